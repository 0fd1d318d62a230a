//! Hours of work survive a kill: an experiment killed with SIGKILL at a random instant leaves
//! its finished units in its checkpoint and no torn output; the same command with `--resume`
//! continues from it, runs only what was not done, and writes the outputs of a run never
//! interrupted, byte for byte (its recording by the official reader's items). Ctrl-C prints the
//! command that resumes; checkpoints that are not this experiment's are refused by name.

mod common;

use common::{
    output_of, path_in, pitchroll, recording_contents, refused, signal, succeeded, temp_dir,
    wait_at_most, Ended, COMMAND_DEADLINE, EVENT_DEADLINE,
};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::Duration;

/// Waits for `child` to end (at most [`COMMAND_DEADLINE`]): how it ended, with the CPU time it
/// used.
fn measure(child: Child) -> Ended {
    let ended = wait_at_most(child, COMMAND_DEADLINE);
    assert!(
        !ended.killed,
        "ran past {COMMAND_DEADLINE:?}:\n{}",
        ended.stderr()
    );
    ended
}

/// Starts pitchroll with `args`, its standard error piped (reaped by [`measure`]).
fn start(args: &[String]) -> Child {
    pitchroll()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("pitchroll starts")
}

/// A seeded pseudo-random source (xorshift64*): the kill instants, the same on every run.
struct Draws(u64);

impl Draws {
    /// A duration uniform in `[0, most)`.
    fn up_to(&mut self, most: Duration) -> Duration {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let unit = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        most.mul_f64(unit)
    }
}

/// The whole records of the checkpoint at `path` (none if there is none): its header, then a
/// record for each batch of units. Each record is its length (8 bytes, little-endian), a 4-byte
/// checksum and its bytes; a record cut short at the end is not counted.
fn records(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap_or_default();
    let (mut at, mut whole) = (0, 0);
    while let Some(length) = bytes.get(at..at + 8) {
        let length = u64::from_le_bytes(length.try_into().unwrap()) as usize;
        at += 12 + length;
        if at > bytes.len() {
            break;
        }
        whole += 1;
    }
    whole
}

/// The size of the file at `path` in bytes (0 if there is none).
fn size(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

/// Runs `args` to its end like [`measure`], watching its checkpoint `checkpoint`: how it ended,
/// and the largest size the checkpoint reached before it was removed (sampled every 10 ms,
/// its whole work within a second's batch).
fn measure_watching(args: &[String], checkpoint: &Path) -> (Ended, u64) {
    let done = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|scope| {
        let watcher = scope.spawn(|| {
            let mut largest = 0;
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                largest = largest.max(size(checkpoint));
                std::thread::sleep(Duration::from_millis(10));
            }
            largest
        });
        let ended = measure(start(args));
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        (ended, watcher.join().unwrap())
    })
}

/// Starts `args`, waits until its checkpoint `checkpoint` holds more records than the
/// `records_before` that were there when it started (it has appended units of its own) and
/// at least `bytes` bytes (so much of the work done, however loaded the machine), then kills
/// it with SIGKILL after a further delay drawn from `draws` below `most`; asserts it was still
/// running (the kill came mid-work) and that none of `outputs` exists, torn or whole. The
/// checkpoint's records after the kill.
fn kill_mid_work(
    args: &[String],
    checkpoint: &Path,
    (records_before, bytes): (usize, u64),
    outputs: &[PathBuf],
    draws: &mut Draws,
    most: Duration,
) -> usize {
    let mut child = start(args);
    // The header and a batch of units, or a batch more than the last kill left.
    let wanted = records_before.max(1) + 1;
    common::wait_for(EVENT_DEADLINE, "new units in the checkpoint", || {
        (records(checkpoint) >= wanted && size(checkpoint) >= bytes)
            || !matches!(child.try_wait(), Ok(None))
    });
    assert!(
        child.try_wait().unwrap().is_none(),
        "{args:?} ended before its checkpoint held new units and {bytes} bytes"
    );
    let delay = draws.up_to(most);
    std::thread::sleep(delay);
    assert!(
        child.try_wait().unwrap().is_none(),
        "{args:?} finished within {delay:?} of its new units: the kill must come mid-work"
    );
    signal("-KILL", child.id());
    let killed = measure(child);
    assert!(!killed.output.status.success());
    for output in outputs {
        assert!(
            !output.exists(),
            "{} exists after a kill {delay:?} after the new units",
            output.display()
        );
    }
    let left = records(checkpoint);
    assert!(
        left >= wanted,
        "the kill leaves the checkpoint with its new units: {left} records"
    );
    left
}

