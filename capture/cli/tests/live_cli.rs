//! `abtf simulate --view` over real HTTP: the command runs as a user runs it (`--view --view-no-open`),
//! the test reads the URL it prints and talks to it through a TCP socket while and after it scans.
//! The session — begun without `--view`, resumed with it — is what a scan without `--view` writes
//! (bit for bit); status.json counts every frame and
//! rotation and names the preview's generation; the contact sheet has a column per rotation; the
//! preview is served through `abtf view`'s own page and routes under `preview/<g>/`, is close to the
//! simulator's truth, and the generation before the last is still served, the one before that not;
//! the token and Host rules hold; after the scan the viewer stays up until SIGINT, then exits 0.
//!
//! What happens mid-scan is tested frame by frame in `view::live`'s unit tests (the observer fed one
//! frame at a time); here every wait is for a state (a line of output, status.json saying so) with a
//! generous deadline, and nothing is asserted about timing.

#![cfg(all(unix, feature = "registration"))]

mod cli_support;

#[path = "../../tests/session_support/mod.rs"]
mod session_support;

use abtf::{MaterialFile, NodeSource};
use cli_support::{http_request, Reply};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

const ROTATIONS: u32 = 3;
const LEDS: u32 = 3;

fn simulate_args(session: &Path) -> Vec<String> {
    [
        "simulate",
        "--quiet",
        "--session",
        session.to_str().unwrap(),
        "--rotations",
        &ROTATIONS.to_string(),
        "--leds",
        &LEDS.to_string(),
        "--size",
        "64",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// A running `abtf simulate --view`; killed when dropped (a failing test leaves nothing).
struct Live {
    child: Child,
    stdout: BufReader<ChildStdout>,
    port: u16,
    token: String,
    /// The command: `simulate` or `scan`.
    name: String,
}

impl Live {
    /// `abtf ARGS --view --view-no-open --view-port 0`, once it has printed its URL.
    fn start(args: &[String]) -> Live {
        let name = args[0].clone();
        let mut child = Command::new(env!("CARGO_BIN_EXE_abtf"))
            .args(args)
            .args(["--view", "--view-no-open", "--view-port", "0"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("abtf runs");
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        assert!(line.starts_with(&format!("abtf {name}: ")), "{line}");
        let url = line
            .split_whitespace()
            .find(|w| w.starts_with("http://"))
            .unwrap_or_else(|| panic!("no URL in `{line}`"));
        let rest = url.strip_prefix("http://127.0.0.1:").expect(url);
        let (port, path) = rest.split_once('/').unwrap();
        let token = path.trim_end_matches('/').to_string();
        assert_eq!(token.len(), 32, "{url}");
        let mut next = String::new();
        stdout.read_line(&mut next).unwrap();
        assert!(next.contains("Ctrl-C"), "{next}");
        Live {
            child,
            stdout,
            port: port.parse().unwrap(),
            token,
            name,
        }
    }

    /// The next line the command prints.
    fn line(&mut self) -> String {
        let mut line = String::new();
        self.stdout.read_line(&mut line).unwrap();
        line
    }

    /// GET `/<token>/<rest>`.
    fn api(&self, rest: &str) -> Reply {
        self.request(
            &format!("/{}/{rest}", self.token),
            Some(&format!("127.0.0.1:{}", self.port)),
        )
    }

    /// One GET, sent verbatim ([`http_request`]).
    fn request(&self, path: &str, host: Option<&str>) -> Reply {
        http_request(self.port, "GET", path, host)
    }

    /// status.json.
    fn status(&self) -> serde_json::Value {
        self.api("api/live/status.json").json()
    }

    /// Waits (a state, not a time: the deadline is only there so a broken build fails) until
    /// status.json says `done`.
    fn wait_for(&self, what: &str, done: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
        let deadline = Instant::now() + Duration::from_secs(300);
        loop {
            let s = self.status();
            if done(&s) {
                return s;
            }
            assert!(Instant::now() < deadline, "never {what}: {s:#}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// SIGINT, as Ctrl-C sends it: the command says the viewer stopped and exits 0.
    fn interrupt(mut self) {
        use nix::sys::signal::{kill, Signal};
        use nix::unistd::Pid;
        kill(Pid::from_raw(self.child.id() as i32), Signal::SIGINT).unwrap();
        let mut rest = String::new();
        self.stdout.read_to_string(&mut rest).unwrap();
        let stopped = format!("abtf {}: viewer stopped", self.name);
        assert!(rest.contains(&stopped), "{rest}");
        let status = self.child.wait().unwrap();
        assert_eq!(status.code(), Some(0), "{status}");
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn f16s(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(2)
        .map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32())
        .collect()
}

#[test]
fn simulate_view_serves_the_session_filling_in_then_stays_up_until_ctrl_c() {
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("live/s");
    // A scan the rig dropped after rotation 0: --view resumes it, the journaled frames shown first.
    let out = Command::new(env!("CARGO_BIN_EXE_abtf"))
        .args(simulate_args(&session))
        .args(["--faults", "disconnect-after=25"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        session_support::journaled(&session),
        4 + (1 + LEDS as usize)
    );
    let mut live = Live::start(&simulate_args(&session));

    // Answering from the start, whatever the scan has done by now.
    let page = live.api("");
    assert_eq!(page.status, 200);
    assert_eq!(page.content_type, "text/html; charset=utf-8");
    assert!(page.text().contains("api/live/status.json"));
    let first = live.status();
    assert_eq!(first["command"], "simulate");
    assert!(first["generation"].as_u64().unwrap() <= ROTATIONS as u64);

    // The token and the Host come first, as for `abtf view`.
    live.request(
        "/api/live/status.json",
        Some(&format!("127.0.0.1:{}", live.port)),
    )
    .refused(403, "token");
    live.request(
        "/0123456789abcdef0123456789abcdef/api/live/status.json",
        Some(&format!("127.0.0.1:{}", live.port)),
    )
    .refused(403, "token");
    live.request(
        &format!("/{}/api/live/status.json", live.token),
        Some("evil.example"),
    )
    .refused(403, "Host");
    live.api("api/live/../live/status.json")
        .refused(400, "`..`");
    live.api("api/0/info.json").refused(404, "not found");

    // The scan ends; the command says the viewer stays up.
    let done = live.line();
    assert!(
        done.contains("scan complete; the viewer stays up until Ctrl-C"),
        "{done}"
    );
    // Once the worker has taken in every frame: every count, and one preview per rotation.
    let expected = 4 + ROTATIONS as u64 * (1 + LEDS as u64);
    let s = live.wait_for("took in every frame and built the last preview", |s| {
        s["frames_shown"] == expected && s["generation"] == ROTATIONS as u64
    });
    assert_eq!(s["state"], "complete");
    assert_eq!(s["session"], "s");
    assert_eq!(s["frames_expected"], expected);
    assert_eq!(s["frames_journaled"], expected);
    assert_eq!(s["rotations_complete"], ROTATIONS as u64);
    assert_eq!(s["rotations_expected"], ROTATIONS as u64);
    assert!(s["problem"].is_null(), "{}", s["problem"]);
    assert_eq!(s["preview"]["rotations"], serde_json::json!([0, 1, 2]));
    let g = ROTATIONS as u64;
    assert_eq!(s["preview"]["page"], format!("preview/{g}/"));

    // The grid so far is the truth's grid: θ of the LEDs, φ of the reported angles.
    let truth = MaterialFile::open(session.join("truth.abtf")).unwrap();
    let theta: Vec<f32> = serde_json::from_value(s["grid"]["theta_deg"].clone()).unwrap();
    let phi: Vec<f32> = serde_json::from_value(s["grid"]["phi_deg"].clone()).unwrap();
    assert_eq!(theta, truth.grid().theta_deg());
    assert_eq!(phi, truth.grid().phi_deg());

    // The contact sheet: a PNG with a column per rotation and a row per θ ring under the
    // reference row.
    let sheet = live.api("api/live/contact-sheet.png");
    assert_eq!(
        (sheet.status, sheet.content_type.as_str()),
        (200, "image/png")
    );
    let img = image::load_from_memory(&sheet.body).unwrap();
    let roi = truth.width();
    let layout = abtf_cli::contact_sheet::SheetLayout::of(roi, roi, 96, &theta, &phi, LEDS + 1);
    assert_eq!((img.width(), img.height()), layout.size());

    // The preview, through `abtf view`'s page and routes under preview/<g>/.
    let page = live.api(&format!("preview/{g}/"));
    assert_eq!(page.status, 200);
    assert!(page.text().contains("const FILE_COUNT = 1;"));
    let info = live.api(&format!("preview/{g}/api/0/info.json")).json();
    assert_eq!(info["index"], 0);
    assert_eq!(info["representation"], "rgba16f");
    assert_eq!(info["node_count"], truth.grid().node_count());
    assert_eq!(info["theta_deg"], s["grid"]["theta_deg"]);
    assert_eq!(info["phi_deg"], s["grid"]["phi_deg"]);
    assert!(info["metadata"]["notes"]
        .as_str()
        .unwrap()
        .contains("not registered"));
    // Its stored slices too (what the page uploads as they are): RGBA16F, 8 bytes a texel.
    let slice = live.api(&format!("preview/{g}/api/0/slice/0?count=2"));
    assert_eq!(slice.status, 200, "{}", slice.text());
    assert_eq!(
        slice.body.len() as u32,
        2 * 8 * truth.width() * truth.height()
    );
    live.api(&format!("preview/{g}/api/0/pca-basis.bin"))
        .refused(404, "not a PCA");
    let sheet = live.api(&format!("preview/{g}/api/0/contact-sheet.png"));
    assert_eq!(
        (sheet.status, sheet.content_type.as_str()),
        (200, "image/png")
    );
    // Every measured node is near the truth (no effects, the centre where the schedule says: the
    // placement by the reported angle is the true geometry; what remains is its bilinear lookup).
    let source = NodeSource::new(&truth).unwrap();
    let (mut err, mut peak, mut n) = (0f64, 0f64, 0usize);
    for node in 0..truth.grid().measured_node_count() {
        let r = live.api(&format!("preview/{g}/api/0/layer/{node}"));
        assert_eq!(r.status, 200, "{}", r.text());
        let got = f16s(&r.body);
        let want = source.node(node).unwrap();
        assert_eq!(got.len(), want.texels.len() * 4);
        for (g, w) in got.chunks_exact(4).zip(&want.texels) {
            for c in 0..3 {
                err += (g[c] as f64 - w[c] as f64).powi(2);
                peak = peak.max(w[c] as f64);
                n += 1;
            }
        }
    }
    let psnr = 10.0 * (peak * peak / (err / n as f64)).log10();
    // 34.3 dB measured.
    assert!(psnr > 30.0, "the preview is {psnr:.1} dB from the truth");

    // The generation before is still served (a page that began on it finishes); the one before
    // that is gone, and the answer names the current one.
    assert_eq!(
        live.api(&format!("preview/{}/api/0/info.json", g - 1))
            .json()["index"],
        0
    );
    live.api(&format!("preview/{}/api/0/info.json", g - 2))
        .refused(404, &format!("preview/{g}/"));
    live.api("preview/").refused(404, "status.json");

    live.interrupt();

    // The session is intact and is the one a scan without --view writes, bit for bit.
    let session_read = abtf_capture::session::Session::open(&session).unwrap();
    assert_eq!(session_read.rotations.len(), ROTATIONS as usize);
    let plain = dir.path().join("plain/s");
    cli_support::ok(
        &simulate_args(&plain)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    session_support::assert_same_session(&session, &plain);
}

#[test]
fn the_view_options_need_view() {
    for extra in [&["--view-no-open"][..], &["--view-port", "8080"]] {
        let dir = tempfile::tempdir().unwrap();
        let mut args = simulate_args(&dir.path().join("s"));
        args.extend(extra.iter().map(|s| s.to_string()));
        let out = Command::new(env!("CARGO_BIN_EXE_abtf"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains("--view"), "{err}");
        assert!(!dir.path().join("s").exists(), "nothing is scanned");
    }
}

/// `abtf scan --view` on the rig emulator with a folder camera: the same viewer (the scan's own
/// Ctrl-C handler is the viewer's), a preview per rotation, SIGINT after the scan exits 0.
#[test]
fn scan_view_serves_a_scan_of_the_rig_emulator() {
    let dir = tempfile::tempdir().unwrap();
    let shots = dir.path().join("shots");
    cli_support::ok(&[
        "synthesize",
        "--out",
        shots.to_str().unwrap(),
        "--size",
        "64",
        "--thetas",
        "2",
        "--phis",
        "6",
    ]);
    let mut emulator = Command::new(env!("CARGO_BIN_EXE_abtf"))
        .args(["rig-emulator", "--fast"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    struct Kill(Child);
    impl Drop for Kill {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let mut line = String::new();
    BufReader::new(emulator.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let _emulator = Kill(emulator);
    let port = line.trim().to_string();
    let session = dir.path().join("session");
    let args: Vec<String> = [
        "scan",
        "--quiet",
        "--port",
        &port,
        "--camera",
        &format!("folder:{}", shots.join("frames").display()),
        "--rotations",
        "2",
        "--leds",
        "2",
        "--roi",
        "8,8,48,48",
        "--session",
        session.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut live = Live::start(&args);
    let done = live.line();
    assert!(done.contains("abtf scan: scan complete"), "{done}");
    let s = live.wait_for("built the last preview", |s| {
        s["frames_shown"] == 10 && s["generation"] == 2
    });
    assert_eq!(s["command"], "scan");
    assert_eq!(
        (s["state"].as_str(), s["rotations_complete"].as_u64()),
        (Some("complete"), Some(2))
    );
    assert_eq!(s["grid"]["phi_deg"], serde_json::json!([0.0, 180.0]));
    assert!(s["problem"].is_null(), "{}", s["problem"]);
    let info = live.api("preview/2/api/0/info.json").json();
    assert_eq!(
        (info["width"].as_u64(), info["node_count"].as_u64()),
        (Some(48), Some(5))
    );
    assert_eq!(live.api("preview/2/api/0/layer/0").status, 200);
    live.interrupt();
    assert_eq!(session_support::journaled(&session), 10);
}
