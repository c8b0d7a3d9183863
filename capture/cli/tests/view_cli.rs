//! `abtf view` over real HTTP: the command runs as a user runs it (`--no-open --port 0`), the tests
//! read the URL it prints and talk to it through a TCP socket, byte for byte: the page loads with the
//! token, a missing or wrong token or another Host is forbidden, unknown paths are not found,
//! traversal is refused, the server goes on answering after bad requests, every node's bytes are what
//! abtf's reader decodes (raw, 8-bit and PCA), info.json describes the file, the contact sheet is
//! `abtf contact-sheet`'s picture, and SIGINT ends it with exit 0. No sleeps: every wait is on a line
//! of the command's output or on a socket.

mod cli_support;

use abtf::{write_material, AngleGrid, MaterialFile, NodeSource, TexelFormat, WriteOptions};
use abtf_testkit::materials::GroundTruth;
use cli_support::{abtf, http_request, ok, s, Reply};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::Duration;

/// 4 rings × 6 azimuths; 24 × 16 texels (not square, so rows and columns cannot be swapped unseen).
fn grid() -> AngleGrid {
    AngleGrid::new(
        vec![10.0, 30.0, 50.0, 70.0],
        (0..6).map(|p| 60.0 * p as f32).collect(),
    )
    .unwrap()
}

fn layers() -> Vec<abtf::LinearImage> {
    let full = GroundTruth::BrushedMetal.model(24).capture(&grid());
    // 24 × 16: the bottom 16 rows of each 24 × 24 capture.
    full.into_iter()
        .map(|img| abtf::LinearImage {
            width: 24,
            height: 16,
            texels: img.texels[..24 * 16].to_vec(),
        })
        .collect()
}

fn material(dir: &Path, name: &str, texel_format: TexelFormat, mips: bool) -> PathBuf {
    let path = dir.join(name);
    let opts = WriteOptions {
        texel_format,
        mips,
        ..WriteOptions::default()
    };
    write_material(&path, grid(), &layers(), opts).unwrap();
    path
}

/// A running `abtf view`: its port and token; killed when dropped (a failing test leaves nothing).
struct Viewer {
    child: Child,
    stdout: BufReader<ChildStdout>,
    port: u16,
    token: String,
}

impl Viewer {
    fn start(files: &[&Path]) -> Viewer {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_abtf"));
        cmd.arg("view")
            .args(files)
            .args(["--no-open", "--port", "0"])
            .stderr(Stdio::inherit());
        Viewer::spawn(cmd)
    }

    /// Runs `cmd` (an `abtf view`) and waits for the URL it prints.
    fn spawn(mut cmd: Command) -> Viewer {
        let mut child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .spawn()
            .expect("abtf runs");
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        // The first line names the URL: http://127.0.0.1:PORT/TOKEN/
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let url = line
            .split_whitespace()
            .find(|w| w.starts_with("http://"))
            .unwrap_or_else(|| panic!("no URL in `{line}`"));
        let rest = url.strip_prefix("http://127.0.0.1:").expect(url);
        let (port, path) = rest.split_once('/').unwrap();
        let token = path.trim_end_matches('/').to_string();
        assert_eq!(token.len(), 32, "{url}");
        assert!(token.bytes().all(|b| b.is_ascii_hexdigit()), "{url}");
        let mut next = String::new();
        stdout.read_line(&mut next).unwrap();
        assert!(next.contains("Ctrl-C"), "{next}");
        Viewer {
            child,
            stdout,
            port: port.parse().unwrap(),
            token,
        }
    }

    /// GET `path` with this server's Host.
    fn get(&self, path: &str) -> Reply {
        self.request("GET", path, Some(&format!("127.0.0.1:{}", self.port)))
    }

    /// GET `/<token>/<rest>`.
    fn api(&self, rest: &str) -> Reply {
        self.get(&format!("/{}/{rest}", self.token))
    }

