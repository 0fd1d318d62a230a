//! Every experiment kind split into shards and merged equals the single process, exactly: its
//! tables, completeness and title, for several numbers of shards, the parts given in any
//! order or as their folder; and parts that do not make a whole refused by name.

mod common;

use common::{fig1a_params, fig2b_plane};
use pitchroll::experiments::atlas::AtlasSpec;
use pitchroll::experiments::bifurcation::BifurcationSpec;
use pitchroll::experiments::integrity::IntegritySpec;
use pitchroll::experiments::shard::{self, Divisible, MergeError, Shard};
use pitchroll::experiments::sweep::{SweepSpec, Tracking};
use pitchroll::experiments::{AnyExperiment, ExperimentResult, ParamRange, Plan};
use pitchroll::{Control, Param, RunSpec, State, IC_A};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// Every table of a result, as the CSV writes it, with its completeness and title.
fn written(r: &dyn ExperimentResult) -> (String, String, Vec<Vec<Vec<String>>>) {
    let tables = r
        .tables()
        .into_iter()
        .map(|t| {
            std::iter::once(t.header.iter().map(|h| h.to_string()).collect())
                .chain(t.rows)
                .collect()
        })
        .collect();
    (r.completeness().to_string(), r.title(), tables)
}

/// Writes the `count` parts of `experiment` into `dir`; their paths.
fn write_parts<E: Divisible>(experiment: &E, count: usize, dir: &std::path::Path) -> Vec<PathBuf> {
    (0..count)
        .map(|index| {
            let run = shard::run_shard(experiment, Shard { index, count }, &Control::default());
            let path = dir.join(format!("p{index}.part"));
            run.write(&path).unwrap();
            path
        })
        .collect()
}

/// Checks that `experiment` split into each of `counts` shards merges into exactly its
/// single-process result; returns that result's tables.
fn merges_exactly<E: Divisible>(experiment: &E, counts: &[usize]) -> Vec<Vec<Vec<String>>> {
    let whole = experiment.run_any(Control::default());
    let expected = written(whole.as_ref());
    assert!(whole.completeness().is_complete());
    for &count in counts {
        let dir = tempfile::tempdir().unwrap();
        let paths = write_parts(experiment, count, dir.path());
        // Given in any order, or as their folder.
        let mut reversed = paths.clone();
        reversed.reverse();
        for given in [reversed, vec![dir.path().to_owned()]] {
            let parts = shard::check_parts(&given, false).unwrap();
            assert_eq!(parts.count, count);
            let merged = shard::merge(&parts).unwrap();
            assert_eq!(written(merged.as_ref()), expected, "{count} shards");
        }
    }
    expected.2
}

fn short(mut spec: RunSpec, t_end: f64) -> RunSpec {
    spec.t_end = t_end;
    spec
}

#[test]
fn sweeps_merge_exactly_independent_and_tracked() {
    let base = short(RunSpec::paper(fig1a_params(), State::from(IC_A)), 400.0);
    let mut spec = SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.46, 0.56, 11));
    let tables = merges_exactly(&spec.validate().unwrap(), &[1, 3, 7, 40]);
    assert_eq!(tables[0].len(), 1 + 22);
    spec.tracking = Tracking::Both;
    // Two passes: with three shards one of them has nothing to do.
    let tables = merges_exactly(&spec.validate().unwrap(), &[2, 3]);
    assert_eq!(tables[0].len(), 1 + 22);
}

#[test]
fn basins_merge_exactly_with_and_without_recurrence() {
    let mut spec = fig2b_plane(600.0, 20, 20);
    let tables = merges_exactly(&spec.validate().unwrap(), &[3]);
    // More than one attractor, so that the clustering order matters.
    assert!(tables[1].len() > 2, "{:?}", tables[1]);
    spec.recurrence = true;
    let recurrent = merges_exactly(&spec.validate().unwrap(), &[4]);
    // Recurrence did end cells early (the shards ran the pilot cells too).
    let integrated =
        |t: &[Vec<String>]| -> f64 { t[1..].iter().map(|r| r[5].parse::<f64>().unwrap()).sum() };
    assert!(
        integrated(&recurrent[0]) < 0.9 * integrated(&tables[0]),
        "{} against {}",
        integrated(&recurrent[0]),
        integrated(&tables[0])
    );
}

