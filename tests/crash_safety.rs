//! Every writer is crash-safe: an experiment killed with SIGKILL at dozens of seeded random
//! instants — while it computes and keeps its checkpoint, and while it writes its outputs —
//! never leaves a torn file under a final name: each of its outputs (the CSV tables, the PNG,
//! the JSON document, the recording, a shard's part) is there whole, byte for byte the
//! uninterrupted run's (a recording: as the official reader reads it), or not there at all,
//! the ones there being the first it writes, and the checkpoint kept until all are there; and
//! `--resume` from whatever each kill left ends with the uninterrupted run's files, no
//! checkpoint and no temporary file left.

mod common;

use common::{
    assert_rerun_verifies, output_of, pitchroll, recording_contents, signal, succeeded, temp_dir,
    COMMAND_DEADLINE,
};
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// A seeded pseudo-random source (xorshift64*): the kill instants, the same on every run.
struct Draws(u64);

impl Draws {
    /// A fraction uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// An experiment command and the files it writes.
struct Writer<'a> {
    /// The command, without its output flags.
    args: &'a [&'a str],
    /// The output flags, `{dir}` standing for the folder written into.
    outputs: &'a [&'a str],
    /// The files written, relative to the folder, in the order they are written (the
    /// checkpoint is removed once they all are).
    files: &'a [&'a str],
    /// How many of the kills must have left a checkpoint holding units, for the resumes to
    /// take (units reach the checkpoint every second, or as their block of runs finishes).
    resumes_with_units: usize,
}

impl Writer<'_> {
    fn command(&self, dir: &Path) -> Vec<String> {
        let dir = dir.to_str().unwrap();
        self.args
            .iter()
            .map(|a| a.to_string())
            .chain(self.outputs.iter().map(|o| o.replace("{dir}", dir)))
            .collect()
    }

    fn spawn(&self, dir: &Path) -> Child {
        pitchroll()
            .args(self.command(dir))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap()
    }
}

/// Whether an output is being written in `dir`: a file under its temporary name that is not
/// the checkpoint's (whose header is created, whole, when the run starts).
fn writing_outputs(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().any(|e| {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        name.ends_with(".partial") && !name.contains(".checkpoint")
    })
}

