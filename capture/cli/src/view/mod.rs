//! `abtf view`: a capture in the browser. A small HTTP server on 127.0.0.1 serves one page (WebGL2,
//! [`PAGE`]) and the named `.abtf` files' data through [`routes`]: their info; their slices as stored
//! (raw texels, BC7 / BC6H blocks, PCA coefficients) and a PCA's basis, which the page uploads as
//! they are; every node decoded through abtf's reader ([`abtf::NodeSource`]: raw, BC and PCA alike)
//! for a browser that cannot take them so; and their contact sheets.
//!
//! What keeps it local and private:
//! - it listens on 127.0.0.1 only, on a free port by default (`--port 0`);
//! - every request must carry the run's token (128 bits from the OS's random source, hex) as the first
//!   path segment, and the `Host` this server is reached at; others get 403;
//! - files are named by their index on the command line: no part of a request becomes a path, and
//!   `..`, `.` and percent-encoded segments are refused (400) rather than interpreted;
//! - the browser is opened on a launch file that redirects to the URL ([`open_browser`]), so the
//!   token never shows in the process list.
//!
//! A bad request gets a 4xx with a plain-text reason and the server goes on; Ctrl-C (SIGINT) stops the
//! workers and the command returns normally (exit 0).
//!
//! The server is in pieces that `abtf scan --view` / `abtf simulate --view` ([`live`]) run too:
//! `Listener` (the socket, the port and the token), `serve` (the workers until a stop), the
//! answer with its headers (every rule above), and a `Site` — the routes a server has and its body
//! for each: `abtf view`'s files here, the scan's live view and its preview there.

pub mod live;
pub mod routes;

use abtf::image::mip_size;
use abtf::{MaterialFile, NodeSource, Representation, TexelFormat, Tiling};
use abtf_capture::error::{CliError, Context, Result};
use abtf_capture::note;
use routes::{LayerFormat, Reject, Route};
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

/// The page: HTML, CSS and JS in one file; the fragment shaders ([`FRAGMENT_SHADER`],
/// [`FRAGMENT_SHADER_PCA`], [`FRAGMENT_SHADER_PCA64`]) are put in at `{{ABTF_WEB_FRAG}}`,
/// `{{ABTF_WEB_FRAG_PCA}}` and `{{ABTF_WEB_FRAG_PCA64}}`, the number of files at `{{ABTF_FILE_COUNT}}`
/// ([`page`]).
pub const PAGE: &str = include_str!("page.html");

/// The page's fragment shader: GLSL ES 3.00 that `cargo xtask web-shader` generates from
/// shaders/web/abtf_web.hlsl (which includes shaders/abtf.hlsl, the one HLSL lookup).
pub const FRAGMENT_SHADER: &str = include_str!("abtf_web.frag.glsl");

/// The page's fragment shader for PCA files (the coefficients and basis on the GPU, reconstructed per
/// pixel by shaders/abtf_pca.hlsl), generated the same way.
pub const FRAGMENT_SHADER_PCA: &str = include_str!("abtf_web_pca.frag.glsl");

/// The same for PCA files of more than 16 basis functions (up to 64, the format's most): compiled
/// with `ABTF_PCA_MAX_BASIS=64`, dearer per pixel, so the page takes it only for those.
pub const FRAGMENT_SHADER_PCA64: &str = include_str!("abtf_web_pca64.frag.glsl");

/// Requests served at once (threads).
pub const WORKERS: usize = 4;

/// The thumbnail width of the contact-sheet route, pixels (`abtf contact-sheet`'s default).
pub const SHEET_THUMB: u32 = 96;

/// What `abtf view` was asked to do.
#[derive(Clone, Debug)]
pub struct ViewOptions {
    /// The `.abtf` files, served as file 0, 1, … in this order.
    pub files: Vec<PathBuf>,
    /// The port on 127.0.0.1; 0: a free one the system picks.
    pub port: u16,
    /// Open the page in the default browser.
    pub open: bool,
}

