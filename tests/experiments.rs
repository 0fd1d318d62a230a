//! The experiments against independent single runs and against each other, through the
//! library's API (run in release: `cargo test --release`; each test takes a few seconds at
//! most): a sweep's band edges and jumps against fresh runs, a basin's cells against long runs,
//! recurrence against full runs, fig 8's diagram, results independent of the thread count, an
//! atlas's columns and tracked rows against sweeps, the integrity measures against the basins.

mod common;

use common::{fig1a_params, fig2b_plane};
use pitchroll::experiments::atlas::{AtlasResult, AtlasSpec};
use pitchroll::experiments::basin::{BasinResult, BasinSpec};
use pitchroll::experiments::bifurcation::BifurcationSpec;
use pitchroll::experiments::integrity::{IntegritySpec, CAPSIZE_ANGLE};
use pitchroll::experiments::sweep::{SweepResult, SweepSpec, Tracking};
use pitchroll::experiments::{Experiment, NamedIc, ParamRange};
use pitchroll::{diagnose_all, Control, DiagnosticsOptions, Regime};
use pitchroll::{Param, Params, RunSpec, State, IC_A, IC_B};
use std::sync::atomic::AtomicBool;

/// Roll counts as excited above this amplitude (the no-roll attractor has a2 ≈ 1e-4 after
/// T = 3000, the roll branch of fig 1a a2 ≥ 0.04).
const ROLL: f64 = 0.01;

fn no_stop() -> AtomicBool {
    AtomicBool::new(false)
}

/// a2 of one independent run at ω2 = `omega2` from `ic` with fig 1a's other parameters.
fn single_a2(omega2: f64, ic: [f64; 4]) -> f64 {
    let spec = RunSpec::paper(
        Params {
            omega2,
            ..fig1a_params()
        },
        State::from(ic),
    );
    spec.validate()
        .unwrap()
        .diagnose(&DiagnosticsOptions::default(), &mut (), None)
        .a2
}

fn roll_of(r: &SweepResult, ic: &str) -> Vec<(f64, bool, f64)> {
    r.curve(ic)
        .map(|row| (row.value, row.a2 > ROLL, row.a2))
        .collect()
}

