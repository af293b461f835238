//! `web-build`: the browser bundle of the tuner, its size budget, its wasm32 lint pass, and a
//! static server for it.
//!
//! ```text
//! web-build build [--release] [--out dist] [--node-out DIR] [--no-opt] [--keep-names]
//! web-build check-size [--dir dist] [--budget tools/web-build/budget.toml]
//! web-build clippy [-- CLIPPY ARGS]
//! web-build serve [--dir dist] [--port 8080] [--host 127.0.0.1]
//! ```
//!
//! `build` compiles the `biped` library for `wasm32-unknown-unknown` as a cdylib (with an
//! installed wasm32 target when there is one, else with Debian's `rustc-web` toolchain linked as
//! `debian` and `-Zbuild-std`), runs wasm-bindgen (`--target web` into the site, `--target nodejs`
//! on the same module for the Node.js smoke test), runs wasm-opt, copies the page shell
//! (`index.html`, `web/`) next to it and writes `.br` / `.gz` copies of every compressible file.
//! `check-size` compares the built files with the committed byte limits. `clippy` lints the
//! library for wasm32 with the same toolchain and the wasm-only clippy.toml. `serve` serves a
//! folder on 127.0.0.1 (port 0: any free port; the URL is printed either way).

mod budget;
mod build;
mod clippy;
mod compress;
mod serve;
mod toolchain;

use anyhow::{bail, Context, Result};
use std::path::PathBuf;

const USAGE: &str = "\
usage:
  web-build build [--release] [--out DIR] [--node-out DIR] [--no-opt] [--keep-names]
      Builds the site into DIR (default dist/ in the repository): index.html, web/, pkg/
      (wasm-bindgen --target web glue and the wasm-opt'ed .wasm), and F.br / F.gz beside every
      compressible file F. The --target nodejs glue of the same module goes to --node-out
      (default: <target dir>/wasm/web-node).
      --release   optimised build (cargo --release, then wasm-opt -O2)
      --no-opt    skip wasm-opt;  --keep-names  keep the name section (readable stacks)
  web-build check-size [--dir DIR] [--budget FILE]
      Fails (exit 1, one line naming file, size and limit) when a file of DIR (default dist/) is
      bigger than its limit in FILE (default tools/web-build/budget.toml).
  web-build clippy [-- ARGS]
      cargo clippy -p biped -p biped-worker --lib for wasm32 with the build's toolchain, -D warnings, and the
      wasm-only lints of scripts/clippy_wasm/clippy.toml; ARGS go to clippy as well.
  web-build serve [--dir DIR] [--port N] [--host ADDR]
      Serves DIR (default dist/) on http://ADDR:N/ (default 127.0.0.1:8080, or $PORT;
      port 0 picks a free one), with the precompressed files where the browser accepts them.
      The URL is printed on stdout.
";

fn main() {
    if let Err(e) = run() {
        eprintln!("web-build: error: {e:#}");
        std::process::exit(1);
    }
}

/// Pulls the value of `--flag VALUE` or `--flag=VALUE`.
fn value(args: &[String], i: &mut usize, flag: &str) -> Result<Option<String>> {
    let a = &args[*i];
    if a == flag {
        *i += 1;
        let v = args
            .get(*i)
            .with_context(|| format!("{flag} needs a value"))?;
        return Ok(Some(v.clone()));
    }
    if let Some(v) = a.strip_prefix(&format!("{flag}=")) {
        return Ok(Some(v.to_string()));
    }
    Ok(None)
}