/// One served file: the open file, its info.json and, made when first asked for, its contact sheet
/// and a node source per mip (a PCA's reads every coefficient slice once to check it).
pub(crate) struct Served<'a> {
    name: &'a str,
    file: &'a MaterialFile,
    info: Vec<u8>,
    sheet: OnceLock<std::result::Result<Vec<u8>, String>>,
    sources: Vec<OnceLock<std::result::Result<NodeSource<'a>, String>>>,
}

impl<'a> Served<'a> {
    /// `file`, served as file `index` under `name`.
    pub(crate) fn new(index: usize, name: &'a str, file: &'a MaterialFile) -> Self {
        Served {
            name,
            file,
            info: serde_json::to_vec_pretty(&info(index, name, file))
                .expect("info.json serialises"),
            sheet: OnceLock::new(),
            sources: (0..file.mip_count()).map(|_| OnceLock::new()).collect(),
        }
    }
}

/// Opens every file (an error names the one at fault; nothing is served then), binds, prints the URL
/// and serves until Ctrl-C.
pub fn view(opts: &ViewOptions) -> Result<()> {
    let opened = open_files(&opts.files)?;
    let files: Vec<Served> = opened
        .iter()
        .enumerate()
        .map(|(index, (name, file))| Served::new(index, name, file))
        .collect();
    let listener = Listener::bind(opts.port, "--port")?;
    let page = page(files.len());
    let url = listener.url();

    let (stop_tx, stop_rx) = std::sync::mpsc::channel::<()>();
    ctrlc::set_handler(move || {
        let _ = stop_tx.send(());
    })
    .map_err(|e| CliError::with_source("cannot catch Ctrl-C", e))?;

    let names: Vec<&str> = files.iter().map(|f| f.name).collect();
    println!("abtf view: serving {} at {url}", names.join(", "));
    println!("abtf view: press Ctrl-C to stop");
    let _ = std::io::stdout().flush();
    // Kept until the server stops: the browser may read it late.
    let _launch = if opts.open { open_browser(&url) } else { None };
    serve(
        &listener,
        &FileSite {
            files: &files,
            page: &page,
        },
        &stop_rx,
    );
    println!("abtf view: stopped");
    Ok(())
}

/// A run's listening server: tiny_http on 127.0.0.1, its port and the run's token.
pub(crate) struct Listener {
    server: tiny_http::Server,
    port: u16,
    token: String,
}

impl Listener {
    /// Listens on 127.0.0.1:`port` (0: a free one) with a fresh token; `flag`: the option that gave
    /// the port, named when it is taken.
    pub(crate) fn bind(port: u16, flag: &str) -> Result<Listener> {
        let server = listen(port)
            .map_err(|e| e.to_string())
            .and_then(|l| tiny_http::Server::from_listener(l, None).map_err(|e| e.to_string()))
            .map_err(|e| {
                CliError::msg(format!(
                    "cannot listen on 127.0.0.1:{port}: {e}{}",
                    if port == 0 {
                        String::new()
                    } else {
                        format!(" (is the port in use? {flag} 0 picks a free one)")
                    }
                ))
            })?;
        let port = server
            .server_addr()
            .to_ip()
            .map(|a| a.port())
            .ok_or_else(|| CliError::msg("the server has no IP address"))?;
        Ok(Listener {
            server,
            port,
            token: token()?,
        })
    }

    /// The URL of the root page (token included).
    pub(crate) fn url(&self) -> String {
        format!("http://127.0.0.1:{}/{}/", self.port, self.token)
    }
}

/// What a server answers: which routes it has and the body of each.
pub(crate) trait Site: Sync {
    /// The routes.
    fn site(&self) -> routes::Site;
    /// The answer to `route` (one of [`Site::site`]'s).
    fn body(&self, route: &Route) -> std::result::Result<Body, Reject>;
}

