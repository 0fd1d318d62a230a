//! First-order theory against the numbers: the slow flow's boundaries of the roll-free
//! response against the continuation's exact flips of the no-roll orbit.

use pitchroll::continuation::{continue_orbit, BifurcationKind, Settings};
use pitchroll::experiments::orbits::OrbitContinuationSpec;
use pitchroll::theory::{roll_free_boundaries, SlowFlow};
use pitchroll::{Control, Param, Params, PitchRoll, RunSpec, State};

/// The flips of the no-roll (period-1) orbit that `pitchroll continue` finds over `from..to`
/// (and half the range beyond each end), ascending. Near the pitch resonance at larger forcing
/// (figs 6c, 6d) the no-roll orbit's pitch swing reaches the spring's length and Newton stops
/// there; the experiment then continues the no-roll orbit from the range's other end too.
fn flips(base: &Params, param: Param, from: f64, to: f64) -> Vec<f64> {
    let result = OrbitContinuationSpec::new(RunSpec::paper(*base, State::zeros()), param, from, to)
        .validate()
        .expect("a valid continuation")
        .run(Control::default());
    let diagram = result.diagram.expect("the no-roll orbit");
    let mut values: Vec<f64> = diagram
        .bifurcations
        .iter()
        .filter(|b| b.kind == BifurcationKind::Flip && b.period == 1)
        .map(|b| b.value)
        .collect();
    values.sort_by(f64::total_cmp);
    values
}

/// The largest distance between the theory's boundaries and the flips, relative to the
/// width of the unstable range (the flips').
fn relative_error(theory: &[f64], flips: &[f64]) -> f64 {
    assert_eq!(theory.len(), 2, "{theory:?}");
    assert_eq!(flips.len(), 2, "{flips:?}");
    let width = flips[1] - flips[0];
    theory
        .iter()
        .zip(flips)
        .map(|(a, b)| (a - b).abs() / width)
        .fold(0.0, f64::max)
}

/// Fig 1a's ω2 boundaries, and fig 6's Ω boundaries: as f1 halves, the pitch amplitude at the
/// flips halves and the theory's error, relative to the unstable range's width, falls (measured:
/// 4.4 %, 2.0 %, 1.0 %, 0.6 % in ω2; 1.3 %, 0.9 %, 0.7 %, 0.5 % in Ω, whose range narrows
/// faster).
#[test]
fn the_roll_free_boundaries_converge_to_the_flips_as_the_forcing_falls() {
    for (param, from, to, forcings, fall) in [
        (
            Param::Omega2,
            0.45,
            0.58,
            [0.008, 0.004, 0.002, 0.001],
            0.65,
        ),
        (Param::Omega, 0.9, 1.1, [0.004, 0.002, 0.001, 0.0005], 0.8),
    ] {
        let errors: Vec<f64> = forcings
            .iter()
            .map(|&f1| {
                let base = Params {
                    f1,
                    ..Params::default()
                };
                let theory = roll_free_boundaries(&base, param);
                let numbers = flips(&base, param, from, to);
                relative_error(&theory, &numbers)
            })
            .collect();
        for pair in errors.windows(2) {
            assert!(pair[1] < fall * pair[0], "{param}: {errors:?}");
        }
        assert!(errors[errors.len() - 1] < 0.01, "{param}: {errors:?}");
    }
}