#[test]
fn fig1a_band_edges_match_independent_runs() {
    let stop = no_stop();
    let spec = SweepSpec::new(
        RunSpec::paper(fig1a_params(), State::from(IC_A)),
        ParamRange::new(Param::Omega2, 0.40, 0.60, 41),
    );
    let r = spec.validate().unwrap().run(Control::new(&stop));
    assert!(r.completeness.is_complete());
    let a = roll_of(&r, "A");
    let b = roll_of(&r, "B");
    let h = 0.005;
    // Upper edge: the last value where either IC rolls.
    let upper = a
        .iter()
        .chain(&b)
        .filter(|p| p.1)
        .map(|p| p.0)
        .fold(f64::MIN, f64::max);
    // Lower edge of IC B's roll (above it the roll branch is the only one the ICs find).
    let b_low = b
        .iter()
        .find(|p| p.1)
        .map(|p| p.0)
        .expect("IC B reaches roll somewhere");
    // Lower edge of IC A's roll.
    let a_low = a
        .iter()
        .find(|p| p.1)
        .map(|p| p.0)
        .expect("IC A rolls somewhere");
    eprintln!("fig1a edges: IC A rolls from {a_low}, IC B from {b_low}, roll up to {upper}");

    // The paper's picture: coexistence (A rolls, B does not) over a band below 0.48 …
    let coexist: Vec<f64> = a
        .iter()
        .zip(&b)
        .filter(|(pa, pb)| pa.1 && !pb.1)
        .map(|(pa, _)| pa.0)
        .collect();
    assert!(
        coexist.len() >= 5,
        "coexistence band too small: {coexist:?}"
    );
    assert!(coexist.iter().all(|&v| v < 0.48), "{coexist:?}");
    assert!(b_low > a_low && b_low < 0.49, "IC B edge {b_low}");
    // … a single roll branch (both ICs) from b_low up to about 0.53 …
    for (pa, pb) in a.iter().zip(&b) {
        if pa.0 >= b_low - 1e-9 && pa.0 <= upper + 1e-9 {
            assert!(pa.1 && pb.1, "both ICs roll at {}: {pa:?} {pb:?}", pa.0);
        }
    }
    assert!((0.52..=0.55).contains(&upper), "upper edge {upper}");
    // … and no roll outside.
    for p in a.iter().chain(&b) {
        if p.0 > upper + 1e-9 || p.0 < a_low - 1e-9 {
            assert!(!p.1, "roll outside the band at {}: a2 = {}", p.0, p.2);
        }
    }

    // Independent runs half a step inside and outside each edge (values the sweep did not
    // compute).
    assert!(single_a2(upper - h / 2.0, IC_A) > ROLL);
    assert!(single_a2(upper - h / 2.0, IC_B) > ROLL);
    assert!(single_a2(upper + h + h / 2.0, IC_A) < ROLL);
    assert!(single_a2(upper + h + h / 2.0, IC_B) < ROLL);
    assert!(single_a2(b_low + h / 2.0, IC_B) > ROLL);
    assert!(single_a2(b_low - h - h / 2.0, IC_B) < ROLL);
    assert!(
        single_a2(b_low - h - h / 2.0, IC_A) > ROLL,
        "coexistence below b_low"
    );
    assert!(single_a2(a_low - h - h / 2.0, IC_A) < ROLL);
    // And the sweep's own edge rows reproduce in fresh runs: exactly on the engine, which the
    // sweep ran on, and to rounding on the plain path.
    let row = r.curve("B").find(|row| row.value == b_low).unwrap();
    let fresh = RunSpec::paper(
        Params {
            omega2: b_low,
            ..fig1a_params()
        },
        State::from(IC_B),
    )
    .validate()
    .unwrap();
    let engine = diagnose_all(
        &[fresh],
        &DiagnosticsOptions::default(),
        &Control::default(),
    );
    assert_eq!(engine[0].as_ref().unwrap().a2, row.a2);
    assert!((single_a2(b_low, IC_B) - row.a2).abs() < 1e-12);
}

#[test]
fn fig1a_tracked_up_and_down_jumps_at_different_omega2() {
    let stop = no_stop();
    let mut spec = SweepSpec::new(
        RunSpec::paper(fig1a_params(), State::from(IC_A)),
        ParamRange::new(Param::Omega2, 0.40, 0.60, 41),
    );
    spec.tracking = Tracking::Both;
    let r = spec.validate().unwrap().run(Control::new(&stop));
    assert_eq!(r.completeness.planned, 82);
    assert!(r.completeness.is_complete());
    let up = roll_of(&r, "up");
    let down = roll_of(&r, "down");
    assert!(
        up.windows(2).all(|w| w[0].0 < w[1].0),
        "up pass in increasing order"
    );
    assert!(
        down.windows(2).all(|w| w[0].0 > w[1].0),
        "down pass in decreasing order"
    );
    // Going up: the no-roll branch holds, then jumps onto the roll branch.
    let k = up
        .iter()
        .position(|p| p.1)
        .expect("the up pass jumps onto roll");
    let up_on = up[k].0;
    assert!(
        up[k].2 - up[k - 1].2 > 0.1,
        "a jump, not a gradual onset: {:?}",
        &up[k - 1..=k]
    );
    // Going down: roll starts near the upper edge and is kept far below up_on (hysteresis).
    let down_on = down.iter().find(|p| p.1).unwrap().0;
    let down_low = down
        .iter()
        .filter(|p| p.1)
        .map(|p| p.0)
        .fold(f64::MAX, f64::min);
    eprintln!(
        "tracking: up jumps onto roll at {up_on}; down: roll from {down_on} down to {down_low}"
    );
    assert!(
        down_on > up_on + 0.02,
        "down onset {down_on} vs up jump {up_on}"
    );
    assert!(
        down_low < up_on - 0.04,
        "down pass keeps roll to {down_low}, up jumps at {up_on}"
    );
    // Independent check of the hysteresis: at a value between, a run from the down pass's
    // state (roll) stays rolling and one from the up pass's state stays still.
    let mid = down
        .iter()
        .find(|p| p.0 < up_on - 0.02 && p.1)
        .map(|p| p.0)
        .unwrap();
    let row_down = r.curve("down").find(|row| row.value == mid).unwrap();
    let row_up = r.curve("up").find(|row| row.value == mid).unwrap();
    let p = Params {
        omega2: mid,
        ..fig1a_params()
    };
    let run = |y: State| {
        RunSpec::paper(p, y)
            .validate()
            .unwrap()
            .diagnose(&DiagnosticsOptions::default(), &mut (), Some(&stop))
            .a2
    };
    assert!(run(row_down.initial) > ROLL);
    assert!(run(row_up.initial) < ROLL);
}

