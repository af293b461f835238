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

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Builds the browser bundle of the tuner, checks its size budget, lints it for wasm32 and
/// serves it.
#[derive(Parser, Debug)]
#[command(name = "web-build", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Builds the site into DIR: index.html, web/, pkg/ (wasm-bindgen --target web glue and the
    /// wasm-opt'ed .wasm), and F.br / F.gz beside every compressible file F.
    Build {
        /// Optimised build (cargo --release, then wasm-opt -O2).
        #[arg(long)]
        release: bool,
        /// Where the site goes (default: dist/ in the repository).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Where the --target nodejs glue of the same module goes (default:
        /// <target dir>/wasm/web-node).
        #[arg(long, value_name = "DIR")]
        node_out: Option<PathBuf>,
        /// Skip wasm-opt.
        #[arg(long, conflicts_with = "opt")]
        no_opt: bool,
        /// Run wasm-opt even for a debug build.
        #[arg(long, hide = true)]
        opt: bool,
        /// Keep the name section (readable stacks).
        #[arg(long)]
        keep_names: bool,
    },
    /// Fails (exit 1, one line naming file, size and limit) when a file of DIR is bigger than its
    /// limit in the budget file.
    CheckSize {
        /// The built site (default: dist/).
        #[arg(long, value_name = "DIR")]
        dir: Option<PathBuf>,
        /// The limits (default: tools/web-build/budget.toml).
        #[arg(long, value_name = "FILE")]
        budget: Option<PathBuf>,
    },
    /// cargo clippy -p biped -p biped-worker --lib for wasm32 with the build's toolchain, -D warnings, and the
    /// wasm-only lints of scripts/clippy_wasm/clippy.toml.
    Clippy {
        /// Further clippy arguments, after `--`.
        #[arg(last = true, value_name = "ARGS")]
        args: Vec<String>,
    },
    /// Serves DIR on http://HOST:PORT/ with the precompressed files where the browser accepts
    /// them; the URL is printed on stdout.
    Serve {
        /// The site (default: dist/).
        #[arg(long, value_name = "DIR")]
        dir: Option<PathBuf>,
        /// Port (default: $PORT, else 8080; 0 picks a free one).
        #[arg(long)]
        port: Option<u16>,
        /// Address to listen on (0.0.0.0: every interface).
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
    },
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli.command) {
        eprintln!("web-build: error: {e:#}");
        std::process::exit(1);
    }
}

fn run(cmd: Cmd) -> Result<()> {
    let root = build::repo_root()?;
    let or_root =
        |p: Option<PathBuf>, default: &str| p.map_or_else(|| root.join(default), absolute);
    match cmd {
        Cmd::Build {
            release,
            out,
            node_out,
            no_opt,
            opt,
            keep_names,
        } => {
            let o = build::Options {
                release,
                out: or_root(out, "dist"),
                node_out: node_out.map(absolute),
                opt: if no_opt {
                    Some(false)
                } else {
                    opt.then_some(true)
                },
                keep_names,
            };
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
        Cmd::CheckSize { dir, budget } => {
            let dir = or_root(dir, "dist");
            let file = or_root(budget, budget::BUDGET_FILE);
            let b = budget::load(&file)?;
            let name = file
                .strip_prefix(&root)
                .unwrap_or(&file)
                .display()
                .to_string();
            budget::check_and_print(&dir, &b, &name)
        }
        Cmd::Clippy { args } => clippy::clippy(&root, &args),
        Cmd::Serve { dir, port, host } => {
            let port = match port {
                Some(p) => p,
                None => match std::env::var("PORT") {
                    Ok(p) if !p.is_empty() => p
                        .parse()
                        .with_context(|| format!("PORT='{p}' is not a port number"))?,
                    _ => 8080,
                },
            };
            serve::serve(&or_root(dir, "dist"), &host, port)
        }
    }
}

/// A path from the command line, relative to the working directory.
fn absolute(p: PathBuf) -> PathBuf {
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

#[cfg(test)]
mod flag_tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_flags_parse_as_the_scripts_write_them() {
        Cli::command().debug_assert();
        let parse = |args: &[&str]| {
            Cli::try_parse_from(["web-build"].iter().chain(args)).map(|c| c.command)
        };
        match parse(&[
            "build",
            "--release",
            "--out=/site",
            "--no-opt",
            "--keep-names",
        ])
        .unwrap()
        {
            Cmd::Build {
                release: true,
                out: Some(out),
                no_opt: true,
                opt: false,
                keep_names: true,
                node_out: None,
            } => assert_eq!(out, PathBuf::from("/site")),
            other => panic!("{other:?}"),
        }
        match parse(&["serve", "--dir", "d", "--port", "0", "--host", "0.0.0.0"]).unwrap() {
            Cmd::Serve { dir, port, host } => {
                assert_eq!(
                    (dir, port, host.as_str()),
                    (Some("d".into()), Some(0), "0.0.0.0")
                )
            }
            other => panic!("{other:?}"),
        }
        match parse(&["clippy", "--", "-W", "clippy::pedantic"]).unwrap() {
            Cmd::Clippy { args } => assert_eq!(args, ["-W", "clippy::pedantic"]),
            other => panic!("{other:?}"),
        }
        match parse(&["check-size", "--budget", "b.toml"]).unwrap() {
            Cmd::CheckSize { dir: None, budget } => assert_eq!(budget, Some("b.toml".into())),
            other => panic!("{other:?}"),
        }
        for bad in [
            &["build", "--bogus"][..],
            &["build", "--opt", "--no-opt"],
            &["serve", "--port", "x"],
            &["clippy", "-W"],
            &["frobnicate"],
            &[],
        ] {
            assert!(parse(bad).is_err(), "{bad:?}");
        }
    }
}
