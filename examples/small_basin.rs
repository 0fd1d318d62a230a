//! A small basin of attraction through the library API: the paper's fig 2b plane, (x(0), φ(0))
//! ∈ [−0.6, 0.6]² with the velocities of IC A, at ω2 = 0.46, f1 = 0.004, Ω = 1.04, on a 12 × 12
//! grid, with its two coexisting attractors (no roll, and period-2 roll with a2 ≈ 0.2785),
//! written as CSV.
//!
//! ```sh
//! cargo run --release --example small_basin -- /tmp/basin.csv
//! ```

use pitchroll::experiments::basin::BasinSpec;
use pitchroll::experiments::{Experiment, ExperimentResult};
use pitchroll::{Control, FnProgress};
use pitchroll::{Params, RunSpec, State, IC_A};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let csv = std::env::args().nth(1).map_or_else(
        || PathBuf::from("recordings/small_basin.csv"),
        PathBuf::from,
    );
    let params = Params {
        omega2: 0.46,
        f1: 0.004,
        omega: 1.04,
        ..Params::default()
    };
    let base = RunSpec::paper(params, State::from(IC_A));
    let basin = BasinSpec::paper_plane(base, (-0.6, 0.6), (-0.6, 0.6), 12, 12).validate()?;

    let progress = FnProgress::new(|done, planned| {
        if done % 36 == 0 {
            eprintln!("{done}/{planned} cells");
        }
    });
    let result = basin.run(Control::default().with_progress(&progress));
    print!("{}", result.summary());

    for table in result.tables() {
        let path = match table.companion {
            None => csv.clone(),
            Some(name) => pitchroll::companion_path(&csv, name),
        };
        pitchroll::write_csv(&path, result.completeness(), table)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