#[test]
fn fig2b_basin_cells_match_independent_runs() {
    let stop = no_stop();
    let spec = fig2b_plane(3000.0, 6, 6);
    let r = spec.validate().unwrap().run(Control::new(&stop));
    eprint!("fig2b 6x6:\n{}", r.summary());
    assert!(r.completeness.is_complete());
    assert_eq!(r.cells.len(), 36);
    let no_roll: Vec<_> = r.attractors.iter().filter(|a| a.no_roll).collect();
    let roll: Vec<_> = r.attractors.iter().filter(|a| !a.no_roll).collect();
    assert_eq!(no_roll.len(), 1, "{}", r.summary());
    assert_eq!(
        roll.len(),
        1,
        "one roll attractor (its two phases merged): {}",
        r.summary()
    );
    assert_eq!(roll[0].period, Some(2));
    assert!(
        (roll[0].a2 - 0.2785).abs() < 0.003,
        "paper: a2 = 0.2785; {}",
        roll[0].a2
    );
    assert!(no_roll[0].a2 < 1e-3);
    // Every cell against one long independent run from the same initial state.
    for c in &r.cells {
        let long = RunSpec {
            t_end: 9000.0,
            initial: spec.initial(c.u, c.v),
            ..spec.base
        };
        let d =
            long.validate()
                .unwrap()
                .diagnose(&DiagnosticsOptions::default(), &mut (), Some(&stop));
        let att = r.attractor(c.attractor);
        assert_eq!(
            att.no_roll,
            d.a2 < ROLL,
            "cell ({}, {}): attractor #{} ({}) but a long run gives a2 = {}",
            c.u,
            c.v,
            att.id,
            att.description,
            d.a2
        );
        assert!(
            (att.a2 - d.a2).abs() < 0.005,
            "cell ({}, {}): {} vs {}",
            c.u,
            c.v,
            att.a2,
            d.a2
        );
    }
}

