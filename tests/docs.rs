//! The repository explains itself: every link in its documentation resolves to a file in the
//! repository (none reaches outside it), every test it cites exists, and the model's
//! description is there.
//!
//! The documentation cites a test as `FILE::NAME` in backticks, FILE the path of its file from
//! the repository's root (`tests/ramp.rs::below_the_flip_a_slow_ramp_lies_on_the_static_diagram`,
//! `src/analysis/mod.rs::two_attractors_coexist_at_omega2_0_46`,
//! `python/tests/test_run.py::test_…`), and runs one with `cargo test --release --test FILE
//! [NAME]`.

mod common;

use std::path::{Component, Path, PathBuf};

const DOCUMENTS: [&str; 4] = [
    "README.md",
    "REPRODUCTION.md",
    "BENCHMARKS.md",
    "recordings/README.md",
];

fn documents() -> Vec<PathBuf> {
    let root = &common::repository();
    let mut files: Vec<PathBuf> = DOCUMENTS.iter().map(|d| root.join(d)).collect();
    for entry in std::fs::read_dir(root.join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            files.push(path);
        }
    }
    files
}

/// The targets of the markdown links `[text](target)` in `text`.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("](") {
        let after = &rest[start + 2..];
        let Some(end) = after.find(')') else { break };
        out.push(after[..end].trim().to_owned());
        rest = &after[end..];
    }
    out
}

/// `path` with `.` and `..` resolved lexically.
fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

#[test]
fn every_link_in_the_documentation_resolves_inside_the_repository() {
    let root = normalise(&common::repository());
    let mut checked = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        for link in links(&text) {
            let target = link.split('#').next().unwrap();
            if target.is_empty() || target.starts_with("http://") || target.starts_with("https://")
            {
                continue;
            }
            let resolved = normalise(&doc.parent().unwrap().join(target));
            assert!(
                resolved.starts_with(&root),
                "{}: the link {link} leaves the repository",
                doc.display()
            );
            assert!(
                resolved.exists(),
                "{}: the link {link} is broken",
                doc.display()
            );
            checked += 1;
        }
        assert!(
            !text.contains("../shared"),
            "{} refers to ../shared, which a clone does not have",
            doc.display()
        );
    }
    assert!(checked > 20, "only {checked} links found");
}

#[test]
fn the_model_and_the_papers_experiments_are_described_in_docs() {
    let root = &common::repository();
    let model = std::fs::read_to_string(root.join("docs/MODEL.md")).unwrap();
    for needle in ["(1 + x)²·φ̈", "IC", "fig", "a1 = f1 / sqrt"] {
        assert!(model.contains(needle), "docs/MODEL.md lacks {needle:?}");
    }
    for id in [
        "fig1a", "fig2a", "fig3", "fig7", "fig8", "fig9a", "fig10a", "fig11a",
    ] {
        assert!(
            model.contains(id),
            "docs/MODEL.md does not name the preset {id}"
        );
    }
}

/// The code of a markdown text: each inline span (`…`, its line breaks made spaces) and each
/// line of a fenced block.
fn code(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find('`') {
        let after = &rest[start..];
        if let Some(block) = after.strip_prefix("```") {
            let end = block.find("```").unwrap_or(block.len());
            out.extend(block[..end].lines().map(str::to_owned));
            rest = &block[(end + 3).min(block.len())..];
            continue;
        }
        let ticks = after.len() - after.trim_start_matches('`').len();
        let inner = &after[ticks..];
        let Some(end) = inner.find(&after[..ticks]) else {
            break;
        };
        out.push(inner[..end].replace('\n', " "));
        rest = &inner[end + ticks..];
    }
    out
}

