use super::statistics::{clopper_pearson, wilson};
use super::*;
use crate::analysis::Density;
use crate::model::{Params, State};
use crate::sea::{Jonswap, SeaSpec};
use crate::work::Completeness;

/// A short study at fig 3's resonance: T = 400, 60 components.
fn study(realisations: u64, fs: f64) -> SeawaySpec {
    let base = RunSpec {
        t_end: 400.0,
        capsize_angle: 30f64.to_radians(),
        ..RunSpec::paper(Params::default(), State::new(0.0, 0.0, 0.01, 0.0))
    };
    let sea = SeaSpec {
        components: 60,
        seed: 11,
        ..SeaSpec::new(Jonswap::standard(fs, 1.02).unwrap())
    };
    SeawaySpec {
        exposures: vec![100.0, 200.0, 400.0],
        spin_up: 50.0,
        ..SeawaySpec::new(base, sea, realisations)
    }
}

/// k, n, the confidence, and SciPy's Wilson and exact intervals.
type Reference = (u64, u64, f64, [f64; 2], [f64; 2]);

#[test]
fn the_intervals_are_scipys() {
    // scipy 1.17.1: binomtest(k, n).proportion_ci(c, "wilson") and (c, "exact"). They agree to
    // 1e-10 relative (to 5e-12 in these cases: statrs's inverse beta against boost's).
    let scipy: [Reference; 7] = [
        (
            5,
            64,
            0.95,
            [0.03383117690855046, 0.17019537354162906],
            [0.02585384016785052, 0.17297832900422086],
        ),
        (
            10,
            64,
            0.95,
            [0.08714842338206585, 0.2642806177254878],
            [0.07755733180012322, 0.2686342442662729],
        ),
        (
            18,
            64,
            0.95,
            [0.18593372333727837, 0.40133930282207403],
            [0.17596632311607094, 0.407600296322024],
        ),
        (
            0,
            1000,
            0.95,
            [0.0, 0.0038267584855551234],
            [0.0, 0.003682083896639526],
        ),
        (
            1,
            10,
            0.9,
            [0.02263490873086718, 0.34771866733585843],
            [0.005116196892304593, 0.394163302436974],
        ),
        (
            999,
            1000,
            0.99,
            [0.9915394337800183, 0.9998825836463816],
            [0.9925937130616469, 0.9999949874707392],
        ),
        (
            37,
            250,
            0.95,
            [0.10931982398325645, 0.1973340188615365],
            [0.10639523150790915, 0.19818203635915346],
        ),
    ];
    for (k, n, c, [wl, wh], [el, eh]) in scipy {
        let w = wilson(k, n, c).unwrap();
        let e = clopper_pearson(k, n, c).unwrap();
        for (ours, theirs) in [(w.lo, wl), (w.hi, wh), (e.lo, el), (e.hi, eh)] {
            assert!(
                (ours - theirs).abs() <= 1e-10 * theirs.abs().max(1e-3),
                "{k}/{n} at {c}: {ours} against scipy's {theirs}"
            );
        }
    }
}

