"""`run`, `continue_orbit`, `transient` and `paper`: the command line's numbers and files, bit
for bit."""

import json
import os
import pickle
import signal
import socket
import subprocess
import time

import numpy as np
import pytest

import pitchroll
from conftest import chunk_rows, default_sigint, rerun, rerun_cli
from test_experiments import assert_columns_equal

RUN = dict(omega2=0.46, t_end=300.0, ic=(0.1, 0.0, 0.2, 0.0))
RUN_FLAGS = ["--omega2", "0.46", "--t-end", "300", "--ic", "0.1,0,0.2,0"]


def inspected(cli, rrd):
    """What `pitchroll inspect --json` reads back from a recording, but for its file name."""
    report = json.loads(cli("inspect", rrd, "--json").stdout)
    report.pop("file")
    return report


def test_a_run_is_the_command_lines_bit_for_bit(cli, tmp_path):
    out = tmp_path / "cli"
    cli("run", *RUN_FLAGS, "--csv", out / "run.csv", "--json", out / "run.json",
        "--rrd", out / "run.rrd")
    result = pitchroll.run(**RUN)
    assert_columns_equal({k: result[k] for k in ["t", "x", "xdot", "phi", "phidot"]},
                         out / "run.csv")
    assert_columns_equal(result.sections, out / "run.sections.csv")
    assert len(result) == 30_001 and result.step[-1] == 30_000
    assert result.t[0] == 0.0 and result.t[-1] == pytest.approx(300.0)
    cli_summary = json.loads((out / "run.json").read_text())
    for key in ["a1", "a2", "regime", "period", "roll_excited", "ending", "steps", "params", "ic",
                "frequencies", "samples_logged", "sections_logged"]:
        assert result.summary[key] == cli_summary[key], key
    assert result.a2 == cli_summary["a2"]  # the summary's entries as attributes
    written = result.write(csv=tmp_path / "py.csv", rrd=tmp_path / "py.rrd")
    assert written == [str(tmp_path / "py.csv"), str(tmp_path / "py.sections.csv"),
                       str(tmp_path / "py.rrd")]
    for name in ["csv", "sections.csv"]:
        assert (tmp_path / f"py.{name}").read_bytes() == (out / f"run.{name}").read_bytes(), name
    # The recording written afterwards holds what the run's own holds, row for row.
    rerun("rrd", "verify", tmp_path / "py.rrd")
    assert chunk_rows(tmp_path / "py.rrd") == chunk_rows(out / "run.rrd")
    assert inspected(cli, tmp_path / "py.rrd") == inspected(cli, out / "run.rrd")


def test_a_dop853_run_is_the_command_lines_and_agrees_with_rk4(cli, tmp_path):
    out = tmp_path / "cli"
    cli("run", *RUN_FLAGS, "--method", "dop853", "--rtol", "1e-11", "--json", out / "run.json",
        "--csv", out / "run.csv", "--rrd", out / "run.rrd")
    result = pitchroll.run(method="dop853", rtol=1e-11, **RUN)
    assert_columns_equal({k: result[k] for k in ["t", "x", "xdot", "phi", "phidot"]},
                         out / "run.csv")
    cli_summary = json.loads((out / "run.json").read_text())
    assert result.summary["method"] == cli_summary["method"] == {
        "name": "dop853", "rtol": 1e-11, "atol": 1e-12}
    rk4 = pitchroll.run(**RUN)
    assert abs(result.a1 - rk4.a1) < 1e-7 and abs(result.a2 - rk4.a2) < 1e-7
    assert rk4.summary["method"] == {"name": "rk4"}


def test_a_run_records_while_it_runs(cli, tmp_path):
    out = tmp_path / "cli"
    cli("run", *RUN_FLAGS, "--rrd", out / "run.rrd", "--log-every", "10",
        "--ramp", "f1:0:0.02", "--lyapunov")
    result = pitchroll.run(**RUN, rrd=tmp_path / "py.rrd", log_every=10, ramp="f1:0:0.02",
                           lyapunov=True)
    assert result.summary["recording"] == str(tmp_path / "py.rrd")
    assert result.summary["ramp"]["param"] == "f1"
    assert result.lyapunov is not None
    assert len(result) == 3_001 and np.all(np.diff(result.step) == 10)
    assert chunk_rows(tmp_path / "py.rrd") == chunk_rows(out / "run.rrd")
    assert inspected(cli, tmp_path / "py.rrd") == inspected(cli, out / "run.rrd")
    assert not list(tmp_path.glob("*.partial"))