/// Along the stable coupled (period-2) branch continued in f1 at fig 3's parameters: the
/// theory's pitch amplitude is the same at every f1 (the saturation); the model's harmonic
/// pitch amplitude approaches it as f1 falls, its excess growing as the square of the roll
/// amplitude — the cubic terms (the pendulum's softening among them) the first-order theory
/// leaves out — while the roll harmonic and the pitch's mean match the theory to a few per
/// cent.
#[test]
fn the_pitch_saturates_on_the_coupled_branch() {
    let base = Params::default();
    let star = SlowFlow::new(&base).unwrap().saturated_pitch();
    let settings = Settings::new(Param::F1, 0.0002, 0.02);
    let diagram = continue_orbit(
        &PitchRoll::new(base.with(Param::F1, 0.0002)).unwrap(),
        &State::zeros(),
        0.0002,
        1,
        settings,
        None,
    )
    .expect("the no-roll orbit");
    let mut points: Vec<_> = diagram
        .branches
        .iter()
        .filter(|b| b.period == 2)
        .flat_map(|b| b.points.iter())
        .filter(|p| p.orbit.stable() && (0.001..=0.03).contains(&p.value))
        .collect();
    points.sort_by(|a, b| a.value.total_cmp(&b.value));
    assert!(points.len() > 20, "{} stable period-2 points", points.len());
    let mut last_excess = 0.0;
    for p in &points {
        let flow = SlowFlow::new(&base.with(Param::F1, p.value)).unwrap();
        let upper = flow.coupled()[0];
        assert!(
            (upper.a1 - star).abs() < 1e-15,
            "the theory's pitch depends on f1"
        );
        let h = p.orbit.harmonics;
        let excess = (h.pitch - star) / star;
        assert!(
            excess > last_excess,
            "f1 = {}: {excess} after {last_excess}",
            p.value
        );
        last_excess = excess;
        let per_a2_squared = excess / (h.roll * h.roll);
        assert!(
            (4.0..7.0).contains(&per_a2_squared),
            "f1 = {}: {per_a2_squared}",
            p.value
        );
        assert!(
            (h.roll - upper.a2).abs() < 0.03 * upper.a2,
            "f1 = {}: {} vs {}",
            p.value,
            h.roll,
            upper.a2
        );
        let mean = flow.pitch_mean(upper.a2);
        assert!(
            (h.pitch_mean - mean).abs() < 0.05 * mean,
            "f1 = {}: {} vs {mean}",
            p.value,
            h.pitch_mean
        );
    }
    // Closest at the smallest forcing on the branch: within 12 %.
    let first = points[0].orbit.harmonics.pitch;
    assert!((first - star).abs() < 0.12 * star, "{first} vs {star}");
}

/// Fig 3's run, twice as long, settles on the period-2 orbit (by T = 3000 it has not
/// converged enough for the engine's early stop): its harmonic amplitudes over the steady window
/// (the plain path), over the converged cycle (the ensemble engine's early stop) and the
/// orbit's own (Newton) agree, and its max-based a1 exceeds the pitch harmonic by about the
/// mean offset.
#[test]
fn a_run_the_ensemble_and_the_orbit_give_the_same_harmonics() {
    use pitchroll::{diagnose_all, Control, DiagnosticsOptions, RunSpec, IC_A};
    let mut spec = RunSpec::paper(Params::default(), State::from(IC_A));
    spec.t_end = 6000.0;
    let run = spec.validate().unwrap();
    let plain = run.diagnose(&DiagnosticsOptions::default(), &mut (), None);
    let window = plain.harmonics.expect("a whole window");
    assert_eq!(window.periods % 2, 0);
    let engine = diagnose_all(
        std::slice::from_ref(&run),
        &DiagnosticsOptions::default(),
        &Control::default(),
    );
    let engine = engine[0].as_ref().unwrap();
    assert!(engine.early_stop.is_some());
    let cycle = engine.harmonics.expect("a converged cycle");
    let last = plain.sections.last().unwrap().state;
    let settings = Settings::new(Param::Omega2, 0.51, 0.52);
    let diagram = continue_orbit(
        &PitchRoll::new(Params::default()).unwrap(),
        &last,
        0.51,
        2,
        settings,
        None,
    )
    .unwrap();
    let orbit = diagram.branches[0]
        .points
        .iter()
        .find(|p| p.value == 0.51)
        .unwrap();
    assert_eq!(orbit.orbit.period, 2);
    let newton = orbit.orbit.harmonics;
    for (name, a, b, c) in [
        ("pitch", window.pitch, cycle.pitch, newton.pitch),
        ("roll", window.roll, cycle.roll, newton.roll),
        (
            "mean",
            window.pitch_mean,
            cycle.pitch_mean,
            newton.pitch_mean,
        ),
    ] {
        assert!(
            (a - c).abs() < 2e-5 && (b - c).abs() < 2e-5,
            "{name}: window {a}, cycle {b}, orbit {c}"
        );
    }
    let offset = plain.a1 - window.pitch;
    assert!(
        offset > 0.5 * window.pitch_mean && offset < 2.0 * window.pitch_mean,
        "a1 {} harmonic {} mean {}",
        plain.a1,
        window.pitch,
        window.pitch_mean
    );
}