#[test]
fn bifurcation_diagrams_merge_exactly_independent_and_tracked() {
    let base = short(RunSpec::paper(fig1a_params(), State::from(IC_A)), 400.0);
    let mut spec = BifurcationSpec::new(base, ParamRange::new(Param::F1, 0.002, 0.02, 9));
    merges_exactly(&spec.validate().unwrap(), &[2, 5]);
    spec.tracking = true;
    merges_exactly(&spec.validate().unwrap(), &[1, 3]);
}

#[test]
fn atlases_merge_exactly_independent_and_with_tracked_rows() {
    let base = short(RunSpec::paper(fig1a_params(), State::from(IC_A)), 400.0);
    let mut spec = AtlasSpec::new(
        base,
        ParamRange::new(Param::Omega2, 0.46, 0.56, 5),
        ParamRange::new(Param::F1, 0.004, 0.012, 3),
    );
    merges_exactly(&spec.validate().unwrap(), &[4]);
    spec.tracked_rows = true;
    merges_exactly(&spec.validate().unwrap(), &[4]);
}

#[test]
fn integrity_studies_merge_exactly() {
    let spec = IntegritySpec::new(
        fig2b_plane(300.0, 8, 8),
        ParamRange::new(Param::F1, 0.004, 0.05, 3),
    );
    let study = spec.validate().unwrap();
    assert_eq!(Divisible::units(&study), 3 * 64);
    merges_exactly(&study, &[5]);
}

#[test]
fn merging_refuses_missing_repeated_foreign_and_interrupted_parts() {
    let base = short(RunSpec::paper(fig1a_params(), State::from(IC_A)), 300.0);
    let spec = SweepSpec::new(base, ParamRange::new(Param::Omega2, 0.46, 0.56, 6));
    let sweep = spec.validate().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let paths = write_parts(&sweep, 4, dir.path());
    let refusal = |given: &[PathBuf]| match shard::check_parts(given, false) {
        Err(e) => e,
        Ok(_) => panic!("{given:?} merged"),
    };
    // Missing shards are named.
    let e = refusal(&paths[..2]);
    assert!(matches!(e, MergeError::Missing(_)), "{e}");
    assert!(
        e.to_string()
            .contains("2 of the 4 shards are missing: 2, 3"),
        "{e}"
    );
    // A shard given twice.
    let copy = dir.path().join("copy.part");
    std::fs::copy(&paths[1], &copy).unwrap();
    let e = refusal(&[paths.clone(), vec![copy]].concat());
    assert!(e.to_string().contains("shard 1/4 is given twice"), "{e}");
    // A part of another experiment.
    let mut other = spec.clone();
    other.base.t_end = 310.0;
    let foreign = tempfile::tempdir().unwrap();
    let foreign_parts = write_parts(&other.validate().unwrap(), 4, foreign.path());
    let e = refusal(&[&paths[..3], &foreign_parts[3..]].concat());
    assert!(e.to_string().contains("specs differ"), "{e}");
    // Not a part at all.
    let junk = dir.path().join("junk.part");
    std::fs::write(&junk, "value,ic\n").unwrap();
    let e = refusal(&[junk]);
    assert!(matches!(e, MergeError::NotAPart { .. }), "{e}");
    // An interrupted shard leaves a part that is refused, or merged as incomplete when
    // asked.
    let stop = AtomicBool::new(true);
    let cut = shard::run_shard(&sweep, Shard { index: 3, count: 4 }, &Control::new(&stop));
    assert!(!cut.header.completeness.is_complete(), "{:?}", cut.header);
    let cut_path = dir.path().join("p3.part");
    std::fs::remove_file(&cut_path).unwrap();
    cut.write(&cut_path).unwrap();
    let e = refusal(&paths);
    assert!(e.to_string().contains("p3.part is incomplete"), "{e}");
    let parts = shard::check_parts(&paths[..3], true).unwrap();
    assert!(parts.missing.as_deref().unwrap().contains("missing: 3"));
    let merged = shard::merge(&parts).unwrap();
    let expected: usize = (0..3)
        .map(|k| Shard { index: k, count: 4 }.units(12).len())
        .sum();
    assert_eq!(merged.completeness().present, expected);
    assert_eq!(merged.completeness().planned, sweep.planned());
}

mod damaged_parts {
    //! Parts that cannot lie: a part cut anywhere, with a byte flipped anywhere, with a length
    //! that claims 2⁶⁰ bytes, or renamed as another shard's, is refused with a message naming
    //! the file — never a panic, never memory beyond the part's size, never a merged result
    //! that differs from the single process's. (Before parts had checksums, a flipped bit in
    //! one of a part's floats was merged without a word.)

    use super::*;
    use proptest::prelude::*;
    use std::sync::OnceLock;

