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
//! `X-Content-Type-Options: nosniff`, a plain-text 404 (`no-store`), no dot-files, and failed
//! requests logged on stderr.

use anyhow::{bail, Context, Result};
use axum::extract::Request;
use axum::handler::HandlerWithoutStateExt;
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::Router;
use std::io::Write;
use std::net::SocketAddr;
use std::path::Path;
use tower_http::services::ServeDir;

/// The site in `dir` as a router (also what the tests drive).
pub fn router(dir: &Path) -> Router {
    let files = ServeDir::new(dir)
        .append_index_html_on_directories(true)
        .precompressed_br()
        .precompressed_gzip()
        .not_found_service(not_found.into_service());
    Router::new()
        .fallback_service(files)
        .layer(middleware::from_fn(site_headers))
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
    let mut res = if hidden(&path) {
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
        eprintln!("{method} {path} -> {}", status.as_u16());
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
        axum::serve(listener, router(&dir))
            .await
            .context("the server stopped")
    })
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