#[test]
fn a_realisations_failure_is_its_first_roll_beyond_the_threshold() {
    let seaway = study(6, 0.03).validate().unwrap();
    let ctl = Control::default();
    let threshold = seaway.spec().base.capsize_angle;
    let mut failures = 0;
    for r in 0..6 {
        let done = seaway.realisation(r, &ctl).unwrap();
        // The same sea, run independently with no capsize: its first |φ| beyond the threshold
        // and its largest |φ| up to then.
        let free = RunSpec {
            capsize_angle: std::f64::consts::PI,
            ..seaway.spec().base
        }
        .validate()
        .unwrap()
        .driven_by(seaway.sea_state().realisation(r))
        .unwrap();
        let (mut first, mut largest, mut pitch) = (None, 0.0_f64, 0.0_f64);
        // φ at every step to the failure, for the upcrossings counted below.
        let mut roll: Vec<(f64, f64)> = Vec::new();
        free.simulate(
            &mut |_step, t: f64, y: &State| {
                if first.is_none() {
                    largest = largest.max(y[2].abs());
                    pitch = pitch.max(y[0].abs());
                    roll.push((t, y[2]));
                    if y[2].abs() > threshold {
                        first = Some(t);
                    }
                }
            },
            None,
        );
        assert_eq!(done.exceedance, first, "realisation {r}");
        assert_eq!(done.max_roll, largest, "realisation {r}");
        assert_eq!(done.max_pitch, pitch, "realisation {r}");
        // Upcrossings of |φ| from the spin-up on: φ up through +level, or down through −level.
        let counted: Vec<&(f64, f64)> = roll.iter().filter(|(t, _)| *t >= 50.0).collect();
        for (i, level) in seaway.spec().levels_degrees.iter().enumerate() {
            let a = level.to_radians();
            let crossings = counted
                .windows(2)
                .filter(|w| {
                    let (p, q) = (w[0].1, w[1].1);
                    (p <= a && q > a) || (p >= -a && q < -a)
                })
                .count() as u64;
            assert_eq!(done.upcrossings[i], crossings, "realisation {r}, {level}°");
            // The time above it: the steps that end above it, each for its length.
            let above: f64 = counted
                .windows(2)
                .filter(|w| w[1].1.abs() > a)
                .map(|w| w[1].0 - w[0].0)
                .sum();
            assert!(
                (done.time_above[i] - above).abs() < 1e-9,
                "realisation {r}, {level}°"
            );
            assert!(done.time_above[i] <= done.counted_for);
        }
        let end = first.unwrap_or(400.0);
        assert_eq!(done.counted_for, end - 50.0);
        assert_eq!(done.left_domain, None);
        let variance = seaway.sea_state().realisation(r).variance();
        assert_eq!(done.significant, 4.0 * variance.sqrt());
        failures += usize::from(first.is_some());
    }
    // At fs = 0.03 the resonance fails some realisations within T = 400 and not others.
    assert!((1..6).contains(&failures), "{failures} of 6 failed");
}

#[test]
fn the_probabilities_and_the_survival_count_the_failures() {
    let seaway = study(24, 0.03).validate().unwrap();
    let result = seaway.run(Control::default());
    assert_eq!(
        result.completeness,
        Completeness {
            planned: 24,
            present: 24
        }
    );
    let times: Vec<f64> = result
        .realisations
        .iter()
        .filter_map(|r| r.exceedance)
        .collect();
    assert!(
        !times.is_empty() && times.len() < 24,
        "{} failures",
        times.len()
    );
    for e in &result.exposures {
        let k = times.iter().filter(|&&t| t <= e.time).count() as u64;
        assert_eq!((e.failures, e.observed), (k, 24));
        assert_eq!(e.probability, Some(k as f64 / 24.0));
        assert_eq!(e.wilson, wilson(k, 24, 0.95));
        assert_eq!(e.clopper_pearson, clopper_pearson(k, 24, 0.95));
    }
    // With every realisation observed to t_end, the survival at each failure time is the
    // share not failed by it, and Greenwood's error is the binomial one, √(S(1 − S)/n).
    for p in &result.survival {
        let failed = times.iter().filter(|&&t| t <= p.step.time).count() as f64;
        let s = 1.0 - failed / 24.0;
        assert!((p.step.survival - s).abs() < 1e-12, "{p:?}");
        if let Some(se) = p.standard_error {
            assert!((se - (s * (1.0 - s) / 24.0).sqrt()).abs() < 1e-12, "{p:?}");
        }
    }
    // The pooled upcrossing rates and the ratio estimator's error, from the realisations.
    let time: f64 = result.realisations.iter().map(|r| r.counted_for).sum();
    for (i, u) in result.upcrossings.iter().enumerate() {
        let count: u64 = result.realisations.iter().map(|r| r.upcrossings[i]).sum();
        let rate = count as f64 / time;
        let squares: f64 = result
            .realisations
            .iter()
            .map(|r| (r.upcrossings[i] as f64 - rate * r.counted_for).powi(2))
            .sum();
        assert_eq!((u.count, u.time, u.rate), (count, time, Some(rate)));
        let above: f64 = result.realisations.iter().map(|r| r.time_above[i]).sum();
        assert_eq!(u.time_fraction_above, Some(above / time));
        let se = (24.0 / 23.0 * squares).sqrt() / time;
        assert!(
            (u.standard_error.unwrap() - se).abs() <= 1e-15 * se,
            "{u:?}"
        );
    }
    // Rarer at higher levels.
    let rates: Vec<f64> = result.upcrossings.iter().map(|u| u.rate.unwrap()).collect();
    assert!(rates.windows(2).all(|w| w[0] >= w[1]), "{rates:?}");
    assert!(rates[0] > 0.0);
    let last = result.survival.last().unwrap();
    assert_eq!(last.step.time, 400.0);
    assert_eq!(last.step.censored, 24 - times.len());
    // The same study from two blocks of 5, in any order of units, is the same result.
    let ctl = Control {
        block: 5,
        ..Control::default()
    };
    assert_eq!(seaway.run(ctl), result);
}

