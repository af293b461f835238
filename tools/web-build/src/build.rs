//! `web-build build`: the site in stages: cargo for wasm32, wasm-bindgen (web and nodejs),
//! wasm-opt, the page shell, precompressed copies, then the swap into place and the report.

use crate::compress::{self, Compressed};
use crate::toolchain::{self, Toolchain, WASM_TARGET};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A WebAssembly module of the site: its package and its file stem (`STEM.wasm` from cargo,
/// `STEM.js` + `STEM_bg.wasm` from bindgen).
#[derive(Clone, Copy)]
struct Module {
    package: &'static str,
    stem: &'static str,
}

/// The tuner: the app with egui and wgpu, started by the page.
const APP: Module = Module {
    package: "biped",
    stem: "biped",
};
/// The core alone, for the Web Workers and the Node.js check (no egui, wgpu or plotters).
const WORKER: Module = Module {
    package: "biped-worker",
    stem: "biped_worker",
};
/// Both, in build order.
const MODULES: [Module; 2] = [APP, WORKER];

/// Options of `web-build build`.
pub struct Options {
    /// cargo --release and wasm-opt.
    pub release: bool,
    /// The site folder.
    pub out: PathBuf,
    /// Where the `--target nodejs` glue goes (default `<target dir>/wasm/web-node`).
    pub node_out: Option<PathBuf>,
    /// Run wasm-opt (default: with `--release`).
    pub opt: Option<bool>,
    /// Keep the name section (readable call stacks, bigger file).
    pub keep_names: bool,
}

/// The repository root: the folder above the working directory that holds this tool, else the
/// one this tool was compiled in.
pub fn repo_root() -> Result<PathBuf> {
    let is_root =
        |d: &Path| d.join("tools/web-build/Cargo.toml").is_file() && d.join("Cargo.toml").is_file();
    if let Ok(cwd) = std::env::current_dir() {
        let mut d: Option<&Path> = Some(&cwd);
        while let Some(p) = d {
            if is_root(p) {
                return Ok(p.to_path_buf());
            }
            d = p.parent();
        }
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    if is_root(&built) {
        return Ok(built.canonicalize().unwrap_or(built));
    }
    bail!("cannot find the repository root (run from inside the repository)")
}

/// Cargo's target folder (`$CARGO_TARGET_DIR` or `<root>/target`).
pub fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) if !d.is_empty() => {
            let d = PathBuf::from(d);
            if d.is_absolute() {
                d
            } else {
                root.join(d)
            }
        }
        _ => root.join("target"),
    }
}

/// `6.80 MiB`, `20.5 KiB`, `341 B`.
fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1024.0 * 1024.0 {
        format!("{:.2} MiB", b / (1024.0 * 1024.0))
    } else if b >= 1024.0 {
        format!("{:.1} KiB", b / 1024.0)
    } else {
        format!("{bytes} B")
    }
}

fn size(p: &Path) -> u64 {
    std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)
}

pub fn run_cmd(cmd: &mut Command, what: &str) -> Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("cannot start {what} ({cmd:?})"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}