    /// One request, sent verbatim ([`http_request`]).
    fn request(&self, method: &str, path: &str, host: Option<&str>) -> Reply {
        http_request(self.port, method, path, host)
    }

    /// SIGINT, as Ctrl-C sends it: the command says it stopped and exits 0.
    fn interrupt(mut self) {
        #[cfg(unix)]
        {
            use nix::sys::signal::{kill, Signal};
            use nix::unistd::Pid;
            kill(Pid::from_raw(self.child.id() as i32), Signal::SIGINT).unwrap();
            let mut rest = String::new();
            self.stdout.read_to_string(&mut rest).unwrap();
            assert!(rest.contains("abtf view: stopped"), "{rest}");
            let status = self.child.wait().unwrap();
            assert_eq!(status.code(), Some(0), "{status}");
        }
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Little-endian f16 of linear RGBA texels: what the layer route's format=f16 must send.
fn f16_bytes(texels: &[[f32; 4]]) -> Vec<u8> {
    texels
        .iter()
        .flatten()
        .flat_map(|c| half::f16::from_f32(*c).to_le_bytes())
        .collect()
}

#[test]
fn the_page_info_and_every_node_come_over_http_and_bad_requests_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let raw = material(dir.path(), "brushed.abtf", TexelFormat::Rgba16Float, true);
    let pca = dir.path().join("brushed-pca.abtf");
    ok(&["convert", s(&raw), s(&pca), "--representation", "pca4-f16"]);
    let v = Viewer::start(&[&raw, &pca]);

    // The page, with the shader and the file count put in.
    let page = v.api("");
    assert_eq!(page.status, 200);
    assert_eq!(page.content_type, "text/html; charset=utf-8");
    let html = page.text();
    assert!(html.contains("<title>abtf view</title>"));
    assert!(html.contains("const FILE_COUNT = 2;"));
    assert!(html.contains("uniform AbtfWeb") && html.contains("sampler2DArray abtfLayers"));
    assert!(!html.contains("{{"), "a placeholder was left in the page");

    // The token: missing, wrong, a prefix of it; another Host.
    v.get("/").refused(403, "token");
    v.get("/api/0/info.json").refused(403, "token");
    v.get("/0123456789abcdef0123456789abcdef/")
        .refused(403, "token");
    v.get(&format!("/{}/", &v.token[..31]))
        .refused(403, "token");
    v.request("GET", &format!("/{}/", v.token), Some("evil.example"))
        .refused(403, "Host");
    v.request("GET", &format!("/{}/", v.token), None)
        .refused(403, "Host");

    // Unknown paths, files and nodes; traversal, encoded or not.
    v.api("index.html").refused(404, "not found");
    v.api("api/2/info.json").refused(404, "file 2");
    v.api("api/0/layer/25").refused(404, "node 25");
    v.api("api/0/layer/0?mip=9").refused(404, "mip 9");
    v.api("../../../../etc/passwd").refused(400, "`..`");
    v.api("api/0/../../etc/passwd").refused(400, "`..`");
    v.api("%2e%2e/%2e%2e/etc/passwd")
        .refused(400, "percent-encoding");
    v.api("api/0/layer/%30").refused(400, "percent-encoding");
    v.api("api/0/layer/0?format=rgba8").refused(400, "f16 only");
    v.api("api/0/layer/0?format=png")
        .refused(400, "format `png`");
    v.request(
        "POST",
        &format!("/{}/", v.token),
        Some(&format!("127.0.0.1:{}", v.port)),
    )
    .refused(405, "GET only");
    // Still answering.
    assert_eq!(v.api("").status, 200);

    // info.json: what the file says.
    let f = MaterialFile::open(&raw).unwrap();
    let info = v.api("api/0/info.json").json();
    assert_eq!(info["index"], 0);
    assert_eq!(info["name"], "brushed.abtf");
    assert_eq!(
        (info["width"].as_u64(), info["height"].as_u64()),
        (Some(24), Some(16))
    );
    assert_eq!(
        info["theta_deg"],
        serde_json::json!([10.0, 30.0, 50.0, 70.0])
    );
    assert_eq!(
        info["phi_deg"],
        serde_json::json!([0.0, 60.0, 120.0, 180.0, 240.0, 300.0])
    );
    assert_eq!(info["node_count"], 25);
    assert_eq!(info["pole_node"], 24);
    assert_eq!(info["representation"], "rgba16f");
    assert_eq!(info["layer_formats"], serde_json::json!(["f16"]));
    assert_eq!(
        info["mips"],
        serde_json::json!([[24, 16], [12, 8], [6, 4], [3, 2], [1, 1]])
    );
    assert_eq!(info["mips"].as_array().unwrap().len() as u32, f.mip_count());
    assert_eq!(info["tiling"]["method"], "repeat");
    assert_eq!(
        info["metadata"]["size_mm"],
        serde_json::json!(f.metadata().size_mm)
    );
    assert_eq!(
        info["metadata"]["observer_falloff"]["strength"],
        serde_json::json!(f.metadata().observer_falloff.strength)
    );
    let pca_info = v.api("api/1/info.json").json();
    assert_eq!(pca_info["name"], "brushed-pca.abtf");
    assert_eq!(pca_info["representation"], "pca4-f16");
    assert_eq!(pca_info["pca_basis"], 4);
    assert_eq!(pca_info["node_count"], 25);

    // Every node at every mip: what abtf's reader decodes (a PCA through its reconstruction).
    for (index, path) in [(0, &raw), (1, &pca)] {
        let file = MaterialFile::open(path).unwrap();
        for mip in 0..file.mip_count() {
            let source = NodeSource::at_mip(&file, mip).unwrap();
            for node in 0..file.grid().node_count() {
                let r = v.api(&format!("api/{index}/layer/{node}?mip={mip}"));
                assert_eq!(r.status, 200, "{}", r.text());
                assert_eq!(r.content_type, "application/octet-stream");
                let want = f16_bytes(&source.node(node).unwrap().texels);
                assert!(r.body == want, "file {index} node {node} mip {mip} differs");
            }
        }
    }
    // The explicit default says the same; a run of nodes is the nodes one after the other.
    assert!(v.api("api/0/layer/3?mip=0&format=f16").body == v.api("api/0/layer/3").body);
    for (index, mip) in [(0, 0), (0, 2), (1, 1)] {
        let run = v.api(&format!("api/{index}/layer/0?mip={mip}&count=25"));
        assert_eq!(run.status, 200, "{}", run.text());
        let singles: Vec<u8> = (0..25)
            .flat_map(|n| v.api(&format!("api/{index}/layer/{n}?mip={mip}")).body)
            .collect();
        assert!(
            run.body == singles,
            "file {index} mip {mip}: the run differs"
        );
    }
    v.api("api/0/layer/20?count=6").refused(404, "node 25");
    v.api("api/0/layer/0?count=0").refused(400, "count `0`");

    // The contact sheet: abtf contact-sheet's picture (thumbnails 96 wide).
    let sheet = v.api("api/0/contact-sheet.png");
    assert_eq!(
        (sheet.status, sheet.content_type.as_str()),
        (200, "image/png")
    );
    let served = image::load_from_memory(&sheet.body).unwrap().to_rgb8();
    let out = dir.path().join("sheet.png");
    ok(&["contact-sheet", s(&raw), "--out", s(&out)]);
    let made = image::open(&out).unwrap().to_rgb8();
    assert!(
        served == made,
        "the served contact sheet differs from abtf contact-sheet's"
    );

    v.interrupt();
}

#[test]
fn an_8_bit_file_serves_its_stored_texels_and_linear_f16() {
    let dir = tempfile::tempdir().unwrap();
    let srgb = material(dir.path(), "srgb.abtf", TexelFormat::Rgba8Srgb, false);
    let v = Viewer::start(&[&srgb]);
    let info = v.api("api/0/info.json").json();
    assert_eq!(info["layer_formats"], serde_json::json!(["rgba8", "f16"]));
    assert_eq!(info["rgba8_srgb"], true);
    assert!(v.api("").text().contains("const FILE_COUNT = 1;"));
    v.api("api/1/info.json").refused(404, "serves 1 file");
    let file = MaterialFile::open(&srgb).unwrap();
    let source = NodeSource::new(&file).unwrap();
    for node in [0, 7, 24] {
        let r = v.api(&format!("api/0/layer/{node}?format=rgba8"));
        assert_eq!(r.status, 200, "{}", r.text());
        assert!(
            r.body == file.read_layer_vec(node, 0).unwrap(),
            "node {node}"
        );
        assert_eq!(r.body.len(), 24 * 16 * 4);
        let run = v.api(&format!("api/0/layer/{node}?format=rgba8&count=1"));
        assert!(run.body == r.body);
        let f16 = v.api(&format!("api/0/layer/{node}?format=f16"));
        assert!(f16.body == f16_bytes(&source.node(node).unwrap().texels));
    }
    v.interrupt();
}

/// `abtf convert SRC DST --representation R`.
fn convert(src: &Path, dst: &Path, representation: &str) {
    let out = Command::new(env!("CARGO_BIN_EXE_abtf"))
        .args(["--quiet", "convert"])
        .arg(src)
        .arg(dst)
        .args(["--representation", representation])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn pca_and_block_files_serve_their_stored_slices_and_the_basis() {
    let dir = tempfile::tempdir().unwrap();
    let src = material(dir.path(), "src.abtf", TexelFormat::Rgba16Float, true);
    let pca = dir.path().join("pca.abtf");
    convert(&src, &pca, "pca8-u8");
    let bc6h = dir.path().join("bc6h.abtf");
    convert(&src, &bc6h, "bc6h");
    let v = Viewer::start(&[&pca, &bc6h]);
    // The PCA: its coefficient slices as stored, its basis texture and decode tables.
    let file = MaterialFile::open(&pca).unwrap();
    let basis = file.pca().unwrap();
    let info = v.api("api/0/info.json").json();
    assert_eq!(info["stored"]["format"], "pca-rgba8");
    assert_eq!(info["stored"]["slices"], 4);
    assert_eq!(info["pca"]["basis_count"], 8);
    assert_eq!(info["pca"]["rows"], basis.rows());
    assert_eq!(info["pca"]["cols"], basis.cols());
    let scale: Vec<f32> = serde_json::from_value(info["pca"]["decode_scale"].clone()).unwrap();
    assert_eq!(scale, basis.decode_scale());
    for mip in 0..file.mip_count() {
        assert_eq!(
            info["stored"]["bytes"][mip as usize],
            file.stored_layer_len(mip).unwrap()
        );
    }
    let r = v.api("api/0/slice/1?count=3&mip=1");
    assert_eq!(r.status, 200, "{}", r.text());
    let want: Vec<u8> = (1..4)
        .flat_map(|s| file.read_stored_vec(s, 1).unwrap())
        .collect();
    assert!(r.body == want);
    assert!(v.api("api/0/pca-basis.bin").body == basis.texture());
    v.api("api/0/slice/4").refused(404, "4 slices");
    v.api("api/0/slice/0?mip=9").refused(404, "mip 9");
    v.api("api/0/slice/0?format=f16").refused(400, "format=f16");
    // The BC6H file: its blocks as a GPU uploads them (16 bytes a 4 × 4 block); no basis.
    let file = MaterialFile::open(&bc6h).unwrap();
    let info = v.api("api/1/info.json").json();
    assert_eq!(info["stored"]["format"], "bc6h");
    assert!(info["pca"].is_null());
    let r = v.api("api/1/slice/24");
    assert_eq!(r.body.len(), (24 / 4) * (16 / 4) * 16);
    assert!(r.body == file.read_stored_vec(24, 0).unwrap());
    v.api("api/1/pca-basis.bin").refused(404, "not a PCA");
    // The page has both shaders.
    let page = v.api("").text();
    assert!(page.contains("uniform highp sampler2DArray abtfLayers;"));
    assert!(page.contains("uniform highp sampler2DArray abtfCoeffs;"));
    v.interrupt();
}

#[test]
fn a_damaged_layer_is_a_500_naming_it_and_the_server_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let path = material(dir.path(), "damaged.abtf", TexelFormat::Rgba8Srgb, false);
    // One byte of one node's texels flipped: the file opens (its directory is intact), that node's
    // checksum fails when it is read.
    let file = MaterialFile::open(&path).unwrap();
    let entry = file.entry(7, 0).unwrap();
    drop(file);
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[entry.offset as usize + 5] ^= 0x40;
    std::fs::write(&path, &bytes).unwrap();
    let v = Viewer::start(&[&path]);
    for route in [
        "api/0/layer/7?format=rgba8",
        "api/0/layer/7?format=f16",
        "api/0/layer/6?count=3&format=rgba8",
        "api/0/slice/7",
    ] {
        let r = v.api(route);
        r.refused(500, "7");
        assert!(
            r.text().to_lowercase().contains("checksum"),
            "{route}: {}",
            r.text()
        );
    }
    // Every other node, and the rest of the API, still answer.
    assert_eq!(v.api("api/0/layer/6?format=rgba8").status, 200);
    assert_eq!(v.api("api/0/layer/6?format=f16").status, 200);
    assert_eq!(v.api("api/0/slice/8").status, 200);
    assert_eq!(v.api("api/0/info.json").status, 200);
    v.interrupt();
}

#[test]
fn a_file_that_is_not_an_abtf_fails_at_start_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let good = material(dir.path(), "good.abtf", TexelFormat::Rgba8Srgb, false);
    let text = dir.path().join("notes.txt");
    std::fs::write(&text, "not a material").unwrap();
    let broken = dir.path().join("broken.abtf");
    std::fs::write(&broken, "not a material either").unwrap();
    let missing = dir.path().join("missing.abtf");
    for (args, says) in [
        (
            vec![s(&text)],
            format!("{} is not an .abtf file", text.display()),
        ),
        (
            vec![s(&good), s(&text)],
            format!("{} is not an .abtf file", text.display()),
        ),
        (
            vec![s(&broken)],
            format!("cannot open {}", broken.display()),
        ),
        (
            vec![s(&missing)],
            format!("cannot open {}", missing.display()),
        ),
    ] {
        let mut all = vec!["view"];
        all.extend(&args);
        all.push("--no-open");
        let out = abtf(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.starts_with("error: ") && err.contains(&says), "{err}");
        assert!(out.stdout.is_empty(), "something was served for {args:?}");
    }
}

