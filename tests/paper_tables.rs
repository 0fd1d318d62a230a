//! `docs/paper` is what the code computes: `pitchroll paper all` and `pitchroll paper all
//! --continuation`, the commands REPRODUCTION.md regenerates it with, run into a temporary
//! folder, write every CSV table `docs/paper` holds, byte for byte, and no other.
//!
//! Cost: the two commands whole — the 25 presets' 7 925 runs of T = 3000 and the eight panels
//! continued with their sweeps — about 20 s and 7 s of wall time on two cores (BENCHMARKS.md,
//! "`pitchroll paper all`"), 40 s of CPU time: the costliest single test of the suite, and
//! the only check that the committed tables are the code's.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

/// The CSV tables of `dir`, by file name.
fn tables(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "csv"))
        .map(|path| {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&path).unwrap())
        })
        .collect()
}

/// The first line where `a` and `b` differ, both shown.
fn first_difference(a: &[u8], b: &[u8]) -> String {
    let (a, b) = (String::from_utf8_lossy(a), String::from_utf8_lossy(b));
    match a
        .lines()
        .zip(b.lines())
        .enumerate()
        .find(|(_, (x, y))| x != y)
    {
        Some((i, (x, y))) => format!("line {}:\n  docs/paper: {x}\n  computed:   {y}", i + 1),
        None => format!(
            "one is a prefix of the other ({} against {} lines)",
            a.lines().count(),
            b.lines().count()
        ),
    }
}

#[test]
fn paper_all_and_its_continuation_write_the_tables_of_docs_paper_byte_for_byte() {
    let dir = common::temp_dir();
    let out = dir.path().to_str().unwrap();
    common::succeeded(&common::run(&["paper", "all", "--out", out]));
    common::succeeded(&common::run(&[
        "paper",
        "all",
        "--continuation",
        "--out",
        out,
    ]));
    let committed = tables(&common::repository().join("docs/paper"));
    let computed = tables(dir.path());
    // 25 presets' tables (a basin's attractors beside its cells) and 8 panels' continuations
    // (branches, bifurcations, sweep).
    assert!(
        committed.len() >= 25 + 3 + 8 * 3,
        "{} tables",
        committed.len()
    );
    assert_eq!(
        committed.keys().collect::<Vec<_>>(),
        computed.keys().collect::<Vec<_>>(),
        "the tables docs/paper holds and the tables the commands write"
    );
    let differing: Vec<String> = committed
        .iter()
        .filter(|(name, bytes)| computed[*name] != **bytes)
        .map(|(name, bytes)| format!("{name}: {}", first_difference(bytes, &computed[name])))
        .collect();
    assert!(
        differing.is_empty(),
        "{} of {} tables differ from docs/paper (regenerate it with the commands of \
         REPRODUCTION.md if the change is meant):\n{}",
        differing.len(),
        committed.len(),
        differing.join("\n")
    );
}
