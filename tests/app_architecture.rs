//! The app's rooms import one way, as ARCHITECTURE.md states, read from the sources (so a new
//! `use` that breaks a rule fails here):
//! - `app::error` imports no other room; `app::session` and `app::jobs` import only `error`
//!   (and the core), never each other, and never egui or eframe;
//! - `app::tuner`, `app::command` and `app::api` sit above them, `app::ui` above those, the app's
//!   root module (`app/mod.rs`) on top; nothing imports a room above its own;
//! - `src/render` uses only the core;
//! - no two modules of the app import each other, directly or through others.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The rooms of the app, lowest first; rooms in one entry do not import each other.
const FLOORS: &[&[&str]] = &[
    &["error"],
    &["session", "jobs"],
    &["tuner"],
    &["command"],
    &["api"],
    &["ui"],
    &[""], // app/mod.rs
];

fn floor(room: &str) -> usize {
    FLOORS
        .iter()
        .position(|f| f.contains(&room))
        .unwrap_or_else(|| panic!("room '{room}' is not in FLOORS"))
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file under `src/` (`src/app/session/driver.rs` → `app::session::driver`).
fn module_of(src: &Path, f: &Path) -> Vec<String> {
    let rel = f.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().to_string())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" {
        parts.push(stem.to_string());
    }
    parts
}

/// The code of a source file without comments and without its `#[cfg(test)]` modules (tests
/// may reach anything).
fn code(text: &str) -> String {
    let mut out = Vec::new();
    let mut skip_depth: Option<i32> = None;
    let mut depth = 0;
    let mut pending_test = false;
    for line in text.lines() {
        let l = line.trim_start();
        if l.starts_with("//") {
            continue;
        }
        if l.starts_with("#[cfg(test)]") || l.starts_with("#[cfg(all(test") {
            pending_test = true;
            continue;
        }
        let opens = line.matches('{').count() as i32;
        let closes = line.matches('}').count() as i32;
        if pending_test && skip_depth.is_none() && l.contains("mod ") {
            skip_depth = Some(depth);
        }
        pending_test = false;
        depth += opens - closes;
        if let Some(d) = skip_depth {
            if depth <= d {
                skip_depth = None;
            }
            continue;
        }
        out.push(line);
    }
    out.join("\n")
}

/// The modules a file refers to: `crate::…` paths and `super::…` paths resolved against its
/// own module, as module paths (the items' names included; callers take prefixes).
fn references(module: &[String], is_mod_rs: bool, code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let words: Vec<&str> = code
        .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
        .filter(|w| w.contains("::"))
        .collect();
    for w in words {
        let mut parts: Vec<&str> = w.split("::").filter(|p| !p.is_empty()).collect();
        if parts.is_empty() {
            continue;
        }
        let mut base: Vec<String> = if parts[0] == "crate" {
            parts.remove(0);
            Vec::new()
        } else if parts[0] == "self" {
            parts.remove(0);
            module.to_vec()
        } else if parts[0] != "super" {
            // A path relative to this module (`views::scene` in `ui/mod.rs`): its children
            // (callers keep only paths that name a module).
            module.to_vec()
        } else {
            // `super` of a file `a/b.rs` (module a::b) is `a`; of `a/b/mod.rs` (module a::b) too.
            let mut b = module.to_vec();
            let _ = is_mod_rs;
            while parts.first() == Some(&"super") {
                parts.remove(0);
                b.pop();
            }
            b
        };
        base.extend(parts.iter().map(|s| s.to_string()));
        out.push(base);
    }
    out
}

/// The longest prefix of `path` that is a module of `modules`.
fn target<'a>(modules: &'a BTreeSet<Vec<String>>, path: &[String]) -> Option<&'a Vec<String>> {
    (1..=path.len())
        .rev()
        .find_map(|n| modules.get(&path[..n].to_vec()))
}

struct Graph {
    modules: BTreeSet<Vec<String>>,
    /// module → modules it refers to.
    edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
    /// module → whether its code names egui or eframe.
    egui: BTreeMap<Vec<String>, bool>,
}

