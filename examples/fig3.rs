//! The paper's fig 3 through the library API: one run at ω2 = 0.51, f1 = 0.004, Ω = 1.04 from
//! IC A, its time series kept over the last 200 time units, and its diagnosis — periodic, with
//! pitch at Ω and roll at Ω/2.
//!
//! ```sh
//! cargo run --release --example fig3
//! ```

use pitchroll::Regime;
use pitchroll::X;
use pitchroll::{DiagnosticsOptions, Params, RunSpec, State, IC_A};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = Params {
        omega2: 0.51,
        f1: 0.004,
        omega: 1.04,
        ..Params::default()
    };
    let run = RunSpec::paper(params, State::from(IC_A)).validate()?;

    // Keep x(t) over the last 200 time units, one sample every 0.1: a closure is an observer.
    let mut tail = Vec::new();
    let mut keep = |step: u64, t: f64, y: &State| {
        if t >= 2800.0 && step.is_multiple_of(10) {
            tail.push((t, y[X]));
        }
    };
    let options = DiagnosticsOptions {
        lyapunov: true,
        spectrum: true,
        ..DiagnosticsOptions::default()
    };
    let d = run.diagnose(&options, &mut keep, None);

    println!("fig 3 — {params}");
    println!(
        "a1 = {:.4}, a2 = {:.4} (max |x|, |φ| over the last tenth)",
        d.a1, d.a2
    );
    let period = d
        .classification
        .period
        .map_or(String::new(), |p| format!(", period {p}"));
    println!("regime: {}{period}", d.classification.regime);
    if let Some(lambda) = d.lyapunov {
        println!("largest Lyapunov exponent: {lambda:.5}");
    }
    if let Some(f) = d.frequencies {
        println!(
            "dominant frequencies: x at {:.4} (Ω = {}), φ at {:.4} (Ω/2 = {})",
            f.x,
            params.omega,
            f.phi,
            params.omega / 2.0
        );
    }
    println!("{} samples of x(t) kept over t ∈ [2800, 3000]", tail.len());
    assert_eq!(d.classification.regime, Regime::Periodic);
    Ok(())
}
