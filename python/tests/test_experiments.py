"""The package's numbers and files are the command line's, bit for bit and byte for byte."""

import csv
import inspect
import json
import math

import numpy as np
import pytest

import pitchroll
from pitchroll import _pitchroll
from conftest import rerun

SWEEP = dict(param="omega2", start=0.44, stop=0.52, points=5, t_end=600.0)
SWEEP_FLAGS = ["--param", "omega2", "--from", "0.44", "--to", "0.52", "--points", "5", "--t-end", "600"]
BASIN = dict(omega2=0.46, res=(12, 9), t_end=400.0)
BASIN_FLAGS = ["--omega2", "0.46", "--res", "12x9", "--t-end", "400"]


def cli_outputs(cli, tmp_path, name, command, flags):
    """The command line's CSV (and companions) and PNG for `command flags`, in tmp_path/cli."""
    out = tmp_path / "cli"
    out.mkdir(exist_ok=True)
    cli(command, *flags, "--csv", out / f"{name}.csv", "--png", out / f"{name}.png",
        "--rrd", out / f"{name}.rrd")
    return out


def read_csv(path):
    with open(path, newline="") as f:
        rows = [row for row in csv.reader(f) if row and not row[0].startswith("#")]
    header, body = rows[0], rows[1:]
    return {name: [row[i] for row in body] for i, name in enumerate(header)}


def assert_columns_equal(result_table, cli_csv):
    """Every column of the result equals the CLI's CSV field by field: numbers bit for bit
    (NaN where the field is empty), text as written."""
    fields = read_csv(cli_csv)
    assert list(result_table) == list(fields)
    for name, column in result_table.items():
        written = fields[name]
        assert len(column) == len(written), name
        for value, field in zip(column.tolist(), written):
            if isinstance(value, bool):
                assert field == str(value).lower(), (name, value, field)
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                if field == "":
                    assert math.isnan(value), (name, value)
                else:
                    assert value == float(field) and (
                        math.copysign(1, value) == math.copysign(1, float(field))
                    ), (name, value, field)
            else:
                assert value == field, (name, value, field)


def test_a_sweep_is_the_command_lines_bit_for_bit(cli, tmp_path):
    out = cli_outputs(cli, tmp_path, "sweep", "sweep", SWEEP_FLAGS)
    result = pitchroll.sweep(**SWEEP)
    assert result.complete and result.planned == 10
    assert_columns_equal(result.tables["main"], out / "sweep.csv")
    written = result.write(csv=tmp_path / "py.csv", png=tmp_path / "py.png")
    assert written == [str(tmp_path / "py.csv"), str(tmp_path / "py.png")]
    assert (tmp_path / "py.csv").read_bytes() == (out / "sweep.csv").read_bytes()
    assert (tmp_path / "py.png").read_bytes() == (out / "sweep.png").read_bytes()
    omega2, a1, a2 = result.curve("A")
    assert omega2.tolist() == pytest.approx([0.44, 0.46, 0.48, 0.50, 0.52])
    assert a1.shape == a2.shape == (5,)


