//! The core's modules import one way, as ARCHITECTURE.md states: each module may use only the
//! modules below it in [`LAYERS`] (and its own submodules), and the files of one folder
//! (`control/`, `analysis/` …) import each other without a circle. Read from the sources, so a
//! new `use crate::…` that points upwards, or a `use super::…` that closes a circle, fails here,
//! tests included.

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

/// The sibling files a file of folder `folder` refers to: `super::NAME` in the file's own code
/// (one more `super::` inside an inline module such as `mod tests`), `crate::FOLDER::NAME`, and
/// the names in `use super::{…}` lists, kept when NAME is one of `siblings`.
fn sibling_refs(text: &str, folder: &str, siblings: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0usize; // inline modules open around this line
    let mut opened: Vec<usize> = Vec::new(); // brace depth at which each inline module opened
    let mut braces = 0usize;
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let t = code.trim_start();
        if (t.starts_with("mod ") || t.starts_with("pub mod ")) && t.trim_end().ends_with('{') {
            opened.push(braces);
            depth += 1;
        }
        let parent = "super::".repeat(depth + 1);
        let crate_path = format!("crate::{folder}::");
        for prefix in [parent.as_str(), crate_path.as_str()] {
            for (i, _) in code.match_indices(prefix) {
                let rest = &code[i + prefix.len()..];
                let names: Vec<String> = if let Some(list) = rest.strip_prefix('{') {
                    list.split('}')
                        .next()
                        .unwrap_or("")
                        .split(',')
                        .map(|n| n.trim().split("::").next().unwrap_or("").to_string())
                        .collect()
                } else {
                    let n: String = rest
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    vec![n]
                };
                out.extend(names.into_iter().filter(|n| siblings.contains(n)));
            }
        }
        for c in code.chars() {
            match c {
                '{' => braces += 1,
                '}' => {
                    braces = braces.saturating_sub(1);
                    if opened.last() == Some(&braces) {
                        opened.pop();
                        depth -= 1;
                    }
                }
                _ => {}
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

/// A circle in `graph` (file → files it refers to), as the files in order, if there is one.
fn find_circle(graph: &[(String, Vec<String>)]) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &[(String, Vec<String>)],
        path: &mut Vec<String>,
        done: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == n) {
            let mut c = path[i..].to_vec();
            c.push(n.to_string());
            return Some(c);
        }
        if done.iter().any(|d| d == n) {
            return None;
        }
        path.push(n.to_string());
        let next = graph.iter().find(|(f, _)| f == n).map(|(_, r)| r.clone());
        for m in next.unwrap_or_default() {
            if let Some(c) = visit(&m, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.push(n.to_string());
        None
    }
    let mut done = Vec::new();
    graph
        .iter()
        .find_map(|(f, _)| visit(f, graph, &mut Vec::new(), &mut done))
}

#[test]
fn the_files_of_a_folder_import_each_other_without_a_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut folders = 0;
    let mut problems = Vec::new();
    for e in std::fs::read_dir(&src).unwrap() {
        let dir = e.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        folders += 1;
        let folder = dir.file_name().unwrap().to_string_lossy().to_string();
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "rs"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().to_string())
            .filter(|n| n != "mod")
            .collect();
        files.sort();
        let graph: Vec<(String, Vec<String>)> = files
            .iter()
            .map(|f| {
                let text = std::fs::read_to_string(dir.join(format!("{f}.rs"))).unwrap();
                let refs = sibling_refs(&text, &folder, &files);
                (f.clone(), refs.into_iter().filter(|r| r != f).collect())
            })
            .collect();
        if let Some(c) = find_circle(&graph) {
            problems.push(format!("{folder}/: {}", c.join(" → ")));
        }
    }
    assert!(folders >= 3, "{folders} folders in core/src");
    assert!(
        problems.is_empty(),
        "import circles:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_circle_check_sees_the_ways_a_file_names_its_siblings() {
    let siblings: Vec<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    let text = "use super::a::X;\nuse super::{b, c::Y};\nfn f() { crate::f::a::g(); }\n";
    assert_eq!(sibling_refs(text, "f", &siblings), ["a", "b", "c"]);
    // Comments, doc links and a test module's own `super::` (the file itself) are not imports;
    // a test module's `super::super::` is.
    let text = "//! [`super::a`]\n// super::b\n#[cfg(test)]\nmod tests {\n    use super::*;\n    use super::super::c;\n}\nuse super::b;\n";
    assert_eq!(sibling_refs(text, "f", &siblings), ["b", "c"]);
    let graph = |edges: &[(&str, &[&str])]| -> Vec<(String, Vec<String>)> {
        edges
            .iter()
            .map(|(f, r)| (f.to_string(), r.iter().map(|s| s.to_string()).collect()))
            .collect()
    };
    assert_eq!(
        find_circle(&graph(&[("a", &["b"]), ("b", &["c"]), ("c", &["a"])])),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
    assert_eq!(
        find_circle(&graph(&[("a", &["b", "c"]), ("b", &["c"]), ("c", &[])])),
        None
    );
}
