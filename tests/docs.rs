//! The repository explains itself: every link in its documentation resolves to a file in the
//! repository (none reaches outside it), and the model's description is there.

use std::path::{Component, Path, PathBuf};

const DOCUMENTS: [&str; 4] = [
    "README.md",
    "REPRODUCTION.md",
    "BENCHMARKS.md",
    "recordings/README.md",
];

fn documents() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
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
    let root = normalise(Path::new(env!("CARGO_MANIFEST_DIR")));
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
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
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