def test_a_basin_is_the_command_lines_byte_for_byte(cli, tmp_path):
    out = cli_outputs(cli, tmp_path, "basin", "basin", BASIN_FLAGS)
    result = pitchroll.basin(**BASIN)
    assert_columns_equal(result.tables["main"], out / "basin.csv")
    assert_columns_equal(result.tables["attractors"], out / "basin.attractors.csv")
    result.write(csv=tmp_path / "py.csv", png=tmp_path / "py.png", rrd=tmp_path / "py.rrd")
    for name in ["csv", "attractors.csv", "png"]:
        assert (tmp_path / f"py.{name}").read_bytes() == (out / f"basin.{name}").read_bytes(), name
    # The recording: the official reader takes it, and it holds what the CLI's does.
    for rrd in [tmp_path / "py.rrd", out / "basin.rrd"]:
        rerun("rrd", "verify", rrd)
    entities = lambda rrd: sorted(
        line.split(" - ")[1] for line in rerun("rrd", "print", rrd).splitlines()
        if line.startswith("Chunk(")
    )
    assert entities(tmp_path / "py.rrd") == entities(out / "basin.rrd")
    # The map as the figure shows it: (ny, nx), the horizontal coordinate fastest.
    assert result.labels.shape == (9, 12)
    u, v = result.axes
    assert u.tolist() == pytest.approx(np.linspace(-0.6, 0.6, 12).tolist())
    assert v.tolist() == pytest.approx(np.linspace(-0.6, 0.6, 9).tolist())
    assert result.labels[2, 5] == result.attractor[2 * 12 + 5]
    assert result.attractors["cells"].sum() == 12 * 9
    assert "cells" in result.report


MODEL_FUNCTIONS = [pitchroll.run, pitchroll.sweep, pitchroll.basin, pitchroll.atlas,
                   pitchroll.bifurcation, pitchroll.integrity, pitchroll.continue_orbit,
                   pitchroll.transient]


def test_every_function_takes_the_models_parameters_from_the_librarys_table(cli):
    table = _pitchroll.parameters()
    assert [p["name"] for p in table] == ["omega1", "omega2", "c1", "c2", "f1", "f2", "omega"]
    assert pitchroll.PARAMETERS[1].symbol == "ω₂"
    assert pitchroll.PARAMETERS[1].default == 0.51
    assert "internal resonance" in pitchroll.PARAMETERS[1].description
    # The table is the command line's: each flag's help holds its description and default.
    help_text = cli("run", "--help").stdout
    for p in pitchroll.PARAMETERS:
        assert f"--{p.name} <{p.name.upper()}>" in help_text, p.name
        assert f"[default: {p.default:g}]" in help_text, p.name
    for function in MODEL_FUNCTIONS:
        signature = inspect.signature(function).parameters
        keywords = [name for name in signature if name in pitchroll._DEFAULT]
        # Every parameter, in the table's order, keyword-only, its default the table's.
        assert keywords == [p.name for p in pitchroll.PARAMETERS], function.__name__
        for p in pitchroll.PARAMETERS:
            keyword = signature[p.name]
            assert keyword.kind is inspect.Parameter.KEYWORD_ONLY, (function.__name__, p.name)
            assert keyword.default == p.default, (function.__name__, p.name)


def test_the_defaults_are_the_command_lines(cli, tmp_path):
    defaults = _pitchroll.defaults()
    for function in MODEL_FUNCTIONS:
        parameters = inspect.signature(function).parameters
        # The model's keywords: the table's (the test above).
        for name in ["t_end", "dt"]:
            assert parameters[name].default == defaults[name], (function.__name__, name)
    for function in [pitchroll.sweep, pitchroll.basin]:
        parameters = inspect.signature(function).parameters
        assert parameters["steady_fraction"].default == defaults["steady_fraction"]
        assert parameters["capsize_angle"].default is None  # 90°, as the library's
    assert defaults["capsize_angle"] == pytest.approx(90.0)
    assert pitchroll.IC_A == tuple(defaults["ic_a"])
    assert pitchroll.IC_B == tuple(defaults["ic_b"])
    assert inspect.signature(pitchroll.basin).parameters["ic"].default == pitchroll.IC_A
    # Everything else by what it computes: the whole default basin and a default sweep.
    out = cli_outputs(cli, tmp_path, "basin", "basin", [])
    pitchroll.basin().write(csv=tmp_path / "basin.csv")
    assert (tmp_path / "basin.csv").read_bytes() == (out / "basin.csv").read_bytes()
    out = cli_outputs(cli, tmp_path, "sweep", "sweep", ["--param", "f1", "--from", "0.002",
                                                         "--to", "0.006", "--points", "3"])
    pitchroll.sweep("f1", 0.002, 0.006, 3).write(csv=tmp_path / "sweep.csv")
    assert (tmp_path / "sweep.csv").read_bytes() == (out / "sweep.csv").read_bytes()


