//! `cargo xtask peak-rss [--abtf PATH]… [--sizes 512,1024,2048] [--process-sizes LIST] [--dir DIR]
//! [--fresh]`: the peak resident memory of the CLI's commands as the material grows (issue 24, item 5:
//! bounded memory).
//!
//! Builds nothing: it runs a built `abtf` (default target/release/abtf; several `--abtf` give one
//! column each, e.g. a build from before a change and one from after). It makes its test materials
//! with the CLI itself: at each side, `abtf synthesize` (8 θ × 12 φ + the pole = 97 nodes), `abtf
//! assemble` (RGBA8 sRGB layers, no mips, uncompressed), then `abtf convert` to pca16-f16; and per
//! `--process-sizes` side (default: the same sides) a simulated session for `abtf process` (`abtf
//! simulate`: frames of that side, 12 rotations × 20 LEDs, 256 frames; the output is the 45 % region
//! of interest on a 20 θ × 12 φ grid, 241 nodes). A side whose session cannot be made is left out of
//! `process`, with the reason under the table. Each command runs under GNU time (`/usr/bin/time -f
//! %M`: the child's ru_maxrss; the Debian package `time` is installed when missing), and the table —
//! MiB, the growth per doubling of the side and per megapixel — goes to standard output as Markdown.
//!
//! The materials are made by the first `--abtf` and kept in DIR (default target/peak-rss) for the
//! next run (`--fresh` makes them again).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

const USAGE: &str = "usage: cargo xtask peak-rss [--abtf PATH]... [--sizes 512,1024,2048] \
                     [--process-sizes LIST (default: --sizes)] [--dir DIR] [--fresh]";

struct Options {
    binaries: Vec<PathBuf>,
    sizes: Vec<u32>,
    process_sizes: Option<Vec<u32>>,
    dir: PathBuf,
    fresh: bool,
}

fn sizes(list: Option<&String>) -> Result<Vec<u32>, String> {
    let list = list.ok_or(USAGE)?;
    list.split(',')
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.trim()
                .parse::<u32>()
                .ok()
                .filter(|&n| n >= 16)
                .ok_or_else(|| format!("peak-rss: `{s}` is not a side in pixels (≥ 16)"))
        })
        .collect()
}

fn parse(root: &Path, args: &[String]) -> Result<Options, String> {
    let mut o = Options {
        binaries: Vec::new(),
        sizes: vec![512, 1024, 2048],
        process_sizes: None,
        dir: root.join("target/peak-rss"),
        fresh: false,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--abtf" => o.binaries.push(PathBuf::from(it.next().ok_or(USAGE)?)),
            "--sizes" => o.sizes = sizes(it.next())?,
            "--process-sizes" => o.process_sizes = Some(sizes(it.next())?),
            "--dir" => o.dir = PathBuf::from(it.next().ok_or(USAGE)?),
            "--fresh" => o.fresh = true,
            _ => return Err(format!("peak-rss: unknown argument `{a}`\n{USAGE}")),
        }
    }
    if o.binaries.is_empty() {
        o.binaries.push(root.join("target/release/abtf"));
    }
    for b in &o.binaries {
        if !b.is_file() {
            return Err(format!(
                "peak-rss: {} is not a built abtf (cargo build --release -p abtf-cli --features registration)",
                b.display()
            ));
        }
    }
    if o.sizes.is_empty() {
        return Err(USAGE.into());
    }
    Ok(o)
}