#[test]
fn recurrence_labels_the_cells_as_the_full_runs_do_in_less_model_time() {
    let spec = fig2b_plane(3000.0, 24, 24);
    let recurrence = BasinSpec {
        recurrence: true,
        ..spec.clone()
    };
    let stop = no_stop();
    let plain = spec.validate().unwrap().run(Control::new(&stop));
    let in_pool = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| recurrence.validate().unwrap().run(Control::new(&stop)))
    };
    let labelled = in_pool(2);
    assert_eq!(labelled, in_pool(1), "the thread count changed the result");
    eprint!("{}{}", plain.summary(), labelled.summary());
    // 24 × 24 cells, pilots every second cell: 144 pilots, 432 others.
    let recognised = labelled.cells.iter().filter(|c| c.recognised).count();
    assert!(recognised > 300, "{recognised} of 432 cells recognised");
    for (a, b) in plain.cells.iter().zip(&labelled.cells) {
        assert_eq!(a.attractor, b.attractor, "cell ({}, {})", a.u, a.v);
        assert!(b.ended_at <= a.ended_at);
        if b.recognised {
            let attractor = labelled.attractor(b.attractor);
            assert_eq!(b.regime, attractor.regime);
            assert!((b.a2 - a.a2).abs() < 0.01, "cell ({}, {})", a.u, a.v);
        }
    }
    for (a, b) in plain.attractors.iter().zip(&labelled.attractors) {
        assert_eq!(
            (a.no_roll, a.regime, a.period, a.cells),
            (b.no_roll, b.regime, b.period, b.cells)
        );
        assert!((a.a2 - b.a2).abs() < 1e-3, "{} vs {}", a.a2, b.a2);
    }
    let time = |r: &BasinResult| r.cells.iter().map(|c| c.ended_at).sum::<f64>();
    assert!(
        time(&labelled) < 0.7 * time(&plain),
        "{} against {}",
        time(&labelled),
        time(&plain)
    );
}

#[test]
fn fig8_low_forcing_has_one_x_and_two_phi_points() {
    let stop = no_stop();
    let p = Params {
        omega2: 0.51,
        omega: 0.96,
        ..Params::default()
    };
    let spec = BifurcationSpec::new(
        RunSpec::paper(p, State::from(IC_A)),
        ParamRange::new(Param::F1, 0.005, 0.007, 3),
    );
    let r = spec.validate().unwrap().run(Control::new(&stop));
    assert_eq!(r.columns.len(), 3);
    let clusters = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let mut c: Vec<f64> = Vec::new();
        for x in v {
            if c.last().is_none_or(|&l| x - l > 0.005) {
                c.push(x);
            }
        }
        c
    };
    for col in &r.columns {
        assert!(
            col.points.len() >= 40,
            "steady window of T = 3000: {}",
            col.points.len()
        );
        let xs = clusters(col.points.iter().map(|p| p.0).collect());
        let phis = clusters(col.points.iter().map(|p| p.1).collect());
        assert_eq!(xs.len(), 1, "f1 = {}: x points {xs:?}", col.value);
        assert_eq!(phis.len(), 2, "f1 = {}: φ points {phis:?}", col.value);
        assert!(
            (phis[0] + phis[1]).abs() < 0.005,
            "φ → −φ every forcing period: {phis:?}"
        );
        assert!(phis[1] > 0.1, "roll is excited: {phis:?}");
    }
    // Every CSV row is a stroboscopic point.
    assert_eq!(
        r.rows().count(),
        r.columns.iter().map(|c| c.points.len()).sum::<usize>()
    );
}

fn small_sweep() -> SweepSpec {
    let base = RunSpec {
        t_end: 600.0,
        ..RunSpec::paper(fig1a_params(), State::from(IC_A))
    };
    SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.45, 0.55, 9))
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let stop = no_stop();
    let in_pool = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let sweep = small_sweep().validate().unwrap().run(Control::new(&stop));
            let mut both = small_sweep();
            both.tracking = Tracking::Both;
            let both = both.validate().unwrap().run(Control::new(&stop));
            let basin = fig2b_plane(600.0, 4, 3)
                .validate()
                .unwrap()
                .run(Control::new(&stop));
            (sweep, both, basin)
        })
    };
    let one = in_pool(1);
    let two = in_pool(2);
    assert_eq!(one.0.rows, two.0.rows);
    assert_eq!(one.1.rows, two.1.rows);
    assert_eq!(one.2.cells, two.2.cells);
    assert_eq!(one.2.attractors, two.2.attractors);
}