def test_sweep_options_are_the_flags(cli, tmp_path):
    ics = [(0.2, 0.04, 0.1, 0.02), (0.05, 0.0, -0.1, 0.0), (0.3, 0.0, 0.0, 0.0)]
    flags = SWEEP_FLAGS + ["--continuation", "both", "--lyapunov", "--full-length"]
    for ic in ics:
        flags += ["--ic", ",".join(map(str, ic))]
    out = cli_outputs(cli, tmp_path, "sweep", "sweep", flags)
    result = pitchroll.sweep(**SWEEP, continuation="both", lyapunov=True, full_length=True,
                             ics=np.array(ics))
    result.write(csv=tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (out / "sweep.csv").read_bytes()
    assert "lyapunov" in result.columns
    # Integrated by DOP853, as --method dop853 does.
    flags = SWEEP_FLAGS + ["--method", "dop853", "--rtol", "1e-9"]
    out = cli_outputs(cli, tmp_path, "sweep-dop853", "sweep", flags)
    pitchroll.sweep(**SWEEP, method="dop853", rtol=1e-9).write(csv=tmp_path / "dop853.csv")
    assert (tmp_path / "dop853.csv").read_bytes() == (out / "sweep-dop853.csv").read_bytes()


def test_arrays_are_views_of_the_memory_the_library_filled():
    result = pitchroll.basin(omega2=0.46, res=(100, 100), t_end=100.0)
    for name in ["u", "v", "attractor", "a2", "ended_at"]:
        column = result[name]
        assert isinstance(column, np.ndarray) and column.shape == (10_000,)
        assert not column.flags.owndata, name
        assert column.base is not None, name
    assert np.shares_memory(result.labels, result.attractor)
    assert result.regime.dtype.kind == "U"


def test_to_pandas_gives_the_table():
    import pandas as pd  # the test extra: pip install "./python[test]"
    frame = pitchroll.sweep(**SWEEP).to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == ["value", "ic", "a1", "a2", "pitch_harmonic", "roll_harmonic",
                                  "pitch_mean", "regime", "period", "ended_at"]
    assert len(frame) == 10


@pytest.mark.parametrize(
    "command, flags, call",
    [
        ("atlas", ["--x", "omega2:0.44:0.52:3", "--y", "f1:0.002:0.008:2", "--t-end", "300"],
         lambda: pitchroll.atlas(("omega2", 0.44, 0.52, 3), "f1:0.002:0.008:2", t_end=300.0)),
        ("atlas", ["--x", "omega2:0.44:0.52:3", "--y", "f1:0.002:0.008:2", "--t-end", "300",
                   "--continuation", "rows", "--ic", "0.1,0,0.05,0", "--lyapunov"],
         lambda: pitchroll.atlas(("omega2", 0.44, 0.52, 3), ("f1", 0.002, 0.008, 2), t_end=300.0,
                                 continuation="rows", ics=[(0.1, 0, 0.05, 0)], lyapunov=True)),
        ("bifurcation", ["--param", "f1", "--from", "0", "--to", "0.02", "--points", "7",
                         "--t-end", "300"],
         lambda: pitchroll.bifurcation("f1", 0, 0.02, 7, t_end=300.0)),
        ("bifurcation", ["--param", "omega2", "--from", "0.45", "--to", "0.55", "--points", "5",
                         "--t-end", "400", "--continuation", "--ic", "0.1,0,0.2,0"],
         lambda: pitchroll.bifurcation("omega2", 0.45, 0.55, 5, t_end=400.0, continuation=True,
                                       ic=(0.1, 0, 0.2, 0))),
        ("integrity", ["--omega2", "0.46", "--param", "f1", "--from", "0.004", "--to", "0.03",
                       "--points", "3", "--res", "5x5", "--t-end", "300"],
         lambda: pitchroll.integrity("f1", 0.004, 0.03, 3, omega2=0.46, res=(5, 5), t_end=300.0)),
    ],
)
def test_atlas_bifurcation_and_integrity_are_the_command_lines(cli, tmp_path, command, flags, call):
    out = cli_outputs(cli, tmp_path, command, command, flags)
    result = call()
    assert result.kind == command and result.complete
    assert_columns_equal(result.tables["main"], out / f"{command}.csv")
    result.write(csv=tmp_path / "py.csv", png=tmp_path / "py.png")
    assert (tmp_path / "py.csv").read_bytes() == (out / f"{command}.csv").read_bytes()
    assert (tmp_path / "py.png").read_bytes() == (out / f"{command}.png").read_bytes()


SEAWAY = dict(fs=0.03, peak=1.02, components=40, realisations=16, t_end=400.0,
              threshold=30.0, exposure=[100.0, 400.0], confidence=0.9, sea_seed=3,
              levels=[5.0, 20.0], spin_up=50.0, tail_from=20.0, self_check=8)
SEAWAY_FLAGS = ["--fs", "0.03", "--peak", "1.02", "--components", "40", "--realisations", "16",
                "--t-end", "400", "--threshold", "30", "--exposure", "100,400",
                "--confidence", "0.9", "--sea-seed", "3", "--levels", "5,20", "--spin-up", "50",
                "--tail-from", "20", "--self-check", "8"]


def test_a_seaway_study_is_the_command_lines_and_its_intervals_are_scipys(cli, tmp_path):
    from scipy.stats import binomtest, chi2

    out = cli_outputs(cli, tmp_path, "seaway", "seaway",
                      SEAWAY_FLAGS + ["--json", str(tmp_path / "seaway.json")])
    result = pitchroll.seaway(**SEAWAY)
    assert result.kind == "seaway" and result.complete and result.planned == 16
    for table in ["main", "exposure", "survival", "upcrossings", "selfcheck", "spectra"]:
        name = "seaway.csv" if table == "main" else f"seaway.{table}.csv"
        assert_columns_equal(result.tables[table], out / name)
    result.write(csv=tmp_path / "py.csv", png=tmp_path / "py.png", json=tmp_path / "py.json")
    for name in ["csv", "exposure.csv", "survival.csv", "upcrossings.csv", "selfcheck.csv",
                 "spectra.csv", "png"]:
        assert (tmp_path / f"py.{name}").read_bytes() == (out / f"seaway.{name}").read_bytes(), name
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "seaway.json").read_bytes()
    # The summary is the JSON document; its tail rate's Garwood interval is SciPy's χ²'s.
    summary = result.summary
    assert summary == json.loads((tmp_path / "seaway.json").read_text())
    tail = summary["tail"]
    failed_after = result.exceedance_t[result.exceedance_t > 20.0]
    assert tail["tail_from"] == 20.0 and tail["failures"] == len(failed_after) > 0
    d, exposure = tail["failures"], tail["exposure"]
    assert tail["garwood"] == pytest.approx(
        [chi2.ppf(0.05, 2 * d) / (2 * exposure), chi2.ppf(0.95, 2 * d + 2) / (2 * exposure)],
        rel=1e-10)
    # The self-check's eight realisations, against the closed forms within a few errors.
    check = summary["self_check"]
    assert check["realisations"] == 8 and check["passed"]
    assert list(result.selfcheck["quantity"]) == ["sigma_x", "sigma_xdot", "zero_upcrossing_rate"]
    assert all(abs(z) < 4 for z in result.selfcheck["z"])
    assert np.count_nonzero(~np.isnan(result.check_mean_square_x)) == 8
    # The spectra: the forcing's integrates to the band's share of m0 = (fs/4)².
    spectra = result.spectra
    bin_width = spectra["omega"][1]
    assert spectra["forcing_S"].sum() * bin_width == pytest.approx(
        summary["band_share"] * (0.03 / 4) ** 2, rel=0.02)
    # The failures by each exposure time, and their intervals as SciPy computes them.
    failed = result.exceedance_t[~np.isnan(result.exceedance_t)]
    assert 0 < len(failed) < 16
    e = result.exposure
    for i, t in enumerate([100.0, 400.0]):
        k, n = int(e["failures"][i]), int(e["observed"][i])
        assert (e["exposure_t"][i], k, n) == (t, int((failed <= t).sum()), 16)
        test = binomtest(k, n)
        for method, lo, hi in [("wilson", "wilson_lo", "wilson_hi"), ("exact", "cp_lo", "cp_hi")]:
            ci = test.proportion_ci(0.9, method)
            assert e[lo][i] == pytest.approx(ci.low, rel=1e-10, abs=1e-14), (method, t)
            assert e[hi][i] == pytest.approx(ci.high, rel=1e-10, abs=1e-14), (method, t)
    # Refused by the library before any work, naming what is wrong.
    with pytest.raises(pitchroll.InvalidInput, match="exposure 500"):
        pitchroll.seaway(fs=0.03, t_end=400.0, exposure=500.0)
    with pytest.raises(pitchroll.InvalidInput, match="sea gamma = 30"):
        pitchroll.seaway(fs=0.03, gamma=30.0)