#[test]
fn a_browser_that_cannot_start_is_a_note_and_the_server_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let good = material(dir.path(), "good.abtf", TexelFormat::Rgba8Srgb, false);
    // No xdg-open / open / cmd on an empty PATH.
    let empty = dir.path().join("no-programs");
    std::fs::create_dir(&empty).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_abtf"));
    cmd.arg("view")
        .arg(&good)
        .env("PATH", &empty)
        .stderr(Stdio::piped());
    let mut v = Viewer::spawn(cmd);
    let mut stderr = BufReader::new(v.child.stderr.take().unwrap());
    let mut note = String::new();
    stderr.read_line(&mut note).unwrap();
    assert!(note.starts_with("note: cannot start a browser"), "{note}");
    assert!(note.contains("open the URL above by hand"), "{note}");
    assert_eq!(v.api("").status, 200);
    v.interrupt();
}

/// The browser is opened on a launch file that redirects to the URL: the token is in the file
/// (this user's only), never in the launcher's arguments (the process list). A stand-in xdg-open
/// writes its arguments and the file it was given into a FIFO the test reads.
#[cfg(target_os = "linux")]
#[test]
fn the_browser_opens_a_launch_file_and_the_token_is_not_an_argument() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let good = material(dir.path(), "good.abtf", TexelFormat::Rgba8Srgb, false);
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let fifo = dir.path().join("launched");
    nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::S_IRWXU).unwrap();
    let script = bin.join("xdg-open");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\n{{ echo \"$@\"; cat \"$1\"; ls -l \"$1\"; }} > '{}'\n",
            fifo.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_abtf"));
    cmd.arg("view")
        .arg(&good)
        .env("PATH", format!("{}:/usr/bin:/bin", bin.display()))
        .stderr(Stdio::inherit());
    let v = Viewer::spawn(cmd);
    // Read on a thread, so a launcher that never runs fails the test (a deadline) instead of hanging it.
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || tx.send(std::fs::read_to_string(&fifo).unwrap()));
    let launched = rx
        .recv_timeout(Duration::from_secs(60))
        .expect("the stand-in xdg-open was never run");
    let mut lines = launched.lines();
    let argv = lines.next().unwrap();
    assert!(!argv.contains(&v.token), "the token is an argument: {argv}");
    assert!(argv.ends_with(".html"), "{argv}");
    let url = format!("http://127.0.0.1:{}/{}/", v.port, v.token);
    assert!(launched.contains(&format!("url={url}")), "{launched}");
    let listing = lines.last().unwrap();
    assert!(
        listing.starts_with("-rw-------"),
        "the launch file is readable by others: {listing}"
    );
    assert_eq!(v.api("").status, 200);
    v.interrupt();
}

