//! `web-build serve`: the built site over HTTP, with axum and tower-http's `ServeDir`.
//!
//! Why these crates and not a server of our own: they are widely used and maintained (tokio-rs,
//! tower-rs), and `ServeDir` already does what a static site needs and a hand-written server gets
//! subtly wrong: keep-alive and HEAD, percent-decoding and refusing `..`, `index.html` for
//! folders, MIME types from the extension (`application/wasm`, which
//! `WebAssembly.instantiateStreaming` insists on), conditional requests (ETag and Last-Modified;
//! If-None-Match / If-Modified-Since answer 304), Range requests, and the precompressed `.br` /
//! `.gz` files that `web-build build` writes next to each file, chosen by the request's
//! Accept-Encoding (with `Content-Encoding` and `Vary: Accept-Encoding`), so the 7-MB module goes
//! over the wire as about 2 MB without compressing anything per request.
//!
//! On top of it, for this site: `Cache-Control: no-cache` on every file (a rebuilt site is picked
//! up on reload, unchanged files revalidate with 304 against their ETag), `charset=utf-8` on text,
//! `X-Content-Type-Options: nosniff`, a plain-text 404 (`no-store`), no dot-files, a 404 for a
//! name too long for any file system (rather than the 500 of the failed open), and failed
//! requests logged on stderr with the path cut to [`LOGGED_PATH`] characters.
//!
//! Clients that hold connections without using them are shed ([`Limits`]): the connections are
//! hyper's HTTP/1 with its header-read timer (it runs whenever a connection waits for a
//! request's head, so it is the idle timeout of a kept-alive connection too), a timeout on
//! answering a request (408), a cap on a connection's life, a cap on the request head's size,
//! and at most [`Limits::max_connections`] connections at once (fewer where the process may
//! open few files); more wait in the listen queue until one closes, so a flood of idle sockets
//! delays a normal client by at most the header-read timeout instead of starving it.

use anyhow::{bail, Context, Result};
use axum::extract::Request;
use axum::handler::HandlerWithoutStateExt;
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::Router;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use std::io::Write;
use std::net::SocketAddr;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;
use tower_http::services::ServeDir;
use tower_http::timeout::TimeoutLayer;

/// How long the server lets clients hold it.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Time a connection may take to send a request's head, and may stay idle between
    /// requests.
    pub header_read: Duration,
    /// Time a request may take to be answered (up to the response's head): 408 beyond.
    pub request: Duration,
    /// Longest life of a connection however busy (bounds a client reading very slowly).
    pub connection: Duration,
    /// Connections served at once.
    pub max_connections: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            header_read: Duration::from_secs(10),
            request: Duration::from_secs(30),
            connection: Duration::from_secs(600),
            max_connections: connection_cap(),
        }
    }
}

/// Largest request head read, bytes (hyper's buffer; a longer head closes the connection).
const MAX_HEAD_BYTES: usize = 64 * 1024;
/// Longest path segment served, bytes as sent: a file name is at most 255 bytes, and the
/// precompressed twin adds `.br`.
const MAX_SEGMENT: usize = 250;
/// Longest path served, bytes as sent.
const MAX_PATH: usize = 2048;
/// Characters of a path that a log line shows.
pub const LOGGED_PATH: usize = 160;

/// Connections at once: 256, or fewer where the open-file limit is low (each connection is a
/// socket and, while a file is sent, a file).
fn connection_cap() -> usize {
    #[cfg(unix)]
    {
        let limit = rustix::process::getrlimit(rustix::process::Resource::Nofile);
        if let Some(soft) = limit.current {
            return ((soft.saturating_sub(32) / 2) as usize).clamp(4, 256);
        }
    }
    256
}

/// The site in `dir` as a router (also what the tests drive).
pub fn router(dir: &Path) -> Router {
    router_with(dir, Limits::default())
}

fn router_with(dir: &Path, limits: Limits) -> Router {
    let files = ServeDir::new(dir)
        .append_index_html_on_directories(true)
        .precompressed_br()
        .precompressed_gzip()
        .not_found_service(not_found.into_service());
    Router::new()
        .fallback_service(files)
        .layer(middleware::from_fn(site_headers))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            limits.request,
        ))
}

/// A path that names no file this site can have: a segment or the whole too long.
fn too_long(path: &str) -> bool {
    path.len() > MAX_PATH || path.split('/').any(|s| s.len() > MAX_SEGMENT)
}