def test_a_runs_arrays_view_the_memory_the_run_filled():
    result = pitchroll.run(t_end=100.0)
    for name in ["t", "x", "xdot", "phi", "phidot", "step"]:
        column = result[name]
        assert not column.flags.owndata and column.base is not None, name
        assert not column.flags.writeable, name
    assert result.step.dtype == np.uint64 and result.t.dtype == np.float64
    omega, x, phi = result.spectra
    assert omega.shape == x.shape == phi.shape and omega.size > 10
    frame = result.to_pandas()
    assert list(frame.columns) == ["step", "t", "x", "xdot", "phi", "phidot"]


def test_a_run_pickles(cli, tmp_path):
    result = pitchroll.run(**RUN, log_every=7)
    again = pickle.loads(pickle.dumps(result))
    for name in result.columns:
        assert np.array_equal(again[name], result[name]), name
    for name in result.sections:
        assert np.array_equal(again.sections[name], result.sections[name]), name
    assert again.summary == result.summary
    result.write(csv=tmp_path / "a.csv", rrd=tmp_path / "a.rrd")
    again.write(csv=tmp_path / "b.csv", rrd=tmp_path / "b.rrd")
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    assert chunk_rows(tmp_path / "a.rrd") == chunk_rows(tmp_path / "b.rrd")
    assert inspected(cli, tmp_path / "a.rrd") == inspected(cli, tmp_path / "b.rrd")


@pytest.mark.parametrize(
    "call, error",
    [
        (lambda: pitchroll.run(dt=0.0), "dt"),
        (lambda: pitchroll.run(t_end=-1.0), "t_end"),
        (lambda: pitchroll.run(log_every=0), "logging interval"),
        (lambda: pitchroll.run(trail=0.0), "trail"),
        (lambda: pitchroll.run(realtime=0.0), "pace"),
        (lambda: pitchroll.run(ramp="f9:0:1"), "f9"),
        (lambda: pitchroll.run(ramp="f1:0"), "param:from:to"),
        (lambda: pitchroll.run(ic=(0.1, 0.2, 0.3)), "4 numbers"),
        (lambda: pitchroll.run(ic=(-1.5, 0, 0, 0)), "x"),
        (lambda: pitchroll.run(live="rerun+http://127.0.0.1:9/proxy"), "127.0.0.1:9"),
        (lambda: pitchroll.run(t_end=1e9, dt=1e-3), "memory"),
        (lambda: pitchroll.run(rtol=1e-8), "dop853"),
        (lambda: pitchroll.run(method="rk5"), "rk5"),
        (lambda: pitchroll.run(method="dop853", rtol=1e-20), "rtol"),
        (lambda: pitchroll.run(method="dop853", atol=0.0), "atol"),
    ],
)
def test_a_run_refuses_bad_input_before_any_work(call, error):
    with pytest.raises(pitchroll.InvalidInput, match=error):
        call()


def test_a_run_refuses_what_the_command_line_refuses(cli, tmp_path):
    for flags, python in [
        (["--dt", "0"], dict(dt=0.0)),
        (["--log-every", "0"], dict(log_every=0)),
        (["--ramp", "omega:0:1e40"], dict(ramp=("omega", 0.0, 1e40))),
        (["--pitch-scale", "1e6"], dict(pitch_scale=1e6)),
    ]:
        done = cli("run", *flags, "--rrd", tmp_path / "x.rrd", check=False)
        assert done.returncode == 2, flags
        with pytest.raises(pitchroll.InvalidInput) as refused:
            pitchroll.run(**python)
        # The same words: the value and what is allowed, as the library says them (the
        # command line names the flag, `invalid --dt = 0: must be …`).
        said = str(refused.value).split(" = ", 1)[1]
        told = done.stderr.strip().split(" = ", 1)[1].replace(": ", " ", 1)
        assert said == told, (flags, str(refused.value), done.stderr)


def test_a_runs_file_that_cannot_be_written_is_an_os_error(tmp_path):
    (tmp_path / "dir.rrd").mkdir()
    with pytest.raises(OSError, match="dir.rrd"):
        pitchroll.run(t_end=10.0, rrd=tmp_path / "dir.rrd")
    result = pitchroll.run(t_end=10.0)
    (tmp_path / "dir.csv").mkdir()
    with pytest.raises(OSError, match="dir.csv"):
        result.write(csv=tmp_path / "dir.csv", rrd=tmp_path / "fine.rrd")
    assert not (tmp_path / "fine.rrd").exists()


