//! `abtf rig-emulator`: its arguments and its run.
//!
//! Run the rig emulator on a pseudo-terminal and print its port, until Ctrl-C (Unix only).

use crate::error::Result;
use crate::output::stdout_error;
use crate::CliError;
use std::path::PathBuf;

/// Run the rig emulator on a pseudo-terminal and print its port, until Ctrl-C (Unix only).
#[derive(clap::Args)]
pub struct Args {
    /// Rig faults (as for `simulate`).
    #[arg(long, default_value = "")]
    pub faults: String,
    #[arg(long, default_value_t = 0x5EED)]
    pub seed: u64,
    /// A fast table and short watchdog/duty windows (tests), instead of the production rig.
    #[arg(long)]
    pub fast: bool,
    /// Also make this path a symbolic link to the pty (e.g. /tmp/abtf-rig).
    #[arg(long)]
    pub link: Option<PathBuf>,
    /// The rig has a ring light around the lens: one more light, on the table's axis (elevation 0,
    /// the last index), that `scan` registers with.
    #[arg(long)]
    pub axis_light: bool,
}

/// Runs `abtf rig-emulator`; `quiet`: no progress bars.
pub fn run(args: Args, _quiet: bool) -> Result<()> {
    let Args {
        faults,
        seed,
        fast,
        link,
        axis_light,
    } = args;
    use crate::rig::{spawn_pty, EmulatorConfig};
    let faults = faults
        .parse()
        .map_err(|e| CliError::with_source("--faults", e))?;
    let base = if fast {
        EmulatorConfig::fast()
    } else {
        EmulatorConfig::default()
    };
    let base = if axis_light {
        base.with_axis_light()
    } else {
        base
    };
    let emu = spawn_pty(EmulatorConfig { seed, ..base }.with_faults(faults))
        .map_err(|e| CliError::with_source("cannot start the rig emulator", e))?;
    if let Some(link) = &link {
        let _ = std::fs::remove_file(link);
        std::os::unix::fs::symlink(emu.port_path(), link)
            .map_err(|e| CliError::with_source(format!("cannot link {}", link.display()), e))?;
    }
    // The emulator serves its port whether or not anyone reads this line (scripts may use
    // --link instead): a closed stdout is not a reason to stop it.
    {
        use std::io::Write as _;
        let mut stdout = std::io::stdout().lock();
        let printed =
            writeln!(stdout, "{}", emu.port_path().display()).and_then(|()| stdout.flush());
        match printed {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => return Err(stdout_error(e)),
            _ => {}
        }
    }
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::SeqCst))
        .map_err(|e| CliError::with_source("cannot install the Ctrl-C handler", e))?;
    while !stop.load(std::sync::atomic::Ordering::SeqCst) {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    if let Some(link) = &link {
        let _ = std::fs::remove_file(link);
    }
    emu.stop();
    Ok(())
}