/// A path as a log line shows it: cut to [`LOGGED_PATH`] characters, with its length.
pub fn logged(path: &str) -> String {
    if path.chars().count() <= LOGGED_PATH {
        path.to_string()
    } else {
        let head: String = path.chars().take(LOGGED_PATH).collect();
        format!("{head}… ({} bytes)", path.len())
    }
}

async fn not_found() -> Response {
    (StatusCode::NOT_FOUND, "not found\n").into_response()
}

/// A path segment that starts with a dot (`.git`, `.env`, also `..`; also percent-encoded).
fn hidden(path: &str) -> bool {
    path.split('/')
        .any(|s| s.starts_with('.') || s.get(..3).is_some_and(|p| p.eq_ignore_ascii_case("%2e")))
}

async fn site_headers(req: Request, next: Next) -> Response {
    let method = req.method().clone();
    let path = req.uri().path().to_string();
    let mut res = if hidden(&path) || too_long(&path) {
        not_found().await
    } else {
        next.run(req).await
    };
    let status = res.status();
    let h = res.headers_mut();
    if status.is_client_error() || status.is_server_error() {
        h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
        if !h.contains_key(header::CONTENT_TYPE) {
            h.insert(
                header::CONTENT_TYPE,
                HeaderValue::from_static("text/plain; charset=utf-8"),
            );
        }
        let _ = writeln!(
            std::io::stderr(),
            "{method} {} -> {}",
            logged(&path),
            status.as_u16()
        );
    } else {
        h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    }
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    // mime_guess gives `text/html`, `text/javascript`, …: say that the text is UTF-8.
    if let Some(ct) = h.get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()) {
        if (ct.starts_with("text/") || ct == "application/javascript" || ct == "image/svg+xml")
            && !ct.contains("charset")
        {
            if let Ok(v) = HeaderValue::from_str(&format!("{ct}; charset=utf-8")) {
                h.insert(header::CONTENT_TYPE, v);
            }
        }
    }
    res
}

/// Serves `dir` on `host:port` (0: any free port) until the process is stopped. Prints the URL
/// (`http://127.0.0.1:PORT/`) on stdout once it listens.
pub fn serve(dir: &Path, host: &str, port: u16) -> Result<()> {
    if !dir.join("index.html").is_file() {
        bail!(
            "{} has no index.html: build the site first (scripts/build-web.sh)",
            dir.display()
        );
    }
    let dir = dir.canonicalize()?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    rt.block_on(async {
        let listener = tokio::net::TcpListener::bind((host, port))
            .await
            .with_context(|| {
                format!(
                    "cannot listen on {host}:{port} (in use? choose another with --port N or PORT=N)"
                )
            })?;
        let addr = listener.local_addr()?;
        announce(&dir, addr)?;
        serve_on(listener, router(&dir), Limits::default()).await;
        Ok(())
    })
}