/// Many small answers on one keep-alive connection, as a browser fetches a file's small mips: each
/// must come at once. Without TCP_NODELAY on the server's sockets the tail of every answer waited
/// for the client's delayed ACK (40 ms on Linux: 100 answers took 4.5 s); the bound is generous.
#[test]
fn small_answers_on_a_kept_alive_connection_are_not_held_back() {
    let dir = tempfile::tempdir().unwrap();
    let m = material(dir.path(), "mips.abtf", TexelFormat::Rgba16Float, true);
    let v = Viewer::start(&[&m]);
    let mut stream = TcpStream::connect(("127.0.0.1", v.port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .unwrap();
    let mut reader = BufReader::new(stream.try_clone().unwrap());
    let started = std::time::Instant::now();
    for n in 0..100 {
        // Mip 1: 12 × 8 texels, 768 bytes: header and body in two writes. The request in one write,
        // as a browser sends it (write! would send it in pieces, which Nagle holds on this side).
        let request = format!(
            "GET /{}/api/0/layer/{}?mip=1 HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n",
            v.token,
            n % 25,
            v.port
        );
        stream.write_all(request.as_bytes()).unwrap();
        let mut length = None;
        loop {
            let mut line = String::new();
            reader.read_line(&mut line).unwrap();
            if line == "\r\n" {
                break;
            }
            if let Some(l) = line.to_ascii_lowercase().strip_prefix("content-length:") {
                length = Some(l.trim().parse::<usize>().unwrap());
            }
        }
        let mut body = vec![0; length.expect("a Content-Length")];
        reader.read_exact(&mut body).unwrap();
        assert_eq!(body.len(), 12 * 8 * 8);
    }
    let took = started.elapsed();
    assert!(
        took < Duration::from_secs(2),
        "100 small answers took {took:?}"
    );
    v.interrupt();
}

#[test]
fn a_port_in_use_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let good = material(dir.path(), "good.abtf", TexelFormat::Rgba8Srgb, false);
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let out = abtf(&["view", s(&good), "--no-open", "--port", &port]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("cannot listen on 127.0.0.1:{port}")),
        "{err}"
    );
}