/// Answers requests on [`WORKERS`] threads until `stop` gets a message (Ctrl-C), or its sender is
/// gone; then stops every worker and returns.
pub(crate) fn serve(listener: &Listener, site: &dyn Site, stop: &std::sync::mpsc::Receiver<()>) {
    let server = &listener.server;
    let stopping = AtomicBool::new(false);
    std::thread::scope(|s| {
        for _ in 0..WORKERS {
            s.spawn(|| loop {
                match server.recv() {
                    Ok(request) => answer(request, listener, site),
                    // recv fails once unblocked: the server is stopping.
                    Err(_) if stopping.load(Ordering::SeqCst) => break,
                    // A connection that could not be accepted: the next one may be.
                    Err(e) => note!("note: a connection failed: {e}"),
                }
            });
        }
        let _ = stop.recv();
        stopping.store(true, Ordering::SeqCst);
        for _ in 0..WORKERS {
            server.unblock();
        }
    });
}

/// A listening socket on 127.0.0.1:`port` (0: a free one) with TCP_NODELAY, which the connections
/// it accepts inherit (on Linux: view_cli.rs's kept-alive test fails without it; macOS and Windows
/// are said to copy the option too, not checked here): tiny_http writes a response's header and body
/// separately, and with Nagle's algorithm the tail of a small body waited for the browser's delayed
/// ACK — 45 ms a request for 1 KiB nodes (a 16 × 16 mip), measured on Linux.
/// SO_REUSEADDR on Unix as std's `TcpListener::bind` sets it (a port in TIME_WAIT can be taken again;
/// a listening one cannot).
fn listen(port: u16) -> std::io::Result<std::net::TcpListener> {
    use socket2::{Domain, Protocol, Socket, Type};
    let socket = Socket::new(Domain::IPV4, Type::STREAM, Some(Protocol::TCP))?;
    socket.set_tcp_nodelay(true)?;
    #[cfg(unix)]
    socket.set_reuse_address(true)?;
    socket.bind(&std::net::SocketAddr::from(([127, 0, 0, 1], port)).into())?;
    socket.listen(128)?;
    Ok(socket.into())
}

/// The page as served for `files` files.
pub fn page(files: usize) -> String {
    PAGE.replace("{{ABTF_WEB_FRAG_PCA64}}", FRAGMENT_SHADER_PCA64)
        .replace("{{ABTF_WEB_FRAG_PCA}}", FRAGMENT_SHADER_PCA)
        .replace("{{ABTF_WEB_FRAG}}", FRAGMENT_SHADER)
        .replace("{{ABTF_FILE_COUNT}}", &files.to_string())
}

/// Opens and checks every file, each with its name (the file name, not the path: what the page
/// labels it with).
fn open_files(paths: &[PathBuf]) -> Result<Vec<(String, MaterialFile)>> {
    if paths.is_empty() || paths.len() > 2 {
        return Err(CliError::msg(format!(
            "abtf view takes one or two .abtf files, not {}",
            paths.len()
        )));
    }
    let mut out = Vec::new();
    for path in paths {
        let is_abtf = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("abtf"));
        if !is_abtf {
            return Err(CliError::msg(format!(
                "{} is not an .abtf file (abtf view serves ABTF materials only)",
                path.display()
            )));
        }
        let file =
            MaterialFile::open(path).with_context(|| format!("cannot open {}", path.display()))?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string());
        out.push((name, file));
    }
    Ok(out)
}

/// The layer formats the layer route gives for `file`: f16 always; rgba8 for files whose layers
/// read as 8-bit texels (raw rgba8-srgb / rgba8, BC7).
pub fn layer_formats(file: &MaterialFile) -> Vec<LayerFormat> {
    let eight_bit = file.pca().is_none()
        && matches!(
            file.texel_format(),
            TexelFormat::Rgba8Srgb | TexelFormat::Rgba8Unorm
        );
    if eight_bit {
        vec![LayerFormat::Rgba8, LayerFormat::F16]
    } else {
        vec![LayerFormat::F16]
    }
}

