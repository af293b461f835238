//! Which Rust toolchain builds (and lints) for wasm32, and the cargo command line for it: one copy,
//! used by `web-build build` and `web-build clippy`.

use anyhow::{bail, Result};
use std::path::Path;
use std::process::{Command, Stdio};

pub const WASM_TARGET: &str = "wasm32-unknown-unknown";

/// How the wasm32 standard library is had.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Toolchain {
    /// The active toolchain has the wasm32 target installed (`rustup target add`).
    Installed,
    /// Debian's rustc-web linked as the rustup toolchain `debian`: std built from source.
    DebianRustup,
    /// Debian's rustc-web without rustup: /usr/bin/cargo, std built from source.
    DebianPlain,
}

/// Standard output of a command that succeeded.
pub fn output(cmd: &mut Command) -> Option<String> {
    let o = cmd.stderr(Stdio::null()).output().ok()?;
    o.status
        .success()
        .then(|| String::from_utf8_lossy(&o.stdout).into_owned())
}

/// An installed wasm32 target if there is one, else Debian's toolchain; `$WEB_BUILD_TOOLCHAIN`
/// (`installed`, `debian`, `auto`) overrides.
pub fn choose(root: &Path) -> Result<Toolchain> {
    let forced = std::env::var("WEB_BUILD_TOOLCHAIN").unwrap_or_default();
    let has_rustup = output(Command::new("rustup").arg("--version")).is_some();
    let debian = if has_rustup {
        Toolchain::DebianRustup
    } else {
        Toolchain::DebianPlain
    };
    match forced.as_str() {
        "installed" => return Ok(Toolchain::Installed),
        "debian" => return Ok(debian),
        "" | "auto" => {}
        other => bail!("WEB_BUILD_TOOLCHAIN='{other}': use installed, debian or auto"),
    }
    if has_rustup {
        let installed = output(
            Command::new("rustup")
                .args(["target", "list", "--installed"])
                .current_dir(root),
        )
        .unwrap_or_default();
        if installed.lines().any(|l| l.trim() == WASM_TARGET) {
            return Ok(Toolchain::Installed);
        }
        let toolchains =
            output(Command::new("rustup").args(["toolchain", "list"])).unwrap_or_default();
        if toolchains
            .lines()
            .any(|l| l.split_whitespace().next() == Some("debian"))
        {
            return Ok(Toolchain::DebianRustup);
        }
    } else {
        // No rustup: a plain rustc with the wasm32 std in its sysroot, or Debian's source build.
        if let Some(sysroot) = output(Command::new("rustc").args(["--print", "sysroot"])) {
            if Path::new(sysroot.trim())
                .join("lib/rustlib")
                .join(WASM_TARGET)
                .is_dir()
            {
                return Ok(Toolchain::Installed);
            }
        }
        if Path::new("/usr/bin/cargo").is_file()
            && Path::new("/usr/lib/rustlib/src/rust/library").is_dir()
        {
            return Ok(Toolchain::DebianPlain);
        }
    }
    bail!(
        "no Rust toolchain that can build {WASM_TARGET}: either `rustup target add {WASM_TARGET}`, \
         or run scripts/setup.sh (Debian: rustc-web, cargo-web, rust-web-src, lld-22, linked as \
         the rustup toolchain `debian`)"
    )
}

/// `cargo SUBCOMMAND` for wasm32 with this toolchain, run in `root`, into `target_dir`:
/// `+debian` or Debian's own cargo where needed, `--target wasm32-unknown-unknown`, and for
/// Debian's toolchain the standard library built from source (`-Zbuild-std`, allowed on a stable
/// compiler by `RUSTC_BOOTSTRAP=1`). Append the subcommand's own arguments.
pub fn cargo(tc: Toolchain, root: &Path, subcommand: &str, target_dir: &Path) -> Command {
    let mut c = base(tc);
    c.current_dir(root)
        .arg(subcommand)
        .args(["--target", WASM_TARGET])
        .arg("--target-dir")
        .arg(target_dir);
    if tc != Toolchain::Installed {
        c.arg("-Zbuild-std=std,panic_abort")
            .env("RUSTC_BOOTSTRAP", "1");
    }
    c
}

/// Plain `cargo` of this toolchain.
pub fn base(tc: Toolchain) -> Command {
    let mut c = match tc {
        Toolchain::Installed => Command::new("cargo"),
        Toolchain::DebianRustup => {
            let mut c = Command::new("cargo");
            c.arg("+debian");
            c
        }
        Toolchain::DebianPlain => {
            let mut c = Command::new("/usr/bin/cargo");
            c.env("RUSTC", "/usr/bin/rustc");
            c
        }
    };
    if tc != Toolchain::Installed {
        // A parent `cargo run` leaves its own toolchain choice in the environment; `+debian` must
        // win over it (for an installed target the active toolchain is the one to use anyway).
        c.env_remove("RUSTUP_TOOLCHAIN");
    }
    c
}