/// `args` with the outputs `dir/STEM.{csv,png,rrd}`.
fn with_outputs(args: &[&str], dir: &Path, stem: &str) -> Vec<String> {
    let at = |ext: &str| {
        dir.join(format!("{stem}.{ext}"))
            .to_str()
            .unwrap()
            .to_owned()
    };
    let mut all: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    for (flag, ext) in [("--csv", "csv"), ("--png", "png"), ("--rrd", "rrd")] {
        all.push(flag.into());
        all.push(at(ext));
    }
    all
}

/// Runs `args` whole into `dir/whole.*`, and killed mid-work (`kills` times at random instants
/// drawn from `seed`, each time resumed from what the last kill left) into `dir/cut.*`, then
/// resumed to the end: the resumed outputs — the main table and the companions `tables`, the
/// figure, the recording — are the whole run's; the checkpoint is gone; and the last resume ran
/// only what was not done: it took `U` of the `N` units from the checkpoint, and its CPU time is
/// below the whole run's less half the share `U/N` it took (the other half a margin for a
/// loaded machine's noise, and for units that differ in cost). Kill `i` of `k` comes once the
/// checkpoint holds `i/(2k)` of the bytes the whole run's held at most, and a random delay
/// below a second after: about half the work is done before the last resume, however loaded
/// the machine.
fn killed_and_resumed_equals_whole(args: &[&str], tables: &[&str], seed: u64, kills: usize) {
    let dir = temp_dir();
    let (whole, whole_bytes) = measure_watching(
        &with_outputs(args, dir.path(), "whole"),
        &path_in(&dir, "whole.checkpoint"),
    );
    let stderr = succeeded(&whole.output);
    assert!(
        stderr.contains("checkpoint") && stderr.contains("(a new checkpoint)"),
        "the first lines name the checkpoint: {stderr}"
    );
    assert!(
        !path_in(&dir, "whole.checkpoint").exists(),
        "removed once the outputs are whole"
    );

    let cut = with_outputs(args, dir.path(), "cut");
    let checkpoint = path_in(&dir, "cut.checkpoint");
    let outputs: Vec<PathBuf> = ["csv", "png", "rrd"]
        .iter()
        .map(|ext| path_in(&dir, &format!("cut.{ext}")))
        .collect();
    let mut draws = Draws(seed);
    let resume: Vec<String> = cut.iter().cloned().chain(["--resume".into()]).collect();
    let mut left = 0;
    for kill in 0..kills {
        let args = if kill == 0 { &cut } else { &resume };
        let bytes = whole_bytes * (kill as u64 + 1) / (2 * kills as u64);
        left = kill_mid_work(
            args,
            &checkpoint,
            (left, bytes),
            &outputs,
            &mut draws,
            Duration::from_secs(1),
        );
    }
    let resumed = measure(start(&resume));
    let stderr = succeeded(&resumed.output);
    assert!(stderr.contains("resuming: "), "{stderr}");
    for table in tables {
        let name = |stem: &str| path_in(&dir, &format!("{stem}{table}.csv"));
        let (a, b) = (
            std::fs::read(name("whole")).unwrap(),
            std::fs::read(name("cut")).unwrap(),
        );
        assert!(a.len() > 100);
        assert!(
            a == b,
            "the resumed {table} table differs from the whole run's"
        );
    }
    assert!(
        std::fs::read(path_in(&dir, "whole.png")).unwrap()
            == std::fs::read(path_in(&dir, "cut.png")).unwrap(),
        "the resumed figure differs"
    );
    common::assert_rerun_verifies(&path_in(&dir, "cut.rrd"));
    assert!(
        recording_contents(&path_in(&dir, "whole.rrd"))
            == recording_contents(&path_in(&dir, "cut.rrd")),
        "the resumed recording differs"
    );
    assert!(!checkpoint.exists(), "the checkpoint is removed at the end");
    let (taken, of) = units_resumed(&stderr);
    assert!(
        4 * taken >= of,
        "the kills left {taken} of {of} units done: too few to tell a resume from a rerun"
    );
    let bound = whole.cpu.mul_f64(1.0 - taken as f64 / (2 * of) as f64);
    assert!(
        resumed.cpu < bound,
        "the resume, with {taken} of {of} units done, used {:?} of CPU; the whole run {:?} \
         (bound {bound:?})",
        resumed.cpu,
        whole.cpu
    );
}

