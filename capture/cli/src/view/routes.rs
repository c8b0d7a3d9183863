//! What a request to `abtf view`'s server asks for: the request target parsed into a [`Route`], or
//! the 4xx answer that refuses it. Pure (no sockets, no files), so every rule is tested here.
//!
//! The routes, under the run's token (`/<token>/…`, 32 lower-case hex digits):
//!
//! | path | answer |
//! | --- | --- |
//! | `/<token>/` | the page |
//! | `/<token>/api/<i>/info.json` | file `i`'s grid, size, mips, representation and metadata |
//! | `/<token>/api/<i>/layer/<n>?mip=M&count=K&format=F` | nodes `n` … `n + K − 1` (`K` default 1) of file `i` at mip `M` (default 0), one after the other: linear RGBA as little-endian f16 (`F` = `f16`, the default) or the stored 8-bit texels (`F` = `rgba8`, 8-bit files only) |
//! | `/<token>/api/<i>/slice/<s>?mip=M&count=K` | stored slices `s` … `s + K − 1` of file `i` at mip `M`, as a GPU uploads them ([`abtf::MaterialFile::read_stored`]): the texels of a raw file, the BC7 / BC6H blocks of a block file, the coefficient slices of a PCA |
//! | `/<token>/api/<i>/pca-basis.bin` | a PCA file's basis texture as stored ([`abtf::pca::PcaBasis::texture`]: RGBA16F, slice-major, the pole row first) |
//! | `/<token>/api/<i>/contact-sheet.png` | file `i`'s contact sheet (`abtf contact-sheet`'s picture) |
//!
//! `abtf scan --view` and `abtf simulate --view` (a [`Site::Live`] server, [`super::live`]) answer
//! these instead:
//!
//! | path | answer |
//! | --- | --- |
//! | `/<token>/` | the live page: progress, the contact sheet so far, a link to the preview |
//! | `/<token>/api/live/status.json` | frames journaled and expected, rotations complete, the grid so far, the preview's generation |
//! | `/<token>/api/live/contact-sheet.png` | the frames so far, labelled θ/φ |
//! | `/<token>/preview/<g>/` | the page above, for generation `g` of the preview (its one file) |
//! | `/<token>/preview/<g>/api/0/…` | the file routes above, of generation `g` of the preview |
//!
//! The page finds its API from its own path, so a page served at `/<token>/preview/<g>/` asks
//! `/<token>/preview/<g>/api/0/…`: the generation in the path keeps every request of one page load on
//! one preview while a later rotation rebuilds it.
//!
//! Files are named by their index on the command line: no part of a request ever becomes a path. A
//! request without the token, or with another one, is refused (403) before anything else is looked
//! at; so is one whose `Host` is not this server's own address (a page elsewhere reaching the port
//! through DNS rebinding). `..`, `.`, empty segments, a backslash and any percent-encoding are refused
//! (400) rather than interpreted.

/// What a request asks for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Route {
    /// The page.
    Page,
    /// File `file`'s info.json.
    Info { file: usize },
    /// Nodes `node` … `node + count − 1` of file `file` at mip `mip`.
    Layer {
        file: usize,
        node: u32,
        count: u32,
        mip: u32,
        format: LayerFormat,
    },
    /// Stored slices `slice` … `slice + count − 1` of file `file` at mip `mip`.
    Slice {
        file: usize,
        slice: u32,
        count: u32,
        mip: u32,
    },
    /// File `file`'s PCA basis texture.
    PcaBasis { file: usize },
    /// File `file`'s contact sheet.
    ContactSheet { file: usize },
    /// The live page of a scan ([`Site::Live`]).
    LivePage,
    /// The scan's status.json.
    LiveStatus,
    /// The contact sheet of the frames journaled so far.
    LiveContactSheet,
    /// `route` (the page, or a file route of file 0) of generation `generation` of the scan's preview.
    Preview { generation: u64, route: Box<Route> },
}

/// Which routes a server has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Site {
    /// `abtf view`: this many files (at least one).
    Files(usize),
    /// A scan's live view: the live routes, and the preview's under `preview/<g>/`.
    Live,
}

