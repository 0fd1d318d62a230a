"""examples/pitchroll.ipynb, executed top to bottom in a fresh kernel of this Python: its
results are the command line's, byte for byte, what it prints is what they hold, what its text
says of them holds, and its Rerun viewer cell displayed the viewer."""

import json
import pathlib
import subprocess
import sys

import nbformat
import pytest
from nbclient import NotebookClient

from conftest import COMMAND_DEADLINE, chunk_rows
from test_experiments import read_csv

NOTEBOOK = pathlib.Path(__file__).resolve().parents[2] / "examples" / "pitchroll.ipynb"

# The whole notebook takes 33-40 s on a quiet 2-core machine, the command line's runs of the
# same about as long again.
pytestmark = pytest.mark.timeout(900)

# Appended to the notebook (in memory, not in the file): its results written by the package's
# writers, the files the command line writes for the same calls.
WRITE_RESULTS = """
import shutil
out = {out!r}
orbits.write(csv=out + "/orbits.csv")
basin.write(csv=out + "/basin.csv")
run.write(csv=out + "/run.csv", json=out + "/run.json")
atlas.write(csv=out + "/atlas.csv")
shutil.copy(rrd, out + "/run.rrd")
"""

# The command line for each call the notebook makes (the package's defaults are the command
# line's: test_experiments checks them).
COMMANDS = {
    "orbits": ["continue", "--param", "omega2", "--from", "0.40", "--to", "0.60",
               "--with-sweep", "41"],
    "basin": ["basin", "--omega2", "0.46", "--res", "61x61", "--t-end", "3000"],
    "run": ["run", "--omega2", "0.47", "--f1", "0.02", "--ic", "0.2,0.04,0.1,0.02",
            "--lyapunov", "--t-end", "3000", "--log-every", "10"],
    "atlas": ["atlas", "--x", "omega2:0.40:0.60:21", "--y", "f1:0.002:0.02:10", "--t-end",
              "3000"],
}


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """The executed notebook and the folder its results were written to. The kernelspec,
    IPython's profile and the notebook's temporary files (its recording) live in a throwaway
    folder: no other Python's kernel and no startup file can stand in, and nothing is written
    into the repository."""
    home = tmp_path_factory.mktemp("notebook")
    out = home / "results"
    out.mkdir()
    # (ipykernel warns that the prefix is not on Jupyter's path: JUPYTER_PATH puts it there.)
    subprocess.run([sys.executable, "-m", "ipykernel", "install", "--prefix", str(home),
                    "--name", "pitchroll-test"], check=True, capture_output=True,
                   timeout=COMMAND_DEADLINE)
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(WRITE_RESULTS.format(out=str(out))))
    with pytest.MonkeyPatch.context() as env:
        env.setenv("JUPYTER_PATH", str(home / "share" / "jupyter"))
        env.setenv("IPYTHONDIR", str(home / "ipython"))
        env.setenv("TMPDIR", str(home))
        NotebookClient(nb, timeout=600, startup_timeout=300, kernel_name="pitchroll-test",
                       resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    return nb, out


@pytest.fixture(scope="module")
def command_line(cli, executed, tmp_path_factory):
    """The command line's files for the notebook's calls: `name.csv` (and its companions)."""
    out = tmp_path_factory.mktemp("notebook-cli")
    for name, command in COMMANDS.items():
        extra = ["--json", out / "run.json", "--rrd", out / "run.rrd"] if name == "run" else []
        cli(*command, "--csv", out / f"{name}.csv", *extra)
    return out


def printed(nb, call):
    """What the notebook's cell that makes `call` printed."""
    (cell,) = [c for c in nb.cells if c.cell_type == "code" and call in c.source]
    return "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")


@pytest.mark.parametrize("name, companions", [
    ("orbits", ["bifurcations.csv", "sweep.csv"]),
    ("basin", ["attractors.csv"]),
    ("run", ["sections.csv"]),
    ("atlas", []),
])
def test_the_notebooks_results_are_the_command_lines(executed, command_line, name, companions):
    _, out = executed
    for table in ["csv", *companions]:
        assert (out / f"{name}.{table}").read_bytes() == \
            (command_line / f"{name}.{table}").read_bytes(), f"{name}.{table}"


def test_the_notebooks_recording_holds_the_command_lines(executed, command_line, cli):
    _, out = executed
    assert chunk_rows(out / "run.rrd") == chunk_rows(command_line / "run.rrd")
    inspected = lambda rrd: {k: v for k, v in json.loads(cli("inspect", rrd, "--json").stdout)
                             .items() if k != "file"}
    assert inspected(out / "run.rrd") == inspected(command_line / "run.rrd")


