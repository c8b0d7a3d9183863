//! Running the `abtf` binary from the CLI tests.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// `abtf --quiet ARGS`.
pub fn abtf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_abtf"))
        .arg("--quiet")
        .args(args)
        .output()
        .expect("the abtf binary runs")
}

/// `abtf --quiet ARGS`, which must succeed.
pub fn ok(args: &[&str]) -> Output {
    let out = abtf(args);
    assert!(
        out.status.success(),
        "abtf {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs a command that must fail with exit code 1; returns stderr.
pub fn fails(args: &[&str]) -> String {
    let out = abtf(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "abtf {args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `abtf --quiet ARGS`, which must succeed and print JSON (a `--json` command).
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_slice(&ok(args).stdout).expect("--json prints JSON")
}

/// Writes `layers` (the grid's measured nodes) to `path` as RGBA16F with a full mip chain.
pub fn write_rgba16f_mips(path: &Path, grid: abtf::AngleGrid, layers: &[abtf::LinearImage]) {
    let opts = abtf::WriteOptions {
        texel_format: abtf::TexelFormat::Rgba16Float,
        mips: true,
        ..abtf::WriteOptions::default()
    };
    abtf::write_material(path, grid, layers, opts).unwrap();
}

/// One HTTP answer of `abtf view`'s server (view_cli.rs, live_cli.rs).
pub struct Reply {
    pub status: u16,
    pub content_type: String,
    pub body: Vec<u8>,
}

impl Reply {
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    /// A 200 of JSON.
    pub fn json(&self) -> serde_json::Value {
        assert_eq!(self.status, 200, "{}", self.text());
        assert_eq!(self.content_type, "application/json");
        serde_json::from_slice(&self.body).unwrap()
    }

    /// A refusal: `status`, in plain text, saying `why`.
    pub fn refused(&self, status: u16, why: &str) {
        assert_eq!(self.status, status, "{}", self.text());
        assert!(
            self.content_type.starts_with("text/plain"),
            "{}",
            self.content_type
        );
        assert!(
            self.text().contains(why),
            "`{}` does not say `{why}`",
            self.text()
        );
    }
}

/// One request to 127.0.0.1:`port`, sent verbatim (no client normalises the path), with
/// `Connection: close` and the `Host` given (None: none). A body that is not the Content-Length it
/// announces fails (HEAD excepted).
pub fn http_request(port: u16, method: &str, path: &str, host: Option<&str>) -> Reply {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(std::time::Duration::from_secs(120)))
        .unwrap();
    let host = host.map(|h| format!("Host: {h}\r\n")).unwrap_or_default();
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\n{host}Connection: close\r\n\r\n"
    )
    .unwrap();
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).unwrap();
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a header");
    let head = String::from_utf8(raw[..split].to_vec()).unwrap();
    let mut lines = head.lines();
    let status: u16 = lines
        .next()
        .unwrap()
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let header = |k: &str| {
        headers
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let body = raw[split + 4..].to_vec();
    if method != "HEAD" {
        assert_eq!(header("content-length"), body.len().to_string(), "{path}");
    }
    Reply {
        status,
        content_type: header("content-type"),
        body,
    }
}