/// File `index`'s info.json: what the page needs to fetch and draw it.
pub fn info(index: usize, name: &str, file: &MaterialFile) -> serde_json::Value {
    let grid = file.grid();
    let mips: Vec<[u32; 2]> = (0..file.mip_count())
        .map(|m| {
            let (w, h) = mip_size(file.width(), file.height(), m);
            [w, h]
        })
        .collect();
    let (major, minor) = file.version();
    let tiling = match file.tiling() {
        Tiling::Repeat => serde_json::json!({ "method": "repeat" }),
        Tiling::Wang { tile } => serde_json::json!({ "method": "wang", "tile": tile }),
    };
    serde_json::json!({
        "index": index,
        "name": name,
        "format_version": format!("{major}.{minor}"),
        "file_bytes": file.file_len(),
        // Texels of mip 0, and every mip's [width, height].
        "width": file.width(),
        "height": file.height(),
        "mips": mips,
        // Degrees; node t × phi_count + p is (theta_deg[t], phi_deg[p]), node_count − 1 the pole.
        "theta_deg": grid.theta_deg(),
        "phi_deg": grid.phi_deg(),
        "node_count": grid.node_count(),
        "pole_node": grid.pole_node(),
        "representation": file.representation().name(),
        "pca_basis": match file.representation() {
            Representation::Pca { basis, .. } => Some(basis),
            _ => None,
        },
        // What the layer route gives (the first is the page's choice) and whether rgba8 is sRGB.
        "layer_formats": layer_formats(file).iter().map(|f| f.name()).collect::<Vec<_>>(),
        "rgba8_srgb": file.texel_format() == TexelFormat::Rgba8Srgb,
        // The slices as stored (the slice route): `format` names what a GPU uploads — a texel format,
        // a block format, or `pca-rgba16f` / `pca-rgba8` coefficients — and `bytes` one slice's size
        // at every mip.
        "stored": {
            "format": stored_format(file),
            "slices": file.slice_count(),
            "bytes": (0..file.mip_count())
                .map(|m| file.stored_layer_len(m).unwrap_or(0))
                .collect::<Vec<_>>(),
        },
        // A PCA file's basis (the pca-basis route) and coefficient decode tables, 4 per slice:
        // decoded = offset + scale × stored (abtf::pca::PcaBasis).
        "pca": file.pca().map(|p| serde_json::json!({
            "basis_count": p.basis_count(),
            "basis_slices": p.basis_slices(),
            "rows": p.rows(),
            "cols": p.cols(),
            "decode_scale": p.decode_scale(),
            "decode_offset": p.decode_offset(),
        })),
        "tiling": tiling,
        "metadata": file.metadata(),
    })
}

/// What file's slices are as stored (info.json's `stored.format`).
pub fn stored_format(file: &MaterialFile) -> String {
    match file.representation() {
        Representation::Raw(t) => t.name().to_owned(),
        Representation::Block(b) => b.name().to_owned(),
        Representation::Pca { coefficients, .. } => match coefficients {
            abtf::pca::CoefficientFormat::Half => "pca-rgba16f".to_owned(),
            abtf::pca::CoefficientFormat::Unorm8 => "pca-rgba8".to_owned(),
        },
    }
}

/// A fresh token: 128 bits from the OS's random source, as 32 lower-case hex digits.
pub fn token() -> Result<String> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| {
        CliError::msg(format!(
            "cannot read the operating system's random source for the access token: {e}"
        ))
    })?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// Opens `url` in the default browser through a launch file: a temporary HTML file (readable by this