/// Waits until `child`, writing into `dir`, ends or `until` holds (checked every millisecond,
/// at most [`COMMAND_DEADLINE`]); whether it still runs, and whether its checkpoint was seen in
/// `dir` meanwhile.
fn running_until(child: &mut Child, dir: &Path, until: impl Fn() -> bool) -> (bool, bool) {
    let started = Instant::now();
    let mut checkpoint_seen = false;
    loop {
        checkpoint_seen |= has_checkpoint(dir);
        if child.try_wait().unwrap().is_some() {
            return (false, checkpoint_seen);
        }
        if until() {
            return (true, checkpoint_seen);
        }
        assert!(
            started.elapsed() < COMMAND_DEADLINE,
            "the run neither ended nor got there within {COMMAND_DEADLINE:?}"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// What a file holds, as compared: a recording by the official reader's items, any other file
/// by its bytes.
#[derive(PartialEq)]
enum Contents {
    Recording(Vec<String>),
    Bytes(Vec<u8>),
}

impl Contents {
    fn of(path: &Path) -> Self {
        if path.extension().is_some_and(|e| e == "rrd") {
            assert_rerun_verifies(path);
            Self::Recording(recording_contents(path))
        } else {
            Self::Bytes(std::fs::read(path).unwrap())
        }
    }
}

/// Asserts that every file of `writer` in `dir` holds what `whole` (the whole run's, in the
/// order of `writer.files`) does.
fn same_files(writer: &Writer, dir: &Path, whole: &[Contents], when: &str) {
    for (file, whole) in writer.files.iter().zip(whole) {
        assert!(
            Contents::of(&dir.join(file)) == *whole,
            "{when}: {file} is not the whole run's"
        );
    }
}

/// Whether the checkpoint is in `dir`.
fn has_checkpoint(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().any(|e| {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        name.ends_with(".checkpoint")
    })
}

/// What a kill left in `dir`, checked against what is allowed: the outputs there are the first
/// ones `writer` writes, each the whole run's (`whole`); the checkpoint, if it was seen before
/// the kill (`checkpointed`), is still there unless every output is; anything under a
/// temporary name is an output's still to write or the checkpoint's. Whether the kill came
/// while the outputs were written: some there but not all, or one under its temporary name.
fn check_what_a_kill_left(
    writer: &Writer,
    dir: &Path,
    whole: &[Contents],
    checkpointed: bool,
    when: &str,
) -> bool {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let there = |name: &str| names.iter().any(|n| n == name);
    let written = writer.files.iter().take_while(|f| there(f)).count();
    let (done, missing) = writer.files.split_at(written);
    assert!(
        missing.iter().all(|f| !there(f)),
        "{when}: {missing:?} are not all missing, though {:?} is: {names:?}",
        missing.first()
    );
    same_files(
        &Writer {
            files: done,
            ..*writer
        },
        dir,
        whole,
        when,
    );
    if checkpointed && written < writer.files.len() {
        assert!(
            has_checkpoint(dir),
            "{when}: outputs missing, the checkpoint gone: {names:?}"
        );
    }
    let partials: Vec<&String> = names.iter().filter(|n| n.ends_with(".partial")).collect();
    assert!(
        partials.iter().all(|p| {
            p.ends_with(".checkpoint.partial")
                || missing
                    .iter()
                    .any(|f| p.strip_suffix(".partial") == Some(f))
        }),
        "{when}: temporary files not of an output still to write: {partials:?}"
    );
    (written > 0 && written < writer.files.len())
        || partials.iter().any(|p| !p.contains(".checkpoint"))
}

/// Runs `writer` whole, then `kills` times from scratch, each killed with SIGKILL (a kill that
/// found the run already ended is drawn again): two in three at an instant drawn from `seed`
/// over the whole run's duration, one in three once it has begun writing its outputs, after a
/// drawn delay of up to 20 ms. After each kill every file present is the whole run's; then
/// `--resume` ends with every file the whole run's and nothing else left.
fn survives_kills(writer: &Writer, seed: u64, kills: usize) {
    let whole_dir = temp_dir();
    let started = Instant::now();
    succeeded(&output_of(
        pitchroll().args(writer.command(whole_dir.path())),
    ));
    let span = started.elapsed();
    let whole: Vec<Contents> = writer
        .files
        .iter()
        .map(|file| Contents::of(&whole_dir.path().join(file)))
        .collect();
    let mut draws = Draws(seed);
    let (mut killed, mut attempts, mut while_writing) = (0, 0, 0);
    // Kills that came while the outputs were written, and kills after which the resume took
    // units from the checkpoint.
    let (mut mid_writing, mut resumed_units) = (0, 0);
    while killed < kills {
        attempts += 1;
        assert!(
            attempts <= 3 * kills,
            "only {killed} of {attempts} kills came before the run ended"
        );
        let dir = temp_dir();
        let mut child = writer.spawn(dir.path());
        let in_writing = attempts % 3 == 0;
        let ((running, seen), when) = if in_writing {
            let watched = running_until(&mut child, dir.path(), || writing_outputs(dir.path()));
            let delay = Duration::from_secs_f64(0.02 * draws.unit());
            std::thread::sleep(delay);
            (
                watched,
                format!("killed {delay:?} into writing its outputs"),
            )
        } else {
            let at = span.mul_f64(draws.unit());
            let deadline = Instant::now() + at;
            let watched = running_until(&mut child, dir.path(), || Instant::now() >= deadline);
            (watched, format!("killed {at:?} after its start"))
        };
        // The checkpoint, once there, stays until every output is written.
        let checkpointed = seen || has_checkpoint(dir.path());
        if running && child.try_wait().unwrap().is_none() {
            signal("-KILL", child.id());
        }
        let status = common::kill_and_reap(child);
        if status.success() {
            continue;
        }
        killed += 1;
        while_writing += usize::from(in_writing);
        mid_writing += usize::from(check_what_a_kill_left(
            writer,
            dir.path(),
            &whole,
            checkpointed,
            &when,
        ));
        let mut resume = writer.command(dir.path());
        resume.push("--resume".into());
        let resumed = succeeded(&output_of(pitchroll().args(&resume)));
        resumed_units +=
            usize::from(resumed.contains("resuming: ") && !resumed.contains("resuming: 0 of"));
        same_files(writer, dir.path(), &whole, &format!("resumed, {when}"));
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|name| name.ends_with(".partial") || name.ends_with(".checkpoint"))
            .collect();
        assert!(left.is_empty(), "{when}: left behind {left:?}");
    }
    eprintln!(
        "{}: {killed} kills in {attempts} attempts ({while_writing} once it began writing the \
         outputs, {mid_writing} while it wrote them; {resumed_units} resumed units from the \
         checkpoint); the whole run {span:?}",
        writer.args.join(" ")
    );
    // The scenarios named happened: kills while the outputs were being written (most of the
    // third of the kills aimed there), and resumes from a checkpoint that held units.
    assert!(
        mid_writing >= kills / 6,
        "only {mid_writing} of {killed} kills came while the outputs were written"
    );
    assert!(
        resumed_units >= writer.resumes_with_units,
        "only {resumed_units} of {killed} resumes took units from the checkpoint"
    );
}

#[test]
fn a_basins_tables_figure_recording_and_checkpoint_survive_two_dozen_kills() {
    survives_kills(
        &Writer {
            args: &["basin", "--res", "40x40", "--t-end", "300"],
            outputs: &[
                "--csv",
                "{dir}/b.csv",
                "--png",
                "{dir}/b.png",
                "--rrd",
                "{dir}/b.rrd",
            ],
            files: &["b.csv", "b.attractors.csv", "b.png", "b.rrd"],
            // Its work takes seconds: most kills come after its first units (19 of 24 on
            // 2026-12-24, on a loaded machine).
            resumes_with_units: 8,
        },
        0xC0FF_EE01,
        24,
    );
}

#[test]
fn a_shards_part_rows_recording_and_checkpoint_survive_two_dozen_kills() {
    survives_kills(
        &Writer {
            args: &[
                "basin", "--res", "48x48", "--t-end", "300", "--shard", "1/2",
            ],
            outputs: &["--csv", "{dir}/s.csv"],
            files: &[
                "s.shard-1-of-2.part",
                "s.shard-1-of-2.csv",
                "s.shard-1-of-2.attractors.csv",
                "s.shard-1-of-2.rrd",
            ],
            // Its work takes under a second: its units reach the checkpoint as it writes its
            // outputs (2 of 24 kills found them there on 2026-12-24). The basin above resumes.
            resumes_with_units: 0,
        },
        0xC0FF_EE02,
        24,
    );
}

#[test]
fn a_transient_studys_json_tables_figure_and_recording_survive_two_dozen_kills() {
    survives_kills(
        &Writer {
            args: &[
                "transient",
                "--omega2",
                "0.46",
                "--f1",
                "0.008",
                "--n",
                "200",
                "--t-end",
                "300",
            ],
            outputs: &[
                "--json",
                "{dir}/t.json",
                "--csv",
                "{dir}/t.csv",
                "--png",
                "{dir}/t.png",
                "--rrd",
                "{dir}/t.rrd",
            ],
            files: &[
                "t.csv",
                "t.attractors.csv",
                "t.survival.csv",
                "t.escape.csv",
                "t.saddle.csv",
                "t.png",
                "t.rrd",
                "t.json",
            ],
            // Its 200 runs are one block, done as it starts writing its outputs: their units
            // reach the checkpoint only then (no kill of 24 found them there on 2026-12-24).
            resumes_with_units: 0,
        },
        0xC0FF_EE03,
        24,
    );
}
