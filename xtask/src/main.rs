//! `cargo xtask <command>`: the project's set-up, test and maintenance commands (see README.md).

mod c_abi;
mod demo;
mod fuzz;
mod header;
mod report;
mod run;
mod system;
mod test;

const USAGE: &str = "usage: cargo xtask <command>
  demo          synthesise a material, assemble it, validate, render previews and a contact sheet
  test          every test (installs missing system packages first)
  header        regenerate native/include/abtf.h from native/src/ffi.rs
  c-abi         build libabtf and run the C test program under AddressSanitizer
  fuzz [SECS]   run the file-format fuzz target (default 60 s)
  report [--quick] [--size N]
                measure accuracy vs time (representations, orders, capture density, scene plans)
                into docs/accuracy-vs-time.md and docs/images/ (--quick: a smoke run into target/)";

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("demo") => demo::run(&root),
        Some("test") => test::run(&root),
        Some("header") => header::run(&root),
        Some("c-abi") => c_abi::run(&root),
        Some("report") => report::run(&root, &args[1..]),
        Some("fuzz") => match args.get(1).map(|s| s.parse::<u32>()) {
            None => fuzz::run(&root, 60),
            Some(Ok(secs)) => fuzz::run(&root, secs),
            Some(Err(_)) => Err(format!("fuzz: `{}` is not a number of seconds", args[1])),
        },
        _ => Err(USAGE.to_owned()),
    };
    if let Err(e) = result {
        eprintln!("xtask: {e}");
        std::process::exit(1);
    }
}