/// user only) that redirects to it, so the token is never an argument of the browser's process,
/// which other users of the machine could read (`ps`) — Jupyter's way. The file lives as long as the
/// returned handle. A failure is a note (the URL is printed either way).
fn open_browser(url: &str) -> Option<tempfile::NamedTempFile> {
    let launch = tempfile::Builder::new()
        .prefix("abtf-view-")
        .suffix(".html")
        .tempfile()
        .and_then(|mut f| {
            writeln!(
                f,
                "<!doctype html><meta charset=\"utf-8\"><title>abtf view</title>\
                 <meta http-equiv=\"refresh\" content=\"0; url={url}\">\
                 <a href=\"{url}\">abtf view</a>"
            )?;
            f.flush()?;
            Ok(f)
        });
    let launch = match launch {
        Ok(f) => f,
        Err(e) => {
            note!("note: cannot write the browser's launch file ({e}); open the URL above by hand");
            return None;
        }
    };
    let target = launch.path().as_os_str().to_owned();
    let mut cmd = if cfg!(target_os = "windows") {
        let mut c = std::process::Command::new("cmd");
        // `start`'s first quoted argument is the window title.
        c.args(["/c", "start", ""]).arg(&target);
        c
    } else if cfg!(target_os = "macos") {
        let mut c = std::process::Command::new("open");
        c.arg(&target);
        c
    } else {
        let mut c = std::process::Command::new("xdg-open");
        c.arg(&target);
        c
    };
    cmd.stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    match cmd.spawn() {
        Ok(mut child) => {
            // Reaped in the background; a launcher that fails says so as a note.
            std::thread::spawn(move || match child.wait() {
                Ok(status) if !status.success() => {
                    note!("note: the browser did not open ({status}); open the URL above by hand")
                }
                Err(e) => note!("note: the browser did not open ({e}); open the URL above by hand"),
                _ => {}
            });
        }
        Err(e) => note!(
            "note: cannot start a browser ({:?}: {e}); open the URL above by hand",
            cmd.get_program()
        ),
    }
    Some(launch)
}

/// `abtf view`'s site: its files and the page.
struct FileSite<'a> {
    files: &'a [Served<'a>],
    page: &'a str,
}

/// A response body and its content type.
pub(crate) struct Body {
    pub(crate) bytes: Vec<u8>,
    pub(crate) content_type: &'static str,
}

impl Body {
    pub(crate) fn html(page: &str) -> Body {
        Body {
            bytes: page.as_bytes().to_vec(),
            content_type: "text/html; charset=utf-8",
        }
    }
}

/// Answers one request: the token, Host and path rules ([`routes`]), then `site`'s body, with the
/// headers every answer carries.
fn answer(request: tiny_http::Request, listener: &Listener, site: &dyn Site) {
    let host = request
        .headers()
        .iter()
        .find(|h| h.field.equiv("Host"))
        .map(|h| h.value.as_str().to_owned());
    let method = request.method().as_str().to_owned();
    let result = routes::route_site(
        &method,
        request.url(),
        host.as_deref(),
        &listener.token,
        listener.port,
        site.site(),
    )
    .and_then(|route| site.body(&route));
    let (status, body) = match result {
        Ok(body) => (200, body),
        Err(Reject { status, reason }) => (
            status,
            Body {
                bytes: format!("{status}: {reason}\n").into_bytes(),
                content_type: "text/plain; charset=utf-8",
            },
        ),
    };
    let header = |k: &str, v: &str| {
        tiny_http::Header::from_bytes(k.as_bytes(), v.as_bytes()).expect("a valid header")
    };
    // Content-Length, never chunked: the body is in memory and the page shows progress by it.
    let response = tiny_http::Response::from_data(body.bytes)
        .with_chunked_threshold(usize::MAX)
        .with_status_code(status)
        .with_header(header("Content-Type", body.content_type))
        .with_header(header("Cache-Control", "no-store"))
        .with_header(header("X-Content-Type-Options", "nosniff"))
        .with_header(header("Referrer-Policy", "no-referrer"))
        .with_header(header(
            "Content-Security-Policy",
            "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; \
             connect-src 'self'; img-src 'self'; frame-ancestors 'none'",
        ));
    // A client that went away is its own business.
    let _ = request.respond(response);
}