/// The flip boundaries of figs 1a–d (ω2 at Ω = 1.04) and 6a–d (Ω at ω2 = 0.51): the theory's
/// against the continuation's (over the panel's range with half of it beyond each end),
/// printed (`cargo test --release --test theory -- --nocapture`) for REPRODUCTION.md. In
/// figs 1a–c and 6a–c, the same boundaries, each within 2 % of the panel's range (pitch
/// amplitudes at the flips up to 0.10). At f1 = 0.02 they are printed, not asserted: the
/// theory's error grows as the square of the pitch amplitude at the flips, 0.245 in fig 1d
/// (12.9 % measured), 0.14 and 0.10 in fig 6d (2.2 %).
#[test]
fn the_paper_panels_flips_against_the_theory() {
    let panels = [
        ("1a", Param::Omega2, 0.004, 0.40_f64, 0.60_f64),
        ("1b", Param::Omega2, 0.006, 0.40, 0.60),
        ("1c", Param::Omega2, 0.008, 0.40, 0.60),
        ("1d", Param::Omega2, 0.02, 0.40, 0.60),
        ("6a", Param::Omega, 0.001, 0.90, 1.10),
        ("6b", Param::Omega, 0.003, 0.90, 1.10),
        ("6c", Param::Omega, 0.006, 0.90, 1.10),
        ("6d", Param::Omega, 0.02, 0.90, 1.10),
    ];
    println!("| fig | f1 | theory | continue | largest error / panel range |");
    println!("| --- | --- | --- | --- | --- |");
    for (fig, param, f1, from, to) in panels {
        let base = Params {
            f1,
            ..Params::default()
        };
        let extra = 0.5 * (to - from);
        let (lo, hi) = (from - extra, to + extra);
        let theory: Vec<f64> = roll_free_boundaries(&base, param)
            .into_iter()
            .filter(|v| (lo..=hi).contains(v))
            .collect();
        let numbers: Vec<f64> = flips(&base, param, from, to)
            .into_iter()
            .filter(|v| (lo..=hi).contains(v))
            .collect();
        let show = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let error = (theory.len() == numbers.len()).then(|| {
            theory
                .iter()
                .zip(&numbers)
                .map(|(a, b)| (a - b).abs() / (to - from))
                .fold(0.0, f64::max)
        });
        let shown = error.map_or("—".to_owned(), |e| format!("{:.2} %", 100.0 * e));
        println!(
            "| {fig} | {f1} | {} | {} | {shown} |",
            show(&theory),
            show(&numbers)
        );
        if ["1a", "1b", "1c", "6a", "6b", "6c"].contains(&fig) {
            let error =
                error.unwrap_or_else(|| panic!("fig {fig}: {theory:?} against {numbers:?}"));
            assert!(error < 0.02, "fig {fig}: {error}");
        }
    }
}

