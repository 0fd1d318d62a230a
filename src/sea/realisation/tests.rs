use super::*;
use crate::model::forcing::Harmonic;

fn standard() -> SeaSpec {
    SeaSpec::new(Jonswap::standard(0.02, 1.0).unwrap())
}

fn spec(components: usize, spacing: Spacing, amplitudes: Amplitudes, seed: u64) -> SeaSpec {
    SeaSpec {
        components,
        spacing,
        amplitudes,
        seed,
        ..standard()
    }
}

#[test]
fn one_component_is_the_harmonic_forcing_bit_for_bit() {
    for f1 in [0.004, 0.0, 0.37] {
        for omega in [1.04, 0.51, 2.7] {
            let harmonic = Harmonic { f1, f2: 0.0, omega };
            let sea = Sea::from_components(
                vec![Component {
                    omega,
                    amplitude: f1,
                    phase: 0.0,
                }],
                0.0,
            )
            .unwrap();
            for k in 0..2000 {
                let t = (k as f64 - 100.0) * 0.731 + (k * k) as f64 * 1.3e-3;
                let (a, b) = (sea.forces(t), harmonic.forces(t));
                assert_eq!(a.pitch.to_bits(), b.pitch.to_bits(), "t = {t}");
                assert_eq!(a.roll.to_bits(), b.roll.to_bits(), "t = {t}");
            }
        }
    }
}

/// A run driven by one component of amplitude f1, frequency Ω and phase 0 is the paper's
/// regular run bit for bit, state by state (its sections aside: a sea has none), for the
/// pendulum and a ship, at parameters off the paper's special values.
#[test]
fn a_run_in_a_sea_of_one_component_is_the_regular_run_bit_for_bit() {
    use crate::model::ship::{test_ships, Ship};
    use crate::{RunSpec, State, IC_A};
    fn states<S: crate::ForcedSystem + Clone>(run: &crate::Run<S>) -> Vec<State> {
        let mut states = Vec::new();
        run.simulate(&mut |_: u64, _: f64, y: &State| states.push(*y), None);
        states
    }
    let params = crate::Params {
        f2: 0.0,
        ..crate::model::OFF_PAPER
    };
    let run = RunSpec {
        t_end: 400.0,
        ..RunSpec::paper(params, State::from(IC_A))
    }
    .validate()
    .unwrap();
    let sea = Sea::from_components(
        vec![Component {
            omega: params.omega,
            amplitude: params.f1,
            phase: 0.0,
        }],
        0.0,
    )
    .unwrap();
    let regular = states(&run);
    assert_eq!(regular.len(), 40_001);
    assert_eq!(states(&run.driven_by(sea.clone()).unwrap()), regular);
    let ship = run.with_ship(test_ships()[1]);
    assert_eq!(
        ship.system().params(),
        Ship::new(params, test_ships()[1]).params()
    );
    assert_eq!(
        states(&ship.driven_by(sea).unwrap()),
        states(&ship),
        "the ship's"
    );
}

#[test]
fn the_default_band_is_half_to_four_times_the_peak_and_the_most_components_are_allowed() {
    let spec = SeaSpec::new(Jonswap::standard(0.02, 1.3).unwrap());
    assert_eq!(spec.band(), (0.65, 5.2));
    let most = SeaSpec {
        components: MAX_COMPONENTS,
        ..spec
    };
    assert_eq!(
        most.validate().unwrap().bin_edges().len(),
        MAX_COMPONENTS + 1
    );
}