impl Site for FileSite<'_> {
    fn site(&self) -> routes::Site {
        routes::Site::Files(self.files.len())
    }

    fn body(&self, route: &Route) -> std::result::Result<Body, Reject> {
        match *route {
            Route::Page => Ok(Body::html(self.page)),
            Route::Info { file }
            | Route::ContactSheet { file }
            | Route::Layer { file, .. }
            | Route::Slice { file, .. }
            | Route::PcaBasis { file } => file_body(&self.files[file], route),
            // Not routes of a file site.
            Route::LivePage
            | Route::LiveStatus
            | Route::LiveContactSheet
            | Route::Preview { .. } => Err(Reject {
                status: 404,
                reason: "not found".into(),
            }),
        }
    }
}

/// The answer to a file route (info, contact sheet, layer) of `f`.
pub(crate) fn file_body(f: &Served<'_>, route: &Route) -> std::result::Result<Body, Reject> {
    let internal = |e: String| Reject {
        status: 500,
        reason: e,
    };
    match *route {
        Route::Info { .. } => Ok(Body {
            bytes: f.info.clone(),
            content_type: "application/json",
        }),
        Route::ContactSheet { .. } => {
            let png = f.sheet.get_or_init(|| contact_sheet_png(f.file, f.name));
            Ok(Body {
                bytes: png.clone().map_err(internal)?,
                content_type: "image/png",
            })
        }
        Route::Layer {
            node,
            count,
            mip,
            format,
            ..
        } => Ok(Body {
            bytes: layer_bytes(f, node, count, mip, format)?,
            content_type: "application/octet-stream",
        }),
        Route::Slice {
            slice, count, mip, ..
        } => Ok(Body {
            bytes: stored_bytes(f, slice, count, mip)?,
            content_type: "application/octet-stream",
        }),
        Route::PcaBasis { .. } => {
            let basis = f.file.pca().ok_or_else(|| Reject {
                status: 404,
                reason: format!(
                    "not found: {} is {}, not a PCA: it has no basis",
                    f.name,
                    f.file.representation().name()
                ),
            })?;
            Ok(Body {
                bytes: basis.texture().to_vec(),
                content_type: "application/octet-stream",
            })
        }
        _ => Err(Reject {
            status: 404,
            reason: "not found".into(),
        }),
    }
}

/// `file`'s contact sheet as a PNG (`abtf contact-sheet`'s picture, [`SHEET_THUMB`] wide thumbnails).
pub(crate) fn contact_sheet_png(
    file: &MaterialFile,
    name: &str,
) -> std::result::Result<Vec<u8>, String> {
    crate::contact_sheet::sheet(file, name, SHEET_THUMB, true)
        .map(|img| abtf_capture::output::png_bytes(&img, abtf_capture::output::PngEffort::Fast))
        .map_err(|e| e.chain())
}

/// The most bytes one layer request answers with (`count` nodes at a mip): larger asks get a 400
/// saying so. The page asks for a few MiB at a time.
pub const MAX_LAYER_RESPONSE_BYTES: u64 = 64 << 20;