/// A small atlas over (ω2, f1) at fig 1a's Ω, T = 600.
fn small_atlas(tracked_rows: bool) -> AtlasResult {
    let base = RunSpec {
        t_end: 600.0,
        ..RunSpec::paper(fig1a_params(), State::from(IC_A))
    };
    let mut spec = AtlasSpec::new(
        base,
        ParamRange::new(Param::Omega2, 0.44, 0.56, 7),
        ParamRange::new(Param::F1, 0.002, 0.02, 4),
    );
    spec.tracked_rows = tracked_rows;
    spec.validate().unwrap().run(Control::default())
}

#[test]
fn an_atlas_column_is_the_sweep_of_its_parameter() {
    let atlas = small_atlas(false);
    assert_eq!(atlas.cells.len(), 7 * 4 * 2);
    assert!(atlas.completeness.is_complete());
    // The column at ω2 = 0.50 (i = 3) against the sweep of f1 there.
    let base = RunSpec {
        t_end: 600.0,
        ..RunSpec::paper(fig1a_params().with(Param::Omega2, 0.50), State::from(IC_A))
    };
    let sweep = SweepSpec::new(base, ParamRange::new(Param::F1, 0.002, 0.02, 4))
        .validate()
        .unwrap()
        .run(Control::default());
    for row in &sweep.rows {
        let cell = atlas
            .cells
            .iter()
            .find(|c| c.i == 3 && c.ic == row.ic && c.y == row.value)
            .unwrap();
        assert_eq!(cell.x, 0.5);
        assert_eq!(
            (cell.a1, cell.a2, cell.regime, cell.period),
            (row.a1, row.a2, row.regime, row.period),
            "f1 = {}, IC {}",
            row.value,
            row.ic
        );
    }
}

#[test]
fn a_tracked_atlas_row_is_the_tracked_sweep() {
    let atlas = small_atlas(true);
    assert_eq!(atlas.cells.len(), 7 * 4 * 2);
    // Row f1 = 0.008 (j = 1) from IC A against `sweep --continuation up` there.
    let base = RunSpec {
        t_end: 600.0,
        ..RunSpec::paper(fig1a_params().with(Param::F1, 0.008), State::from(IC_A))
    };
    let mut spec = SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.44, 0.56, 7));
    spec.tracking = Tracking::Up;
    spec.ics = vec![NamedIc::new("A", IC_A)];
    let sweep = spec.validate().unwrap().run(Control::default());
    assert_eq!(sweep.rows.len(), 7);
    let row: Vec<_> = atlas
        .cells
        .iter()
        .filter(|c| c.j == 1 && c.ic == "A")
        .collect();
    for (cell, point) in row.iter().zip(&sweep.rows) {
        assert_eq!(cell.x, point.value);
        assert_eq!(
            (cell.a1, cell.a2, cell.regime, cell.period),
            (point.a1, point.a2, point.regime, point.period)
        );
    }
    // Tracked and independent rows differ somewhere (the tracking is not a no-op).
    let independent = small_atlas(false);
    assert_ne!(atlas.cells, independent.cells);
}

/// Fig 2b's plane with capsize at 40°, `n × n` cells, T = 300.
fn capsize_plane(n: usize) -> BasinSpec {
    let mut spec = fig2b_plane(300.0, n, n);
    spec.base.capsize_angle = CAPSIZE_ANGLE;
    spec
}