/// Accepts connections on `listener` and serves `app` on each, within `limits`, forever.
pub async fn serve_on(listener: tokio::net::TcpListener, app: Router, limits: Limits) {
    let permits = Arc::new(tokio::sync::Semaphore::new(limits.max_connections.max(1)));
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(limits.header_read)
        .keep_alive(true)
        .max_buf_size(MAX_HEAD_BYTES);
    loop {
        let Ok(permit) = permits.clone().acquire_owned().await else {
            return;
        };
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            Err(e) => {
                // Out of file descriptors, a connection reset before accept: wait a little
                // rather than spin.
                let _ = writeln!(std::io::stderr(), "web-build serve: accept failed: {e}");
                tokio::time::sleep(Duration::from_millis(100)).await;
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        let conn =
            http.serve_connection(TokioIo::new(stream), TowerToHyperService::new(app.clone()));
        tokio::spawn(async move {
            let _permit = permit;
            let _ = tokio::time::timeout(limits.connection, conn).await;
        });
    }
}

fn announce(dir: &Path, addr: SocketAddr) -> Result<()> {
    println!("Serving {} on http://{addr}/", dir.display());
    if addr.ip().is_unspecified() {
        println!(
            "Listening on all interfaces; on this machine: http://127.0.0.1:{}/",
            addr.port()
        );
    }
    println!("Open http://{addr}/ in a browser (Ctrl-C stops the server).");
    std::io::stdout().flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compress::compress_site;
    use crate::test_dir;
    use axum::body::Body;
    use tower::ServiceExt;

    struct Got {
        status: u16,
        headers: axum::http::HeaderMap,
        body: Vec<u8>,
    }

    fn get(site: &Path, path: &str, headers: &[(&str, &str)]) -> Got {
        let mut req = Request::builder().uri(path);
        for (k, v) in headers {
            req = req.header(*k, *v);
        }
        let req = req.body(Body::empty()).unwrap();
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async {
            let res = router(site).oneshot(req).await.unwrap();
            let status = res.status().as_u16();
            let headers = res.headers().clone();
            let body = axum::body::to_bytes(res.into_body(), 1 << 30)
                .await
                .unwrap()
                .to_vec();
            Got {
                status,
                headers,
                body,
            }
        })
    }

    fn header<'a>(g: &'a Got, name: &str) -> &'a str {
        g.headers
            .get(name)
            .map(|v| v.to_str().unwrap())
            .unwrap_or("")
    }

    fn site() -> std::path::PathBuf {
        let tmp = test_dir("serve");
        let site = tmp.join("site");
        std::fs::create_dir_all(site.join("pkg")).unwrap();
        std::fs::write(site.join("index.html"), "<!doctype html><title>t</title>").unwrap();
        let module: Vec<u8> = (0..20_000u32)
            .flat_map(|i| (i % 251).to_le_bytes())
            .collect();
        std::fs::write(site.join("pkg/m.wasm"), &module).unwrap();
        std::fs::write(site.join(".secret"), "no").unwrap();
        std::fs::write(tmp.join("outside.txt"), "no").unwrap();
        compress_site(&site, None).unwrap();
        site
    }

    #[test]
    fn serves_the_site_as_browsers_need_it() {
        let site = site();
        let module = std::fs::read(site.join("pkg/m.wasm")).unwrap();
        let br = std::fs::read(site.join("pkg/m.wasm.br")).unwrap();
        let gz = std::fs::read(site.join("pkg/m.wasm.gz")).unwrap();

        // The precompressed variants, by Accept-Encoding; the file itself without it.
        let g = get(
            &site,
            "/pkg/m.wasm",
            &[("accept-encoding", "gzip, deflate, br, zstd")],
        );
        assert_eq!(g.status, 200);
        assert_eq!(header(&g, "content-type"), "application/wasm");
        assert_eq!(header(&g, "content-encoding"), "br");
        assert_eq!(header(&g, "vary"), "accept-encoding");
        assert_eq!(header(&g, "cache-control"), "no-cache");
        assert_eq!(header(&g, "x-content-type-options"), "nosniff");
        assert!(!header(&g, "last-modified").is_empty());
        assert_eq!(g.body, br);
        let etag = header(&g, "etag").to_string();
        assert!(etag.starts_with('"'), "{etag}");

        let g = get(&site, "/pkg/m.wasm", &[("accept-encoding", "gzip")]);
        assert_eq!(header(&g, "content-encoding"), "gzip");
        assert_eq!(g.body, gz);
        let g = get(&site, "/pkg/m.wasm", &[]);
        assert_eq!(header(&g, "content-encoding"), "");
        assert_eq!(g.body, module);
        assert_ne!(
            header(&g, "etag"),
            etag,
            "each representation has its own ETag"
        );

        // Revalidation of an unchanged file.
        let g = get(
            &site,
            "/pkg/m.wasm",
            &[("accept-encoding", "br"), ("if-none-match", &etag)],
        );
        assert_eq!(g.status, 304);
        assert_eq!(header(&g, "cache-control"), "no-cache");
        assert!(g.body.is_empty());

        // Ranges (of the identity representation).
        let g = get(&site, "/pkg/m.wasm", &[("range", "bytes=0-3")]);
        assert_eq!(g.status, 206);
        assert_eq!(g.body, module[..4]);

        // The folder's index.html, as UTF-8 HTML.
        let g = get(&site, "/", &[]);
        assert_eq!(g.status, 200);
        assert_eq!(header(&g, "content-type"), "text/html; charset=utf-8");
        assert!(g.body.starts_with(b"<!doctype html>"));
    }

    #[test]
    fn refuses_what_is_not_part_of_the_site() {
        let site = site();
        for path in [
            "/missing.js",
            "/pkg/missing.wasm",
            "/../outside.txt",
            "/pkg/../../outside.txt",
            "/%2e%2e/outside.txt",
            "/pkg/%2E%2E/%2e%2e/outside.txt",
            "/.secret",
            "/%2esecret",
        ] {
            let g = get(&site, path, &[]);
            assert_eq!(g.status, 404, "{path}");
            assert_eq!(header(&g, "cache-control"), "no-store", "{path}");
            assert_ne!(g.body, b"no", "{path}");
        }
    }

    #[test]
    fn over_long_names_are_not_found_and_logged_short() {
        let site = site();
        let long = format!("/{}", "a".repeat(256));
        let g = get(&site, &long, &[]);
        assert_eq!(g.status, 404);
        let g = get(&site, &format!("/pkg/{}.wasm", "b".repeat(300)), &[]);
        assert_eq!(g.status, 404);
        let g = get(&site, &"/x".repeat(1500), &[]);
        assert_eq!(g.status, 404);
        let line = logged(&long);
        assert!(line.chars().count() < LOGGED_PATH + 20, "{line}");
        assert!(line.ends_with("(257 bytes)"), "{line}");
        assert_eq!(logged("/pkg/m.wasm"), "/pkg/m.wasm");
    }

    /// A server on a free port of 127.0.0.1 with these limits, on its own runtime thread.
    fn spawn_server(site: &Path, limits: Limits) -> SocketAddr {
        let std_listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        std_listener.set_nonblocking(true).unwrap();
        let addr = std_listener.local_addr().unwrap();
        let app = router_with(site, limits);
        std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_multi_thread()
                .worker_threads(2)
                .enable_all()
                .build()
                .unwrap();
            rt.block_on(async move {
                let listener = tokio::net::TcpListener::from_std(std_listener).unwrap();
                serve_on(listener, app, limits).await;
            });
        });
        addr
    }

    /// `GET path` on a new connection; the status and how long the answer took.
    fn timed_get(addr: SocketAddr, path: &str) -> (u16, std::time::Duration) {
        use std::io::Read;
        let t0 = std::time::Instant::now();
        let mut c = std::net::TcpStream::connect(addr).unwrap();
        c.set_read_timeout(Some(std::time::Duration::from_secs(20)))
            .unwrap();
        write!(
            c,
            "GET {path} HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n"
        )
        .unwrap();
        let mut head = [0u8; 12];
        c.read_exact(&mut head).unwrap();
        let status = std::str::from_utf8(&head[9..12]).unwrap().parse().unwrap();
        (status, t0.elapsed())
    }

    #[test]
    fn fault_slow_clients_are_shed_while_others_are_served() {
        use std::io::Read;
        let site = site();
        let limits = Limits {
            header_read: Duration::from_millis(600),
            request: Duration::from_secs(5),
            connection: Duration::from_secs(30),
            max_connections: 4,
        };
        let addr = spawn_server(&site, limits);
        // Twice as many connections as the server serves at once, each with half a request
        // head, held open.
        let mut slow: Vec<std::net::TcpStream> = (0..8)
            .map(|_| {
                let mut c = std::net::TcpStream::connect(addr).unwrap();
                c.write_all(b"GET /index.html HTTP/1.1\r\nHost: t\r\nX-Slow: ")
                    .unwrap();
                c
            })
            .collect();
        // An idle kept-alive connection, after one answered request.
        let mut idle = std::net::TcpStream::connect(addr).unwrap();
        write!(idle, "GET / HTTP/1.1\r\nHost: t\r\n\r\n").unwrap();
        // A normal client is still answered: at worst after the slow ones time out.
        let (status, took) = timed_get(addr, "/index.html");
        assert_eq!(status, 200);
        assert!(took < Duration::from_secs(5), "answered after {took:?}");
        // The slow and the idle ones were closed by the server within its timeouts.
        let t0 = std::time::Instant::now();
        for c in slow.iter_mut().chain([&mut idle]) {
            c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
            let mut buf = Vec::new();
            // EOF (possibly after an answer): the server closed it.
            c.read_to_end(&mut buf).unwrap();
        }
        assert!(t0.elapsed() < Duration::from_secs(8), "{:?}", t0.elapsed());
        // And the server goes on serving.
        assert_eq!(timed_get(addr, "/pkg/m.wasm").0, 200);
    }

    #[test]
    fn clear_errors_for_a_missing_site_and_a_taken_port() {
        let empty = test_dir("serve-empty");
        let e = serve(&empty, "127.0.0.1", 0).unwrap_err().to_string();
        assert!(
            e.contains("no index.html") && e.contains("build-web.sh"),
            "{e}"
        );

        let site = site();
        let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = taken.local_addr().unwrap().port();
        let e = format!("{:#}", serve(&site, "127.0.0.1", port).unwrap_err());
        assert!(
            e.contains(&format!("127.0.0.1:{port}")) && e.contains("--port"),
            "{e}"
        );
    }
}