#[test]
fn a_calm_sea_fails_no_realisation() {
    // fs = 0.002: below the threshold of the parametric resonance, the roll decays.
    let result = study(8, 0.002).validate().unwrap().run(Control::default());
    assert!(result
        .realisations
        .iter()
        .all(|r| r.exceedance.is_none() && r.max_roll < 0.02));
    let e = result.exposures.last().unwrap();
    assert_eq!((e.failures, e.observed, e.probability), (0, 8, Some(0.0)));
    let z2 = 1.959963984540054_f64.powi(2);
    assert!((e.wilson.unwrap().hi - z2 / (8.0 + z2)).abs() < 1e-12);
    assert_eq!(result.survival.len(), 1);
    assert_eq!(result.survival[0].step.survival, 1.0);
}

#[test]
fn bad_settings_are_refused_by_name() {
    let good = study(4, 0.03);
    let refused = |spec: SeawaySpec| spec.validate().unwrap_err().to_string();
    let cases = [
        (
            SeawaySpec {
                realisations: 0,
                ..good.clone()
            },
            "realisations 0: must be 1 to 10000000",
        ),
        (
            SeawaySpec {
                exposures: vec![],
                ..good.clone()
            },
            "exposure : must be one or more increasing times in (0, t_end = 400]",
        ),
        (
            SeawaySpec {
                exposures: vec![200.0, 100.0],
                ..good.clone()
            },
            "exposure 200,100: must be one or more increasing",
        ),
        (
            SeawaySpec {
                exposures: vec![401.0],
                ..good.clone()
            },
            "exposure 401:",
        ),
        (
            SeawaySpec {
                exposures: vec![0.0],
                ..good.clone()
            },
            "exposure 0:",
        ),
        (
            SeawaySpec {
                confidence: 0.3,
                ..good.clone()
            },
            "confidence 0.3: must be a number in [0.5, 0.9999]",
        ),
        (
            SeawaySpec {
                levels_degrees: vec![20.0, 10.0],
                ..good.clone()
            },
            "levels 20,10: must be increasing angles in degrees, each in (0, 180]",
        ),
        (
            SeawaySpec {
                levels_degrees: vec![0.0],
                ..good.clone()
            },
            "levels 0:",
        ),
        (
            SeawaySpec {
                spin_up: 400.0,
                ..good.clone()
            },
            "spin-up 400: must be a time in [0, t_end = 400)",
        ),
        (
            SeawaySpec {
                sea: SeaSpec {
                    components: 0,
                    ..good.sea.clone()
                },
                ..good.clone()
            },
            "sea components = 0",
        ),
        (
            SeawaySpec {
                sea: SeaSpec {
                    band: Some((0.5, 400.0)),
                    ..good.sea.clone()
                },
                ..good.clone()
            },
            "of the sea state, whose components lie in its band [0.5, 400]",
        ),
        (
            SeawaySpec {
                sea: SeaSpec {
                    spacing: crate::sea::Spacing::Equal,
                    ..good.sea.clone()
                },
                ..good.clone()
            },
            "a sea of 60 components at the centres of equal bins repeats itself",
        ),
    ];
    for (spec, message) in cases {
        let err = refused(spec);
        assert!(err.contains(message), "{message:?} not in {err:?}");
    }
    assert!(SeawaySpec {
        allow_repetition: true,
        sea: SeaSpec {
            spacing: crate::sea::Spacing::Equal,
            ..good.sea.clone()
        },
        ..good.clone()
    }
    .validate()
    .is_ok());
}

