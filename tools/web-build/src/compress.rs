//! Precompressed copies of the site: `F.br` (brotli, quality 11, 4-MiB window) and `F.gz` (gzip,
//! level 9) next to every compressible file `F`, written once by the build so that no server
//! compresses per request. `web-build serve` sends them (tower-http's `ServeDir` with
//! `precompressed_br` / `precompressed_gzip`), and so can any static host that looks for them
//! (nginx `gzip_static` / `brotli_static`, Caddy `file_server { precompressed }`).
//!
//! Both encoders are pure Rust and maintained: `brotli` (Dropbox's port of Google's encoder) and
//! `flate2` (miniz_oxide backend). Quality 11 is slow (most of this stage is the brotli pass over
//! the .wasm), so results are cached by content in the target folder, like wasm-opt's: a rebuild
//! whose module did not change reuses them.

use anyhow::{Context, Result};
use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Extensions worth compressing (text, and WebAssembly).
const COMPRESSIBLE: &[&str] = &[
    "html", "htm", "js", "mjs", "css", "wasm", "svg", "json", "map", "txt", "csv",
];
/// Smaller files are left alone: the headers cost more than the compression saves.
const MIN_SIZE: u64 = 256;
/// Brotli quality (0–11) and window (log2 bytes: 22 = 4 MiB, brotli's default). On the 6.8-MB
/// module (2026-12-15): q11 1.89 MiB in 16.5 s of CPU, q10 +4 % in 12.6 s, q9 +14 % in 1.8 s;
/// a 16-MiB window (24) is no smaller. gzip -9 gives 2.61 MiB in 0.5 s.
const BROTLI_QUALITY: i32 = 11;
const BROTLI_LGWIN: i32 = 22;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Encoding {
    Brotli,
    Gzip,
}

impl Encoding {
    pub const ALL: [Encoding; 2] = [Encoding::Brotli, Encoding::Gzip];

    /// The file name suffix, also the cache entry's.
    pub fn suffix(self) -> &'static str {
        match self {
            Encoding::Brotli => "br",
            Encoding::Gzip => "gz",
        }
    }

    /// What decides the output besides the input (part of the cache key).
    fn settings(self) -> String {
        match self {
            Encoding::Brotli => format!("brotli-9 q{BROTLI_QUALITY} w{BROTLI_LGWIN}"),
            Encoding::Gzip => "flate2-1 gzip best mtime0".to_string(),
        }
    }

    pub fn compress(self, data: &[u8]) -> Result<Vec<u8>> {
        match self {
            Encoding::Brotli => {
                let params = brotli::enc::BrotliEncoderParams {
                    quality: BROTLI_QUALITY,
                    lgwin: BROTLI_LGWIN,
                    size_hint: data.len(),
                    ..Default::default()
                };
                let mut out = Vec::with_capacity(data.len() / 3);
                brotli::BrotliCompress(&mut &data[..], &mut out, &params)
                    .context("brotli compression")?;
                Ok(out)
            }
            Encoding::Gzip => {
                // GzEncoder writes mtime 0 and no file name: the output depends on the input only.
                let mut enc = flate2::write::GzEncoder::new(
                    Vec::with_capacity(data.len() / 3),
                    flate2::Compression::best(),
                );
                enc.write_all(data)?;
                Ok(enc.finish()?)
            }
        }
    }
}

/// One compressible file of the site and the sizes of what was written next to it.
#[derive(Clone, Debug)]
pub struct Compressed {
    /// Relative to the site folder, with `/`.
    pub path: String,
    pub size: u64,
    /// Bytes of `F.br` and `F.gz`; `None` where that encoding did not make the file smaller
    /// (then nothing is written and the server sends `F` itself).
    pub br: Option<u64>,
    pub gz: Option<u64>,
}

/// Summary of a compression pass.
pub struct Report {
    pub files: Vec<Compressed>,
    /// Jobs (file × encoding) taken from the cache, of all jobs.
    pub cached: usize,
    pub jobs: usize,
}

fn compressible(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .is_some_and(|e| COMPRESSIBLE.contains(&e.as_str()))
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    for e in std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))? {
        let e = e?;
        let p = e.path();
        if e.file_type()?.is_dir() {
            walk(&p, out)?;
        } else if compressible(&p) && e.metadata()?.len() >= MIN_SIZE {
            out.push(p);
        }
    }
    Ok(())
}

/// Bytes written (`None`: not smaller, nothing written) and whether they came from the cache.
type JobResult = (Option<u64>, bool);

fn cache_key(data: &[u8], enc: Encoding) -> String {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    data.hash(&mut h);
    enc.settings().hash(&mut h);
    format!("{:016x}-{}", h.finish(), data.len())
}