def test_a_continuation_is_the_command_lines_bit_for_bit(cli, tmp_path):
    out = tmp_path / "cli"
    flags = ["--param", "omega2", "--from", "0.44", "--to", "0.56", "--with-sweep", "5",
             "--t-end", "600"]
    cli("continue", *flags, "--csv", out / "c.csv", "--png", out / "c.png",
        "--json", out / "c.json")
    result = pitchroll.continue_orbit("omega2", 0.44, 0.56, with_sweep=5, t_end=600.0)
    assert result.kind == "continue" and result.complete and result.spec is None
    assert_columns_equal(result.tables["main"], out / "c.csv")
    assert_columns_equal(result.bifurcations, out / "c.bifurcations.csv")
    assert_columns_equal(result.sweep, out / "c.sweep.csv")
    result.write(csv=tmp_path / "py.csv", png=tmp_path / "py.png", json=tmp_path / "py.json")
    for name in ["csv", "bifurcations.csv", "sweep.csv", "png", "json"]:
        assert (tmp_path / f"py.{name}").read_bytes() == (out / f"c.{name}").read_bytes(), name
    assert result.document == json.loads((out / "c.json").read_text())
    # The no-roll branch: stable at both ends, losing stability inside the resonance.
    first = result.branch(0)
    assert first["stable"][0] and first["stable"][-1] and not first["stable"].all()
    assert set(result.bifurcations["kind"]) >= {"flip"}