#[test]
fn the_safe_fraction_is_the_basins_share_of_cells_that_do_not_capsize() {
    let spec = IntegritySpec::new(
        capsize_plane(12),
        ParamRange::new(Param::F1, 0.004, 0.02, 3),
    );
    let r = spec.validate().unwrap().run(Control::default());
    assert_eq!(r.points.len(), 3);
    let n = 12;
    for p in &r.points {
        let mut basin = capsize_plane(n);
        basin.base.params = basin.base.params.with(Param::F1, p.value);
        let b = basin.validate().unwrap().run(Control::default());
        let is_safe = |c: &&pitchroll::experiments::basin::BasinCell| {
            !matches!(c.regime, Regime::Capsized | Regime::Diverged)
        };
        let safe: Vec<(f64, f64)> = b
            .cells
            .iter()
            .filter(is_safe)
            .map(|c| (c.i as f64 / (n - 1) as f64, c.j as f64 / (n - 1) as f64))
            .collect();
        assert_eq!(
            p.safe_fraction,
            safe.len() as f64 / b.cells.len() as f64,
            "f1 = {}",
            p.value
        );
        // The raw measures of this basin, computed here from its cells: the safe area (cells
        // × a cell's area, in the plane scaled to the unit square), and the largest safe disc
        // (the safe cell farthest from every capsizing cell and from the window's edge).
        let capsizing: Vec<(f64, f64)> = b
            .cells
            .iter()
            .filter(|c| !is_safe(c))
            .map(|c| (c.i as f64 / (n - 1) as f64, c.j as f64 / (n - 1) as f64))
            .collect();
        let clearance = |&(x, y): &(f64, f64)| {
            let edge = x.min(1.0 - x).min(y).min(1.0 - y);
            capsizing
                .iter()
                .map(|&(a, b)| (x - a).hypot(y - b))
                .fold(edge, f64::min)
        };
        let largest_disc = safe.iter().map(clearance).fold(0.0, f64::max);
        let area = safe.len() as f64 / ((n - 1) * (n - 1)) as f64;
        assert!(
            (p.raw.safe_area - area).abs() < 1e-12,
            "f1 = {}: {:?}, safe area {area}",
            p.value,
            p.raw
        );
        assert!(
            (p.raw.integrity_factor - largest_disc).abs() < 1e-12,
            "f1 = {}: {:?}, largest safe disc {largest_disc}",
            p.value,
            p.raw
        );
    }
    // The normalised measures are each raw one over the first point's.
    let first = r.points[0].raw;
    assert!(first.safe_area > 0.0 && first.integrity_factor > 0.0 && first.lim > 0.0);
    for p in &r.points {
        let normalised = [
            (p.gim, p.raw.safe_area / first.safe_area),
            (p.lim, p.raw.lim / first.lim),
            (
                p.integrity_factor,
                p.raw.integrity_factor / first.integrity_factor,
            ),
        ];
        for (measure, expected) in normalised {
            assert!(
                (measure - expected).abs() < 1e-12,
                "f1 = {}: {measure} against {expected}",
                p.value
            );
        }
    }
    // Forcing erodes the safe basin here.
    assert!(r.points[2].safe_fraction < r.points[0].safe_fraction);
    assert!(r.points[2].gim < 1.0, "{:?}", r.points[2]);
}

#[test]
fn integrity_measures_do_not_depend_on_the_resolution_beyond_a_cell() {
    let at = |n: usize| {
        IntegritySpec::new(
            capsize_plane(n),
            ParamRange::new(Param::F1, 0.008, 0.008, 1),
        )
        .validate()
        .unwrap()
        .run(Control::default())
        .points
        .remove(0)
        .raw
    };
    let (coarse, fine) = (at(15), at(30));
    // A cell of the coarse grid, in scaled coordinates, and its diagonal.
    let cell = 1.0 / 14.0;
    let diagonal = cell * std::f64::consts::SQRT_2;
    assert!(
        (coarse.safe_fraction - fine.safe_fraction).abs() < 0.1,
        "{coarse:?} {fine:?}"
    );
    assert!(
        (coarse.integrity_factor - fine.integrity_factor).abs() <= diagonal,
        "{coarse:?} {fine:?}"
    );
    assert!(
        (coarse.lim - fine.lim).abs() <= diagonal,
        "{coarse:?} {fine:?}"
    );
}