/// The units a resumed run took from its checkpoint, and the units in all, from its line
/// "resuming: U of N units (P points) done before".
fn units_resumed(stderr: &str) -> (usize, usize) {
    let line = stderr
        .lines()
        .find_map(|line| line.split_once("resuming: ").map(|(_, rest)| rest))
        .unwrap_or_else(|| panic!("no resuming line in: {stderr}"));
    let words: Vec<&str> = line.split_whitespace().collect();
    match words[..] {
        [taken, "of", of, "units", ..] => (taken.parse().unwrap(), of.parse().unwrap()),
        _ => panic!("unexpected resuming line: {line}"),
    }
}

#[test]
fn a_basin_killed_at_a_random_instant_resumes_to_the_uninterrupted_outputs() {
    // The acceptance case: 60 × 60 cells, T = 3000, killed twice.
    killed_and_resumed_equals_whole(
        &["basin", "--res", "60x60"],
        &["", ".attractors"],
        0x5EED_0001,
        2,
    );
}

#[test]
fn a_sweep_an_atlas_and_an_integrity_study_killed_resume_to_their_uninterrupted_outputs() {
    killed_and_resumed_equals_whole(
        &[
            "sweep",
            "--param",
            "omega2",
            "--from",
            "0.40",
            "--to",
            "0.60",
            "--points",
            "1200",
            "--full-length",
        ],
        &[""],
        0x5EED_0002,
        1,
    );
    killed_and_resumed_equals_whole(
        &[
            "atlas",
            "--x",
            "omega2:0.44:0.56:48",
            "--y",
            "f1:0.002:0.02:48",
            "--full-length",
        ],
        &[""],
        0x5EED_0003,
        1,
    );
    killed_and_resumed_equals_whole(
        &[
            "integrity",
            "--param",
            "f1",
            "--from",
            "0.002",
            "--to",
            "0.006",
            "--points",
            "3",
            "--res",
            "28x28",
        ],
        &[""],
        0x5EED_0004,
        1,
    );
}