    /// A 6 × 5 basin of short runs in 3 shards: its single-process tables, and its parts'
    /// bytes.
    fn reference() -> &'static (pitchroll::experiments::basin::Basin, String, Vec<Vec<u8>>) {
        static REFERENCE: OnceLock<(pitchroll::experiments::basin::Basin, String, Vec<Vec<u8>>)> =
            OnceLock::new();
        REFERENCE.get_or_init(|| {
            let basin = fig2b_plane(200.0, 6, 5).validate().unwrap();
            let whole = format!("{:?}", written(basin.run_any(Control::default()).as_ref()));
            let dir = tempfile::tempdir().unwrap();
            let parts = write_parts(&basin, 3, dir.path())
                .iter()
                .map(|p| std::fs::read(p).unwrap())
                .collect();
            (basin, whole, parts)
        })
    }

    /// Merges the three parts, the part `damaged` replaced by `bytes` and named `name`: the
    /// merged tables, or the refusal.
    fn merge_with(damaged: usize, bytes: &[u8], name: &str) -> Result<String, MergeError> {
        let (_, _, parts) = reference();
        let dir = tempfile::tempdir().unwrap();
        let paths: Vec<PathBuf> = (0..3)
            .map(|k| {
                let path = if k == damaged {
                    dir.path().join(name)
                } else {
                    dir.path().join(format!("b.shard-{k}-of-3.part"))
                };
                std::fs::write(&path, if k == damaged { bytes } else { &parts[k][..] }).unwrap();
                path
            })
            .collect();
        let checked = shard::check_parts(&paths, false)?;
        let merged = shard::merge(&checked)?;
        Ok(format!("{:?}", written(merged.as_ref())))
    }

    /// The refusal names the damaged file.
    fn names_the_file(e: &MergeError, name: &str) -> bool {
        e.to_string().contains(name)
    }

    #[test]
    fn whole_parts_merge_and_a_renamed_or_huge_one_is_refused() {
        let (_, whole, parts) = reference();
        assert_eq!(
            &merge_with(1, &parts[1], "b.shard-1-of-3.part").unwrap(),
            whole
        );
        // Shard 1's part under shard 2's name (and shard 2's nowhere).
        let e = merge_with(2, &parts[1], "b.shard-2-of-3.part").unwrap_err();
        assert!(
            e.to_string()
                .contains("its name says shard 2/3, its header shard 1/3"),
            "{e}"
        );
        // A first record claiming 2^60 bytes.
        let mut huge = parts[0].clone();
        huge[..8].copy_from_slice(&(1u64 << 60).to_le_bytes());
        let e = merge_with(0, &huge, "b.shard-0-of-3.part").unwrap_err();
        assert!(
            matches!(e, MergeError::NotAPart { .. }) && names_the_file(&e, "b.shard-0-of-3.part"),
            "{e}"
        );
        assert!(e.to_string().contains("cut short"), "{e}");
        // A part of another experiment's header with this one's units: the spec differs.
        let other = fig2b_plane(210.0, 6, 5).validate().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let foreign = std::fs::read(&write_parts(&other, 3, dir.path())[0]).unwrap();
        let e = merge_with(0, &foreign, "b.shard-0-of-3.part").unwrap_err();
        assert!(e.to_string().contains("specs differ"), "{e}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        #[test]
        fn a_part_cut_anywhere_is_refused_by_name(part in 0usize..3, cut in any::<prop::sample::Index>()) {
            let (_, _, parts) = reference();
            let cut = cut.index(parts[part].len());
            let name = format!("b.shard-{part}-of-3.part");
            let e = merge_with(part, &parts[part][..cut], &name).unwrap_err();
            prop_assert!(names_the_file(&e, &name), "{}", e);
        }

        #[test]
        fn a_part_with_a_byte_flipped_is_refused_by_name(
            part in 0usize..3,
            at in any::<prop::sample::Index>(),
            flip in 1u8..=255,
        ) {
            let (_, whole, parts) = reference();
            let mut bytes = parts[part].clone();
            let at = at.index(bytes.len());
            bytes[at] ^= flip;
            let name = format!("b.shard-{part}-of-3.part");
            match merge_with(part, &bytes, &name) {
                Err(e) => prop_assert!(
                    names_the_file(&e, &name) || matches!(e, MergeError::Mismatch { .. } | MergeError::Duplicate { .. }),
                    "{}", e
                ),
                // Never a different result.
                Ok(merged) => prop_assert_eq!(&merged, whole, "a flip at {} was merged", at),
            }
        }
    }
}