/// Every experiment built on the forcing's period, asked for an irregular sea, is refused by
/// the forcing's name before any work: the validation's first check, so that a spec otherwise
/// valid is refused for the sea alone.
#[test]
fn every_experiment_built_on_sections_refuses_an_irregular_sea_by_name() {
    use pitchroll::experiments::orbits::OrbitContinuationSpec;
    use pitchroll::experiments::theory::{EnvelopeSpec, TheorySpec};
    use pitchroll::experiments::transient::{Ensemble, TransientSpec};
    use pitchroll::experiments::ExperimentError;
    use pitchroll::{Jonswap, SeaSpec};

    let sea = SeaSpec {
        components: 20,
        ..SeaSpec::new(Jonswap::standard(0.02, 1.0).unwrap())
    }
    .validate()
    .unwrap()
    .realisation(2);
    let base = RunSpec::paper(fig1a_params(), State::from(IC_A));
    let range = ParamRange::new(Param::Omega2, 0.45, 0.55, 5);
    let refusal = |result: Result<(), ExperimentError>| result.unwrap_err();
    let with_sea = Some(sea.clone());
    let sweep = SweepSpec {
        sea: with_sea.clone(),
        ..SweepSpec::new(base, range)
    };
    let basin = BasinSpec {
        sea: with_sea.clone(),
        ..fig2b_plane(300.0, 8, 8)
    };
    let cases: Vec<(&str, ExperimentError)> = vec![
        ("sweep", refusal(sweep.validate().map(drop))),
        ("basin", refusal(basin.validate().map(drop))),
        (
            "atlas",
            refusal(
                AtlasSpec {
                    sea: with_sea.clone(),
                    ..AtlasSpec::new(base, range, ParamRange::new(Param::F1, 0.002, 0.004, 3))
                }
                .validate()
                .map(drop),
            ),
        ),
        (
            "integrity",
            refusal(
                IntegritySpec::new(basin.clone(), ParamRange::new(Param::F1, 0.002, 0.004, 3))
                    .validate()
                    .map(drop),
            ),
        ),
        (
            "bifurcation",
            refusal(
                BifurcationSpec {
                    sea: with_sea.clone(),
                    ..BifurcationSpec::new(base, range)
                }
                .validate()
                .map(drop),
            ),
        ),
        (
            "continue",
            refusal(
                OrbitContinuationSpec {
                    sea: with_sea.clone(),
                    ..OrbitContinuationSpec::new(base, Param::Omega2, 0.45, 0.55)
                }
                .validate()
                .map(drop),
            ),
        ),
        (
            "transient",
            refusal(
                TransientSpec {
                    sea: with_sea.clone(),
                    ..TransientSpec::new(
                        base,
                        Ensemble::Box {
                            n: 8,
                            spread: [0.01; 4],
                        },
                    )
                }
                .validate()
                .map(drop),
            ),
        ),
        (
            "theory",
            refusal(
                TheorySpec {
                    sea: with_sea.clone(),
                    ..TheorySpec::new(fig1a_params(), range)
                }
                .validate()
                .map(drop),
            ),
        ),
        (
            "theory --simulate",
            refusal(
                EnvelopeSpec {
                    sea: with_sea.clone(),
                    ..EnvelopeSpec::new(base)
                }
                .validate()
                .map(drop),
            ),
        ),
    ];
    for (experiment, error) in cases {
        let ExperimentError::AperiodicForcing {
            experiment: named, ..
        } = &error
        else {
            panic!("{experiment}: refused for another reason: {error}");
        };
        assert_eq!(*named, experiment);
        let message = error.to_string();
        assert!(
            message.starts_with(&format!("{experiment} needs ")),
            "{message}"
        );
        assert!(
            message.contains(
                "an irregular sea of 20 components (realisation 2 of seed 0) has no period"
            ),
            "{message}"
        );
    }
    // The same specs without the sea are valid: the sea alone was refused.
    assert!(SweepSpec { sea: None, ..sweep }.validate().is_ok());
    assert!(BasinSpec { sea: None, ..basin }.validate().is_ok());
}
