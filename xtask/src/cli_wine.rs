//! The Windows `abtf.exe` against the Linux `abtf`: the command line's default build (abtf-cli, no
//! flags) is pure Rust and builds for Windows, and under Wine they give the same outputs — byte for byte —
//! as the Linux binary on the same inputs: assemble, inspect, validate, render and convert; and
//! `abtf view`'s server answers the same requests with the same bytes and stops on Ctrl-C ([`view`]).

use crate::run::{cargo, status};
use crate::unity::plugins::{ensure_windows_target, Profile, WINDOWS_TARGET};
use crate::unity::{target_dir, wine};
use std::path::Path;
use std::process::Command;

/// One CLI run: its arguments (paths relative to the run folder, so both platforms print the same
/// text) and the output files it writes there.
struct Step {
    args: &'static [&'static str],
    outputs: &'static [&'static str],
}

const STEPS: &[Step] = &[
    Step {
        args: &[
            "assemble",
            "--manifest",
            "frames/frames.csv",
            "--out",
            "m.abtf",
            "--texel",
            "rgba16f",
            "--mips",
            "--compress",
            "lz4",
            "--name",
            "wine",
            "--capture-date",
            "2026-12-16",
        ],
        outputs: &["m.abtf"],
    },
    Step {
        args: &["inspect", "m.abtf"],
        outputs: &[],
    },
    Step {
        args: &["inspect", "m.abtf", "--json"],
        outputs: &[],
    },
    Step {
        args: &["validate", "m.abtf"],
        outputs: &[],
    },
    Step {
        args: &[
            "render", "m.abtf", "--light", "40,30", "--view", "20,200", "--shape", "sphere",
            "--size", "96", "--out", "r.png",
        ],
        outputs: &["r.png"],
    },
    Step {
        args: &[
            "convert",
            "m.abtf",
            "p.abtf",
            "--representation",
            "pca8-f16",
        ],
        outputs: &["p.abtf"],
    },
    Step {
        args: &[
            "convert",
            "m.abtf",
            "s.abtf",
            "--representation",
            "rgba8-srgb",
            "--compress",
            "zstd",
        ],
        outputs: &["s.abtf"],
    },
    Step {
        args: &["inspect", "p.abtf"],
        outputs: &[],
    },
];