/// Runs `bin -q args…` in `cwd` under GNU time; its peak RSS in KiB and its wall time in seconds.
fn measure(bin: &Path, cwd: &Path, args: &[String]) -> Result<(u64, f64), String> {
    let report = cwd.join(".peak-rss-time");
    let shown = format!("{} -q {}", bin.display(), args.join(" "));
    eprintln!("xtask: $ {shown}");
    let out = Command::new("/usr/bin/time")
        .arg("-f")
        .arg("%M %e")
        .arg("-o")
        .arg(&report)
        .arg(bin)
        .arg("-q")
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| format!("cannot start /usr/bin/time: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "`{shown}` failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let text = std::fs::read_to_string(&report)
        .map_err(|e| format!("cannot read {}: {e}", report.display()))?;
    let _ = std::fs::remove_file(&report);
    // The last line: GNU time puts "Command exited with non-zero status" lines before it.
    let last = text.lines().last().unwrap_or("");
    let mut f = last.split_whitespace();
    match (
        f.next().and_then(|k| k.parse().ok()),
        f.next().and_then(|s| s.parse().ok()),
    ) {
        (Some(kib), Some(secs)) => Ok((kib, secs)),
        _ => Err(format!("GNU time wrote `{last}` for `{shown}`")),
    }
}

/// Makes side `n`'s materials in `dir` with `bin` unless they are there (a `ready` mark).
fn materials(bin: &Path, dir: &Path, n: u32, session: bool, fresh: bool) -> Result<(), String> {
    let mark = dir.join(if session { "ready-session" } else { "ready" });
    if mark.is_file() && !fresh {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let s = n.to_string();
    let steps: Vec<Vec<&str>> = if session {
        if fresh {
            let _ = std::fs::remove_dir_all(dir.join("session"));
        }
        vec![vec!["simulate", "--session", "session", "--size", &s]]
    } else {
        vec![
            vec!["synthesize", "--out", "frames", "--size", &s],
            vec![
                "assemble",
                "--manifest",
                "frames/frames.csv",
                "--out",
                "raw.abtf",
            ],
            vec![
                "convert",
                "raw.abtf",
                "pca16.abtf",
                "--representation",
                "pca16-f16",
            ],
        ]
    };
    for step in steps {
        let args: Vec<String> = step.iter().map(|s| s.to_string()).collect();
        let t = Instant::now();
        // A scan that stops (at large sides on a busy machine the simulated camera can be slow
        // enough for the emulated rig's LED watchdog) says to run it again: it resumes.
        let mut tries = 1;
        while let Err(e) = measure(bin, dir, &args) {
            if tries >= 5 || !e.contains("run the same command again to resume") {
                return Err(e);
            }
            eprintln!("xtask: {e}\nxtask: resuming ({tries})");
            tries += 1;
        }
        eprintln!("xtask: ({:.0} s)", t.elapsed().as_secs_f64());
    }
    std::fs::write(&mark, "").map_err(|e| format!("cannot write {}: {e}", mark.display()))
}

/// One measured command: a row of the table.
struct Row {
    command: &'static str,
    input: &'static str,
    /// Arguments after `abtf -q`; `{out}` becomes a per-binary output name.
    args: &'static [&'static str],
    /// Needs the simulated session (`process`).
    session: bool,
}

const ROWS: &[Row] = &[
    Row {
        command: "inspect",
        input: "pca16-f16",
        args: &["inspect", "pca16.abtf"],
        session: false,
    },
    Row {
        command: "validate",
        input: "raw rgba8-srgb",
        args: &["validate", "raw.abtf"],
        session: false,
    },
    Row {
        command: "validate",
        input: "pca16-f16",
        args: &["validate", "pca16.abtf"],
        session: false,
    },
    Row {
        command: "diff",
        input: "raw vs pca16-f16",
        args: &["diff", "raw.abtf", "pca16.abtf"],
        session: false,
    },
    Row {
        command: "contact-sheet",
        input: "pca16-f16",
        args: &["contact-sheet", "pca16.abtf", "--out", "{out}.png"],
        session: false,
    },
    Row {
        command: "convert",
        input: "raw → pca16-f16",
        args: &[
            "convert",
            "raw.abtf",
            "{out}.abtf",
            "--representation",
            "pca16-f16",
        ],
        session: false,
    },
    Row {
        command: "convert",
        input: "pca16-f16 → rgba16f",
        args: &[
            "convert",
            "pca16.abtf",
            "{out}.abtf",
            "--representation",
            "rgba16f",
        ],
        session: false,
    },
    Row {
        command: "render",
        input: "raw rgba8-srgb",
        args: &[
            "render",
            "raw.abtf",
            "--light",
            "30,40",
            "--out",
            "{out}.png",
        ],
        session: false,
    },
    Row {
        command: "render",
        input: "pca16-f16",
        args: &[
            "render",
            "pca16.abtf",
            "--light",
            "30,40",
            "--out",
            "{out}.png",
        ],
        session: false,
    },
    Row {
        command: "process",
        input: "simulated session",
        args: &["process", "session", "--out", "{out}.abtf"],
        session: true,
    },
];

/// Least-squares slope of `y` against `x`.
fn slope(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

pub fn run(root: &Path, args: &[String]) -> Result<(), String> {
    let o = parse(root, args)?;
    crate::system::ensure_packages(&["time"])?;
    crate::run::started();
    let first = &o.binaries[0];
    let mut process_sizes = o.process_sizes.clone().unwrap_or_else(|| o.sizes.clone());
    for &n in &o.sizes {
        crate::run::step("peak-rss", &format!("materials {n}²"));
        materials(first, &o.dir.join(n.to_string()), n, false, o.fresh)?;
    }
    // A side whose session cannot be made is left out of `process` (and said so), not the run.
    let mut notes = Vec::new();
    process_sizes.retain(|&n| {
        crate::run::step("peak-rss", &format!("simulated session {n}²"));
        match materials(first, &o.dir.join(n.to_string()), n, true, o.fresh) {
            Ok(()) => true,
            Err(e) => {
                eprintln!("xtask: {e}");
                notes.push(format!("no `process` at {n}²: `abtf simulate` failed: {e}"));
                false
            }
        }
    });
    let mut all_sizes = o.sizes.clone();
    all_sizes.extend(&process_sizes);
    all_sizes.sort_unstable();
    all_sizes.dedup();
    // results[row][binary][size] = (KiB, s)
    let mut results = vec![vec![vec![None; all_sizes.len()]; o.binaries.len()]; ROWS.len()];
    for (r, row) in ROWS.iter().enumerate() {
        for (b, bin) in o.binaries.iter().enumerate() {
            for (i, &n) in all_sizes.iter().enumerate() {
                let wanted = if row.session {
                    &process_sizes
                } else {
                    &o.sizes
                };
                if !wanted.contains(&n) {
                    continue;
                }
                crate::run::step(
                    "peak-rss",
                    &format!("{} {} {n}² ({})", row.command, row.input, bin.display()),
                );
                let out = format!("out-{r}-{b}");
                let args: Vec<String> = row.args.iter().map(|a| a.replace("{out}", &out)).collect();
                let dir = o.dir.join(n.to_string());
                // A failed command is a cell of the table, not the end of the run.
                results[r][b][i] =
                    Some(measure(bin, &dir, &args).map_err(|e| eprintln!("xtask: {e}")));
                for ext in ["abtf", "png"] {
                    let _ = std::fs::remove_file(dir.join(format!("{out}.{ext}")));
                }
            }
        }
    }
    print!(
        "{}",
        table(&o.binaries, &all_sizes, &o.sizes, &process_sizes, &results)
    );
    for n in notes {
        println!("\n{n}");
    }
    Ok(())
}

/// `results[row][binary][side]`: not run, failed, or (peak KiB, seconds).
type Results = Vec<Vec<Vec<Option<Result<(u64, f64), ()>>>>>;

/// The Markdown table: one row per command, one column per side (binaries separated by " / "), then
/// the growth per doubling of the side (between the two largest sides measured) and per megapixel
/// (least squares over every side).
fn table(
    binaries: &[PathBuf],
    sizes: &[u32],
    material_sizes: &[u32],
    process_sizes: &[u32],
    results: &Results,
) -> String {
    let mib = |kib: u64| kib as f64 / 1024.0;
    let names: Vec<String> = binaries.iter().map(|b| b.display().to_string()).collect();
    let mut s = format!(
        "Peak RSS in MiB (GNU time %M){}; wall time in parentheses.\n\n| command | input |",
        if names.len() > 1 {
            format!(", {}", names.join(" / "))
        } else {
            format!(", {}", names[0])
        }
    );
    for n in sizes {
        s += &format!(" {n}² |");
    }
    s += " MiB per doubling of the side | MiB per megapixel |\n|---|---|";
    for _ in sizes {
        s += "---:|";
    }
    s += "---:|---:|\n";
    for (row, per_binary) in ROWS.iter().zip(results) {
        s += &format!("| {} | {} |", row.command, row.input);
        for i in 0..sizes.len() {
            let cells: Vec<String> = per_binary
                .iter()
                .map(|r| match r[i] {
                    Some(Ok((kib, secs))) => format!("{:.0} ({secs:.1} s)", mib(kib)),
                    Some(Err(())) => "failed".into(),
                    None => "–".into(),
                })
                .collect();
            s += &format!(" {} |", cells.join(" / "));
        }
        let mut doubling = Vec::new();
        let mut per_mpx = Vec::new();
        for r in per_binary {
            let points: Vec<(u32, f64)> = sizes
                .iter()
                .zip(r)
                .filter_map(|(&n, v)| match v {
                    Some(Ok((kib, _))) => Some((n, mib(*kib))),
                    _ => None,
                })
                .collect();
            doubling.push(match points.as_slice() {
                [.., (a, ya), (b, yb)] if *b == 2 * a => format!("{:+.0}", yb - ya),
                _ => "–".into(),
            });
            let mp: Vec<(f64, f64)> = points
                .iter()
                .map(|&(n, y)| (n as f64 * n as f64 / 1e6, y))
                .collect();
            per_mpx.push(slope(&mp).map_or("–".into(), |v| format!("{v:.1}")));
        }
        s += &format!(" {} | {} |\n", doubling.join(" / "), per_mpx.join(" / "));
    }
    if process_sizes != material_sizes {
        s += &format!(
            "\n`process` measured at sides {process_sizes:?}, the other commands at \
             {material_sizes:?}.\n"
        );
    }
    s
}