PICKLED = [
    lambda: pitchroll.sweep(**SWEEP, lyapunov=True),
    lambda: pitchroll.basin(**BASIN),
    lambda: pitchroll.atlas("omega2:0.44:0.52:3", "f1:0.002:0.008:2", t_end=300.0),
    lambda: pitchroll.bifurcation("f1", 0, 0.02, 5, t_end=300.0),
    lambda: pitchroll.integrity("f1", 0.004, 0.03, 2, omega2=0.46, res=(4, 4), t_end=300.0),
    lambda: pitchroll.continue_orbit("omega2", 0.44, 0.56, with_sweep=3, t_end=300.0),
    lambda: pitchroll.paper("fig3"),
    lambda: pitchroll.transient(omega2=0.46, f1=0.008, n=10, t_end=1000.0, resamples=20),
    lambda: pitchroll.seaway(fs=0.03, peak=1.02, components=30, realisations=6, t_end=300.0),
]


@pytest.mark.parametrize("call", PICKLED)
def test_a_result_pickles_whole(tmp_path, call):
    import pickle

    result = call()
    again = pickle.loads(pickle.dumps(result))
    assert type(again) is type(result) and again.kind == result.kind
    assert (again.planned, again.present, again.title) == (result.planned, result.present,
                                                            result.title)
    for table, columns in result.tables.items():
        for name, column in columns.items():
            assert np.array_equal(again.tables[table][name], column, equal_nan=column.dtype.kind == "f"), (table, name)
    # Everything the result writes, from what it kept: the same bytes.
    result.write(csv=tmp_path / "a.csv", png=tmp_path / "a.png")
    again.write(csv=tmp_path / "b.csv", png=tmp_path / "b.png")
    for a in sorted(tmp_path.glob("a.*")):
        b = tmp_path / ("b" + a.name[1:])
        assert a.read_bytes() == b.read_bytes(), a.name


def _sweep_in_a_worker(f1):
    return pitchroll.sweep("omega2", 0.44, 0.52, 3, f1=f1, t_end=300.0)


def test_results_cross_processes():
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(2) as pool:
        results = pool.map(_sweep_in_a_worker, [0.004, 0.006])
    for f1, result in zip([0.004, 0.006], results):
        here = _sweep_in_a_worker(f1)
        assert np.array_equal(result.a2, here.a2) and list(result.ic) == list(here.ic)
