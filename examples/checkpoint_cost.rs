//! What a checkpoint costs: a 64 × 64 basin (fig 2b's plane at ω2 = 0.51, T = 3000) run plain
//! — blocks of the default 4096 runs, nothing written — and checkpointed, as every experiment
//! command runs it — blocks of 1024 runs, every finished cell appended to a checkpoint synced
//! each second — side by side, alternating, `ROUNDS` times (default 3).
//!
//! `cargo run --release --example checkpoint_cost [ROUNDS]`

use pitchroll::experiments::basin::BasinSpec;
use pitchroll::experiments::checkpoint::Checkpointed;
use pitchroll::experiments::Experiment;
use pitchroll::{Control, Params, RunSpec, State, IC_A};
use std::time::Instant;

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map_or(3, |n| n.parse().expect("ROUNDS is a whole number"));
    let params = Params {
        omega2: 0.51,
        omega: 1.04,
        f1: 0.004,
        ..Params::default()
    };
    let base = RunSpec::paper(params, State::from(IC_A));
    let basin = BasinSpec::paper_plane(base, (-0.6, 0.6), (-0.6, 0.6), 64, 64)
        .validate()
        .expect("a valid basin");
    let dir =
        std::env::temp_dir().join(format!("pitchroll-checkpoint-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let path = dir.join("basin.checkpoint");
    let (mut plain, mut checkpointed) = (Vec::new(), Vec::new());
    for round in 1..=rounds {
        let started = Instant::now();
        let whole = basin.run(Control::default());
        plain.push(started.elapsed().as_secs_f64());
        let started = Instant::now();
        let kept = Checkpointed::open(&basin, None, &path, false).expect("a new checkpoint");
        let resumable = kept.run(Control::default());
        assert!(kept.finish().expect("the checkpoint is written"));
        checkpointed.push(started.elapsed().as_secs_f64());
        kept.remove().expect("the checkpoint is removed");
        assert_eq!(whole.cells.len(), resumable.cells.len());
        println!(
            "round {round}: plain {:.2} s, checkpointed {:.2} s",
            plain[round - 1],
            checkpointed[round - 1]
        );
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (p, c) = (median(&mut plain), median(&mut checkpointed));
    println!(
        "median: plain {p:.2} s, checkpointed {c:.2} s, ratio {:.3}",
        c / p
    );
    let _ = std::fs::remove_dir_all(&dir);
}