#[test]
fn a_sea_is_an_aperiodic_forcing_with_roll_a_share_of_pitch() {
    let state = SeaSpec {
        roll_ratio: 0.25,
        seed: 7,
        ..standard()
    }
    .validate()
    .unwrap();
    let sea = state.realisation(3);
    assert_eq!(sea.period(), None);
    let fastest = sea.components().iter().map(|c| c.omega).fold(0.0, f64::max);
    assert_eq!(sea.fastest_frequency(), fastest);
    let edges = state.bin_edges();
    let top_bin = (edges[edges.len() - 2], edges[edges.len() - 1]);
    assert!(
        top_bin.0 <= fastest && fastest <= top_bin.1,
        "{fastest} in {top_bin:?}"
    );
    assert_eq!(
        sea.describe(),
        "an irregular sea of 200 components (realisation 3 of seed 7)"
    );
    for t in [0.0, 1.5, 77.0] {
        let forces = sea.forces(t);
        let sum: f64 = sea
            .components()
            .iter()
            .map(|c| c.amplitude * (c.omega * t + c.phase).cos())
            .sum();
        assert!((forces.pitch - sum).abs() < 1e-15, "{t}");
        assert_eq!(forces.roll, 0.25 * forces.pitch);
    }
    assert_ne!(sea.forces(1.5).pitch, sea.forces(0.0).pitch);
    let one = Sea::from_components(sea.components()[..1].to_vec(), 0.0)
        .unwrap()
        .with_label("a test");
    assert_eq!(one.describe(), "an irregular sea of 1 component (a test)");
}

#[test]
fn a_realisation_is_its_seed_and_stream_alone() {
    let state = spec(40, Spacing::Jitter, Amplitudes::Rayleigh, 11)
        .validate()
        .unwrap();
    assert_eq!(state.realisation(2), state.realisation(2));
    let alone = state.realisation(5);
    let after: Vec<Sea> = (0..=5).map(|r| state.realisation(r)).collect();
    assert_eq!(after[5], alone);
    for (r, earlier) in after[..5].iter().enumerate() {
        assert_ne!(earlier.components(), alone.components(), "{r}");
    }
    let other_seed = spec(40, Spacing::Jitter, Amplitudes::Rayleigh, 12)
        .validate()
        .unwrap();
    assert_ne!(other_seed.realisation(5).components(), alone.components());
}

#[test]
fn the_draws_come_in_their_documented_order() {
    let (n, seed, r) = (30, 4, 9);
    let state = spec(n, Spacing::Jitter, Amplitudes::Rayleigh, seed)
        .validate()
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(r);
    let uniforms: Vec<f64> = (0..3 * n).map(|_| rng.random::<f64>()).collect();
    let edges = state.bin_edges();
    for (i, c) in state.realisation(r).components().iter().enumerate() {
        let width = edges[i + 1] - edges[i];
        let omega = edges[i] + uniforms[i] * width;
        assert_eq!(c.omega, omega, "{i}");
        assert_eq!(c.phase, TAU * uniforms[n + i], "{i}");
        let factor = -2.0 * (1.0 - uniforms[2 * n + i]).ln();
        let amplitude = (state.spectrum().density(omega) * width * factor).sqrt();
        assert_eq!(c.amplitude, amplitude, "{i}");
    }
    // Without jitter, the phases come first; without Rayleigh factors, nothing after them.
    let equal = spec(n, Spacing::Equal, Amplitudes::Deterministic, seed)
        .validate()
        .unwrap();
    for (i, c) in equal.realisation(r).components().iter().enumerate() {
        assert_eq!(c.phase, TAU * uniforms[i], "{i}");
        assert_eq!(c.omega, edges[i] + 0.5 * (edges[i + 1] - edges[i]));
        let width = edges[i + 1] - edges[i];
        assert_eq!(
            c.amplitude,
            (state.spectrum().density(c.omega) * width * 2.0).sqrt()
        );
    }
}

#[test]
fn every_frequency_lies_in_its_bin_and_every_phase_in_a_turn() {
    for spacing in [Spacing::EqualEnergyJitter, Spacing::Jitter, Spacing::Equal] {
        let state = spec(200, spacing, Amplitudes::Deterministic, 3)
            .validate()
            .unwrap();
        let edges = state.bin_edges();
        assert_eq!(edges.len(), 201);
        assert_eq!((edges[0], edges[200]), state.band());
        for r in 0..5 {
            for (i, c) in state.realisation(r).components().iter().enumerate() {
                assert!(edges[i] < edges[i + 1], "{spacing:?} bin {i}");
                assert!(
                    edges[i] <= c.omega && c.omega <= edges[i + 1],
                    "{spacing:?} {i}"
                );
                assert!((0.0..TAU).contains(&c.phase), "{spacing:?} {i}");
                assert!(c.amplitude > 0.0);
            }
        }
    }
}

