//! The documentation's generated tables stay in step with the code: the parameter table of
//! docs/reference/parameters.md is exactly what `biped params --markdown` prints, every trace.csv
//! column is documented in docs/reference/trace.md, the README starts with the two commands, stays
//! short, and every page it links to exists.

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn readme() -> String {
    read("README.md")
}

#[test]
fn parameter_table_matches_the_registry() {
    let table = biped::cli::params_cmd::markdown();
    assert!(
        read("docs/reference/parameters.md").contains(&table),
        "docs/reference/parameters.md's table is stale: paste `biped params --markdown`"
    );
}

#[test]
fn every_trace_column_is_documented() {
    let r = read("docs/reference/trace.md");
    for c in biped_core::trace::COLUMNS {
        let row = format!("| `{}` | {} | {} |", c.name, c.unit, c.meaning);
        assert!(
            r.contains(&row),
            "docs/reference/trace.md lacks the row for column {}",
            c.name
        );
    }
}

#[test]
fn readme_starts_with_the_two_commands() {
    let r = readme();
    let head: String = r.lines().take(6).collect::<Vec<_>>().join("\n");
    assert!(head.contains("bash scripts/serve.sh"), "{head}");
    assert!(head.contains("bash scripts/test.sh"), "{head}");
    let ci = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/.ci/run")).unwrap();
    assert!(ci.contains("scripts/test.sh"));
}

#[test]
fn readme_reads_in_ten_minutes_and_its_links_resolve() {
    let r = readme();
    let n = r.lines().count();
    assert!(
        n <= 300,
        "README.md is {n} lines: move reference material into docs/"
    );
    let mut pages = vec![("README.md".to_string(), r.clone())];
    for dir in ["docs", "docs/reference"] {
        for e in std::fs::read_dir(format!("{}/{dir}", env!("CARGO_MANIFEST_DIR"))).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "md") {
                let rel = format!("{dir}/{}", p.file_name().unwrap().to_string_lossy());
                pages.push((rel.clone(), read(&rel)));
            }
        }
    }
    let mut checked = 0;
    for (page, text) in &pages {
        let here = std::path::Path::new(page).parent().unwrap();
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = &rest[..end];
            if target.starts_with("http") || target.starts_with('#') || target.contains(' ') {
                continue;
            }
            let file = target.split('#').next().unwrap();
            let path = here.join(file);
            assert!(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join(&path)
                    .exists(),
                "{page} links to {target}, which does not exist"
            );
            if let Some(anchor) = target.split_once('#').map(|(_, a)| a) {
                if file.ends_with(".md") {
                    let body = read(&path.to_string_lossy());
                    assert!(
                        body.lines()
                            .any(|l| l.starts_with('#') && slug(l) == anchor),
                        "{page} links to {target}: no such heading"
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} links checked");
}

/// The anchor GitHub gives a Markdown heading: lower case, punctuation dropped, spaces to '-'.
fn slug(heading: &str) -> String {
    heading
        .trim_start_matches('#')
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == '-' || *c == ' ' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}