/// The tests of a source file: the functions marked `#[test]` of a Rust file, the
/// `def test_…` functions of a Python one.
fn tests_in(path: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let mut tests = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        if path.extension().is_some_and(|e| e == "py") {
            if let Some(name) = line.strip_prefix("def test_") {
                tests.push(format!("test_{}", identifier(name)));
            }
            continue;
        }
        let Some(name) = line
            .strip_prefix("fn ")
            .or_else(|| line.strip_prefix("pub fn "))
            .or_else(|| line.strip_prefix("async fn "))
        else {
            continue;
        };
        // Its attributes and doc comments, upwards.
        let marked = lines[..i]
            .iter()
            .rev()
            .take_while(|l| l.starts_with("#[") || l.starts_with("//"))
            .any(|l| l.starts_with("#[test]"));
        if marked {
            tests.push(identifier(name).to_owned());
        }
    }
    tests
}

/// The identifier `text` starts with.
fn identifier(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// Every file under `dir` (recursively) whose name ends in `.rs` or `.py`.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy();
        if path.is_dir() && !name.starts_with('.') && name != "target" {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs" || e == "py") {
            out.push(path);
        }
    }
}

#[test]
fn every_test_the_documentation_cites_exists() {
    let root = &common::repository();
    // Every test of the repository, and every word of its code and manifests.
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches", "examples", "python", "scripts"] {
        sources(&root.join(dir), &mut files);
    }
    let mut all_tests = std::collections::BTreeSet::new();
    let mut words = std::collections::BTreeSet::new();
    for file in &files {
        all_tests.extend(tests_in(file));
    }
    for file in files.iter().cloned().chain([root.join("Cargo.toml")]) {
        let text = std::fs::read_to_string(file).unwrap();
        words.extend(
            text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .map(str::to_owned),
        );
    }
    assert!(
        all_tests.len() > 300,
        "only {} tests found",
        all_tests.len()
    );

    let mut cited = 0;
    let mut wrong = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        let doc = doc.strip_prefix(root).unwrap().display().to_string();
        for span in code(&text) {
            let tokens: Vec<&str> = span.split_whitespace().collect();
            for (k, token) in tokens.iter().enumerate() {
                let token = token.trim_matches(|c: char| ",;.()".contains(c));
                // `FILE::NAME`: a test of that file.
                if let Some((file, name)) = token.split_once("::") {
                    if file.ends_with(".rs") || file.ends_with(".py") {
                        cited += 1;
                        if !tests_in(&root.join(file)).iter().any(|t| t == name) {
                            wrong.push(format!("{doc}: `{token}`: {file} has no test {name}"));
                        }
                        continue;
                    }
                }
                // `cargo test … --test FILE [NAME]`: the file, and a test of it whose name
                // holds NAME.
                if token == "--test" && tokens[..k].contains(&"cargo") {
                    let Some(file) = tokens.get(k + 1) else {
                        wrong.push(format!("{doc}: `{span}` names no test file"));
                        continue;
                    };
                    let path = root.join("tests").join(format!("{file}.rs"));
                    let tests = tests_in(&path);
                    cited += 1;
                    if tests.is_empty() {
                        wrong.push(format!("{doc}: `{span}`: no tests in {}", path.display()));
                    }
                    if let Some(filter) = tokens.get(k + 2).filter(|f| !f.starts_with('-')) {
                        if !tests.iter().any(|t| t.contains(filter)) {
                            wrong.push(format!(
                                "{doc}: `{span}`: no test of tests/{file}.rs matches {filter}"
                            ));
                        }
                    }
                }
            }
            // A bare name: a test must be cited with its file, and a name of four words or
            // more (as tests are named) must name something of the repository.
            let bare = span.trim();
            let snake = !bare.is_empty()
                && bare.starts_with(|c: char| c.is_ascii_lowercase())
                && bare
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
            if snake && all_tests.contains(bare) {
                wrong.push(format!(
                    "{doc}: `{bare}` is a test: cite it as `FILE::{bare}`"
                ));
            } else if snake && bare.matches('_').count() >= 3 && !words.contains(bare) {
                wrong.push(format!("{doc}: `{bare}` names nothing in the repository"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    assert!(cited >= 10, "only {cited} tests cited");
}