#[test]
fn equal_energy_bins_hold_equal_variances() {
    let state = standard().validate().unwrap();
    let spectrum = state.spectrum();
    let (lo, hi) = state.band();
    let share = spectrum.band_variance(lo, hi) / 200.0;
    for (i, bin) in state.bin_edges().windows(2).enumerate() {
        let variance = spectrum.band_variance(bin[0], bin[1]);
        assert!(
            ((variance - share) / share).abs() < 1e-12,
            "bin {i}: {variance} vs {share}"
        );
    }
    // Narrow at the peak, wide in the tail.
    let widths: Vec<f64> = state.bin_edges().windows(2).map(|e| e[1] - e[0]).collect();
    let narrowest = widths.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(widths[199] > 100.0 * narrowest, "{widths:?}");
    assert!((state.band_share() - 0.99680585).abs() < 5e-9);
}

/// The mean over `realisations` of each realisation's variance `Σ aᵢ²/2`, and the standard
/// error of that mean (the realisations' standard deviation over √realisations).
fn mean_variance(state: &SeaState, realisations: u64) -> (f64, f64) {
    let variances: Vec<f64> = (0..realisations)
        .map(|r| state.realisation(r).variance())
        .collect();
    let n = realisations as f64;
    let mean = variances.iter().sum::<f64>() / n;
    let spread = variances.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (spread / n).sqrt())
}

#[test]
fn the_realisations_variance_is_the_bands_on_average() {
    // Each frequency uniform in its bin makes E[S(Ωᵢ)ΔΩᵢ] the bin's variance: unbiased.
    for (spacing, amplitudes, most_error) in [
        (Spacing::EqualEnergyJitter, Amplitudes::Deterministic, 3e-3),
        (Spacing::Jitter, Amplitudes::Deterministic, 5e-3),
        (Spacing::EqualEnergyJitter, Amplitudes::Rayleigh, 1e-2),
    ] {
        let state = spec(50, spacing, amplitudes, 21).validate().unwrap();
        let (lo, hi) = state.band();
        let m0 = state.spectrum().band_variance(lo, hi);
        let (mean, error) = mean_variance(&state, 400);
        // The standard error is small against m0 (the check has teeth; measured: 0.15 %, 0.24 %
        // and 0.69 % of m0 for these three, the means within 1.5, 0.4 and 1.9 of it) ...
        assert!(
            error < most_error * m0,
            "{spacing:?} {amplitudes:?}: {error}"
        );
        // ... and the mean within four of it.
        assert!(
            (mean - m0).abs() < 4.0 * error,
            "{spacing:?} {amplitudes:?}: {mean} vs {m0} ± {error}"
        );
    }
}

#[test]
fn the_autocorrelation_weighs_each_component_by_its_variance() {
    let sea = Sea::from_components(
        vec![
            Component {
                omega: 1.0,
                amplitude: 1.0,
                phase: 0.3,
            },
            Component {
                omega: 2.0,
                amplitude: 2.0,
                phase: 1.1,
            },
        ],
        0.0,
    )
    .unwrap();
    for tau in [0.0_f64, 0.7, 2.9] {
        let exact = (tau.cos() + 4.0 * (2.0 * tau).cos()) / 5.0;
        assert!((sea.autocorrelation(tau) - exact).abs() < 1e-15, "at {tau}");
    }
}