/// The first realisations' self-check: each is its sea on pitch alone from pitch's stationary
/// response, so its mean square of x is the closed-form response's, sampled at the same steps,
/// to RK4's error; pooled, the σ's meet their closed forms within their standard errors, and
/// a sea of the wrong size is many standard errors off.
#[test]
fn the_self_check_meets_the_closed_forms_and_catches_a_sea_of_the_wrong_size() {
    let spec = SeawaySpec {
        self_check: 20,
        ..study(24, 0.03)
    };
    let seaway = spec.validate().unwrap();
    let result = seaway.run(Control::default());
    let checked: Vec<&Realisation> = result
        .realisations
        .iter()
        .filter(|r| r.self_check.is_some())
        .collect();
    assert_eq!(checked.len(), 20);
    assert!(checked
        .iter()
        .enumerate()
        .all(|(i, r)| r.realisation == i as u64));
    let response = PitchResponse::of(&spec.base.params);
    let dt = spec.base.dt;
    for r in &checked[..3] {
        let sea = seaway.sea_state().realisation(r.realisation);
        let steps = (spec.base.t_end / dt).round() as u64;
        let (mut square, mut crossings, mut before) = (0.0, 0, 0.0);
        for k in 0..=steps {
            let t = k as f64 * dt;
            let x: f64 = sea
                .components()
                .iter()
                .map(|c| {
                    (response.transfer(c.omega)
                        * nalgebra::Complex::from_polar(c.amplitude, c.omega * t + c.phase))
                    .re
                })
                .sum();
            if k > 0 {
                square += x * x * dt;
                crossings += u64::from(before <= 0.0 && x > 0.0);
            }
            before = x;
        }
        let check = r.self_check.as_ref().unwrap();
        let closed_form = square / spec.base.t_end;
        assert!(
            (check.mean_square / closed_form - 1.0).abs() < 1e-6,
            "{} against {closed_form}",
            check.mean_square
        );
        assert_eq!(check.zero_upcrossings, crossings);
        assert_eq!((check.time, check.left_domain), (spec.base.t_end, None));
    }
    let check = result.self_check.unwrap();
    assert_eq!((check.realisations, check.left_domain), (20, 0));
    assert_eq!(
        check.expected,
        response.expected(seaway.sea_state()).unwrap()
    );
    // The pooled σ_x and its delta-method error, from the realisations.
    let squares: Vec<f64> = checked
        .iter()
        .map(|r| r.self_check.as_ref().unwrap().mean_square)
        .collect();
    let mean = squares.iter().sum::<f64>() / 20.0;
    let spread = squares.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / 19.0;
    assert!((check.sigma_x.ensemble - mean.sqrt()).abs() < 1e-15);
    let se = (spread / 20.0).sqrt() / (2.0 * mean.sqrt());
    assert!((check.sigma_x.standard_error.unwrap() - se).abs() < 1e-15 * se.max(1.0));
    // (Rice's rate by its z-score too: 20 records of T = 400 count too few zeros for the
    // few parts in 10⁴ by which these non-Gaussian records miss it to show.)
    for (name, q) in check.quantities() {
        let z = q.z().unwrap();
        assert!(z.abs() < 3.0, "{name}: {q:?}, z = {z}");
    }
    let rice = check.zero_upcrossing_rate;
    assert!(rice.relative_difference().abs() < 5e-3, "{rice:?}");
    assert!(check.passed(), "{check:?}");
    // The same realisations judged as if the sea state were twice as strong (a variance off
    // by 4, as a one-sided spectrum taken for a two-sided one is off by 2): failed.
    let doubled = SeawaySpec {
        sea: SeaSpec {
            spectrum: Jonswap::standard(0.06, 1.02).unwrap(),
            ..spec.sea
        },
        ..spec.clone()
    }
    .validate()
    .unwrap();
    let wrong = SelfCheck::of(&doubled, &result.realisations).unwrap();
    assert!(wrong.sigma_x.z().unwrap() < -8.0, "{wrong:?}");
    assert!(!wrong.passed());
    // And as if the model's pitch frequency were 2π times its own (Hz taken for rad/s):
    // Rice's rate is off, and so is the check.
    let mut hertz = spec.clone();
    hertz.base.params.omega1 *= std::f64::consts::TAU;
    let wrong = SelfCheck::of(&hertz.validate().unwrap(), &result.realisations).unwrap();
    assert!(
        wrong.zero_upcrossing_rate.relative_difference() < -0.2,
        "{wrong:?}"
    );
    assert!(!wrong.passed());
    // The check runs' spectrum of x is the linear response seen through the window: its
    // power over [0.9, 1.1] (the resonance) and over [1.2, 2] against the closed form's, within
    // four standard errors of the realisations' spread.
    let spectra = &result.spectra;
    let windowed = spectra.linear_pitch_windowed.as_ref().unwrap();
    let bin = spectra.omega[1];
    let band_power = |density: &[f64], (lo, hi): (f64, f64)| -> f64 {
        spectra
            .omega
            .iter()
            .zip(density)
            .filter(|(w, _)| (lo..=hi).contains(*w))
            .map(|(_, s)| s * bin)
            .sum()
    };
    let ctl = Control::default();
    let per_realisation: Vec<Density> = (0..20)
        .map(|r| {
            let done = seaway.realisation(r, &ctl).unwrap();
            done.self_check.unwrap().pitch_spectrum.unwrap()
        })
        .collect();
    let mut pooled = Density::empty(windowed.len());
    per_realisation.iter().for_each(|d| pooled.add(d));
    assert_eq!(spectra.check_pitch, pooled.mean(), "pooled in order");
    assert_eq!(spectra.check_segments, pooled.segments);
    for band in [(0.9, 1.1), (1.2, 2.0)] {
        let powers: Vec<f64> = per_realisation
            .iter()
            .map(|d| band_power(&d.mean().unwrap(), band))
            .collect();
        let mean = powers.iter().sum::<f64>() / 20.0;
        let se = (powers.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / 19.0 / 20.0).sqrt();
        let expected = band_power(windowed, band);
        assert!(
            (mean - expected).abs() < 4.0 * se,
            "{band:?}: {mean} ± {se} against {expected}"
        );
    }
    // Its whole area is pitch's variance (the window keeps the area, to the band's edges).
    let area: f64 = windowed.iter().sum::<f64>() * bin;
    assert!(
        (area / check.expected.variance - 1.0).abs() < 2e-3,
        "{area}"
    );
    // Each part is in the table and the report.
    let text = result.report().unwrap();
    assert!(
        text.contains("self-check on the no-roll plane (20 realisations")
            && text.contains("z = ")
            && !text.contains("FAILED"),
        "{text}"
    );
    // None checked: no self-check, and the report says why.
    let unchecked = SeawaySpec {
        self_check: 0,
        ..study(2, 0.03)
    }
    .validate()
    .unwrap()
    .run(Control::default());
    assert_eq!(unchecked.self_check, None);
    assert!(unchecked
        .report()
        .unwrap()
        .contains("no self-check (--self-check 0)"));
}

