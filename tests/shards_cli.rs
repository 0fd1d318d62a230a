//! Experiments run as shards and merged, as a user of a cluster meets them: the merged CSV
//! identical byte for byte to one process's, the same figure, a recording that verifies; and
//! parts that do not make a whole refused by name.

mod common;

use common::{path_in, run, succeeded, temp_dir};
use std::path::Path;

/// Runs `args` in one process into `dir/single.*`, and as `count` shards into `dir/parts/`
/// merged into `dir/merged.*`; checks the outputs are the same.
fn sharded_equals_single(dir: &Path, args: &[&str], count: usize, tables: &[&str]) {
    let at = |name: &str| dir.join(name).to_str().unwrap().to_owned();
    let (csv, png, rrd) = (at("single.csv"), at("single.png"), at("single.rrd"));
    let single = [args, &["--csv", &csv, "--png", &png, "--rrd", &rrd]].concat();
    succeeded(&run(&single));
    for k in 0..count {
        let shard = format!("{k}/{count}");
        succeeded(&run(&[
            args,
            &["--csv", &at("parts/x.csv"), "--shard", &shard],
        ]
        .concat()));
        let part = |ext: &str| dir.join(format!("parts/x.shard-{k}-of-{count}.{ext}"));
        for ext in ["csv", "rrd", "part"] {
            assert!(part(ext).exists(), "{ext} of shard {k}");
        }
        let csv = std::fs::read_to_string(part("csv")).unwrap();
        assert!(
            csv.starts_with(&format!(
                "# part {shard} of the experiment with spec sha256:"
            )),
            "{csv}"
        );
        assert!(csv
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("# spec: {\"experiment\":"));
        common::assert_rerun_verifies(&part("rrd"));
    }
    let (out, parts) = (at("merged"), at("parts"));
    let merged = succeeded(&run(&["merge", "--out", &out, &parts]));
    assert!(
        merged.contains(&format!("{count} part(s) of {count} shard(s)")),
        "{merged}"
    );
    for table in tables {
        let single = std::fs::read(dir.join(format!("single{table}.csv"))).unwrap();
        let merged = std::fs::read(dir.join(format!("merged{table}.csv"))).unwrap();
        assert!(single.len() > 100);
        assert!(single == merged, "the merged {table} table differs");
    }
    assert!(
        std::fs::read(dir.join("single.png")).unwrap()
            == std::fs::read(dir.join("merged.png")).unwrap(),
        "the merged figure differs"
    );
    common::assert_rerun_verifies(&dir.join("merged.rrd"));
    assert!(
        common::recording_contents(&dir.join("single.rrd"))
            == common::recording_contents(&dir.join("merged.rrd")),
        "the merged recording differs"
    );
}

#[test]
fn a_sharded_sweep_basin_and_transient_merge_into_the_single_process_outputs() {
    let dir = temp_dir();
    sharded_equals_single(
        dir.path(),
        &[
            "sweep", "--param", "omega2", "--from", "0.44", "--to", "0.56", "--points", "7",
            "--t-end", "500",
        ],
        3,
        &[""],
    );
    let dir = temp_dir();
    sharded_equals_single(
        dir.path(),
        &[
            "basin", "--omega2", "0.46", "--res", "9x7", "--t-end", "500",
        ],
        4,
        &["", ".attractors"],
    );
    let dir = temp_dir();
    sharded_equals_single(
        dir.path(),
        &["transient", "--n", "30", "--t-end", "600"],
        3,
        &["", ".attractors", ".survival", ".escape", ".saddle"],
    );
}

#[test]
fn merge_refuses_parts_that_do_not_make_a_whole() {
    let dir = temp_dir();
    let args = [
        "bifurcation",
        "--param",
        "f1",
        "--from",
        "0",
        "--to",
        "0.02",
        "--points",
        "6",
        "--t-end",
        "300",
    ];
    let parts = path_in(&dir, "parts/b.csv");
    for k in [0, 2] {
        let shard = format!("{k}/3");
        succeeded(&run(&[
            &args[..],
            &["--csv", parts.to_str().unwrap(), "--shard", &shard],
        ]
        .concat()));
    }
    let out = path_in(&dir, "merged");
    let parts_dir = path_in(&dir, "parts");
    let merge = |extra: &[&str]| {
        run(&[
            &[
                "merge",
                "--out",
                out.to_str().unwrap(),
                parts_dir.to_str().unwrap(),
            ],
            extra,
        ]
        .concat())
    };
    let refused = merge(&[]);
    assert_eq!(refused.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        stderr.contains("1 of the 3 shards are missing: 1"),
        "{stderr}"
    );
    assert!(stderr.contains("--allow-missing"), "{stderr}");
    assert!(
        !path_in(&dir, "merged.csv").exists(),
        "nothing written on a refusal"
    );
    // What is there, marked incomplete.
    let partial = merge(&["--allow-missing"]);
    assert_eq!(partial.status.code(), Some(130), "{partial:?}");
    let csv = std::fs::read_to_string(path_in(&dir, "merged.csv")).unwrap();
    assert!(csv.starts_with("# incomplete: 4 of 6 points"), "{csv}");
    // Bad shards are refused before any work.
    for (shard, needle) in [("3/3", "numbered 0 to 2"), ("1/0", "from 1"), ("x", "K/N")] {
        let output = run(&[&args[..], &["--shard", shard]].concat());
        assert_eq!(output.status.code(), Some(2), "{shard}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(needle), "{shard}: {stderr}");
    }
    // A file that is not a part.
    let junk = path_in(&dir, "junk.part");
    std::fs::write(&junk, b"not a part").unwrap();
    let output = run(&[
        "merge",
        "--out",
        out.to_str().unwrap(),
        junk.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("is not a whole pitchroll part"));
}

#[test]
fn a_sharded_seaway_study_merges_into_the_single_process_outputs() {
    let dir = temp_dir();
    sharded_equals_single(
        dir.path(),
        &[
            "seaway",
            "--fs",
            "0.03",
            "--peak",
            "1.02",
            "--components",
            "40",
            "--realisations",
            "12",
            "--t-end",
            "300",
            "--exposure",
            "150,300",
            "--self-check",
            "5",
        ],
        3,
        &[
            "",
            ".exposure",
            ".survival",
            ".upcrossings",
            ".selfcheck",
            ".spectra",
        ],
    );
}
