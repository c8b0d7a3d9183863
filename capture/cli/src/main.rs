//! `abtf`: ABTF measured materials on the command line. Parses the arguments and dispatches to the
//! command's module (`abtf_cli::commands`); nothing else lives here.

use abtf_capture::note;
use abtf_capture::output::is_stdout_closed;
use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "abtf",
    version,
    about = "ABTF measured materials: capture a sample on the rig or its simulator (scan, simulate, \
             rig-emulator, process, calibrate), build and convert .abtf files (assemble, synthesize, \
             convert, tile), check them (inspect, validate, diff, contact-sheet), preview them (render) \
             or look at them in the browser (view) and plan what a scene loads (plan)"
)]
struct Cli {
    /// Show no progress bars.
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: abtf_cli::commands::Command,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version print to stdout and succeed; a usage error is a user-facing error.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match abtf_cli::commands::run(cli.command, cli.quiet) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader has all it wanted (`| head`): nothing to report.
        Err(e) if is_stdout_closed(&e) => ExitCode::SUCCESS,
        Err(e) => {
            note!("error: {}", e.chain());
            ExitCode::from(1)
        }
    }
}
