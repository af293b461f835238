//! `web-build check-size`: the built site against the byte limits of `tools/web-build/budget.toml`.

use anyhow::{bail, Context, Result};
use serde::Deserialize;
use std::path::Path;

/// The committed budget, relative to the repository root.
pub const BUDGET_FILE: &str = "tools/web-build/budget.toml";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    pub limit: Vec<Limit>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limit {
    /// Relative to the site folder, e.g. `pkg/biped_bg.wasm.gz`.
    pub file: String,
    /// The most bytes the file may have.
    pub max_bytes: u64,
    /// Its size when the limit was set (shown next to the current size).
    pub measured: Option<u64>,
}

pub fn parse(text: &str) -> Result<Budget> {
    let b: Budget = toml::from_str(text)?;
    if b.limit.is_empty() {
        bail!("no [[limit]] entries");
    }
    Ok(b)
}

pub fn load(path: &Path) -> Result<Budget> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse(&text).with_context(|| format!("{} is not a valid budget", path.display()))
}

/// One file within its limit.
#[derive(Debug)]
pub struct Checked<'a> {
    pub limit: &'a Limit,
    pub size: u64,
}

fn mib(bytes: u64) -> String {
    format!("{:.2} MiB", bytes as f64 / (1024.0 * 1024.0))
}

/// Every limited file of `site` against its limit; an error (one line, naming each file over its
/// limit or missing, its size and the limit) unless all are within. `budget_name` is how the
/// messages name the budget file.
pub fn check<'a>(site: &Path, budget: &'a Budget, budget_name: &str) -> Result<Vec<Checked<'a>>> {
    let mut ok = Vec::new();
    let mut bad = Vec::new();
    let mut over = false;
    for l in &budget.limit {
        let p = site.join(&l.file);
        match std::fs::metadata(&p) {
            Ok(m) if m.len() <= l.max_bytes => ok.push(Checked {
                limit: l,
                size: m.len(),
            }),
            Ok(m) => {
                over = true;
                bad.push(format!(
                    "{} is {} bytes ({}), over its limit of {} bytes ({}) in {budget_name}",
                    l.file,
                    m.len(),
                    mib(m.len()),
                    l.max_bytes,
                    mib(l.max_bytes)
                ))
            }
            Err(_) => bad.push(format!(
                "{} is missing (limit {} bytes in {budget_name}): build the site first \
                 (scripts/build-web.sh)",
                p.display(),
                l.max_bytes
            )),
        }
    }
    if !bad.is_empty() {
        let advice = if over {
            " (make it smaller, or raise the limit deliberately as the budget file explains)"
        } else {
            ""
        };
        bail!("size budget: {}{advice}", bad.join("; "));
    }
    Ok(ok)
}

/// Prints one line per file; `Err` as [`check`].
pub fn check_and_print(site: &Path, budget: &Budget, budget_name: &str) -> Result<()> {
    let ok = check(site, budget, budget_name)?;
    for c in &ok {
        let was = c
            .limit
            .measured
            .map(|m| format!(", {} when the limit was set", m))
            .unwrap_or_default();
        println!(
            "web-build: size ok: {} {} bytes ({}) of {} ({:.0} % of the limit{was})",
            c.limit.file,
            c.size,
            mib(c.size),
            c.limit.max_bytes,
            100.0 * c.size as f64 / c.limit.max_bytes as f64
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_dir;

    fn budget(file: &str, max: u64) -> Budget {
        Budget {
            limit: vec![Limit {
                file: file.into(),
                max_bytes: max,
                measured: None,
            }],
        }
    }

    #[test]
    fn over_budget_fails_naming_file_size_and_limit() {
        let site = test_dir("budget");
        std::fs::create_dir_all(site.join("pkg")).unwrap();
        std::fs::write(site.join("pkg/m.wasm.gz"), vec![7u8; 1000]).unwrap();

        let over = budget("pkg/m.wasm.gz", 999);
        let e = check(&site, &over, "budget.toml").unwrap_err().to_string();
        assert!(!e.contains('\n'), "one line: {e}");
        for want in ["pkg/m.wasm.gz", "1000 bytes", "999 bytes", "budget.toml"] {
            assert!(e.contains(want), "'{want}' not in: {e}");
        }
        assert!(check_and_print(&site, &over, "budget.toml").is_err());

        let exact = budget("pkg/m.wasm.gz", 1000);
        let ok = check(&site, &exact, "budget.toml").unwrap();
        assert_eq!(ok[0].size, 1000);

        let missing = budget("pkg/other.wasm.gz", 1 << 30);
        let e = check(&site, &missing, "budget.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("other.wasm.gz") && e.contains("missing"), "{e}");
        let _ = std::fs::remove_dir_all(&site);
    }

    #[test]
    fn the_committed_budget_limits_the_gzipped_module_with_a_margin() {
        let b = parse(include_str!("../budget.toml")).unwrap();
        let gz = b
            .limit
            .iter()
            .find(|l| l.file == "pkg/biped_bg.wasm.gz")
            .expect("a limit for the gzipped module");
        let measured = gz.measured.expect("the size the limit was set from");
        let margin = gz.max_bytes as f64 / measured as f64 - 1.0;
        assert!((0.05..=0.30).contains(&margin), "margin {margin:.2}");
        for l in &b.limit {
            assert!(l.max_bytes > 0 && !l.file.starts_with('/'), "{l:?}");
        }
        assert!(parse("[[limit]]\nfile = \"a\"\nmax = 3\n").is_err());
    }
}
