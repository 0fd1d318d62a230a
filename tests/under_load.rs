//! Bounds that hold on a loaded machine: every core busy twice over, as under a parallel
//! build. Its own test binary, so that the load it makes reaches no other test's timing.

mod common;

use common::{measure, path_in, pitchroll, temp_dir, MachineLoad};

#[test]
fn a_run_that_outpaces_its_file_keeps_bounded_memory_on_a_loaded_machine() {
    // Every step logged: the run makes samples faster than the file's writer encodes them,
    // and only back-pressure from the writer bounds what waits for it (before it was bounded
    // in bytes, 48 MB at T = 2000 and 184–208 MB at T = 8000, the more the slower the writer).
    let dir = temp_dir();
    let _load = MachineLoad::start();
    let dense_run = |t_end: &str| {
        let rrd = path_in(&dir, &format!("dense{t_end}.rrd"));
        let ended = measure(
            pitchroll()
                .args(["run", "--t-end", t_end, "--log-every", "1", "--rrd"])
                .arg(&rrd),
        );
        let status = ended.output.status;
        assert!(status.success(), "run --t-end {t_end}: {status:?}");
        let written = std::fs::metadata(&rrd).unwrap().len();
        std::fs::remove_file(&rrd).unwrap();
        (ended.peak_memory, written)
    };
    let (short_peak, short_file) = dense_run("2000");
    let (long_peak, long_file) = dense_run("8000");
    eprintln!(
        "every step logged, machine loaded: T = 2000: {:.1} MB peak ({:.0} MB file); \
         T = 8000: {:.1} MB peak ({:.0} MB file)",
        short_peak as f64 / 1e6,
        short_file as f64 / 1e6,
        long_peak as f64 / 1e6,
        long_file as f64 / 1e6
    );
    assert!(
        long_file > 3 * short_file,
        "{short_file} → {long_file} bytes"
    );
    assert!(long_peak < 64_000_000, "peak {long_peak} bytes");
    // What grows is the file's index (its footer), about 2 KB a chunk.
    assert!(
        long_peak < short_peak + 8_000_000,
        "memory grows with the run: {short_peak} → {long_peak}"
    );
}