/// Writes `F.br` and `F.gz` next to every compressible file under `site`, on all cores. With a
/// `cache` folder, reuses earlier results for identical inputs there and afterwards keeps only the
/// entries this pass used.
pub fn compress_site(site: &Path, cache: Option<&Path>) -> Result<Report> {
    let mut paths = Vec::new();
    walk(site, &mut paths)?;
    paths.sort();
    let inputs: Vec<Vec<u8>> = paths
        .iter()
        .map(|p| std::fs::read(p).with_context(|| format!("cannot read {}", p.display())))
        .collect::<Result<_>>()?;
    // Largest first, so that the long brotli pass over the .wasm starts at once.
    let mut jobs: Vec<(usize, Encoding)> = (0..paths.len())
        .flat_map(|i| Encoding::ALL.map(|e| (i, e)))
        .collect();
    jobs.sort_by_key(|&(i, e)| (std::cmp::Reverse(inputs[i].len()), e == Encoding::Gzip));
    if let Some(c) = cache {
        std::fs::create_dir_all(c).with_context(|| format!("cannot create {}", c.display()))?;
    }

    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<JobResult>>> = Mutex::new(vec![None; jobs.len()]);
    let used: Mutex<HashSet<String>> = Mutex::new(HashSet::new());
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(jobs.len().max(1));
    std::thread::scope(|s| -> Result<()> {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| -> Result<()> {
                    loop {
                        let j = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&(i, enc)) = jobs.get(j) else {
                            return Ok(());
                        };
                        let data = &inputs[i];
                        let key = format!("{}.{}", cache_key(data, enc), enc.suffix());
                        let cached = cache.map(|c| c.join(&key)).filter(|p| p.is_file());
                        let (bytes, from_cache) = match &cached {
                            Some(p) => (std::fs::read(p)?, true),
                            None => (enc.compress(data)?, false),
                        };
                        if let Some(c) = cache {
                            if !from_cache {
                                // Whole entries only (another job may look for the same key);
                                // a failed cache write only costs time next build.
                                let tmp = c.join(format!("{key}.{j}.tmp"));
                                if std::fs::write(&tmp, &bytes).is_ok() {
                                    let _ = std::fs::rename(&tmp, c.join(&key));
                                }
                            }
                            used.lock().unwrap().insert(key);
                        }
                        let dst = suffixed(&paths[i], enc);
                        let written = if (bytes.len() as u64) < data.len() as u64 {
                            std::fs::write(&dst, &bytes)
                                .with_context(|| format!("cannot write {}", dst.display()))?;
                            Some(bytes.len() as u64)
                        } else {
                            None
                        };
                        results.lock().unwrap()[j] = Some((written, from_cache));
                    }
                })
            })
            .collect();
        for w in workers {
            w.join().expect("a compression thread panicked")?;
        }
        Ok(())
    })?;

    if let Some(c) = cache {
        let used = used.into_inner().unwrap();
        for e in std::fs::read_dir(c)?.flatten() {
            if !used.contains(&*e.file_name().to_string_lossy()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    let results = results.into_inner().unwrap();
    let mut files: Vec<Compressed> = paths
        .iter()
        .zip(&inputs)
        .map(|(p, d)| Compressed {
            path: relative(site, p),
            size: d.len() as u64,
            br: None,
            gz: None,
        })
        .collect();
    let mut cached = 0;
    for (&(i, enc), r) in jobs.iter().zip(&results) {
        let (written, from_cache) = r.expect("every job ran");
        cached += from_cache as usize;
        match enc {
            Encoding::Brotli => files[i].br = written,
            Encoding::Gzip => files[i].gz = written,
        }
    }
    Ok(Report {
        files,
        cached,
        jobs: jobs.len(),
    })
}

/// `F` + `.br` / `.gz`.
pub fn suffixed(p: &Path, enc: Encoding) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(".");
    s.push(enc.suffix());
    PathBuf::from(s)
}

fn relative(site: &Path, p: &Path) -> String {
    let r = p.strip_prefix(site).unwrap_or(p);
    r.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_dir;
    use std::io::Read;

    #[test]
    fn round_trip_cache_and_what_is_skipped() {
        let tmp = test_dir("compress");
        let (site, cache) = (tmp.join("site"), tmp.join("cache"));
        std::fs::create_dir_all(site.join("pkg")).unwrap();
        let text: String = (0..400)
            .map(|i| format!("line {i} of the module\n"))
            .collect();
        std::fs::write(site.join("pkg/a.wasm"), &text).unwrap();
        std::fs::write(site.join("index.html"), format!("<!doctype html>{text}")).unwrap();
        std::fs::write(site.join("tiny.js"), "x").unwrap(); // below MIN_SIZE
        std::fs::write(site.join("image.png"), &text).unwrap(); // not compressible

        let r = compress_site(&site, Some(&cache)).unwrap();
        let names: Vec<_> = r.files.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(names, ["index.html", "pkg/a.wasm"]);
        assert_eq!((r.jobs, r.cached), (4, 0));
        let mut br = Vec::new();
        let f = std::fs::File::open(site.join("pkg/a.wasm.br")).unwrap();
        brotli::Decompressor::new(f, 4096)
            .read_to_end(&mut br)
            .unwrap();
        assert_eq!(br, text.as_bytes());
        let mut gz = Vec::new();
        let f = std::fs::File::open(site.join("pkg/a.wasm.gz")).unwrap();
        flate2::read::GzDecoder::new(f)
            .read_to_end(&mut gz)
            .unwrap();
        assert_eq!(gz, text.as_bytes());
        assert!(r.files[1].br.unwrap() < r.files[1].size);
        assert!(r.files[1].gz.unwrap() < r.files[1].size);
        assert!(!site.join("tiny.js.gz").exists());
        assert!(!site.join("image.png.br").exists());

        // Again: everything comes from the cache, with the same bytes.
        let before = std::fs::read(site.join("pkg/a.wasm.br")).unwrap();
        std::fs::remove_file(site.join("pkg/a.wasm.br")).unwrap();
        let r2 = compress_site(&site, Some(&cache)).unwrap();
        assert_eq!((r2.jobs, r2.cached), (4, 4));
        assert_eq!(std::fs::read(site.join("pkg/a.wasm.br")).unwrap(), before);
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