/// How the layer route encodes a node's texels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerFormat {
    /// Linear RGBA, 4 × IEEE 754 binary16 a texel, little-endian: 8 bytes a texel.
    F16,
    /// The file's own 8-bit texels (sRGB-encoded RGB for an rgba8-srgb file, linear for rgba8): 4 bytes
    /// a texel.
    Rgba8,
}

impl LayerFormat {
    /// The name in `format=` and in info.json's `layer_formats`.
    pub fn name(self) -> &'static str {
        match self {
            LayerFormat::F16 => "f16",
            LayerFormat::Rgba8 => "rgba8",
        }
    }
}

/// A refused request: its status code and the plain-text reason sent with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reject {
    pub status: u16,
    pub reason: String,
}

fn reject(status: u16, reason: impl Into<String>) -> Reject {
    Reject {
        status,
        reason: reason.into(),
    }
}

/// Parses one request: `method`, the request target as sent (`url`, not decoded), the `Host` header
/// (None: absent), the run's `token`, the server's `port` and the number of files served.
pub fn route(
    method: &str,
    url: &str,
    host: Option<&str>,
    token: &str,
    port: u16,
    files: usize,
) -> Result<Route, Reject> {
    route_site(method, url, host, token, port, Site::Files(files))
}

/// [`route`] for a server with the routes of `site`.
pub fn route_site(
    method: &str,
    url: &str,
    host: Option<&str>,
    token: &str,
    port: u16,
    site: Site,
) -> Result<Route, Reject> {
    let (path, query) = url.split_once('?').unwrap_or((url, ""));
    // The token comes first: without it nothing else about the request is worth an answer. Compared
    // in constant time (another user of the machine can reach the port and time the answers).
    let rest = path.strip_prefix('/').and_then(|p| {
        let end = p.find('/').unwrap_or(p.len());
        same_secret(&p[..end], token).then(|| &p[end..])
    });
    let Some(rest) = rest else {
        return Err(reject(
            403,
            "forbidden: the path must start with this run's token (the URL `abtf view` printed)",
        ));
    };
    let host_ok = host.is_some_and(|h| {
        h.eq_ignore_ascii_case(&format!("127.0.0.1:{port}"))
            || h.eq_ignore_ascii_case(&format!("localhost:{port}"))
    });
    if !host_ok {
        return Err(reject(
            403,
            format!(
                "forbidden: the Host header must be 127.0.0.1:{port} or localhost:{port} (got {})",
                host.unwrap_or("none")
            ),
        ));
    }
    if method != "GET" && method != "HEAD" {
        return Err(reject(
            405,
            format!("method {method} is not allowed: GET only"),
        ));
    }
    if url.contains('%') || url.contains('\\') {
        return Err(reject(
            400,
            "bad request: percent-encoding and backslashes are not accepted in paths",
        ));
    }
    if rest.is_empty() {
        // `/<token>`: the page's relative URLs need the trailing slash; the browser follows this.
        return Err(reject(404, format!("not found: the page is /{token}/")));
    }
    let mut segments: Vec<&str> = rest[1..].split('/').collect();
    // A live site's preview page: `preview/<g>/`, the one place besides the root with a trailing slash.
    let preview = match (site, segments.as_slice()) {
        (Site::Live, ["preview"] | ["preview", ""] | ["preview", _]) => {
            return Err(reject(
                404,
                format!(
                    "not found: {path} (the preview is at /{token}/preview/<generation>/, as \
                     status.json names it)"
                ),
            ))
        }
        (Site::Live, ["preview", g, ..]) if segments.len() >= 3 => Some(
            parse_index(g)
                .map(|g| g as u64)
                .ok_or_else(|| reject(404, format!("not found: {path}")))?,
        ),
        _ => None,
    };
    if preview.is_some() {
        segments.drain(..2);
    }
    if segments == [""] {
        return Ok(match (site, preview) {
            (Site::Files(_), _) => Route::Page,
            (Site::Live, None) => Route::LivePage,
            (Site::Live, Some(generation)) => Route::Preview {
                generation,
                route: Box::new(Route::Page),
            },
        });
    }
    if segments
        .iter()
        .any(|s| s.is_empty() || *s == "." || *s == "..")
    {
        return Err(reject(
            400,
            "bad request: empty, `.` and `..` path segments are not accepted",
        ));
    }
    let not_found = || reject(404, format!("not found: {path}"));
    let files = match (site, preview) {
        (Site::Files(n), _) => n,
        (Site::Live, Some(generation)) => {
            return file_route(&segments, query, 1, path).map(|route| Route::Preview {
                generation,
                route: Box::new(route),
            })
        }
        (Site::Live, None) => {
            return match segments.as_slice() {
                ["api", "live", "status.json"] => Ok(Route::LiveStatus),
                ["api", "live", "contact-sheet.png"] => Ok(Route::LiveContactSheet),
                _ => Err(not_found()),
            }
        }
    };
    file_route(&segments, query, files, path)
}

