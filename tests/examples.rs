//! The examples run, and say what the command line says: `examples/fig3.rs` prints fig 3's
//! diagnosis as `pitchroll run` gives it, and `examples/small_basin.rs` writes the tables
//! `pitchroll basin` writes for the same 12 × 12 plane, byte for byte. The examples are the
//! binaries `cargo test` builds beside this test's (`target/<profile>/examples/`); the third,
//! `examples/checkpoint_cost.rs`, is a benchmark of minutes (BENCHMARKS.md, "What a
//! checkpoint costs") and is not run here.
//!
//! Cost: fig 3's run three times and two 144-cell basins at T = 3000; about 3 s.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The example `name` as `cargo test` builds it: in the `examples` folder beside the `deps`
/// folder this test runs from, newer than every source it was built from (its dep-info file,
/// `NAME.d`, lists them): `cargo test --test examples` alone does not rebuild the examples, and
/// a stale one would test old code.
fn example(name: &str) -> Command {
    let exe = std::env::current_exe().unwrap();
    let examples = exe
        .parent()
        .and_then(|deps| deps.parent())
        .unwrap()
        .join("examples");
    let path: PathBuf = examples.join(name);
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let built = modified(&path).unwrap_or_else(|| {
        panic!(
            "{} is not built: build the examples (cargo test without --test, or cargo build \
             --release --examples)",
            path.display()
        )
    });
    let info = std::fs::read_to_string(examples.join(format!("{name}.d"))).unwrap();
    let (_, sources) = info.split_once(": ").unwrap();
    for source in sources.split_whitespace().map(Path::new) {
        assert!(
            modified(source).is_none_or(|t| t <= built),
            "{} is older than {}: rebuild the examples (cargo test without --test, or cargo \
             build --release --examples)",
            path.display(),
            source.display()
        );
    }
    Command::new(path)
}

#[test]
fn the_fig3_example_prints_what_pitchroll_run_gives() {
    let output = common::output_of(&mut example("fig3"));
    let printed = common::succeeded(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let run = common::run(&["run", "--lyapunov", "--log-every", "1000", "--json", "-"]);
    common::succeeded(&run);
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let number = |key: &str| summary[key].as_f64().unwrap();
    let frequency = |key: &str| summary["frequencies"][key].as_f64().unwrap();
    for line in [
        format!(
            "a1 = {:.4}, a2 = {:.4} (max |x|, |φ| over the last tenth)",
            number("a1"),
            number("a2")
        ),
        "regime: periodic, period 2".to_owned(),
        format!("largest Lyapunov exponent: {:.5}", number("lyapunov")),
        format!(
            "dominant frequencies: x at {:.4} (Ω = 1.04), φ at {:.4} (Ω/2 = 0.52)",
            frequency("x"),
            frequency("phi")
        ),
    ] {
        assert!(
            stdout.contains(&line),
            "{line:?} not in:\n{stdout}{printed}"
        );
    }
    assert_eq!(summary["regime"], "periodic");
    // x(t) kept every 10th step over t ∈ [2800, 3000].
    let kept: usize = stdout
        .lines()
        .find_map(|l| l.strip_suffix(" samples of x(t) kept over t ∈ [2800, 3000]"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count of samples in:\n{stdout}"));
    assert!((2000..=2001).contains(&kept), "{kept} samples");
}

#[test]
fn the_small_basin_example_writes_the_tables_pitchroll_basin_writes() {
    let dir = common::temp_dir();
    let ours = common::path_in(&dir, "example.csv");
    let output = common::output_of(example("small_basin").arg(&ours));
    common::succeeded(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains(&format!("wrote {}", ours.display())),
        "{stdout}"
    );
    let files = common::ExperimentFiles::new(&dir, "basin");
    files.write(&[
        "basin", "--omega2", "0.46", "--f1", "0.004", "--res", "12x12",
    ]);
    for (example_table, command_table) in [
        (ours.clone(), files.csv.clone()),
        (
            pitchroll::companion_path(&ours, "attractors"),
            pitchroll::companion_path(&files.csv, "attractors"),
        ),
    ] {
        let (ours, theirs) = (
            std::fs::read_to_string(&example_table).unwrap(),
            std::fs::read_to_string(&command_table).unwrap(),
        );
        let differing = ours.lines().zip(theirs.lines()).find(|(a, b)| a != b);
        assert!(
            ours == theirs,
            "{} ({} lines) and {} ({} lines) differ, first at {differing:?}",
            example_table.display(),
            ours.lines().count(),
            command_table.display(),
            theirs.lines().count()
        );
    }
    // Fig 2b's two attractors, as the example's documentation says.
    let attractors =
        std::fs::read_to_string(pitchroll::companion_path(&ours, "attractors")).unwrap();
    assert_eq!(attractors.lines().count(), 1 + 2, "{attractors}");
    assert!(
        stdout.contains("no roll") && stdout.contains("period-2"),
        "{stdout}"
    );
}
