"""Long calls behave as Python users expect, and bad input is refused before any work."""

import signal
import sys
import textwrap
import threading
import time

import pytest

import pitchroll
from pitchroll import InvalidInput
from conftest import Child

# 400 runs to the end: about 3 s of CPU (1.5 s on a quiet core), the call the tests need
# long enough to watch what happens while it runs.
LONG_BASIN = dict(omega2=0.46, res=(20, 20), t_end=3000.0, full_length=True)


def test_the_gil_is_released_while_the_library_works():
    # While a long call runs in one thread, the main thread keeps running Python.
    done = threading.Event()
    worker = threading.Thread(
        target=lambda: (pitchroll.basin(**LONG_BASIN, threads=1), done.set())
    )
    ticks = 0
    deadline = time.monotonic() + 600
    worker.start()
    while not done.is_set():
        assert time.monotonic() < deadline, f"the call still running after 10 minutes ({ticks})"
        ticks += 1
        time.sleep(0.001)
    worker.join(timeout=60)
    assert ticks > 100, f"the main thread ran {ticks} times during the call"


def test_two_threads_calls_overlap():
    # Each call's progress as its thread reports it, in one list in the order reported: the
    # calls ran side by side if each advanced while the other was part way. Calls serialised
    # (a lock held through the work) would each advance only while the other had not started
    # or had finished. Events, not durations: a loaded machine slows both alike.
    small = dict(LONG_BASIN, threads=1)
    reports = []  # (call, done, planned)
    both_started = threading.Barrier(2, timeout=60)

    def call(name):
        both_started.wait()
        pitchroll.basin(**small, progress=lambda done, planned: reports.append((name, done, planned)))

    threads = [threading.Thread(target=call, args=(name,)) for name in "ab"]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=600)
        assert not t.is_alive(), "a call still running after 10 minutes"

    def advanced_while_part_way(mover, other):
        part_way = [i for i, (name, done, planned) in enumerate(reports)
                    if name == other and 0 < done < planned]
        if not part_way:
            return False
        done = [d for name, d, _ in reports[part_way[0]:part_way[-1] + 1] if name == mover]
        return len(done) >= 2 and done[-1] > done[0]

    assert {name for name, done, planned in reports if done == planned} == {"a", "b"}, reports
    assert advanced_while_part_way("a", "b") and advanced_while_part_way("b", "a"), reports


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
    import sys, pitchroll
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

# How long a child has to say it started, and then to answer the signal, before the test fails
# with what it said: generous for a loaded machine, and well short of the work left when the
# signal comes (CHILD's basin: minutes of CPU; RUN_CHILD's paced run: a minute).
START_DEADLINE = 120.0
ANSWER_DEADLINE = 10.0


def interrupted_child(tmp_path, mode, script=CHILD):
    """Runs `script` in a child, sends it SIGINT once it says it started; the line it printed
    next, the CPU time it used after the signal (all its threads, to its end: the work a
    loaded machine does not stretch, unlike the wall clock), and its exit code."""
    with Child([sys.executable, "-c", script, mode, tmp_path]) as child:
        assert child.line(within=START_DEADLINE) == "started", child.what_it_said()
        cpu_before = child.cpu_so_far()
        child.process.send_signal(signal.SIGINT)
        line = child.line(within=ANSWER_DEADLINE)
        code = child.wait(within=ANSWER_DEADLINE)
        assert code == 0, child.what_it_said()
        return line, child.cpu - cpu_before, child.what_it_said()


def test_ctrl_c_raises_keyboard_interrupt_within_half_a_cpu_second(tmp_path):
    line, cpu_after, said = interrupted_child(tmp_path, "raise")
    assert line == "KeyboardInterrupt", said
    # Half a second of CPU, the interpreter's exit included: 0.04-0.12 s measured (two workers
    # finishing their cells, the poll that sees the signal); the rest of the work is minutes.
    assert cpu_after < 0.5, f"{cpu_after:.3f} s of CPU after the signal"
    assert list(tmp_path.iterdir()) == [], "nothing written, no .partial left"


def test_ctrl_c_with_partial_returns_what_was_done_marked_incomplete(tmp_path):
    line, cpu_after, said = interrupted_child(tmp_path, "partial")
    words = line.split()
    assert words[0] == "returned", said
    present, planned, complete = int(words[1]), int(words[2]), words[3]
    assert 0 < present < planned == 150 * 150 and complete == "False"
    assert cpu_after < 0.5, f"{cpu_after:.3f} s of CPU after the signal (the CSV written)"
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
        if done >= 30 and not started.said:
            print("started", flush=True)
            started.said = True
    started.said = False
    try:
        result = pitchroll.run(realtime=100.0, t_end=6000.0, rrd=sys.argv[2] + "/run.rrd",
                               progress=started, partial=partial)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(0)
    print("returned", len(result), result.complete, result.summary["ending"]["t"], flush=True)
    result.write(csv=sys.argv[2] + "/run.csv")
    """
)


def interrupted_run(tmp_path, mode):
    """A paced run (100 time units a second, to t = 6000: a minute) interrupted at t >= 30;
    it mostly waits for its pace, so its answer is timed by the wall clock, within
    ANSWER_DEADLINE where finishing the run would take the rest of the minute."""
    return interrupted_child(tmp_path, mode, script=RUN_CHILD)


def test_ctrl_c_in_a_paced_run_raises_and_leaves_no_recording(tmp_path):
    line, _, said = interrupted_run(tmp_path, "raise")
    assert line == "KeyboardInterrupt", said
    assert list(tmp_path.iterdir()) == [], "no recording, no .partial left"


def test_ctrl_c_in_a_paced_run_with_partial_keeps_what_was_simulated(cli, tmp_path):
    line, _, said = interrupted_run(tmp_path, "partial")
    words = line.split()
    assert words[0] == "returned", said
    samples, complete, t = int(words[1]), words[2], float(words[3])
    # Stopped where the signal came: 100 time units a second, for at most ANSWER_DEADLINE.
    assert complete == "False" and 30 <= t < 30 + 100 * ANSWER_DEADLINE, line
    assert samples == round(t / 0.01) + 1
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