/// The file routes (`api/<i>/…`) of `files` files; `path`: the request's, for messages.
fn file_route(segments: &[&str], query: &str, files: usize, path: &str) -> Result<Route, Reject> {
    let not_found = || reject(404, format!("not found: {path}"));
    let file = |s: &str| -> Result<usize, Reject> {
        let i = parse_index(s).ok_or_else(not_found)?;
        if i >= files {
            return Err(reject(
                404,
                format!(
                    "not found: file {i} (this run serves {files} file{}, 0..{})",
                    if files == 1 { "" } else { "s" },
                    files - 1
                ),
            ));
        }
        Ok(i)
    };
    let route = match segments {
        ["api", i, "info.json"] => Route::Info { file: file(i)? },
        ["api", i, "contact-sheet.png"] => Route::ContactSheet { file: file(i)? },
        ["api", i, "pca-basis.bin"] => Route::PcaBasis { file: file(i)? },
        ["api", i, "slice", n] => {
            let file = file(i)?;
            let slice = parse_index(n)
                .and_then(|n| u32::try_from(n).ok())
                .ok_or_else(not_found)?;
            let (mut mip, mut count) = (0, 1);
            for pair in query.split('&').filter(|p| !p.is_empty()) {
                match pair.split_once('=') {
                    Some(("mip", m)) => mip = query_number(m, "mip", 0)?,
                    Some(("count", k)) => count = query_number(k, "count", 1)?,
                    _ => {
                        return Err(reject(
                            400,
                            format!("bad request: unknown query `{pair}` (mip=M, count=K)"),
                        ))
                    }
                }
            }
            Route::Slice {
                file,
                slice,
                count,
                mip,
            }
        }
        ["api", i, "layer", n] => {
            let file = file(i)?;
            let node = parse_index(n)
                .and_then(|n| u32::try_from(n).ok())
                .ok_or_else(not_found)?;
            let (mut mip, mut count, mut format) = (0, 1, LayerFormat::F16);
            for pair in query.split('&').filter(|p| !p.is_empty()) {
                match pair.split_once('=') {
                    Some(("mip", m)) => mip = query_number(m, "mip", 0)?,
                    Some(("count", k)) => count = query_number(k, "count", 1)?,
                    Some(("format", "f16")) => format = LayerFormat::F16,
                    Some(("format", "rgba8")) => format = LayerFormat::Rgba8,
                    Some(("format", f)) => {
                        return Err(reject(
                            400,
                            format!("bad request: format `{f}` is not f16 or rgba8"),
                        ))
                    }
                    _ => {
                        return Err(reject(
                            400,
                            format!(
                                "bad request: unknown query `{pair}` (mip=M, count=K, format=f16|rgba8)"
                            ),
                        ))
                    }
                }
            }
            Route::Layer {
                file,
                node,
                count,
                mip,
                format,
            }
        }
        _ => return Err(not_found()),
    };
    Ok(route)
}

/// A query value `name=value` that must be a decimal number ≥ `least`.
fn query_number(value: &str, name: &str, least: u32) -> Result<u32, Reject> {
    parse_index(value)
        .and_then(|v| u32::try_from(v).ok())
        .filter(|&v| v >= least)
        .ok_or_else(|| {
            reject(
                400,
                if least == 0 {
                    format!("bad request: {name} `{value}` is not a number")
                } else {
                    format!("bad request: {name} `{value}` is not a number ≥ {least}")
                },
            )
        })
}