def test_a_continuation_from_an_initial_condition(cli, tmp_path):
    out = tmp_path / "cli"
    flags = ["--param", "omega2", "--from", "0.50", "--to", "0.47", "--from-ic", "0.1,0,0.2,0",
             "--period", "2", "--t-end", "1500"]
    cli("continue", *flags, "--csv", out / "c.csv")
    result = pitchroll.continue_orbit("omega2", 0.50, 0.47, from_ic=(0.1, 0, 0.2, 0), period=2,
                                      t_end=1500.0)
    result.write(csv=tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (out / "c.csv").read_bytes()
    with pytest.raises(pitchroll.InvalidInput, match="from_ic"):
        pitchroll.continue_orbit("omega2", 0.50, 0.47, period=2)
    with pytest.raises(pitchroll.InvalidInput, match="differ"):
        pitchroll.continue_orbit("omega2", 0.5, 0.5)
    with pytest.raises(pitchroll.InvalidInput, match="0: must be from 1"):
        pitchroll.continue_orbit("omega2", 0.4, 0.5, with_sweep=0)


def test_a_paper_panel_is_the_command_lines(cli, tmp_path):
    assert list(pitchroll.presets())[:2] == ["fig1a", "fig1b"]
    assert "fig2b" in pitchroll.presets()
    out = tmp_path / "cli"
    cli("paper", "fig2b", "--resolution", "8", "--out", out)
    result = pitchroll.paper("fig2b", resolution=8)
    assert result.kind == "paper"
    result.write(csv=tmp_path / "py.csv", png=tmp_path / "py.png")
    assert (tmp_path / "py.csv").read_bytes() == (out / "fig2b.csv").read_bytes()
    assert (tmp_path / "py.png").read_bytes() == (out / "fig2b.png").read_bytes()
    with pytest.raises(pitchroll.InvalidInput, match="fig99"):
        pitchroll.paper("fig99")
    with pytest.raises(pitchroll.InvalidInput, match="continuation"):
        pitchroll.paper("fig2b", continuation=True)
    with pytest.raises(pitchroll.InvalidInput, match="at least 2"):
        pitchroll.paper("fig2b", resolution=1)


def test_a_run_streams_live_to_a_viewer(cli, tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    saved = tmp_path / "received.rrd"
    # Stopped by SIGINT (it then writes the end of its file), so that is set to its default
    # action in the server, whatever this process inherited.
    server = subprocess.Popen(
        [rerun_cli(), "--serve-grpc", "--bind", "127.0.0.1", "--port", str(port), "--save",
         str(saved)],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True, preexec_fn=default_sigint,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert server.poll() is None, f"the rerun server ended: {server.returncode}"
                assert time.monotonic() < deadline, "the rerun server did not come up in 60 s"
                time.sleep(0.1)
        result = pitchroll.run(**RUN, live=f"rerun+http://127.0.0.1:{port}/proxy",
                               rrd=tmp_path / "run.rrd")
        (viewer,) = result.summary["viewers"]
        assert viewer["lost"] is None and viewer["messages_sent"] > 0, viewer
        # The server writes what it receives as it comes, and may still be writing the end
        # (on a loaded machine): stopped before, its file would lack it. Wait (at most a
        # minute) until the file holds the run's series, as tests/live.rs does.
        expected = chunk_rows(tmp_path / "run.rrd")["/series/x"]
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                if chunk_rows(saved).get("/series/x") == expected:
                    break
            except subprocess.CalledProcessError:
                pass  # not yet readable
            time.sleep(0.2)
    finally:
        os.killpg(server.pid, signal.SIGINT)
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait(timeout=30)
            pytest.fail("the rerun server did not stop within 30 s of SIGINT")
    # What the viewer got is what the file holds.
    assert chunk_rows(saved).get("/series/x") == chunk_rows(tmp_path / "run.rrd")["/series/x"]


TRANSIENT = ["--omega2", "0.46", "--f1", "0.008", "--t-end", "1500", "--resamples", "50"]


@pytest.mark.parametrize(
    "flags, python",
    [
        (["--n", "24", "--spread", "0.2,0,0.2,0", "--seed", "3"],
         dict(n=24, spread=(0.2, 0, 0.2, 0), seed=3)),
        (["--grid", "--res", "5x4", "--delta", "0.1,0.02", "--tail-from", "100"],
         dict(grid=True, res=(5, 4), delta=[0.1, 0.02], tail_from=100.0)),
        (["--ics-from", "{ics}", "--saddle-at", "200"],
         dict(ics=[(0.2, 0.04, 0.1, 0.02), (0.0, 0.0, 0.3, 0.0), (0.1, 0.0, -0.2, 0.0)],
              saddle_at=200.0)),
    ],
)
def test_a_transient_study_is_the_command_lines(cli, tmp_path, flags, python):
    ics = tmp_path / "ics.csv"
    ics.write_text("x,xdot,phi,phidot\n0.2,0.04,0.1,0.02\n0,0,0.3,0\n0.1,0,-0.2,0\n")
    flags = [f.replace("{ics}", str(ics)) for f in flags]
    out = tmp_path / "cli"
    cli("transient", *TRANSIENT, *flags, "--csv", out / "t.csv", "--png", out / "t.png",
        "--json", out / "t.json")
    result = pitchroll.transient(omega2=0.46, f1=0.008, t_end=1500.0, resamples=50, **python)
    assert result.kind == "transient" and result.complete
    assert_columns_equal(result.tables["main"], out / "t.csv")
    for table in ["attractors", "survival", "escape", "saddle"]:
        assert_columns_equal(getattr(result, table), out / f"t.{table}.csv")
    result.write(csv=tmp_path / "py.csv", png=tmp_path / "py.png", json=tmp_path / "py.json")
    for name in ["csv", "attractors.csv", "survival.csv", "escape.csv", "saddle.csv", "png",
                 "json"]:
        assert (tmp_path / f"py.{name}").read_bytes() == (out / f"t.{name}").read_bytes(), name
    assert result.document == json.loads((out / "t.json").read_text())
    again = pickle.loads(pickle.dumps(result))
    again.write(csv=tmp_path / "again.csv")
    assert (tmp_path / "again.csv").read_bytes() == (out / "t.csv").read_bytes()


@pytest.mark.parametrize(
    "flags, python",
    [
        (["--n", "0"], dict(n=0)),
        (["--spread", "-0.1"], dict(spread=-0.1)),
        (["--delta", "0.1,-0.01"], dict(delta=[0.1, -0.01])),
        (["--resamples", "1000000000"], dict(resamples=1_000_000_000)),
        (["--tail-from", "nan"], dict(tail_from=float("nan"))),
        (["--saddle-at", "5000"], dict(saddle_at=5000.0)),
        (["--grid", "--res", "0x4"], dict(grid=True, res=(0, 4))),
    ],
)
def test_a_transient_study_refuses_what_the_command_line_refuses(cli, tmp_path, flags, python):
    refused = cli("transient", *TRANSIENT, *flags, "--csv", tmp_path / "t.csv",
                  "--png", tmp_path / "t.png", "--rrd", tmp_path / "t.rrd", check=False)
    assert refused.returncode == 2, f"the CLI took {flags}: {refused.stdout}"
    with pytest.raises(pitchroll.InvalidInput):
        pitchroll.transient(**{**dict(omega2=0.46, f1=0.008, t_end=1500.0, resamples=50),
                               **python})
    with pytest.raises(pitchroll.InvalidInput, match="exclude"):
        pitchroll.transient(grid=True, ics=[(0.1, 0, 0, 0)])
    assert list(tmp_path.iterdir()) == []