/// `profile`: which build of abtf.exe runs under Wine (the test command's: dev, sharing the Windows
/// plugin's dependencies; outputs do not depend on it).
pub fn run(root: &Path, profile: Profile) -> Result<(), String> {
    ensure_windows_target()?;
    status(
        cargo()
            .current_dir(root)
            .args([
                "build",
                "--target",
                WINDOWS_TARGET,
                "--bin",
                "abtf",
                "-p",
                "abtf-cli",
            ])
            .args(profile.flag()),
    )?;
    // The Linux side is the binary the workspace tests already built: `cargo build -p abtf-cli`
    // would resolve features for that package alone and compile a second copy of 52 crates, OpenCV's
    // bindings among them (measured with `cargo build --unit-graph`); the workspace's test build is a
    // no-op after the test command's own, and makes target/debug/abtf otherwise.
    status(
        cargo()
            .current_dir(root)
            .args(["test", "--workspace", "--no-run"])
            .args(crate::run::WORKSPACE_FEATURES),
    )?;
    let target = target_dir(root);
    let exe = target
        .join(WINDOWS_TARGET)
        .join(profile.dir())
        .join("abtf.exe");
    let linux = target.join("debug/abtf");
    let base = target.join("cli-wine");
    let _ = std::fs::remove_dir_all(&base);
    let (lin_dir, win_dir) = (base.join("linux"), base.join("windows"));
    for d in [&lin_dir, &win_dir] {
        std::fs::create_dir_all(d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    }
    // The same input frames for both (made once, by the Linux binary).
    let frames = base.join("frames");
    status(Command::new(&linux).args([
        "synthesize",
        "--out",
        &frames.to_string_lossy(),
        "--size",
        "48",
        "--thetas",
        "4",
        "--phis",
        "6",
    ]))?;
    for d in [&lin_dir, &win_dir] {
        copy_dir(&frames, &d.join("frames"))?;
    }
    wine::build_shim(root, &win_dir)?;
    let win_exe = win_dir.join("abtf.exe");
    std::fs::copy(&exe, &win_exe).map_err(|e| format!("cannot copy {}: {e}", exe.display()))?;

    let mut compared = 0;
    for step in STEPS {
        let shown = step.args.join(" ");
        let mut l = Command::new(&linux);
        l.args(step.args).current_dir(&lin_dir);
        let mut w = wine::command(root, &win_exe, &win_dir);
        w.args(step.args);
        let lo = run_captured(&mut l, &format!("abtf {shown}"))?;
        let wo = run_captured(&mut w, &format!("abtf.exe {shown} (Wine)"))?;
        // Windows consoles end lines with \n here too (we print with println!); compare as text.
        if lo != wo {
            return Err(format!(
                "abtf {shown}: the output differs on Windows\n--- Linux\n{lo}\n--- Windows (Wine)\n{wo}"
            ));
        }
        for out in step.outputs {
            let (a, b) = (read(&lin_dir.join(out))?, read(&win_dir.join(out))?);
            if a != b {
                return Err(format!(
                    "abtf {shown}: {out} differs ({} bytes on Linux, {} on Windows)",
                    a.len(),
                    b.len()
                ));
            }
            compared += 1;
        }
    }
    eprintln!(
        "xtask: abtf.exe under Wine: {} commands, stdout and {compared} output files equal the Linux binary's",
        STEPS.len()
    );
    let mut l = Command::new(&linux);
    l.current_dir(&lin_dir);
    let w = wine::command(root, &win_exe, &win_dir);
    view(l, w)
}

/// What [`view`] asks both servers for (under the token), and the status each must answer.
const VIEW_REQUESTS: &[(&str, u16)] = &[
    ("", 200),
    ("api/0/info.json", 200),
    ("api/1/info.json", 200),
    ("api/0/layer/3?format=rgba8&count=2", 200),
    ("api/0/layer/5?format=f16&mip=0", 200),
    ("api/1/slice/1?count=2", 200),
    ("api/1/pca-basis.bin", 200),
    ("api/1/layer/7", 200),
    ("api/0/contact-sheet.png", 200),
    ("api/0/layer/9999", 404),
    ("api/0/../../etc", 400),
    ("api/2/info.json", 404),
];

/// `abtf view s.abtf p.abtf --no-open` on both (`linux`, `windows`: the commands to run, in their run
/// folders): every [`VIEW_REQUESTS`] answer must have the same status and bytes, a request without
/// the token must be refused (403), and SIGINT — which Wine turns into the console's Ctrl-C — must
/// stop each with "abtf view: stopped" and exit 0.
fn view(mut linux: Command, mut windows: Command) -> Result<(), String> {
    let start = |cmd: &mut Command,
                 what: &str|
     -> Result<
        (
            std::process::Child,
            String,
            std::io::BufReader<std::process::ChildStdout>,
        ),
        String,
    > {
        use std::io::BufRead;
        cmd.args(["view", "s.abtf", "p.abtf", "--no-open"])
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::piped());
        let mut child = cmd
            .spawn()
            .map_err(|e| format!("cannot start {what}: {e}"))?;
        let mut out = std::io::BufReader::new(child.stdout.take().expect("piped"));
        let mut line = String::new();
        out.read_line(&mut line)
            .map_err(|e| format!("cannot read {what}'s output: {e}"))?;
        let url = line
            .split_whitespace()
            .find_map(|w| w.strip_prefix("http://"))
            .map(|u| u.trim_end_matches('/').to_owned());
        match url {
            Some(u) => Ok((child, u, out)),
            None => {
                let _ = child.kill();
                Err(format!("{what} printed no URL: `{line}`"))
            }
        }
    };
    let (mut lc, lu, mut lo) = start(&mut linux, "abtf view")?;
    let (mut wc, wu, mut wo) = match start(&mut windows, "abtf.exe view (Wine)") {
        Ok(w) => w,
        Err(e) => {
            let _ = lc.kill();
            return Err(e);
        }
    };
    let result = (|| {
        for (path, want) in VIEW_REQUESTS {
            let (ls, lb) = http_get(&lu, path)?;
            let (ws, wb) = http_get(&wu, path)?;
            if ls != *want || ws != *want {
                return Err(format!(
                    "abtf view /{path}: {ls} on Linux, {ws} on Windows, not {want}"
                ));
            }
            // A refusal names the request, whose token differs: compare its first words only.
            let same = if *want == 200 {
                lb == wb
            } else {
                lb.split(|&b| b == b':').next() == wb.split(|&b| b == b':').next()
            };
            if !same {
                return Err(format!(
                    "abtf view /{path}: the answer differs ({} bytes on Linux, {} on Windows)",
                    lb.len(),
                    wb.len()
                ));
            }
        }
        let host = wu.split('/').next().unwrap_or_default().to_owned();
        let (status, _) = http_get(&host, "")?;
        if status != 403 {
            return Err(format!(
                "abtf.exe view answered {status} without the token, not 403"
            ));
        }
        Ok(())
    })();
    let mut stopped = Vec::new();
    for (child, out, what) in [
        (&mut lc, &mut lo, "abtf view"),
        (&mut wc, &mut wo, "abtf.exe view (Wine)"),
    ] {
        use std::io::Read;
        let _ = status(Command::new("kill").args(["-INT", &child.id().to_string()]));
        let code = child
            .wait()
            .map_err(|e| format!("cannot wait for {what}: {e}"))?;
        let mut rest = String::new();
        let _ = out.read_to_string(&mut rest);
        stopped.push((what, code, rest));
    }
    result?;
    for (what, code, rest) in stopped {
        if !code.success() || !rest.contains("abtf view: stopped") {
            return Err(format!(
                "{what} did not stop cleanly on SIGINT ({code}): `{rest}`"
            ));
        }
    }
    eprintln!(
        "xtask: abtf.exe view under Wine: {} requests answered as the Linux binary answers them; \
         stopped by Ctrl-C",
        VIEW_REQUESTS.len()
    );
    Ok(())
}