/// The tail rate from lifetimes of known law: exponential ones (rate 0.004 past t0 = 100,
/// censored at 1000) give a rate whose Garwood interval holds 0.004 and a Kolmogorov–Smirnov
/// test that does not reject; failures bunched at one time are rejected.
#[test]
fn the_tail_rate_is_the_failures_over_the_time_at_risk_and_its_test_sees_a_bunch() {
    use rand::{Rng, SeedableRng};
    let spec = SeawaySpec {
        tail_from: Some(100.0),
        ..study(400, 0.03)
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let exponential: Vec<Lifetime> = (0..400)
        .map(|i| {
            // A quarter fail early, before t0: they are not in the tail.
            let time = if i % 4 == 0 {
                50.0
            } else {
                100.0 - (1.0 - rng.random::<f64>()).ln() / 0.004
            };
            Lifetime {
                time: time.min(1000.0),
                censored: time >= 1000.0,
            }
        })
        .collect();
    let tail = TailRate::of(&exponential, &spec);
    let past: Vec<&Lifetime> = exponential.iter().filter(|l| l.time > 100.0).collect();
    let failures = past.iter().filter(|l| !l.censored).count() as u64;
    let exposure: f64 = past.iter().map(|l| l.time - 100.0).sum();
    assert_eq!(
        (tail.tail_from, tail.failures, tail.exposure),
        (100.0, failures, exposure)
    );
    assert_eq!(tail.rate, Some(failures as f64 / exposure));
    assert_eq!(tail.garwood, garwood(failures, exposure, 0.95));
    let g = tail.garwood.unwrap();
    assert!(g.lo < 0.004 && 0.004 < g.hi, "{tail:?}");
    assert!(tail.ks_p_value.unwrap() > 0.05, "{tail:?}");
    // The same number of failures, all in [500, 510]: not a constant rate.
    let bunched: Vec<Lifetime> = (0..300)
        .map(|i| Lifetime {
            time: 500.0 + (i % 10) as f64,
            censored: false,
        })
        .chain((0..100).map(|_| Lifetime {
            time: 1000.0,
            censored: true,
        }))
        .collect();
    let tail = TailRate::of(&bunched, &spec);
    assert!(tail.ks_p_value.unwrap() < 0.01, "{tail:?}");
    assert!(tail.ks_distance.unwrap() > 0.3, "{tail:?}");
    // Too few failures for the test: the rate and its interval alone.
    let few: Vec<Lifetime> = bunched[295..].to_vec();
    let tail = TailRate::of(&few, &spec);
    assert_eq!(
        (tail.failures, tail.ks_distance, tail.ks_p_value),
        (5, None, None)
    );
    assert!(tail.garwood.is_some());
}

/// A sea so violent that pitch's stationary response starts some realisations outside the
/// model's domain (1 + x ≤ 0): their self-check left the domain at t = 0, and the study
/// still has every realisation.
#[test]
fn a_self_check_that_starts_outside_the_domain_left_it_at_once() {
    let mut spec = SeawaySpec {
        self_check: 8,
        ..study(8, 0.6)
    };
    spec.base.t_end = 50.0;
    spec.exposures = vec![50.0];
    spec.spin_up = 0.0;
    let seaway = spec.validate().unwrap();
    let result = seaway.run(Control::default());
    assert_eq!(result.realisations.len(), 8);
    let response = PitchResponse::of(&spec.base.params);
    let mut outside = 0;
    for r in &result.realisations {
        let sea = seaway.sea_state().realisation(r.realisation);
        let (x, _) = response.stationary_state(&sea);
        let check = r.self_check.as_ref().unwrap();
        if 1.0 + x <= 0.0 {
            outside += 1;
            assert_eq!(
                (check.left_domain, check.time),
                (Some(0.0), 0.0),
                "{check:?}"
            );
        }
    }
    assert!(outside > 0, "no realisation starts outside at fs = 0.6");
}
