//! The core's modules import one way, as ARCHITECTURE.md states: each module may use only the
//! modules below it in [`LAYERS`] (and its own submodules). Read from the sources, so a new
//! `use crate::…` that points upwards fails here, tests included.

use std::path::Path;

/// The core's modules, lowest first; modules in one entry do not import each other.
const LAYERS: &[&[&str]] = &[
    &["error", "lanes"],
    &["model"],
    &["dynamics", "mjcf"],
    &["terrain"],
    &["contact"],
    &["sim"],
    &["control"],
    &["sample"],
    &["metrics", "trace"],
    &["walk"],
    &["events"],
    &["preset"],
    &["run"],
    &["batch"],
    &["compare", "scenarios", "sweep", "timeline"],
    &["analysis"],
    &["tune"],
    &["jobs"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// `crate::NAME` references in a source text's code (comments and doc links are not imports).
fn crate_refs(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let code: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.push(name);
        }
    }
    out
}

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn core_modules_import_one_way() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut problems = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" {
            continue;
        }
        let Some(own) = layer(&top) else {
            problems.push(format!("{}: module {top} is not in LAYERS", rel.display()));
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap();
        for r in crate_refs(&text) {
            if r == top {
                continue;
            }
            match layer(&r) {
                Some(l) if l < own => {}
                Some(_) => problems.push(format!(
                    "{}: uses crate::{r}, not below {top}",
                    rel.display()
                )),
                None => {} // a re-export such as crate::Error
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn architecture_md_lists_the_same_layers() {
    let md =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../ARCHITECTURE.md"))
            .expect("ARCHITECTURE.md at the repository root");
    let order: Vec<String> = LAYERS
        .iter()
        .map(|l| {
            l.iter()
                .map(|m| format!("`{m}`"))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    let line = order.join(" → ");
    assert!(
        md.contains(&line),
        "ARCHITECTURE.md should state the layer order:\n{line}"
    );
}