/// Empties `dir` (creating it). Refuses folders that do not look like build output.
fn fresh_dir(dir: &Path, marker: &str) -> Result<()> {
    if dir.exists() {
        let empty = std::fs::read_dir(dir)?.next().is_none();
        if !empty && !dir.join(marker).exists() {
            bail!(
                "{} is not empty and has no {marker}: not deleting it (choose another folder)",
                dir.display()
            );
        }
        std::fs::remove_dir_all(dir).with_context(|| format!("cannot empty {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))
}

fn copy_tree(from: &Path, to: &Path) -> Result<u64> {
    let mut n = 0;
    std::fs::create_dir_all(to)?;
    for e in std::fs::read_dir(from).with_context(|| format!("cannot read {}", from.display()))? {
        let e = e?;
        let name = e.file_name();
        if name.to_string_lossy().starts_with('.') {
            continue;
        }
        let src = e.path();
        let dst = to.join(&name);
        if e.file_type()?.is_dir() {
            n += copy_tree(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst)
                .with_context(|| format!("cannot copy {} to {}", src.display(), dst.display()))?;
            n += 1;
        }
    }
    Ok(n)
}

/// The wasm-opt to run: `$WASM_OPT`, binaryen from tests/web/node_modules (npm `binaryen@132`),
/// or a `wasm-opt` on PATH that is new enough (Debian's 108 writes modules browsers reject).
fn find_wasm_opt(root: &Path) -> Result<Vec<String>> {
    if let Ok(p) = std::env::var("WASM_OPT") {
        if !p.is_empty() {
            return Ok(vec![p]);
        }
    }
    let npm = root.join("tests/web/node_modules/binaryen/bin/wasm-opt");
    if npm.is_file() {
        return Ok(vec!["node".into(), npm.display().to_string()]);
    }
    if let Some(v) = toolchain::output(Command::new("wasm-opt").arg("--version")) {
        // "wasm-opt version 116 (version_116)"
        let n: u32 = v
            .split_whitespace()
            .nth(2)
            .and_then(|s| s.parse().ok())
            .unwrap_or(0);
        if n >= 116 {
            return Ok(vec!["wasm-opt".into()]);
        }
        eprintln!(
            "web-build: ignoring the wasm-opt on PATH ({}): too old",
            v.trim()
        );
    }
    bail!(
        "no usable wasm-opt: run scripts/setup.sh (npm ci in tests/web installs binaryen@132), \
         set WASM_OPT, or build with --no-opt"
    )
}

/// The WebAssembly features rustc enables by default for wasm32-unknown-unknown (Rust ≥ 1.82);
/// wasm-opt must accept them, and every current browser has them.
const WASM_FEATURES: &[&str] = &[
    "--enable-bulk-memory",
    "--enable-bulk-memory-opt",
    "--enable-call-indirect-overlong",
    "--enable-multivalue",
    "--enable-mutable-globals",
    "--enable-nontrapping-float-to-int",
    "--enable-reference-types",
    "--enable-sign-ext",
];

/// What the stages share.
struct Ctx<'a> {
    root: &'a Path,
    o: &'a Options,
    /// `<target dir>/wasm`: cargo's wasm32 output and the caches of the later stages.
    wasm_target_dir: PathBuf,
    /// The new site, built here and swapped into `o.out` at the end.
    staging: PathBuf,
}

impl Ctx<'_> {
    fn profile(&self) -> &'static str {
        if self.o.release {
            "release"
        } else {
            "debug"
        }
    }

    fn site_wasm(&self, site: &Path, m: Module) -> PathBuf {
        site.join("pkg").join(format!("{}_bg.wasm", m.stem))
    }
}

