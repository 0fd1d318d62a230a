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
    /// Whether units reach its checkpoint while it runs (every second, as the basin's do),
    /// not only as its one block of runs finishes: then a third of the kills come once the
    /// checkpoint is there, and each of their resumes must take units from it.
    journals_while_running: bool,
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

/// Whether the writing of the outputs has begun in `dir`: the first of them is there under its
/// own name. (Not a file under a temporary name: before any work, the run checks that each
/// output can be written by creating its temporary file and removing it at once.)
fn writing_began(writer: &Writer, dir: &Path) -> bool {
    dir.join(writer.files[0]).exists()
}

/// Where in a run a kill is aimed.
#[derive(Clone, Copy, PartialEq)]
enum Aim {
    /// At an instant drawn over the whole run's duration.
    Anywhere,
    /// A drawn 5–25 ms after the checkpoint appeared: it is created with the first batch of
    /// units (its header written and renamed, then the batch's record appended at once).
    UnitsJournaled,
    /// At an instant drawn over the time the whole run took to write its outputs after the
    /// first, once that first one is written.
    Writing,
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
/// found the run already ended is aimed the same way and drawn again, one at the writing over
/// half the span), aimed in turn ([`Aim`]): at an instant drawn
/// from `seed` over the whole run's duration; once its checkpoint holds units (if the writer
/// journals while it runs; else anywhere again); once it has written its first output. After
/// each kill every file present is the whole run's; then `--resume` ends with every file the
/// whole run's and nothing else left, and after a kill once units were journaled, it says it
/// took units from the checkpoint.
fn survives_kills(writer: &Writer, seed: u64, kills: usize) {
    let whole_dir = temp_dir();
    let started = Instant::now();
    let mut child = writer.spawn(whole_dir.path());
    // How long it takes to write its outputs after the first one: the kills aimed at the
    // writing are drawn over that time, on a fast machine or a slow one.
    let (writing, _) = running_until(&mut child, whole_dir.path(), || {
        writing_began(writer, whole_dir.path())
    });
    let first_written_at = started.elapsed();
    let ended = common::wait_at_most(child, COMMAND_DEADLINE);
    assert!(
        ended.output.status.success() && !ended.killed,
        "the whole run failed ({}, killed at the deadline: {})",
        ended.output.status,
        ended.killed
    );
    let span = started.elapsed();
    assert!(writing, "the whole run was never seen writing its outputs");
    let writing_time = span - first_written_at;
    let whole: Vec<Contents> = writer
        .files
        .iter()
        .map(|file| Contents::of(&whole_dir.path().join(file)))
        .collect();
    let mut draws = Draws(seed);
    // The span the kills aimed at the writing are drawn over: halved each time one finds the
    // run ended (its writing went faster than the whole run's did, on a machine less loaded).
    let mut writing_span = writing_time;
    let (mut killed, mut attempts, mut while_writing) = (0, 0, 0);
    // Kills that came while the outputs were written, and kills after which the resume took
    // units from the checkpoint.
    let (mut mid_writing, mut resumed_units, mut aimed_at_units) = (0, 0, 0);
    while killed < kills {
        attempts += 1;
        assert!(
            attempts <= 3 * kills,
            "only {killed} of {attempts} kills came before the run ended"
        );
        let dir = temp_dir();
        let mut child = writer.spawn(dir.path());
        // Aimed by the kill it is to be, so that one that finds the run ended is aimed the
        // same way again.
        let aim = match killed % 3 {
            2 => Aim::Writing,
            1 if writer.journals_while_running => Aim::UnitsJournaled,
            _ => Aim::Anywhere,
        };
        let ((running, seen), when) = match aim {
            Aim::Writing => {
                let watched =
                    running_until(&mut child, dir.path(), || writing_began(writer, dir.path()));
                let delay = writing_span.mul_f64(draws.unit());
                std::thread::sleep(delay);
                (
                    watched,
                    format!("killed {delay:?} into writing its outputs"),
                )
            }
            Aim::UnitsJournaled => {
                let watched = running_until(&mut child, dir.path(), || has_checkpoint(dir.path()));
                let delay = Duration::from_secs_f64(0.005 + 0.02 * draws.unit());
                std::thread::sleep(delay);
                (
                    watched,
                    format!("killed {delay:?} after its checkpoint appeared"),
                )
            }
            Aim::Anywhere => {
                let at = span.mul_f64(draws.unit());
                let deadline = Instant::now() + at;
                let watched = running_until(&mut child, dir.path(), || Instant::now() >= deadline);
                (watched, format!("killed {at:?} after its start"))
            }
        };
        // The checkpoint, once there, stays until every output is written.
        let checkpointed = seen || has_checkpoint(dir.path());
        if running && child.try_wait().unwrap().is_none() {
            signal("-KILL", child.id());
        }
        let status = common::kill_and_reap(child);
        if status.success() {
            if aim == Aim::Writing {
                writing_span /= 2;
            }
            continue;
        }
        killed += 1;
        while_writing += usize::from(aim == Aim::Writing);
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
        let took_units = resumed.contains("resuming: ") && !resumed.contains("resuming: 0 of");
        assert!(
            took_units || aim != Aim::UnitsJournaled,
            "{when}: the resume took no units from the checkpoint: {resumed}"
        );
        resumed_units += usize::from(took_units);
        aimed_at_units += usize::from(aim == Aim::UnitsJournaled);
        same_files(writer, dir.path(), &whole, &format!("resumed, {when}"));
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|name| name.ends_with(".partial") || name.ends_with(".checkpoint"))
            .collect();
        assert!(left.is_empty(), "{when}: left behind {left:?}");
    }
    eprintln!(
        "{}: {killed} kills in {attempts} attempts ({while_writing} once it had written its first \
         output, {mid_writing} while it wrote the others; {aimed_at_units} once the checkpoint held \
         units; {resumed_units} resumes took units from it); the whole run {span:?}, its \
         writing {writing_time:?}",
        writer.args.join(" ")
    );
    // The scenarios named happened: kills while the outputs were being written (most of the
    // third of the kills aimed there), and resumes from a checkpoint that held units.
    assert!(
        mid_writing >= kills / 6,
        "only {mid_writing} of {killed} kills came while the outputs were written"
    );
    if writer.journals_while_running {
        assert!(
            aimed_at_units >= kills / 4,
            "only {aimed_at_units} of {killed} kills came once the checkpoint held units"
        );
    }
}

#[test]
fn a_basins_tables_figure_recording_and_checkpoint_survive_two_dozen_kills() {
    survives_kills(
        &Writer {
            args: &["basin", "--res", "40x40", "--t-end", "500"],
            outputs: &[
                "--csv",
                "{dir}/b.csv",
                "--png",
                "{dir}/b.png",
                "--rrd",
                "{dir}/b.rrd",
            ],
            files: &["b.csv", "b.attractors.csv", "b.png", "b.rrd"],
            // Its work takes seconds (1.9 s alone on 2026-12-24), its units reach the checkpoint
            // every second.
            journals_while_running: true,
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
            journals_while_running: false,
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
            journals_while_running: false,
        },
        0xC0FF_EE03,
        24,
    );
}