/// Whether `given` is `secret`, in time that depends on their lengths only.
fn same_secret(given: &str, secret: &str) -> bool {
    given.len() == secret.len()
        && given
            .bytes()
            .zip(secret.bytes())
            .fold(0u8, |acc, (a, b)| acc | (a ^ b))
            == 0
}

/// A decimal index without sign, leading zeros or anything else (`0`, `17`; not `+1`, `01`, `1e3`).
fn parse_index(s: &str) -> Option<usize> {
    if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) || (s.len() > 1 && s.starts_with('0'))
    {
        return None;
    }
    s.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: &str = "0123456789abcdef0123456789abcdef";
    const HOST: Option<&str> = Some("127.0.0.1:4000");

    fn get(url: &str) -> Result<Route, Reject> {
        route("GET", url, HOST, T, 4000, 2)
    }

    fn status(url: &str) -> u16 {
        get(url).expect_err(url).status
    }

    #[test]
    fn the_routes_map_to_files_by_index() {
        assert_eq!(get(&format!("/{T}/")), Ok(Route::Page));
        assert_eq!(get(&format!("/{T}/?x=1")), Ok(Route::Page));
        assert_eq!(
            get(&format!("/{T}/api/1/info.json")),
            Ok(Route::Info { file: 1 })
        );
        assert_eq!(
            get(&format!("/{T}/api/0/contact-sheet.png")),
            Ok(Route::ContactSheet { file: 0 })
        );
        assert_eq!(
            get(&format!("/{T}/api/0/layer/12")),
            Ok(Route::Layer {
                file: 0,
                node: 12,
                count: 1,
                mip: 0,
                format: LayerFormat::F16
            })
        );
        assert_eq!(
            get(&format!("/{T}/api/1/layer/0?mip=3&format=rgba8&count=24")),
            Ok(Route::Layer {
                file: 1,
                node: 0,
                count: 24,
                mip: 3,
                format: LayerFormat::Rgba8
            })
        );
        assert_eq!(
            get(&format!("/{T}/api/1/slice/3?count=2&mip=1")),
            Ok(Route::Slice {
                file: 1,
                slice: 3,
                count: 2,
                mip: 1
            })
        );
        assert_eq!(
            get(&format!("/{T}/api/0/pca-basis.bin")),
            Ok(Route::PcaBasis { file: 0 })
        );
        assert_eq!(
            route(
                "HEAD",
                &format!("/{T}/"),
                Some("localhost:4000"),
                T,
                4000,
                1
            ),
            Ok(Route::Page)
        );
    }

    #[test]
    fn a_missing_or_wrong_token_is_forbidden_before_anything_else() {
        for url in [
            "/",
            "/api/0/info.json",
            "/0123456789abcdef0123456789abcdee/",
            &format!("/{}/", &T[..31]),
            &format!("/{T}x/"),
            &format!("/x/{T}/"),
            &format!("/%2e%2e/{T}/"),
            &format!("http://127.0.0.1:4000/{T}/"),
            "",
            "*",
        ] {
            assert_eq!(status(url), 403, "{url}");
        }
        // POST with a wrong token: still 403 (the method is looked at after the token).
        assert_eq!(
            route("POST", "/x/", HOST, T, 4000, 1).unwrap_err().status,
            403
        );
    }

    #[test]
    fn another_host_is_forbidden() {
        for host in [None, Some("evil.example:4000"), Some("127.0.0.1:4001")] {
            let r = route("GET", &format!("/{T}/"), host, T, 4000, 1).unwrap_err();
            assert_eq!(r.status, 403, "{host:?}");
            assert!(r.reason.contains("Host"), "{}", r.reason);
        }
    }

    #[test]
    fn traversal_and_encodings_are_refused() {
        for url in [
            format!("/{T}/../etc/passwd"),
            format!("/{T}/api/0/../../x"),
            format!("/{T}/./"),
            format!("/{T}//api/0/info.json"),
            format!("/{T}/api/0/info.json/"),
            format!("/{T}/api/0/layer/"),
            format!("/{T}/%2e%2e/%2e%2e/etc/passwd"),
            format!("/{T}/api/%30/info.json"),
            format!("/{T}/..%2fetc"),
            format!("/{T}/api\\0\\info.json"),
        ] {
            assert_eq!(status(&url), 400, "{url}");
        }
    }

    #[test]
    fn unknown_paths_files_and_nodes_are_not_found() {
        for url in [
            format!("/{T}"),
            format!("/{T}/index.html"),
            format!("/{T}/etc/passwd"),
            format!("/{T}/api/2/info.json"),
            format!("/{T}/api/01/info.json"),
            format!("/{T}/api/-1/info.json"),
            format!("/{T}/api/x/info.json"),
            format!("/{T}/api/0/layer/+1"),
            format!("/{T}/api/0/layer/99999999999"),
            format!("/{T}/api/0/layer/1/2"),
            format!("/{T}/api/0"),
        ] {
            assert_eq!(status(&url), 404, "{url}");
        }
    }

    #[test]
    fn bad_queries_and_methods_name_the_problem() {
        let r = get(&format!("/{T}/api/0/layer/1?mip=x")).unwrap_err();
        assert_eq!((r.status, r.reason.contains("mip `x`")), (400, true));
        let r = get(&format!("/{T}/api/0/layer/1?format=png")).unwrap_err();
        assert_eq!((r.status, r.reason.contains("format `png`")), (400, true));
        let r = get(&format!("/{T}/api/0/layer/1?count=0")).unwrap_err();
        assert_eq!((r.status, r.reason.contains("count `0`")), (400, true));
        let r = get(&format!("/{T}/api/0/layer/1?size=2")).unwrap_err();
        assert_eq!((r.status, r.reason.contains("size=2")), (400, true));
        let r = get(&format!("/{T}/api/0/slice/1?format=f16")).unwrap_err();
        assert_eq!((r.status, r.reason.contains("format=f16")), (400, true));
        let r = get(&format!("/{T}/api/0/slice/1?count=x")).unwrap_err();
        assert_eq!((r.status, r.reason.contains("count `x`")), (400, true));
        assert_eq!(status(&format!("/{T}/api/2/slice/0")), 404);
        assert_eq!(status(&format!("/{T}/api/0/slice/01")), 404);
        let r = route("POST", &format!("/{T}/"), HOST, T, 4000, 1).unwrap_err();
        assert_eq!(r.status, 405);
    }

    fn live(url: &str) -> Result<Route, Reject> {
        route_site("GET", url, HOST, T, 4000, Site::Live)
    }

    fn preview(generation: u64, route: Route) -> Route {
        Route::Preview {
            generation,
            route: Box::new(route),
        }
    }

    #[test]
    fn a_live_site_serves_its_page_status_sheet_and_the_preview_by_generation() {
        assert_eq!(live(&format!("/{T}/")), Ok(Route::LivePage));
        assert_eq!(
            live(&format!("/{T}/api/live/status.json")),
            Ok(Route::LiveStatus)
        );
        assert_eq!(
            live(&format!("/{T}/api/live/contact-sheet.png?n=12")),
            Ok(Route::LiveContactSheet)
        );
        assert_eq!(
            live(&format!("/{T}/preview/3/")),
            Ok(preview(3, Route::Page))
        );
        assert_eq!(
            live(&format!("/{T}/preview/1/api/0/info.json")),
            Ok(preview(1, Route::Info { file: 0 }))
        );
        assert_eq!(
            live(&format!("/{T}/preview/12/api/0/contact-sheet.png")),
            Ok(preview(12, Route::ContactSheet { file: 0 }))
        );
        assert_eq!(
            live(&format!("/{T}/preview/2/api/0/layer/5?count=3&mip=1")),
            Ok(preview(
                2,
                Route::Layer {
                    file: 0,
                    node: 5,
                    count: 3,
                    mip: 1,
                    format: LayerFormat::F16
                }
            ))
        );
    }

    #[test]
    fn a_live_site_keeps_every_rule_of_the_file_site() {
        // The token, the Host and the method come first, as for files.
        assert_eq!(
            live("/api/live/status.json").unwrap_err().status,
            403,
            "no token"
        );
        let other_host = route_site(
            "GET",
            &format!("/{T}/api/live/status.json"),
            Some("evil.example:4000"),
            T,
            4000,
            Site::Live,
        );
        assert_eq!(other_host.unwrap_err().status, 403);
        let post = route_site("POST", &format!("/{T}/"), HOST, T, 4000, Site::Live);
        assert_eq!(post.unwrap_err().status, 405);
        for url in [
            format!("/{T}/preview/1/../../api/live/status.json"),
            format!("/{T}/preview/1//"),
            format!("/{T}/preview/1/api/0/info.json/"),
            format!("/{T}/api/live/%73tatus.json"),
            format!("/{T}/preview/1/./"),
        ] {
            assert_eq!(live(&url).unwrap_err().status, 400, "{url}");
        }
        for url in [
            // The preview has one file; the live site has no file routes of its own.
            format!("/{T}/preview/1/api/1/info.json"),
            format!("/{T}/api/0/info.json"),
            format!("/{T}/preview/01/"),
            format!("/{T}/preview/x/"),
            format!("/{T}/preview/-1/"),
            format!("/{T}/api/live/status"),
            format!("/{T}/api/live"),
            format!("/{T}/preview/1/api/0/layer/1/2"),
        ] {
            assert_eq!(live(&url).unwrap_err().status, 404, "{url}");
        }
        // Without the generation the answer says where the preview is.
        let r = live(&format!("/{T}/preview/")).unwrap_err();
        assert_eq!(r.status, 404);
        assert!(r.reason.contains("status.json"), "{}", r.reason);
        // A file site has no live routes.
        assert_eq!(status(&format!("/{T}/api/live/status.json")), 404);
        assert_eq!(status(&format!("/{T}/preview/1/")), 400);
    }

    proptest::proptest! {
        // Seeded: the same cases on every run.
        #![proptest_config(proptest::test_runner::Config {
            cases: 2000,
            failure_persistence: None,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0xAB7F_0028),
            ..proptest::test_runner::Config::default()
        })]
        /// Any request target — bytes of a path alphabet with traversal, encodings and queries mixed
        /// in — gets an answer, never a panic; one that is served carries the token, names a file
        /// that exists and has no `.` or `..` segment, `%` or backslash.
        #[test]
        fn hostile_targets_are_answered_and_never_escape(
            parts in proptest::collection::vec(
                proptest::prop_oneof![
                    proptest::strategy::Just(format!("/{T}")),
                    proptest::strategy::Just("/".to_owned()),
                    proptest::strategy::Just("..".to_owned()),
                    proptest::strategy::Just("%2e".to_owned()),
                    proptest::strategy::Just("\\".to_owned()),
                    proptest::strategy::Just("api".to_owned()),
                    proptest::strategy::Just("layer".to_owned()),
                    proptest::strategy::Just("slice".to_owned()),
                    proptest::strategy::Just("info.json".to_owned()),
                    proptest::strategy::Just("pca-basis.bin".to_owned()),
                    proptest::strategy::Just("?mip=1&count=2".to_owned()),
                    "[0-9]{1,3}",
                    "[ -~]{0,6}",
                ],
                0..10,
            ),
            files in 1usize..3,
        ) {
            let url: String = parts.concat();
            if let Ok(r) = route("GET", &url, HOST, T, 4000, files) {
                proptest::prop_assert!(url.starts_with(&format!("/{T}/")), "{url}");
                let path = url.split('?').next().unwrap_or_default();
                proptest::prop_assert!(
                    !path.split('/').any(|s| s == ".." || s == ".")
                        && !url.contains('%')
                        && !url.contains('\\'),
                    "{url}"
                );
                let file = match r {
                    Route::Page => 0,
                    Route::Info { file }
                    | Route::ContactSheet { file }
                    | Route::PcaBasis { file }
                    | Route::Layer { file, .. }
                    | Route::Slice { file, .. } => file,
                    // A file site has no live routes.
                    Route::LivePage
                    | Route::LiveStatus
                    | Route::LiveContactSheet
                    | Route::Preview { .. } => usize::MAX,
                };
                proptest::prop_assert!(file < files, "{url}");
            }
        }
    }
}