/// Wall time of each stage, and whether a cache saved it.
#[derive(Default)]
struct Timings(Vec<(&'static str, Duration, bool)>);

impl Timings {
    fn time<T>(&mut self, stage: &'static str, f: impl FnOnce() -> Result<(T, bool)>) -> Result<T> {
        let t = Instant::now();
        let (v, cached) = f()?;
        self.0.push((stage, t.elapsed(), cached));
        Ok(v)
    }
}

pub fn build(root: &Path, o: &Options) -> Result<()> {
    let t_all = Instant::now();
    for f in ["index.html", "web/main.js"] {
        if !root.join(f).is_file() {
            bail!("{} is missing", root.join(f).display());
        }
    }
    let opt = o.opt.unwrap_or(o.release);
    // Find every tool before the long cargo stage.
    let wasm_opt = if opt {
        Some(find_wasm_opt(root)?)
    } else {
        None
    };
    let tc = toolchain::choose(root)?;
    let staging = o.out.with_file_name(format!(
        "{}.staging",
        o.out.file_name().and_then(|s| s.to_str()).unwrap_or("dist")
    ));
    let cx = Ctx {
        root,
        o,
        wasm_target_dir: target_dir(root).join("wasm"),
        staging,
    };
    let mut t = Timings::default();

    let raw = t.time("cargo", || {
        let r: Result<Vec<PathBuf>> = MODULES.iter().map(|m| stage_cargo(&cx, tc, *m)).collect();
        Ok((r?, false))
    })?;
    let (bindgen_size, node_out) =
        t.time("wasm-bindgen", || Ok((stage_bindgen(&cx, &raw)?, false)))?;
    if let Some(cmd) = &wasm_opt {
        t.time("wasm-opt", || {
            let mut all_cached = true;
            for m in MODULES {
                all_cached &= stage_wasm_opt(&cx, cmd, m)?;
            }
            Ok(((), all_cached))
        })?;
    }
    let shell_files = stage_shell(&cx)?;
    let compressed = t.time("compress", || {
        let r = stage_compress(&cx)?;
        let cached = r.cached == r.jobs;
        Ok((r.files, cached))
    })?;
    swap_in(&cx)?;
    report(
        &cx,
        &raw,
        bindgen_size,
        opt,
        &compressed,
        &node_out,
        shell_files,
    );
    let stages: Vec<String> =
        t.0.iter()
            .map(|(s, d, cached)| {
                format!(
                    "{s} {:.1} s{}",
                    d.as_secs_f64(),
                    if *cached { " (cached)" } else { "" }
                )
            })
            .collect();
    println!(
        "web-build: {}, total {:.1} s",
        stages.join(", "),
        t_all.elapsed().as_secs_f64()
    );
    Ok(())
}

/// 1. cargo: a module's library as a cdylib, for wasm32 only (native builds keep an rlib).
///    Returns the module.
fn stage_cargo(cx: &Ctx, tc: Toolchain, m: Module) -> Result<PathBuf> {
    let mut cargo = toolchain::cargo(tc, cx.root, "rustc", &cx.wasm_target_dir);
    cargo.args([
        "-p",
        m.package,
        "--lib",
        "--crate-type",
        "cdylib",
        "--locked",
    ]);
    if cx.o.release {
        cargo.arg("--release");
    }
    println!(
        "web-build: cargo {} ({tc:?} toolchain, {}) -> {}",
        m.package,
        cx.profile(),
        cx.wasm_target_dir.display()
    );
    run_cmd(&mut cargo, "cargo (wasm32 build)")?;
    let raw = cx
        .wasm_target_dir
        .join(WASM_TARGET)
        .join(cx.profile())
        .join(format!("{}.wasm", m.stem));
    if !raw.is_file() {
        bail!("cargo finished but {} is missing", raw.display());
    }
    Ok(raw)
}

/// 2. wasm-bindgen: the site's glue of both modules (into the staging folder) and Node's glue of
///    the worker module. Returns the size of the app's module and Node's folder.
fn stage_bindgen(cx: &Ctx, raw: &[PathBuf]) -> Result<(u64, PathBuf)> {
    let o = cx.o;
    fresh_dir(&cx.staging, "index.html")?;
    // Mark the staging folder as ours straight away, so a failed build can be cleaned next time.
    std::fs::write(cx.staging.join("index.html"), "")?;
    let pkg = cx.staging.join("pkg");
    for (m, raw) in MODULES.iter().zip(raw) {
        wasm_bindgen_cli_support::Bindgen::new()
            .input_path(raw)
            .out_name(m.stem)
            .web(true)?
            .omit_default_module_path(false)
            .typescript(false)
            .debug(!o.release)
            .keep_debug(!o.release)
            .remove_producers_section(true)
            .generate(&pkg)
            .with_context(|| format!("wasm-bindgen --target web ({})", m.package))?;
    }
    let worker_raw = &raw[1];
    let node_out = o
        .node_out
        .clone()
        .unwrap_or_else(|| cx.wasm_target_dir.join("web-node"));
    fresh_dir(&node_out, "package.json")?;
    wasm_bindgen_cli_support::Bindgen::new()
        .input_path(worker_raw)
        .out_name(WORKER.stem)
        .nodejs(true)?
        .typescript(false)
        .debug(!o.release)
        .remove_producers_section(true)
        .generate(&node_out)
        .context("wasm-bindgen --target nodejs")?;
    // CommonJS, whatever a package.json further up says.
    std::fs::write(
        node_out.join("package.json"),
        "{ \"name\": \"biped-node\", \"private\": true, \"type\": \"commonjs\", \"main\": \"biped_worker.js\" }\n",
    )?;
    Ok((size(&cx.site_wasm(&cx.staging, APP)), node_out))
}

/// 3. wasm-opt on a module of the site. The result is cached by input and flags: an unchanged
///    module, e.g. a rebuild after editing only the page shell, skips the slow step. Returns
///    whether the cache was used.
fn stage_wasm_opt(cx: &Ctx, cmd: &[String], m: Module) -> Result<bool> {
    let bg = cx.site_wasm(&cx.staging, m);
    let mut flags: Vec<String> = vec!["-O2".into()];
    flags.extend(WASM_FEATURES.iter().map(|s| s.to_string()));
    if cx.o.keep_names {
        flags.push("-g".into());
    }
    let input = std::fs::read(&bg)?;
    let key = {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        input.hash(&mut h);
        flags.hash(&mut h);
        format!("{:016x}", h.finish())
    };
    let cache_dir = cx.wasm_target_dir.join("web-opt-cache").join(m.stem);
    let cached = cache_dir.join(format!("{key}.wasm"));
    if cached.is_file() {
        std::fs::copy(&cached, &bg)?;
        println!(
            "web-build: wasm-opt skipped for {} (module unchanged since the last build)",
            m.package
        );
        return Ok(true);
    }
    let tmp = bg.with_file_name(format!("{}_bg.opt.wasm", m.stem));
    let mut c = Command::new(&cmd[0]);
    c.args(&cmd[1..]).arg(&bg).args(&flags).arg("-o").arg(&tmp);
    println!("web-build: {} {}", cmd.join(" "), flags.join(" "));
    run_cmd(&mut c, "wasm-opt")?;
    std::fs::rename(&tmp, &bg)?;
    // Keep one entry: the latest.
    let _ = std::fs::remove_dir_all(&cache_dir);
    if std::fs::create_dir_all(&cache_dir).is_ok() {
        let _ = std::fs::copy(&bg, &cached);
    }
    Ok(false)
}

/// 4. The page shell: index.html and web/. Returns the number of files.
fn stage_shell(cx: &Ctx) -> Result<u64> {
    std::fs::copy(cx.root.join("index.html"), cx.staging.join("index.html"))?;
    Ok(1 + copy_tree(&cx.root.join("web"), &cx.staging.join("web"))?)
}

/// 5. `.br` and `.gz` next to every compressible file of the site (cached by content).
fn stage_compress(cx: &Ctx) -> Result<compress::Report> {
    println!("web-build: compressing (brotli -q 11, gzip -9)");
    compress::compress_site(
        &cx.staging,
        Some(&cx.wasm_target_dir.join("web-compress-cache")),
    )
}

/// 6. Swap the new site in.
fn swap_in(cx: &Ctx) -> Result<()> {
    let out = &cx.o.out;
    if out.exists() {
        fresh_dir(out, "index.html")?;
        std::fs::remove_dir(out)?;
    }
    std::fs::rename(&cx.staging, out)
        .with_context(|| format!("cannot move {} to {}", cx.staging.display(), out.display()))
}

/// 7. Sizes: the module through the stages, and what a browser downloads.
fn report(
    cx: &Ctx,
    raw: &[PathBuf],
    bindgen_size: u64,
    opt: bool,
    compressed: &[Compressed],
    node_out: &Path,
    shell_files: u64,
) {
    let site = &cx.o.out;
    println!(
        "web-build: sizes{:>24}{:>12}{:>12}",
        "file", "gzip -9", "brotli 11"
    );
    let raw_gz = std::fs::read(&raw[0])
        .ok()
        .and_then(|d| compress::Encoding::Gzip.compress(&d).ok())
        .map(|g| human(g.len() as u64))
        .unwrap_or_default();
    println!(
        "  {:<26}{:>12}{:>12}",
        "wasm from cargo",
        human(size(&raw[0])),
        raw_gz
    );
    println!("  {:<26}{:>12}", "after wasm-bindgen", human(bindgen_size));
    let opt_name = if opt {
        "site .wasm (wasm-opt -O2)"
    } else {
        "site .wasm (not optimised)"
    };
    let wasm_rel = format!("pkg/{}_bg.wasm", APP.stem);
    let glue_rel = format!("pkg/{}.js", APP.stem);
    let opt_or = |b: Option<u64>| b.map(human).unwrap_or_else(|| "-".into());
    for c in compressed {
        let name = if c.path == wasm_rel {
            opt_name.to_string()
        } else if c.path == glue_rel {
            "JS glue".to_string()
        } else {
            c.path.clone()
        };
        println!(
            "  {name:<26}{:>12}{:>12}{:>12}",
            human(c.size),
            opt_or(c.gz),
            opt_or(c.br)
        );
    }
    let total = |f: fn(&Compressed) -> Option<u64>| -> u64 {
        compressed.iter().map(|c| f(c).unwrap_or(c.size)).sum()
    };
    println!(
        "  {:<26}{:>12}{:>12}{:>12}",
        "compressible, in all",
        human(total(|_| None)),
        human(total(|c| c.gz)),
        human(total(|c| c.br))
    );
    if !compressed.iter().any(|c| c.path == wasm_rel) {
        println!(
            "  {opt_name:<26}{:>12}",
            human(size(&cx.site_wasm(site, APP)))
        );
    }
    println!(
        "web-build: site in {} ({shell_files} shell files, .br/.gz beside each compressible file), Node.js glue in {}",
        site.display(),
        node_out.display()
    );
}