#[test]
fn bins_at_their_centres_repeat_and_jittered_bins_do_not() {
    // Centres 0.5, 0.6, …, 4.0: whole multiples of ΔΩ = 0.1, the record repeats exactly.
    let whole = SeaSpec {
        band: Some((0.45, 4.05)),
        ..spec(36, Spacing::Equal, Amplitudes::Deterministic, 0)
    }
    .validate()
    .unwrap();
    let period = whole.repetition_period().unwrap();
    assert!((period - 20.0 * std::f64::consts::PI).abs() < 1e-12);
    let sea = whole.realisation(0);
    assert!((sea.autocorrelation(period) - 1.0).abs() < 1e-9);
    assert!(sea.autocorrelation(0.5 * period) < 0.5);
    for t in [0.0, 3.7, 41.0] {
        assert!((sea.pitch(t + period) - sea.pitch(t)).abs() < 1e-9 * sea.variance().sqrt());
    }

    // Over the default band the envelope repeats, the carrier shifted by one phase:
    // ρ(2π/ΔΩ) = cos(2π(lo/ΔΩ + ½)).
    let equal = spec(200, Spacing::Equal, Amplitudes::Deterministic, 0)
        .validate()
        .unwrap();
    let period = equal.repetition_period().unwrap();
    let sea = equal.realisation(0);
    let (lo, hi) = equal.band();
    let shift = TAU * (lo / ((hi - lo) / 200.0) + 0.5);
    assert!((sea.autocorrelation(period) - shift.cos()).abs() < 1e-9);
    let envelope = sea
        .components()
        .iter()
        .map(|c| c.amplitude.powi(2) * (c.omega * period - shift).cos())
        .sum::<f64>()
        / (2.0 * sea.variance());
    assert!((envelope - 1.0).abs() < 1e-9);

    // Jittered bins: no return at 2π/ΔΩ, for every seed tried (the largest |ρ| of seeds 0 to
    // 9 is 0.04).
    for seed in 0..10 {
        let state = spec(
            200,
            Spacing::EqualEnergyJitter,
            Amplitudes::Deterministic,
            seed,
        )
        .validate()
        .unwrap();
        assert_eq!(state.repetition_period(), None);
        let rho = state.realisation(0).autocorrelation(period);
        assert!(rho.abs() < 0.1, "seed {seed}: {rho}");
    }
}

#[test]
fn bad_settings_are_refused_by_name() {
    let good = standard();
    let cases = [
        (
            SeaSpec {
                components: 0,
                ..good.clone()
            },
            "sea components = 0:",
        ),
        (
            SeaSpec {
                components: MAX_COMPONENTS + 1,
                ..good.clone()
            },
            "sea components = 100001:",
        ),
        (
            SeaSpec {
                band: Some((0.0, 4.0)),
                ..good.clone()
            },
            "sea band = 0:4:",
        ),
        (
            SeaSpec {
                band: Some((f64::NAN, 4.0)),
                ..good.clone()
            },
            "sea band = NaN:4:",
        ),
        (
            SeaSpec {
                band: Some((0.5, f64::INFINITY)),
                ..good.clone()
            },
            "sea band = 0.5:inf:",
        ),
        (
            SeaSpec {
                // Empty, though it holds the peak (1).
                band: Some((1.0, 1.0)),
                ..good.clone()
            },
            "sea band = 1:1:",
        ),
        (
            SeaSpec {
                band: Some((1.5, 4.0)),
                ..good.clone()
            },
            "sea band = 1.5:4: the band lo:hi must",
        ),
        (
            SeaSpec {
                band: Some((0.2, 0.9)),
                ..good.clone()
            },
            "sea band = 0.2:0.9:",
        ),
        (
            SeaSpec {
                roll_ratio: -0.1,
                ..good.clone()
            },
            "sea roll_ratio = -0.1:",
        ),
        (
            SeaSpec {
                roll_ratio: f64::NAN,
                ..good.clone()
            },
            "sea roll_ratio = NaN:",
        ),
        (
            SeaSpec {
                spectrum: Jonswap {
                    peak: 0.0,
                    ..good.spectrum
                },
                ..good.clone()
            },
            "sea peak = 0:",
        ),
    ];
    for (spec, message) in cases {
        let err = spec.validate().unwrap_err().to_string();
        assert!(err.starts_with(message), "{err}");
    }
    assert!(SeaSpec {
        components: 1,
        ..good.clone()
    }
    .validate()
    .is_ok());
    assert!(SeaSpec {
        band: Some((1.0, 1.5)),
        ..good.clone()
    }
    .validate()
    .is_ok());
}