def test_what_the_notebook_prints_is_what_its_results_hold(executed, command_line):
    nb, _ = executed
    summary = json.loads((command_line / "run.json").read_text())
    said = printed(nb, "pitchroll.run(")
    assert f"regime: {summary['regime']}" in said, said
    assert f"largest Lyapunov exponent: {summary['lyapunov']:+.4f} per unit time" in said, said
    assert f"a1 = {summary['a1']:.4f}, a2 = {summary['a2']:.4f} rad" in said, said
    bifurcations = read_csv(command_line / "orbits.bifurcations.csv")
    said = printed(nb, "pitchroll.continue_orbit(")
    for kind, value, branch in zip(bifurcations["kind"], bifurcations["value"],
                                   bifurcations["branch"]):
        assert f"{kind} at omega2 = {float(value):.6f} on branch {branch}" in said, said
    attractors = read_csv(command_line / "basin.attractors.csv")
    said = printed(nb, "pitchroll.basin(")
    for i, fraction in zip(attractors["id"], attractors["fraction"]):
        assert f"#{i}: " in said and f"{100 * float(fraction):.1f} % of the cells" in said, said


def rolls(a2):
    """A roll of over 3° (the upright ship's a2 is below 10⁻³ here, a roll's above 0.06)."""
    return float(a2) > 0.05


def test_what_the_notebooks_text_says_of_its_results_holds(command_line):
    # Section 1: "Between the two flips the no-roll orbit is unstable and every run rolls ...
    # From ω2 ≈ 0.42 to 0.47 the run from A rolls and the run from B stays upright; below
    # 0.42 both stay upright ... stays upright up to 0.501".
    bifurcations = read_csv(command_line / "orbits.bifurcations.csv")
    flips = sorted(float(v) for kind, v, branch in zip(
        bifurcations["kind"], bifurcations["value"], bifurcations["branch"])
        if kind == "flip" and branch == "0")
    assert len(flips) == 2 and round(flips[0], 3) == 0.501, flips
    sweep = read_csv(command_line / "orbits.sweep.csv")
    runs = {}
    for value, ic, a2 in zip(sweep["value"], sweep["ic"], sweep["a2"]):
        runs.setdefault(float(value), {})[ic] = rolls(a2)
    for value, rolled in runs.items():
        if flips[0] < value < flips[1]:
            assert rolled == {"A": True, "B": True}, value
        elif 0.42 <= value <= 0.47:
            assert rolled == {"A": True, "B": False}, value
        elif value < 0.42:
            assert rolled == {"A": False, "B": False}, value
    # Section 2: at ω2 = 0.46 "the upright ship and the rolling one coexist".
    attractors = read_csv(command_line / "basin.attractors.csv")
    kinds = {("upright" if no_roll == "true" else "rolls" if rolls(a2) else "other")
             for no_roll, a2, cells in zip(attractors["no_roll"], attractors["a2"],
                                            attractors["cells"]) if int(cells) > 0}
    assert {"upright", "rolls"} <= kinds, attractors
    # Section 3: "At T = 3000 the motion is chaotic by every measure: a positive exponent".
    summary = json.loads((command_line / "run.json").read_text())
    assert summary["regime"] == "chaotic" and summary["lyapunov"] > 0, summary
    # Section 4: "at the weakest forcing it spans ω2 = 0.46–0.52 (at 0.53 the run has not
    # settled by T = 3000) ... B, whose roll tongue is narrower at weak forcing".
    atlas = read_csv(command_line / "atlas.csv")
    weakest = min(float(y) for y in atlas["y"])
    cells = {ic: {round(float(x), 2): (regime, period) for x, y, i, regime, period in zip(
        atlas["x"], atlas["y"], atlas["ic"], atlas["regime"], atlas["period"])
        if i == ic and float(y) == weakest} for ic in "AB"}
    tongue = {ic: sorted(x for x, (_, period) in cells[ic].items() if period == "2")
              for ic in "AB"}
    assert tongue["A"] == [round(0.46 + 0.01 * k, 2) for k in range(7)], cells["A"]
    assert cells["A"][0.53][0] == "transient", cells["A"]
    assert set(tongue["B"]) < set(tongue["A"]), tongue


def test_the_viewer_cell_displayed_the_viewer(executed):
    nb, _ = executed
    (viewer,) = [c for c in nb.cells if "rerun-viewer" in c.metadata.get("tags", [])]
    shown = [o for o in viewer.outputs
             if "application/vnd.jupyter.widget-view+json" in o.get("data", {})]
    assert shown, f"the Rerun viewer cell displayed no viewer widget: {viewer.outputs}"