/// Nodes `node` … `node + count − 1` of `f` at `mip` in `format`, one after the other (module docs of
/// [`routes`]).
fn layer_bytes(
    f: &Served<'_>,
    node: u32,
    count: u32,
    mip: u32,
    format: LayerFormat,
) -> std::result::Result<Vec<u8>, Reject> {
    let not_found = |reason: String| Reject {
        status: 404,
        reason,
    };
    let nodes = f.file.grid().node_count();
    let end = u64::from(node) + u64::from(count);
    if end > u64::from(nodes) {
        return Err(not_found(format!(
            "not found: node {} (the file has {nodes} nodes, 0..{})",
            end - 1,
            nodes - 1
        )));
    }
    let Some(slot) = f.sources.get(mip as usize) else {
        return Err(not_found(format!(
            "not found: mip {mip} (the file has {} mips)",
            f.file.mip_count()
        )));
    };
    let eight_bit = match format {
        LayerFormat::Rgba8 if !layer_formats(f.file).contains(&LayerFormat::Rgba8) => {
            return Err(Reject {
                status: 400,
                reason: format!(
                    "bad request: {} is {}: its nodes come as format=f16 only",
                    f.name,
                    f.file.representation().name()
                ),
            });
        }
        LayerFormat::Rgba8 => true,
        LayerFormat::F16 => false,
    };
    let (w, h) = mip_size(f.file.width(), f.file.height(), mip);
    let total = u64::from(w) * u64::from(h) * if eight_bit { 4 } else { 8 } * u64::from(count);
    if total > MAX_LAYER_RESPONSE_BYTES {
        return Err(Reject {
            status: 400,
            reason: format!(
                "bad request: {count} nodes at mip {mip} are {total} bytes, more than the \
                 {MAX_LAYER_RESPONSE_BYTES} one answer holds: ask for fewer (count=K)"
            ),
        });
    }
    let mut out = Vec::with_capacity(total as usize);
    for n in node..node + count {
        let internal = |e: String| Reject {
            status: 500,
            reason: format!("cannot read node {n} at mip {mip} of {}: {e}", f.name),
        };
        if eight_bit {
            // 8-bit layers (raw or BC7, read as texels): node n is slice n, as stored.
            out.extend(
                f.file
                    .read_layer_vec(n, mip)
                    .map_err(|e| internal(e.to_string()))?,
            );
        } else {
            let source = slot
                .get_or_init(|| NodeSource::at_mip(f.file, mip).map_err(|e| e.to_string()))
                .as_ref()
                .map_err(|e| internal(e.clone()))?;
            let image = source.node(n).map_err(|e| internal(e.to_string()))?;
            out.extend(f16_bytes(&image.texels));
        }
    }
    Ok(out)
}

/// Stored slices `slice` … `slice + count − 1` of `f` at `mip`, one after the other, as a GPU uploads
/// them ([`abtf::MaterialFile::read_stored`]).
fn stored_bytes(
    f: &Served<'_>,
    slice: u32,
    count: u32,
    mip: u32,
) -> std::result::Result<Vec<u8>, Reject> {
    let slices = f.file.slice_count();
    let end = u64::from(slice) + u64::from(count);
    if end > u64::from(slices) {
        return Err(Reject {
            status: 404,
            reason: format!(
                "not found: slice {} (the file has {slices} slices, 0..{})",
                end - 1,
                slices - 1
            ),
        });
    }
    let len = f.file.stored_layer_len(mip).map_err(|_| Reject {
        status: 404,
        reason: format!(
            "not found: mip {mip} (the file has {} mips)",
            f.file.mip_count()
        ),
    })?;
    let total = len as u64 * u64::from(count);
    if total > MAX_LAYER_RESPONSE_BYTES {
        return Err(Reject {
            status: 400,
            reason: format!(
                "bad request: {count} slices at mip {mip} are {total} bytes, more than the \
                 {MAX_LAYER_RESPONSE_BYTES} one answer holds: ask for fewer (count=K)"
            ),
        });
    }
    let mut out = Vec::with_capacity(total as usize);
    for s in slice..slice + count {
        out.extend(f.file.read_stored_vec(s, mip).map_err(|e| Reject {
            status: 500,
            reason: format!("cannot read slice {s} at mip {mip} of {}: {e}", f.name),
        })?);
    }
    Ok(out)
}

/// Linear RGBA texels as little-endian IEEE 754 binary16, 8 bytes a texel (what WebGL2 uploads as
/// RGBA16F / HALF_FLOAT).
pub fn f16_bytes(texels: &[[f32; 4]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(texels.len() * 8);
    for t in texels {
        for c in t {
            out.extend_from_slice(&half::f16::from_f32(*c).to_le_bytes());
        }
    }
    out
}