fn graph() -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
    let mut edges = BTreeMap::new();
    let mut egui = BTreeMap::new();
    for f in &files {
        let m = module_of(&src, f);
        let text = code(&std::fs::read_to_string(f).unwrap());
        let is_mod = f.file_name().is_some_and(|n| n == "mod.rs");
        let refs: BTreeSet<Vec<String>> = references(&m, is_mod, &text)
            .iter()
            .filter_map(|r| target(&modules, r).cloned())
            .filter(|t| *t != m)
            .collect();
        let uses_egui = [
            "egui::",
            "eframe::",
            "egui_plot::",
            "use egui",
            "use eframe",
        ]
        .iter()
        .any(|p| text.contains(p));
        edges.insert(m.clone(), refs);
        egui.insert(m, uses_egui);
    }
    Graph {
        modules,
        edges,
        egui,
    }
}

/// The room of an app module (`app::session::driver` → `session`; `app` → ``).
fn room(m: &[String]) -> Option<&str> {
    match m {
        [a] if a == "app" => Some(""),
        [a, r, ..] if a == "app" => Some(r.as_str()),
        _ => None,
    }
}

#[test]
fn app_rooms_import_one_way() {
    let g = graph();
    let mut problems = Vec::new();
    for (m, refs) in &g.edges {
        let Some(from) = room(m) else { continue };
        if m.last().is_some_and(|n| n.ends_with("tests")) {
            continue; // a test module reaches what it tests
        }
        for t in refs {
            let Some(to) = room(t) else { continue };
            if from == to {
                continue;
            }
            let (f, d) = (floor(from), floor(to));
            if d >= f {
                problems.push(format!(
                    "{} (room '{from}', floor {f}) imports {} (room '{to}', floor {d})",
                    m.join("::"),
                    t.join("::")
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "imports against the rooms' order:\n{}",
        problems.join("\n")
    );
}

#[test]
fn session_and_jobs_never_use_egui_and_render_uses_only_the_core() {
    let g = graph();
    let mut problems = Vec::new();
    for (m, uses) in &g.egui {
        if matches!(room(m), Some("session" | "jobs" | "error")) && *uses {
            problems.push(format!("{} uses egui/eframe", m.join("::")));
        }
    }
    for (m, refs) in &g.edges {
        if m.first().is_some_and(|r| r == "render") {
            for t in refs {
                if t.first().is_some_and(|r| r != "render") {
                    problems.push(format!("{} imports {}", m.join("::"), t.join("::")));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn no_module_of_the_app_imports_itself_through_others() {
    let g = graph();
    let app: Vec<&Vec<String>> = g.modules.iter().filter(|m| room(m).is_some()).collect();
    for start in &app {
        // Depth-first search for a path back to `start`.
        let mut stack = vec![(*start).clone()];
        let mut seen = BTreeSet::new();
        while let Some(m) = stack.pop() {
            for t in g.edges.get(&m).into_iter().flatten() {
                // A child naming its parent (`super::Screen`) is how Rust nests modules, not a
                // circle; only edges between modules that do not contain each other count.
                if room(t).is_none() || m.starts_with(t) || t.starts_with(&m) {
                    continue;
                }
                assert!(
                    t != *start,
                    "circle: {} reaches itself through {}",
                    start.join("::"),
                    m.join("::")
                );
                if seen.insert(t.clone()) {
                    stack.push(t.clone());
                }
            }
        }
    }
}

#[test]
fn the_rule_catches_an_import_up() {
    // The checker itself: a session module naming the UI, or egui, is found.
    let m: Vec<String> = ["app", "session", "driver"].map(String::from).to_vec();
    let refs = references(
        &m,
        false,
        "use crate::app::ui::theme;\nuse super::pinned::Pinned;",
    );
    assert_eq!(refs[0], ["app", "ui", "theme"].map(String::from).to_vec());
    assert_eq!(
        refs[1],
        ["app", "session", "pinned", "Pinned"]
            .map(String::from)
            .to_vec()
    );
    assert!(floor(room(&refs[0]).unwrap()) > floor(room(&m).unwrap()));
    let stripped = code("use a::b;\n#[cfg(test)]\nmod tests {\n    use crate::app::ui;\n}\n");
    assert!(!stripped.contains("crate::app::ui"), "{stripped}");
}