fn run() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(cmd) = args.first() else {
        print!("{USAGE}");
        bail!("no command given");
    };
    let root = build::repo_root()?;
    match cmd.as_str() {
        "build" => {
            let mut o = build::Options {
                release: false,
                out: root.join("dist"),
                node_out: None,
                opt: None,
                keep_names: false,
            };
            let mut i = 1;
            while i < args.len() {
                if let Some(v) = value(&args, &mut i, "--out")? {
                    o.out = absolute(v);
                } else if let Some(v) = value(&args, &mut i, "--node-out")? {
                    o.node_out = Some(absolute(v));
                } else {
                    match args[i].as_str() {
                        "--release" => o.release = true,
                        "--no-opt" => o.opt = Some(false),
                        "--opt" => o.opt = Some(true),
                        "--keep-names" => o.keep_names = true,
                        "-h" | "--help" => {
                            print!("{USAGE}");
                            return Ok(());
                        }
                        other => bail!("unknown argument '{other}'\n{USAGE}"),
                    }
                }
                i += 1;
            }
            build::build(&root, &o)?;
            if o.release {
                // Informational here; `check-size` (scripts/test.sh) is the gate.
                let checked = budget::load(&root.join(budget::BUDGET_FILE))
                    .and_then(|b| budget::check_and_print(&o.out, &b, budget::BUDGET_FILE));
                if let Err(e) = checked {
                    eprintln!("web-build: warning: {e:#}");
                }
            }
            Ok(())
        }
        "check-size" => {
            let mut dir = root.join("dist");
            let mut file = root.join(budget::BUDGET_FILE);
            let mut i = 1;
            while i < args.len() {
                if let Some(v) = value(&args, &mut i, "--dir")? {
                    dir = absolute(v);
                } else if let Some(v) = value(&args, &mut i, "--budget")? {
                    file = absolute(v);
                } else if matches!(args[i].as_str(), "-h" | "--help") {
                    print!("{USAGE}");
                    return Ok(());
                } else {
                    bail!("unknown argument '{}'\n{USAGE}", args[i]);
                }
                i += 1;
            }
            let b = budget::load(&file)?;
            let name = file
                .strip_prefix(&root)
                .unwrap_or(&file)
                .display()
                .to_string();
            budget::check_and_print(&dir, &b, &name)
        }
        "clippy" => {
            let extra: Vec<String> = match args.get(1).map(String::as_str) {
                None => Vec::new(),
                Some("--") => args[2..].to_vec(),
                Some("-h" | "--help") => {
                    print!("{USAGE}");
                    return Ok(());
                }
                Some(other) => {
                    bail!("unknown argument '{other}' (clippy's own go after --)\n{USAGE}")
                }
            };
            clippy::clippy(&root, &extra)
        }
        "serve" => {
            let mut dir = root.join("dist");
            let mut port: u16 = match std::env::var("PORT") {
                Ok(p) if !p.is_empty() => p
                    .parse()
                    .with_context(|| format!("PORT='{p}' is not a port number"))?,
                _ => 8080,
            };
            let mut host = "127.0.0.1".to_string();
            let mut i = 1;
            while i < args.len() {
                if let Some(v) = value(&args, &mut i, "--dir")? {
                    dir = absolute(v);
                } else if let Some(v) = value(&args, &mut i, "--port")? {
                    port = v
                        .parse()
                        .with_context(|| format!("--port '{v}' is not a port number"))?;
                } else if let Some(v) = value(&args, &mut i, "--host")? {
                    host = v;
                } else if matches!(args[i].as_str(), "-h" | "--help") {
                    print!("{USAGE}");
                    return Ok(());
                } else {
                    bail!("unknown argument '{}'\n{USAGE}", args[i]);
                }
                i += 1;
            }
            serve::serve(&dir, &host, port)
        }
        "-h" | "--help" | "help" => {
            print!("{USAGE}");
            Ok(())
        }
        other => bail!("unknown command '{other}'\n{USAGE}"),
    }
}

/// A path from the command line, relative to the working directory.
fn absolute(p: String) -> PathBuf {
    let p = PathBuf::from(p);
    if p.is_absolute() {
        p
    } else {
        std::env::current_dir().map(|d| d.join(&p)).unwrap_or(p)
    }
}

/// A fresh, empty folder for one test.
#[cfg(test)]
pub fn test_dir(name: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "web-build-test-{}-{name}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