/// Fig 3's and fig 4's runs settle on period-2 orbits: the Floquet exponent each reports is
/// the continuation's at the same parameters (within 1 %, both by Newton); the paper's T = 3000
/// Lyapunov estimate differs from it by less than twice its reported uncertainty, and over
/// T = 30 000 it has converged onto it (0.3 % measured, 1 % asserted) with a small uncertainty.
#[test]
fn a_settled_runs_floquet_exponent_is_the_continuations_and_the_lyapunov_estimate_says_how_far_it_is(
) {
    use pitchroll::continuation::settled_orbit;
    use pitchroll::{DiagnosticsOptions, RunSpec, IC_A};
    let opts = DiagnosticsOptions {
        lyapunov: true,
        ..DiagnosticsOptions::default()
    };
    for omega2 in [0.51, 0.54] {
        let f1 = if omega2 == 0.51 { 0.004 } else { 0.008 };
        let params = Params {
            omega2,
            f1,
            ..Params::default()
        };
        let spec = RunSpec::paper(params, State::from(IC_A));
        let d = spec.validate().unwrap().diagnose(&opts, &mut (), None);
        let orbit =
            settled_orbit(&PitchRoll::new(params).unwrap(), spec.dt, &d).expect("a periodic run");
        assert_eq!(orbit.period, 2);
        let floquet = orbit.floquet_exponent(params.omega);
        let settings = Settings::new(Param::Omega2, omega2, omega2 + 0.01);
        let diagram = continue_orbit(
            &PitchRoll::new(params).unwrap(),
            &orbit.point,
            omega2,
            2,
            settings,
            None,
        )
        .unwrap();
        let continued = diagram.branches[0]
            .points
            .iter()
            .find(|p| p.value == omega2)
            .unwrap();
        let theirs = continued.orbit.floquet_exponent(params.omega);
        assert!(
            (floquet - theirs).abs() < 0.01 * theirs.abs(),
            "{floquet} vs {theirs}"
        );
        let lambda = d.lyapunov.unwrap();
        let trust = d.lyapunov_convergence.unwrap();
        assert_eq!((trust.from, trust.to), (2700.0, 3000.0));
        assert!(
            (lambda - floquet).abs() < 2.0 * trust.uncertainty(),
            "{lambda} ± {} vs {floquet}",
            trust.uncertainty()
        );
        let long = RunSpec {
            t_end: 30_000.0,
            ..spec
        }
        .validate()
        .unwrap()
        .diagnose(&opts, &mut (), None);
        let (lambda, trust) = (long.lyapunov.unwrap(), long.lyapunov_convergence.unwrap());
        assert!(
            (lambda - floquet).abs() < 0.01 * floquet.abs(),
            "{lambda} vs {floquet}"
        );
        assert!(trust.uncertainty() < 0.05 * floquet.abs(), "{trust:?}");
    }
}

/// Fig 1a's stable roll branch (period 2, continued in ω2 at f1 = 0.004): the theory's
/// harmonic amplitudes against the orbits', printed for REPRODUCTION.md. The roll within 6 %
/// from ω2 = 0.44 to the flip; its error is largest at the smallest ω2, where a2 is largest
/// (it rises again next to the flip, which the theory puts 0.0007 early).
#[test]
fn fig_1a_along_the_roll_branch() {
    let base = Params::default();
    let settings = Settings::new(Param::Omega2, 0.40, 0.60);
    let diagram = continue_orbit(
        &PitchRoll::new(base.with(Param::Omega2, 0.40)).unwrap(),
        &State::zeros(),
        0.40,
        1,
        settings,
        None,
    )
    .unwrap();
    println!("| ω2 | a2 theory | a2 orbit | error | a1 theory | a1 orbit (harmonic) | error | a1 orbit (max) |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut errors = Vec::new();
    for omega2 in [0.44, 0.46, 0.48, 0.50, 0.52, 0.53] {
        let orbit = diagram
            .branches
            .iter()
            .filter(|b| b.period == 2)
            .flat_map(|b| b.points.iter())
            .filter(|p| p.orbit.stable())
            .min_by(|a, b| {
                (a.value - omega2)
                    .abs()
                    .total_cmp(&(b.value - omega2).abs())
            })
            .unwrap();
        let flow = SlowFlow::new(&base.with(Param::Omega2, orbit.value)).unwrap();
        let upper = flow.coupled()[0];
        let h = orbit.orbit.harmonics;
        let e2 = (upper.a2 - h.roll) / h.roll;
        let e1 = (upper.a1 - h.pitch) / h.pitch;
        println!(
            "| {:.4} | {:.4} | {:.4} | {:+.1} % | {:.4} | {:.4} | {:+.1} % | {:.4} |",
            orbit.value,
            upper.a2,
            h.roll,
            100.0 * e2,
            upper.a1,
            h.pitch,
            100.0 * e1,
            orbit.orbit.a1
        );
        errors.push((h.roll, e2.abs()));
    }
    assert!(errors.iter().all(|&(_, e)| e < 0.06), "{errors:?}");
    let largest_roll = errors.iter().max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    let smallest_roll = errors.iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    assert!(largest_roll.1 > smallest_roll.1, "{errors:?}");
}