#[test]
fn ctrl_c_prints_the_command_that_resumes_and_that_command_finishes_the_work() {
    // A basin (units: cells, thousands to a block) and a seaway study (units: realisations,
    // each a plain run in an irregular sea, a few to a block).
    let cases: [(&[&str], &[&str]); 2] = [
        (
            &["basin", "--res", "48x48", "--t-end", "2000"],
            &["csv", "attractors.csv", "png"],
        ),
        (
            &[
                "seaway",
                "--fs",
                "0.03",
                "--peak",
                "1.02",
                "--components",
                "100",
                "--realisations",
                "96",
                "--t-end",
                "1000",
                "--self-check",
                "10",
            ],
            &[
                "csv",
                "exposure.csv",
                "survival.csv",
                "upcrossings.csv",
                "selfcheck.csv",
                "spectra.csv",
                "png",
            ],
        ),
    ];
    for (args, files) in cases {
        let dir = temp_dir();
        let whole = with_outputs(args, dir.path(), "whole");
        succeeded(&output_of(pitchroll().args(&whole)));
        let cut = with_outputs(args, dir.path(), "cut");
        let checkpoint = path_in(&dir, "cut.checkpoint");
        let mut child = start(&cut);
        common::wait_for(EVENT_DEADLINE, "units in the checkpoint", || {
            records(&checkpoint) >= 2 || !matches!(child.try_wait(), Ok(None))
        });
        signal("-INT", child.id());
        let stopped = measure(child);
        let stderr = stopped.stderr();
        assert_eq!(
            stopped.output.status.code(),
            Some(130),
            "{args:?}: {stderr}"
        );
        let (_, command) = stderr
            .split_once("continue with:\n  ")
            .unwrap_or_else(|| panic!("no resume command in: {stderr}"));
        let command = command.lines().next().unwrap();
        assert!(command.ends_with(" --resume"), "{command}");
        // The command, as a user pastes it into a shell.
        let resumed = output_of(std::process::Command::new("sh").args(["-c", command]));
        let stderr = succeeded(&resumed);
        assert!(stderr.contains("resuming: "), "{stderr}");
        for file in files {
            assert!(
                std::fs::read(path_in(&dir, &format!("whole.{file}"))).unwrap()
                    == std::fs::read(path_in(&dir, &format!("cut.{file}"))).unwrap(),
                "{args:?}: the resumed {file} differs"
            );
        }
        assert!(!checkpoint.exists());
    }
}

#[test]
fn checkpoints_that_are_not_this_experiments_are_refused_by_name() {
    let dir = temp_dir();
    let basin = |f1: &str| with_outputs(&["basin", "--res", "40x40", "--f1", f1], dir.path(), "b");
    let resuming = |f1: &str| [basin(f1), vec!["--resume".to_owned()]].concat();
    let checkpoint = path_in(&dir, "b.checkpoint");
    let csv = path_in(&dir, "b.csv");
    // --resume with nothing to resume starts afresh, and says so.
    let fresh = succeeded(&output_of(pitchroll().args(resuming("0.004"))));
    assert!(
        fresh.contains("no checkpoint to resume: starting afresh"),
        "{fresh}"
    );
    let whole = std::fs::read(&csv).unwrap();
    // A checkpoint left by a killed run of this experiment.
    kill_mid_work(
        &basin("0.004"),
        &checkpoint,
        (0, 0),
        &[],
        &mut Draws(1),
        Duration::ZERO,
    );
    let left = std::fs::read(&checkpoint).unwrap();
    let stderr = refused(
        &output_of(pitchroll().args(basin("0.004"))),
        "b.checkpoint exists",
    );
    assert!(stderr.contains("--resume"), "{stderr}");
    let stderr = refused(
        &output_of(pitchroll().args(resuming("0.005"))),
        "is not a checkpoint of this experiment",
    );
    assert!(stderr.contains("spec"), "{stderr}");
    assert!(
        std::fs::read(&checkpoint).unwrap() == left,
        "a refused checkpoint is left as it was"
    );
    // A damaged one: a byte flipped inside its header.
    let mut bytes = left.clone();
    bytes[40] ^= 0x55;
    std::fs::write(&checkpoint, &bytes).unwrap();
    refused(
        &output_of(pitchroll().args(resuming("0.004"))),
        "is not a usable checkpoint",
    );
    // Cut inside its last record: the torn end is dropped and run again, and the outputs are
    // the whole run's.
    std::fs::write(&checkpoint, &left[..left.len() - 7]).unwrap();
    std::fs::remove_file(&csv).unwrap();
    let stderr = succeeded(&output_of(pitchroll().args(resuming("0.004"))));
    assert!(stderr.contains("its last record was torn"), "{stderr}");
    assert!(std::fs::read(&csv).unwrap() == whole);
    assert!(!checkpoint.exists());
}