#[test]
fn given_components_are_checked() {
    let c = Component {
        omega: 1.0,
        amplitude: 0.1,
        phase: 0.3,
    };
    let cases = [
        (vec![], 0.0, "a sea needs at least one component"),
        (
            vec![c, Component { omega: 0.0, ..c }],
            0.0,
            "sea component 1: omega = 0:",
        ),
        (
            vec![Component {
                omega: f64::INFINITY,
                ..c
            }],
            0.0,
            "sea component 0: omega = inf:",
        ),
        (
            vec![Component {
                amplitude: -1.0,
                ..c
            }],
            0.0,
            "sea component 0: amplitude = -1:",
        ),
        (
            vec![Component {
                phase: f64::NAN,
                ..c
            }],
            0.0,
            "sea component 0: phase = NaN:",
        ),
        (vec![c], -1.0, "sea roll_ratio = -1:"),
    ];
    for (components, kappa, message) in cases {
        let err = Sea::from_components(components, kappa)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with(message), "{err}");
    }
    let sea = Sea::from_components(
        vec![
            c,
            Component {
                amplitude: 0.0,
                ..c
            },
        ],
        0.5,
    )
    .unwrap();
    assert_eq!(sea.label(), "given components");
    assert_eq!(sea.roll_ratio(), 0.5);
    assert_eq!(sea.components().len(), 2);
}

#[test]
fn a_spec_survives_json() {
    let spec = SeaSpec {
        band: Some((0.3, 5.0)),
        roll_ratio: 0.1,
        ..spec(17, Spacing::Jitter, Amplitudes::Rayleigh, 99)
    };
    let json = serde_json::to_string(&spec).unwrap();
    assert!(
        json.contains("\"spacing\":\"jitter\"") && json.contains("\"rayleigh\""),
        "{json}"
    );
    assert_eq!(serde_json::from_str::<SeaSpec>(&json).unwrap(), spec);
    let default = serde_json::to_string(&standard()).unwrap();
    assert!(default.contains("\"equal-energy-jitter\""), "{default}");
}

#[test]
fn a_sea_survives_json_and_is_checked_when_read() {
    let sea = standard().validate().unwrap().realisation(4);
    let json = serde_json::to_string(&sea).unwrap();
    assert!(
        json.contains("\"label\":\"realisation 4 of seed 0\""),
        "{json}"
    );
    assert_eq!(serde_json::from_str::<Sea>(&json).unwrap(), sea);
    // A sea read from data is checked as given components are.
    let bad = r#"{"components":[{"omega":-1.0,"amplitude":0.1,"phase":0.0}],"roll_ratio":0.0,"label":"x"}"#;
    let err = serde_json::from_str::<Sea>(bad).unwrap_err().to_string();
    assert!(err.starts_with("sea component 0: omega = -1:"), "{err}");
}

#[test]
fn a_run_longer_than_a_record_that_repeats_is_refused_unless_allowed() {
    let equal = SeaSpec {
        band: Some((0.45, 4.05)),
        ..spec(36, Spacing::Equal, Amplitudes::Deterministic, 0)
    }
    .validate()
    .unwrap();
    let period = 20.0 * std::f64::consts::PI;
    assert_eq!(equal.check_duration(period, false), Ok(()));
    let err = equal.check_duration(period + 0.01, false).unwrap_err();
    assert_eq!(
        err,
        SeaError::Repeats {
            components: 36,
            period: equal.repetition_period().unwrap(),
            t_end: period + 0.01
        }
    );
    assert!(err
        .to_string()
        .starts_with("a sea of 36 components at the centres of equal bins repeats itself after 2π/ΔΩ = 62.83185307179"));
    assert_eq!(equal.check_duration(1e6, true), Ok(()));
    // Jittered bins never repeat: any length is allowed.
    let jittered = spec(36, Spacing::Jitter, Amplitudes::Deterministic, 0)
        .validate()
        .unwrap();
    assert_eq!(jittered.check_duration(1e6, false), Ok(()));
}