/// GET `http://{base}/{path}` (base: `127.0.0.1:PORT/TOKEN`, or just the address): status and body.
fn http_get(base: &str, path: &str) -> Result<(u16, Vec<u8>), String> {
    use std::io::{Read, Write};
    let (addr, prefix) = base
        .split_once('/')
        .map_or((base, String::new()), |(a, t)| (a, format!("/{t}")));
    let target = format!("{prefix}/{path}");
    let mut s =
        std::net::TcpStream::connect(addr).map_err(|e| format!("cannot connect to {addr}: {e}"))?;
    s.set_read_timeout(Some(std::time::Duration::from_secs(120)))
        .map_err(|e| e.to_string())?;
    write!(
        s,
        "GET {target} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .map_err(|e| format!("cannot send to {addr}: {e}"))?;
    let mut reply = Vec::new();
    s.read_to_end(&mut reply)
        .map_err(|e| format!("cannot read from {addr}: {e}"))?;
    let end = reply
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .ok_or_else(|| format!("GET {target}: no end of headers"))?;
    let head = String::from_utf8_lossy(&reply[..end]);
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .ok_or_else(|| format!("GET {target}: no status in `{head}`"))?;
    Ok((status, reply[end + 4..].to_vec()))
}

fn run_captured(cmd: &mut Command, what: &str) -> Result<String, String> {
    eprintln!("xtask: $ {what}");
    let out = cmd
        .output()
        .map_err(|e| format!("cannot start {what}: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout).replace("\r\n", "\n");
    if !out.status.success() {
        return Err(format!(
            "{what} failed ({}):\n{stdout}{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(stdout)
}

fn read(p: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()))
}

/// Copies a folder tree (`synthesize` writes `frames.csv` beside a `frames/` folder of PNGs).
fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    std::fs::create_dir_all(to).map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    for e in std::fs::read_dir(from).map_err(|e| format!("cannot list {}: {e}", from.display()))? {
        let e = e.map_err(|e| e.to_string())?;
        let (p, dest) = (e.path(), to.join(e.file_name()));
        if e.file_type().map_err(|e| e.to_string())?.is_dir() {
            copy_dir(&p, &dest)?;
        } else {
            std::fs::copy(&p, &dest).map_err(|e| format!("cannot copy {}: {e}", p.display()))?;
        }
    }
    Ok(())
}
