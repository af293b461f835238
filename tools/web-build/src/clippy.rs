//! `web-build clippy`: clippy on the app library for wasm32, with the toolchain the build uses
//! and the wasm-only lint configuration of `scripts/clippy_wasm/clippy.toml`.
//!
//! That configuration (selected with `CLIPPY_CONF_DIR`, as rerun does) disallows what compiles
//! for wasm32-unknown-unknown but panics in a browser: `std::time::Instant::now`,
//! `std::time::SystemTime::now` (the app uses `web_time`) and `std::thread::spawn`. It cannot be
//! the workspace's own clippy.toml, where the native binaries may use them.

use crate::build::{run_cmd, target_dir};
use crate::toolchain::{self, Toolchain};
use anyhow::{bail, Result};
use std::path::Path;

/// The folder of the wasm-only clippy.toml, relative to the repository root.
pub const CONF_DIR: &str = "scripts/clippy_wasm";

pub fn clippy(root: &Path, extra: &[String]) -> Result<()> {
    let tc = toolchain::choose(root)?;
    let conf = root.join(CONF_DIR);
    if !conf.join("clippy.toml").is_file() {
        bail!("{} is missing", conf.join("clippy.toml").display());
    }
    let target = target_dir(root).join("wasm");

    // Clippy itself: a clear message when the toolchain has none.
    if toolchain::output(toolchain::base(tc).args(["clippy", "--version"])).is_none() {
        let hint = match tc {
            Toolchain::Installed => "rustup component add clippy",
            Toolchain::DebianRustup | Toolchain::DebianPlain => {
                "run scripts/setup.sh (installs Debian's rust-web-clippy, the clippy of rustc-web)"
            }
        };
        bail!("the {tc:?} toolchain for wasm32 has no clippy: {hint}");
    }

    let mut c = toolchain::cargo(tc, root, "clippy", &target);
    // --release: the code as shipped, and the host half (build scripts, proc macros) is what
    // `web-build build --release` already compiled into the same target folder.
    c.args([
        "-p",
        "biped",
        "-p",
        "biped-worker",
        "--lib",
        "--locked",
        "--release",
    ])
    .env("CLIPPY_CONF_DIR", &conf)
    .args(["--", "-D", "warnings"])
    .args(extra);
    println!(
        "web-build: clippy for {} ({tc:?} toolchain, CLIPPY_CONF_DIR={CONF_DIR})",
        toolchain::WASM_TARGET
    );
    run_cmd(&mut c, "clippy (wasm32)")
}
