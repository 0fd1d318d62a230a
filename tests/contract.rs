//! What README.md promises other tools: the keys of `pitchroll run --json` and their values
//! (the library's numbers, bit for bit, checked again independently), `--lyapunov-spectrum`
//! from the command line, and the entities of a run's recording ("What a recording holds: a
//! contract"), each with the archetype and the timelines the README's table gives it. Both
//! lists are read from the README itself, so that the README and the code cannot part.
//!
//! Cost: five runs of the model at T = 3000 (one of them written every step as CSV), one at
//! T = 30 000, a ramp, and the library's own runs beside them: about 10 s on two cores.

mod common;

use pitchroll::continuation::settled_exponent;
use pitchroll::{DiagnosticsOptions, Params, RunSpec, State, IC_A};
use rerun::dataframe::external::re_chunk_store::{ChunkStore, ChunkStoreConfig};
use rerun::external::re_log_types::StoreKind;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// README.md.
fn readme() -> String {
    std::fs::read_to_string(common::repository().join("README.md")).unwrap()
}

/// Whether `word` is a snake_case name (a JSON key, a timeline).
fn is_name(word: &str) -> bool {
    word.starts_with(|c: char| c.is_ascii_lowercase())
        && word
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
}

/// The backticked names of `text` with the depth of parentheses each stands at, in order.
fn backticked_names(text: &str) -> Vec<(usize, String)> {
    let (mut out, mut depth, mut code) = (Vec::new(), 0usize, None::<String>);
    for c in text.chars() {
        match (&mut code, c) {
            (Some(span), '`') => {
                if is_name(span) {
                    out.push((depth, std::mem::take(span)));
                }
                code = None;
            }
            (Some(span), c) => span.push(c),
            (None, '`') => code = Some(String::new()),
            (None, '(') => depth += 1,
            (None, ')') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    out
}

/// The JSON summary's keys as the README lists them (its paragraph "The JSON summary holds
/// …"): the top-level keys, and the keys of the objects described in parentheses after them.
fn readme_json_keys() -> (BTreeSet<String>, BTreeMap<String, BTreeSet<String>>) {
    let text = readme();
    let start = text
        .find("The JSON summary holds")
        .expect("the README lists the keys");
    let paragraph = &text[start..start + text[start..].find("\n\n").unwrap()];
    let (mut top, mut nested) = (BTreeSet::new(), BTreeMap::new());
    let mut last = String::new();
    for (depth, name) in backticked_names(paragraph) {
        match depth {
            0 => {
                top.insert(name.clone());
                last = name;
            }
            1 if !["null", "true", "false"].contains(&name.as_str()) => {
                nested
                    .entry(last.clone())
                    .or_insert_with(BTreeSet::new)
                    .insert(name);
            }
            _ => {}
        }
    }
    (top, nested)
}

/// The keys of a JSON object.
fn keys(value: &Value) -> BTreeSet<String> {
    value.as_object().unwrap().keys().cloned().collect()
}

/// `pitchroll run ARGS --json -`: the summary.
fn run_json(args: &[&str]) -> Value {
    let output = common::run(&[&["run"], args, &["--json", "-"]].concat());
    common::succeeded(&output);
    serde_json::from_slice(&output.stdout).unwrap()
}

/// A number of the summary.
fn number(summary: &Value, path: &[&str]) -> f64 {
    let mut value = summary;
    for key in path {
        value = &value[key];
    }
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{path:?} is not a number: {summary}"))
}

/// Whether `value` rounds to `quoted` at the quoted number's last digit `unit`.
fn rounds_to(value: f64, quoted: f64, unit: f64) -> bool {
    (value - quoted).abs() <= 0.5 * unit * (1.0 + 1e-9)
}

/// The rows of a CSV table of numbers, its header skipped.
fn rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// The harmonic amplitudes of x at Ω and of φ at Ω/2 and x's mean over `[from, to]`, by the
/// trapezoidal rule over the points `(t, x, φ)` given (sorted by t), written out from their
/// definition (README: `harmonics`).
fn harmonics_of(points: &[(f64, f64, f64)], omega: f64, from: f64, to: f64) -> [f64; 3] {
    let inside: Vec<&(f64, f64, f64)> =
        points.iter().filter(|p| p.0 >= from && p.0 <= to).collect();
    let (mut pitch, mut roll, mut mean) = ([0.0f64; 2], [0.0f64; 2], 0.0);
    for w in inside.windows(2) {
        let (a, b) = (w[0], w[1]);
        let h = 0.5 * (b.0 - a.0);
        for (sum, value, frequency) in [(&mut pitch, 1, omega), (&mut roll, 2, 0.5 * omega)] {
            let of = |p: &(f64, f64, f64)| if value == 1 { p.1 } else { p.2 };
            sum[0] += h * (of(a) * (frequency * a.0).cos() + of(b) * (frequency * b.0).cos());
            sum[1] -= h * (of(a) * (frequency * a.0).sin() + of(b) * (frequency * b.0).sin());
        }
        mean += h * (a.1 + b.1);
    }
    let length = to - from;
    let amplitude = |s: [f64; 2]| 2.0 * s[0].hypot(s[1]) / length;
    [amplitude(pitch), amplitude(roll), mean / length]
}

#[test]
fn the_json_summary_holds_the_keys_the_readme_lists() {
    let (top, nested) = readme_json_keys();
    assert!(top.len() > 25, "{top:?}");
    let summary = run_json(&["--lyapunov", "--t-end", "600", "--log-every", "100"]);
    let mut expected = top.clone();
    expected.remove("ramp"); // only with --ramp
    assert_eq!(
        keys(&summary),
        expected,
        "the summary's keys, and the README's"
    );
    for object in ["lyapunov_convergence", "harmonics", "frequencies"] {
        assert_eq!(
            keys(&summary[object]),
            nested[object],
            "the keys of {object}, and the README's"
        );
    }
    let ramped = run_json(&[
        "--ramp",
        "f1:0:0.01",
        "--t-end",
        "600",
        "--log-every",
        "100",
    ]);
    assert_eq!(keys(&ramped), top, "a ramped run's keys, and the README's");
}

#[test]
fn the_json_summarys_exponents_and_harmonics_are_the_librarys_and_check_out() {
    // Fig 3's run, the command's defaults, every step written as CSV.
    let dir = common::temp_dir();
    let csv = common::path_in(&dir, "run.csv");
    let summary = run_json(&["--lyapunov", "--csv", csv.to_str().unwrap()]);
    let run = RunSpec::paper(Params::default(), State::from(IC_A))
        .validate()
        .unwrap();
    let options = DiagnosticsOptions {
        lyapunov: true,
        spectrum: true,
        ..DiagnosticsOptions::default()
    };
    let d = run.diagnose(&options, &mut (), None);

    // The library's numbers, to the bit.
    let convergence = d.lyapunov_convergence.unwrap();
    let harmonics = d.harmonics.unwrap();
    let floquet = settled_exponent(run.system(), run.spec().dt, &d).unwrap();
    for (path, library) in [
        (&["a1"][..], d.a1),
        (&["a2"], d.a2),
        (&["lyapunov"], d.lyapunov.unwrap()),
        (&["lyapunov_convergence", "from"], convergence.from),
        (&["lyapunov_convergence", "to"], convergence.to),
        (&["lyapunov_convergence", "middle"], convergence.middle),
        (
            &["lyapunov_convergence", "first_half"],
            convergence.first_half,
        ),
        (
            &["lyapunov_convergence", "second_half"],
            convergence.second_half,
        ),
        (&["floquet_exponent"], floquet),
        (&["harmonics", "pitch"], harmonics.pitch),
        (&["harmonics", "roll"], harmonics.roll),
        (&["harmonics", "pitch_mean"], harmonics.pitch_mean),
        (&["harmonics", "periods"], harmonics.periods as f64),
    ] {
        assert_eq!(number(&summary, path), library, "{path:?}");
    }

    // The window is the run's last tenth; the exponent is its halves' average, weighted by
    // their lengths, and the printed ± is their half-difference.
    let (from, middle, to) = (convergence.from, convergence.middle, convergence.to);
    assert_eq!((from, to), (2700.0, 3000.0));
    assert!(from < middle && middle < to);
    let weighted = (convergence.first_half * (middle - from)
        + convergence.second_half * (to - middle))
        / (to - from);
    assert!((weighted - d.lyapunov.unwrap()).abs() < 1e-15);

    // The harmonics from the written samples and sections, over the window's last `periods`
    // whole forcing periods that fit in it.
    let omega = run.spec().params.omega;
    let mut points: Vec<(f64, f64, f64)> = rows(&csv).iter().map(|r| (r[0], r[1], r[3])).collect();
    let sections = rows(&csv.with_file_name("run.sections.csv"));
    points.extend(sections.iter().map(|r| (r[1], r[2], r[4])));
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points.dedup_by(|a, b| a.0 == b.0);
    let periods = harmonics.periods as usize;
    let last = sections
        .iter()
        .rposition(|r| r[1] <= to)
        .expect("a section in the window");
    let first = last - periods;
    assert!(
        sections[first][1] >= from,
        "the harmonics' window is in the steady window"
    );
    let [pitch, roll, mean] = harmonics_of(&points, omega, sections[first][1], sections[last][1]);
    for (name, ours, theirs) in [
        ("pitch", pitch, harmonics.pitch),
        ("roll", roll, harmonics.roll),
        ("pitch_mean", mean, harmonics.pitch_mean),
    ] {
        assert!(
            (ours - theirs).abs() < 1e-9 * theirs.abs(),
            "{name}: {theirs} in the summary, {ours} from the samples"
        );
    }

    // The Floquet exponent is what the Lyapunov exponent converges to: over T = 30 000 the
    // estimate is within 1 % of it (measured 0.4 %), by the tangent flow instead of Newton.
    let long = run_json(&["--lyapunov", "--t-end", "30000", "--log-every", "100000"]);
    let long_lambda = number(&long, &["lyapunov"]);
    assert!(
        (long_lambda - floquet).abs() < 0.01 * floquet.abs(),
        "λ over T = 30 000 {long_lambda}, Floquet {floquet}"
    );

    // The numbers the documentation quotes for fig 3 (README.md, REPRODUCTION.md,
    // docs/THEORY.md), to the digits quoted.
    for (path, quoted, unit) in [
        (&["a1"][..], 0.032550, 1e-6),
        (&["a2"], 0.175369, 1e-6),
        (&["harmonics", "pitch"], 0.030255, 1e-6),
        (&["harmonics", "roll"], 0.176669, 1e-6),
        (&["harmonics", "pitch_mean"], 0.002142, 1e-6),
        (&["lyapunov"], -0.0035, 1e-4),
        (&["lyapunov_convergence", "first_half"], -0.0021, 1e-4),
        (&["lyapunov_convergence", "second_half"], -0.0049, 1e-4),
        (&["floquet_exponent"], -0.00234, 1e-5),
        (&["frequencies", "x"], 1.0400, 1e-4),
        (&["frequencies", "phi"], 0.5200, 1e-4),
    ] {
        let value = number(&summary, path);
        assert!(
            rounds_to(value, quoted, unit),
            "{path:?} = {value}, quoted {quoted}"
        );
    }
    let uncertainty = 0.5 * (convergence.first_half - convergence.second_half).abs();
    assert!(rounds_to(uncertainty, 0.0014, 1e-4), "± {uncertainty}");
    assert!(
        rounds_to(long_lambda, -0.00235, 1e-5),
        "λ over T = 30 000: {long_lambda}"
    );
}

#[test]
fn run_lyapunov_spectrum_gives_the_librarys_four_exponents() {
    // Fig 5's chaotic run.
    let args = ["--omega2", "0.47", "--f1", "0.02", "--log-every", "100"];
    let summary = run_json(&[&args[..], &["--lyapunov-spectrum"]].concat());
    let params = Params {
        omega2: 0.47,
        f1: 0.02,
        ..Params::default()
    };
    let run = RunSpec::paper(params, State::from(IC_A))
        .validate()
        .unwrap();
    let options = DiagnosticsOptions {
        lyapunov_spectrum: true,
        lyapunov: true,
        spectrum: true,
        ..DiagnosticsOptions::default()
    };
    let d = run.diagnose(&options, &mut (), None);
    let library = d.lyapunov_spectrum.unwrap();
    let spectrum: Vec<f64> = summary["lyapunov_spectrum"]
        .as_array()
        .unwrap_or_else(|| panic!("no spectrum in {summary}"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(spectrum, library, "the library's spectrum, to the bit");
    // Its first exponent is the largest, reported as `lyapunov`; the four sum to about the
    // damping's −(c1 + c2) (Liouville; the library's tests hold the sum to the divergence).
    assert_eq!(number(&summary, &["lyapunov"]), d.lyapunov.unwrap());
    assert!(spectrum.windows(2).all(|w| w[0] >= w[1]), "{spectrum:?}");
    let sum: f64 = spectrum.iter().sum();
    assert!((sum + 0.01).abs() < 0.001, "sum {sum} of {spectrum:?}");
    assert_eq!(summary["regime"], "chaotic");
    // As REPRODUCTION.md quotes it (fig 5).
    for (value, quoted) in spectrum.iter().zip([0.0089, -0.0012, -0.0034, -0.0138]) {
        assert!(rounds_to(*value, quoted, 1e-4), "{spectrum:?}");
    }
    // The printed summary gives the four too.
    let dir = common::temp_dir();
    let rrd = common::path_in(&dir, "run.rrd");
    let rrd = ["--lyapunov-spectrum", "--rrd", rrd.to_str().unwrap()];
    let output = common::run(&[&["run"], &args[..], &rrd[..]].concat());
    common::succeeded(&output);
    let printed = String::from_utf8_lossy(&output.stdout);
    let line = format!(
        "Lyapunov spectrum (QR): {}",
        spectrum
            .iter()
            .map(|l| format!("{l:+.6}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    assert!(printed.contains(&line), "{line:?} not in:\n{printed}");
}

/// One entity of the README's contract: its path, the archetype the table names for it (if
/// any), its timelines (`None`: static), and whether it needs `--ramp`.
#[derive(Debug)]
struct Promised {
    path: String,
    archetype: Option<String>,
    timelines: Option<Vec<String>>,
    ramp: bool,
}

/// The README's table under "What a recording holds", row by row: entity paths (a `…/rest`
/// continuing the previous path of its cell), the archetype named first in backticks in its
/// "what" (CamelCase), and its timelines (backticked; `static`), with `<param>` as `f1`.
fn readme_contract() -> Vec<Promised> {
    let text = readme();
    let start = text.find("## What a recording holds").unwrap();
    let section = &text[start..];
    let section = &section[..section[3..].find("\n## ").unwrap()];
    let mut promised = Vec::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").collect();
        assert_eq!(cells.len(), 3, "{line}");
        let spans = |cell: &str| -> Vec<String> {
            cell.split('`')
                .skip(1)
                .step_by(2)
                .map(|s| s.replace("<param>", "f1"))
                .collect()
        };
        let archetype = spans(cells[1])
            .into_iter()
            .find(|s| s.starts_with(|c: char| c.is_ascii_uppercase()));
        let timelines = (cells[2].trim() != "static").then(|| spans(cells[2]));
        let ramp = cells[1].contains("with `--ramp`");
        let mut previous = String::new();
        for path in spans(cells[0]) {
            let path = match path.strip_prefix("…/") {
                Some(rest) => {
                    let head = rest.split('/').next().unwrap();
                    let at = previous.rfind(&format!("/{head}")).expect(&path);
                    format!("{}/{rest}", &previous[..at])
                }
                None => path,
            };
            previous = path.clone();
            promised.push(Promised {
                path,
                archetype: archetype.clone(),
                timelines: timelines.clone(),
                ramp,
            });
        }
    }
    promised
}

/// What a recording holds for each entity: the archetypes of its components, its timelines,
/// and whether it has rows on any timeline.
#[derive(Debug, Default)]
struct Held {
    archetypes: BTreeSet<String>,
    timelines: BTreeSet<String>,
    temporal: bool,
}

/// The recording `path` read back (the data, not the blueprint), entity by entity.
fn held(path: &Path) -> BTreeMap<String, Held> {
    let mut file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let stores =
        ChunkStore::from_rrd_reader(&ChunkStoreConfig::COMPACTION_DISABLED, &mut file).unwrap();
    let (_, store) = stores
        .into_iter()
        .find(|(id, _)| id.kind() == StoreKind::Recording)
        .expect("a recording store");
    let mut held: BTreeMap<String, Held> = BTreeMap::new();
    for chunk in store.iter_physical_chunks() {
        let entity = chunk.entity_path().to_string();
        let entry = held
            .entry(entity.trim_start_matches('/').to_owned())
            .or_default();
        entry.archetypes.extend(
            chunk
                .component_descriptors()
                .filter_map(|d| d.archetype.map(|a| a.short_name().to_owned())),
        );
        entry
            .timelines
            .extend(chunk.timelines().keys().map(|t| t.to_string()));
        entry.temporal |= !chunk.is_static();
    }
    held
}

#[test]
fn a_recording_holds_the_entities_the_readme_calls_a_contract() {
    let promised = readme_contract();
    assert!(promised.len() >= 25, "{promised:#?}");
    // Fig 3's run with its exponent (events: the roll settles), and a ramp of f1.
    let dir = common::temp_dir();
    let plain = common::path_in(&dir, "run.rrd");
    let ramped = common::path_in(&dir, "ramp.rrd");
    for (file, extra) in [
        (&plain, &["--lyapunov"][..]),
        (&ramped, &["--ramp", "f1:0:0.03", "--omega", "0.96"][..]),
    ] {
        let args = [
            &["run", "--log-every", "100", "--rrd", file.to_str().unwrap()][..],
            extra,
        ];
        common::succeeded(&common::run(&args.concat()));
    }
    let (plain, ramped) = (held(&plain), held(&ramped));
    let mut wrong = Vec::new();
    for p in &promised {
        let recording = if p.ramp { &ramped } else { &plain };
        let Some(h) = recording.get(&p.path) else {
            wrong.push(format!("{}: not in the recording", p.path));
            continue;
        };
        if let Some(archetype) = &p.archetype {
            if !h.archetypes.contains(archetype) {
                wrong.push(format!(
                    "{}: no {archetype}, only {:?}",
                    p.path, h.archetypes
                ));
            }
        }
        match &p.timelines {
            None if h.temporal => wrong.push(format!("{}: not static: {h:?}", p.path)),
            Some(timelines) => {
                for t in timelines {
                    if !h.timelines.contains(t) {
                        wrong.push(format!("{}: not on the timeline {t}: {h:?}", p.path));
                    }
                }
            }
            None => {}
        }
    }
    // With --ramp, everything logged over time is also on the parameter's timeline.
    for (path, h) in ramped.iter().filter(|(_, h)| h.temporal) {
        if !h.timelines.contains("f1 in millionths") {
            wrong.push(format!("{path} (ramped): not on f1 in millionths: {h:?}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
