"""Long calls behave as Python users expect, and bad input is refused before any work."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import pitchroll
from pitchroll import InvalidInput

# About a second or two of work on 2 cores; cells that settle early end early.
LONG_BASIN = dict(omega2=0.46, res=(60, 60), t_end=3000.0, full_length=True)


def test_the_gil_is_released_while_the_library_works():
    # While a long call runs in one thread, the main thread keeps running Python.
    done = threading.Event()
    worker = threading.Thread(
        target=lambda: (pitchroll.basin(**LONG_BASIN, threads=1), done.set())
    )
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert ticks > 100, f"the main thread ran {ticks} times during the call"


def test_two_threads_calls_overlap():
    small = dict(LONG_BASIN, res=(40, 40), threads=1)
    started = time.perf_counter()
    pitchroll.basin(**small)
    one = time.perf_counter() - started
    results = []
    threads = [threading.Thread(target=lambda: results.append(pitchroll.basin(**small)))
               for _ in range(2)]
    started = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    both = time.perf_counter() - started
    assert len(results) == 2
    if os.cpu_count() >= 2:
        # Serialised by a GIL held through the work, two would take 2 × one.
        assert both < 1.6 * one, f"one call {one:.2f} s, two side by side {both:.2f} s"


def test_progress_reaches_every_point_in_order():
    seen = []
    result = pitchroll.sweep("omega2", 0.44, 0.52, 9, t_end=600.0,
                             progress=lambda done, planned: seen.append((done, planned)))
    assert seen, "the callback was called"
    assert seen[-1] == (result.planned, result.planned)
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))


def test_a_progress_callback_that_raises_stops_the_call():
    def fail(done, planned):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        pitchroll.basin(**LONG_BASIN, progress=fail)


def test_a_tqdm_bar():
    import tqdm  # noqa: F401 - a test requirement: pip install "./python[test]"

    result = pitchroll.sweep("omega2", 0.44, 0.52, 5, t_end=300.0, progress=True)
    assert result.complete


def test_threads_bounds_the_pool():
    one = pitchroll.sweep("omega2", 0.44, 0.52, 5, t_end=300.0, threads=1)
    many = pitchroll.sweep("omega2", 0.44, 0.52, 5, t_end=300.0)
    assert one.a2.tolist() == many.a2.tolist()
    with pytest.raises(InvalidInput, match="threads"):
        pitchroll.sweep("omega2", 0.44, 0.52, 5, threads=0)


CHILD = textwrap.dedent(
    """
    import sys, time, pitchroll
    partial = sys.argv[1] == "partial"
    def started(done, planned):
        if done > 0 and not started.said:
            print("started", flush=True)
            started.said = True
    started.said = False
    try:
        result = pitchroll.basin(omega2=0.46, res=(150, 150), t_end=3000.0, full_length=True,
                                 progress=started, partial=partial)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(0)
    print("returned", result.present, result.planned, result.complete, flush=True)
    result.write(csv=sys.argv[2] + "/b.csv")
    """
)


def interrupted_child(tmp_path, mode, script=CHILD, settle=0.0):
    """Runs `script` in a child, sends it SIGINT `settle` seconds after it says it started;
    the line it printed next, how long after the signal, and the child."""
    child = subprocess.Popen(
        [sys.executable, "-c", script, mode, str(tmp_path)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    assert child.stdout.readline().strip() == "started", child.stderr.read()
    time.sleep(settle)
    child.send_signal(signal.SIGINT)
    sent = time.perf_counter()
    line = child.stdout.readline().strip()
    reacted = time.perf_counter() - sent
    child.wait(timeout=30)
    return line, reacted, child


def test_ctrl_c_raises_keyboard_interrupt_within_half_a_second(tmp_path):
    line, reacted, child = interrupted_child(tmp_path, "raise")
    assert line == "KeyboardInterrupt", child.stderr.read()
    assert reacted < 0.5, f"KeyboardInterrupt {reacted:.3f} s after the signal"
    assert child.returncode == 0
    assert list(tmp_path.iterdir()) == [], "nothing written, no .partial left"


def test_ctrl_c_with_partial_returns_what_was_done_marked_incomplete(tmp_path):
    line, reacted, child = interrupted_child(tmp_path, "partial")
    words = line.split()
    assert words[0] == "returned", child.stderr.read()
    present, planned, complete = int(words[1]), int(words[2]), words[3]
    assert 0 < present < planned == 150 * 150 and complete == "False"
    assert reacted < 0.5
    text = (tmp_path / "b.csv").read_text()
    assert text.startswith("# incomplete"), text[:200]
    assert [p.name for p in tmp_path.iterdir()] == ["b.csv"] or sorted(
        p.name for p in tmp_path.iterdir()
    ) == ["b.attractors.csv", "b.csv"]


# -- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "python, flags, words",
    [
        (dict(f1=-1.0), ["--f1", "-1"], "f1"),
        (dict(omega1=float("nan")), ["--omega1", "NaN"], "omega1"),
        (dict(c1=-0.1), ["--c1", "-0.1"], "c1"),
        (dict(omega=0.0), ["--omega", "0"], "omega"),
        (dict(dt=0.0), ["--dt", "0"], "dt"),
        (dict(dt=-0.01), ["--dt", "-0.01"], "dt"),
        (dict(t_end=-5.0), ["--t-end", "-5"], "t_end"),
        (dict(t_end=float("inf")), ["--t-end", "inf"], "t_end"),
        (dict(steady_fraction=1.5), ["--steady-fraction", "1.5"], "steady"),
        (dict(capsize_angle=-3.0), ["--capsize-angle", "-3"], "capsize"),
        (dict(points=0), ["--points", "0"], "points"),
        (dict(param="omega3"), ["--param", "omega3"], "omega3"),
        (dict(start=0.6, stop=float("nan")), ["--from", "0.6", "--to", "NaN"], None),
        (dict(continuation="sideways"), ["--continuation", "sideways"], "sideways"),
        (dict(ics=[(float("nan"), 0, 0, 0)]), ["--ic", "NaN,0,0,0"], None),
        (dict(atol=1e-9), ["--atol", "1e-9"], "dop853"),
        (dict(method="dop853", rtol=0.5), ["--method", "dop853", "--rtol", "0.5"], "rtol"),
    ],
)
def test_a_sweep_refuses_what_the_command_line_refuses(cli, tmp_path, python, flags, words):
    args = dict(param="omega2", start=0.44, stop=0.52, points=3, t_end=300.0)
    args.update(python)
    base = {"--param": "omega2", "--from": "0.44", "--to": "0.52", "--points": "3",
            "--t-end": "300"}
    for flag, value in zip(flags[::2], flags[1::2]):
        base.pop(flag, None)
    given = [x for kv in base.items() for x in kv] + flags
    refused = cli("sweep", *given, "--csv", tmp_path / "s.csv", "--png", tmp_path / "s.png",
                  "--rrd", tmp_path / "s.rrd", check=False)
    assert refused.returncode == 2, f"the CLI took {flags}: {refused.stdout}"
    with pytest.raises(InvalidInput) as e:
        pitchroll.sweep(**args)
    if words:
        assert words in str(e.value), str(e.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "python, flags, words",
    [
        (dict(res=(0, 10)), ["--res", "0x10"], "cells 0"),
        (dict(x_range=(0.5, -0.5)), ["--x-range=0.5:-0.5"], None),
        (dict(res=(100_000, 100_000)), ["--res", "100000x100000"], "memory"),
        (dict(plane="x,q"), ["--plane", "x,q"], "q"),
        (dict(plane="x"), ["--plane", "x"], "plane"),
        (dict(ic=(0.1, 0.0, float("inf"), 0.0)), ["--ic", "0.1,0,inf,0"], None),
        (dict(recurrence=True, full_length=True), ["--recurrence", "--full-length"], None),
    ],
)
def test_a_basin_refuses_what_the_command_line_refuses(cli, tmp_path, python, flags, words):
    refused = cli("basin", "--t-end", "300", *flags, "--csv", tmp_path / "b.csv",
                  "--png", tmp_path / "b.png", "--rrd", tmp_path / "b.rrd", check=False)
    assert refused.returncode == 2, f"the CLI took {flags}: {refused.stdout}"
    with pytest.raises(InvalidInput) as e:
        pitchroll.basin(t_end=300.0, **python)
    if words:
        assert words in str(e.value), str(e.value)


@pytest.mark.parametrize(
    "call, error",
    [
        (lambda: pitchroll.sweep("omega2", 0.44, 0.52, 3, f1="0.1"), TypeError),
        (lambda: pitchroll.sweep("omega2", "a", 0.52, 3), TypeError),
        (lambda: pitchroll.sweep("omega2", 0.44, 0.52, 2.5), TypeError),
        (lambda: pitchroll.sweep("omega2", 0.44, 0.52, -3), InvalidInput),
        (lambda: pitchroll.sweep("omega2", 0.44, 0.52, 3, ics=[(1, 2, 3)]), InvalidInput),
        (lambda: pitchroll.sweep("omega2", 0.44, 0.52, 3, ics="A"), TypeError),
        (lambda: pitchroll.sweep(2, 0.44, 0.52, 3), TypeError),
        (lambda: pitchroll.sweep("omega2", 0.44, 0.52, 3, lyapunov="yes"), TypeError),
        (lambda: pitchroll.sweep("omega2", 0.44, 0.52, 3, progress=5), TypeError),
        (lambda: pitchroll.basin(ic=(1, 2, 3)), InvalidInput),
        (lambda: pitchroll.basin(res="40 by 40"), InvalidInput),
        (lambda: pitchroll.basin(res=(40.0, 40)), TypeError),
        (lambda: pitchroll.basin(x_range=(0.1,)), TypeError),
        (lambda: pitchroll.basin(plane=("x", 2)), TypeError),
        (lambda: pitchroll.basin(threads=-1), InvalidInput),
        (lambda: pitchroll.basin(t_end=None), TypeError),
    ],
)
def test_wrong_types_are_refused_by_name(call, error):
    with pytest.raises(error):
        call()


def test_a_write_that_cannot_be_done_names_the_file_and_writes_nothing(tmp_path):
    result = pitchroll.sweep("omega2", 0.44, 0.52, 3, t_end=300.0)
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OSError, match="file"):
        result.write(csv=tmp_path / "ok.csv", png=blocker / "inside" / "s.png")
    with pytest.raises(InvalidInput, match="png"):
        result.write(csv=tmp_path / "ok.csv", png=tmp_path / "s.jpg")
    with pytest.raises(InvalidInput, match="same file"):
        result.write(csv=tmp_path / "s.x", rrd=tmp_path / "s.x")
    with pytest.raises(InvalidInput, match="JSON"):
        result.write(json=tmp_path / "s.json")
    with pytest.raises(InvalidInput):
        result.write()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


@pytest.mark.parametrize(
    "call, flags",
    [
        (lambda: pitchroll.atlas("omega2:0.44:0.52:0", "f1:0.002:0.008:2"),
         ["atlas", "--x", "omega2:0.44:0.52:0", "--y", "f1:0.002:0.008:2"]),
        (lambda: pitchroll.atlas("omega2:0.44:0.52:3", "f1:0.002:0.008:2", continuation="cols"),
         ["atlas", "--x", "omega2:0.44:0.52:3", "--y", "f1:0.002:0.008:2", "--continuation",
          "cols"]),
        (lambda: pitchroll.atlas("omega9:0.44:0.52:3", "f1:0.002:0.008:2"),
         ["atlas", "--x", "omega9:0.44:0.52:3", "--y", "f1:0.002:0.008:2"]),
        (lambda: pitchroll.bifurcation("f1", 0, 0.02, 0),
         ["bifurcation", "--param", "f1", "--from", "0", "--to", "0.02", "--points", "0"]),
        (lambda: pitchroll.integrity("f1", 0.004, 0.03, 3, res=(1, 5)),
         ["integrity", "--param", "f1", "--from", "0.004", "--to", "0.03", "--points", "3",
          "--res", "1x5"]),
    ],
)
def test_the_other_experiments_refuse_what_the_command_line_refuses(cli, tmp_path, call, flags):
    refused = cli(*flags, "--csv", tmp_path / "x.csv", "--png", tmp_path / "x.png",
                  "--rrd", tmp_path / "x.rrd", check=False)
    assert refused.returncode == 2, f"the CLI took {flags}: {refused.stdout}"
    with pytest.raises(InvalidInput):
        call()
    assert list(tmp_path.iterdir()) == []


RUN_CHILD = textwrap.dedent(
    """
    import sys, pitchroll
    partial = sys.argv[1] == "partial"
    def started(done, planned):
        if done > 0 and not started.said:
            print("started", flush=True)
            started.said = True
    started.said = False
    try:
        result = pitchroll.run(realtime=200.0, rrd=sys.argv[2] + "/run.rrd", progress=started,
                               partial=partial)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(0)
    print("returned", len(result), result.complete, result.summary["ending"]["t"], flush=True)
    result.write(csv=sys.argv[2] + "/run.csv")
    """
)


def interrupted_run(tmp_path, mode):
    return interrupted_child(tmp_path, mode, script=RUN_CHILD, settle=0.3)


def test_ctrl_c_in_a_paced_run_raises_and_leaves_no_recording(tmp_path):
    line, reacted, child = interrupted_run(tmp_path, "raise")
    assert line == "KeyboardInterrupt", child.stderr.read()
    assert reacted < 0.5, f"KeyboardInterrupt {reacted:.3f} s after the signal"
    assert list(tmp_path.iterdir()) == [], "no recording, no .partial left"


def test_ctrl_c_in_a_paced_run_with_partial_keeps_what_was_simulated(cli, tmp_path):
    line, reacted, child = interrupted_run(tmp_path, "partial")
    words = line.split()
    assert words[0] == "returned", child.stderr.read()
    samples, complete, t = int(words[1]), words[2], float(words[3])
    assert complete == "False" and 0 < t < 3000 and samples == round(t / 0.01) + 1
    assert reacted < 0.5
    # The recording was finished with everything simulated; the table ends where the run did.
    inspected = cli("inspect", tmp_path / "run.rrd", "--json").stdout
    assert f'"samples": {samples}' in inspected
    lines = (tmp_path / "run.csv").read_text().splitlines()
    assert len(lines) == samples + 2 and lines[-1].startswith("# interrupted at t = ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "run.rrd",
                                                          "run.sections.csv"]


def test_a_runs_progress_counts_its_time_units():
    seen = []
    pitchroll.run(t_end=300.0, progress=lambda done, planned: seen.append((done, planned)))
    assert seen[-1] == (300, 300)
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))
    capsized = []
    result = pitchroll.run(f1=0.1, capsize_angle=20.0, t_end=300.0,
                           progress=lambda done, planned: capsized.append((done, planned)))
    assert result.summary["ending"]["reason"] == "capsized"
    assert capsized[-1] == (300, 300), "a run that ended early is done"
