"""`ship=`: a ship's righting curve and roll damping, from a file or a dict of its keys, in
`run`, `continue_orbit` and every experiment — the command line's `--ship` numbers, bit for
bit."""

import json

import numpy as np
import pytest

import pitchroll
from test_experiments import assert_columns_equal

SOFT = {"name": "softening", "source": "test", "righting": {"polynomial": [1.0, -0.2]},
        "damping": {"linear": 0.004, "quadratic": 0.01}}
SOFT_TOML = ('name = "softening"\nsource = "test"\n[righting]\npolynomial = [1.0, -0.2]\n'
             "[damping]\nlinear = 0.004\nquadratic = 0.01\n")


def test_a_ships_run_from_a_file_or_a_dict_is_the_command_lines(cli, tmp_path):
    path = tmp_path / "soft.toml"
    path.write_text(SOFT_TOML)
    out = tmp_path / "cli"
    cli("run", "--ship", path, "--omega2", "0.46", "--t-end", "600", "--csv", out / "run.csv",
        "--json", out / "run.json", "--rrd", out / "run.rrd")
    by_file = pitchroll.run(ship=path, omega2=0.46, t_end=600.0)
    by_dict = pitchroll.run(ship=SOFT, omega2=0.46, t_end=600.0)
    columns = ["t", "x", "xdot", "phi", "phidot"]
    assert_columns_equal({k: by_file[k] for k in columns}, out / "run.csv")
    for k in columns:
        np.testing.assert_array_equal(by_file[k], by_dict[k])
    summary = json.loads((out / "run.json").read_text())
    assert by_file.summary["a2"] == summary["a2"]
    # The ship's curve and damping, not the pendulum's (c2 the file's 0.004 in both).
    pendulum = pitchroll.run(omega2=0.46, t_end=600.0, c2=0.004)
    assert by_file.summary["a2"] != pendulum.summary["a2"]


def test_a_ships_orbits_are_continued_as_the_command_line_continues_them(cli, tmp_path):
    path = tmp_path / "soft.toml"
    path.write_text(SOFT_TOML)
    out = tmp_path / "cli"
    flags = ["--param", "omega2", "--from", "0.40", "--to", "0.60"]
    cli("continue", "--ship", path, *flags, "--csv", out / "c.csv", "--json", out / "c.json")
    result = pitchroll.continue_orbit("omega2", 0.40, 0.60, ship=SOFT)
    assert_columns_equal(result.tables["main"], out / "c.csv")
    assert result.document == json.loads((out / "c.json").read_text())
    assert result.document["ship"] == "softening"
    assert list(result.bifurcations["kind"]).count("flip") >= 2


def test_a_ships_experiments_are_the_command_lines(
    cli, tmp_path
):
    path = tmp_path / "soft.toml"
    path.write_text(SOFT_TOML)
    out = tmp_path / "cli"
    ship = ["--ship", path, "--t-end", "600"]
    omega2 = ["--param", "omega2", "--from", "0.44", "--to", "0.52"]
    cli("sweep", *omega2, "--points", "3", *ship, "--csv", out / "s.csv")
    cli("atlas", "--x", "omega2:0.44:0.52:3", "--y", "f1:0.002:0.008:2", *ship,
        "--csv", out / "a.csv")
    cli("bifurcation", *omega2, "--points", "3", *ship, "--csv", out / "b.csv")
    cli("continue", *omega2, "--with-sweep", "3", *ship, "--csv", out / "c.csv")
    sweep = pitchroll.sweep("omega2", 0.44, 0.52, 3, ship=SOFT, t_end=600.0)
    assert_columns_equal(sweep.tables["main"], out / "s.csv")
    atlas = pitchroll.atlas(("omega2", 0.44, 0.52, 3), ("f1", 0.002, 0.008, 2), ship=path,
                            t_end=600.0)
    assert_columns_equal(atlas.tables["main"], out / "a.csv")
    diagram = pitchroll.bifurcation("omega2", 0.44, 0.52, 3, ship=SOFT, t_end=600.0)
    assert_columns_equal(diagram.tables["main"], out / "b.csv")
    orbits = pitchroll.continue_orbit("omega2", 0.44, 0.52, ship=SOFT, with_sweep=3,
                                      t_end=600.0)
    assert_columns_equal(orbits.sweep, out / "c.sweep.csv")
    cli("basin", "--res", "6x5", *ship, "--csv", out / "basin.csv")
    basin = pitchroll.basin(res=(6, 5), ship=SOFT, t_end=600.0)
    assert_columns_equal(basin.tables["main"], out / "basin.csv")
    cli("integrity", "--param", "f1", "--from", "0.002", "--to", "0.01", "--points", "2",
        "--res", "5x4", *ship, "--csv", out / "i.csv")
    integrity = pitchroll.integrity("f1", 0.002, 0.01, 2, res=(5, 4), ship=SOFT, t_end=600.0)
    assert_columns_equal(integrity.tables["main"], out / "i.csv")
    cli("transient", "--n", "16", *ship, "--csv", out / "t.csv")
    transient = pitchroll.transient(n=16, ship=path, t_end=600.0)
    assert_columns_equal(transient.tables["main"], out / "t.csv")
    # The ship's, not the pendulum's (c2 the file's 0.004 in both).
    pendulum = pitchroll.sweep("omega2", 0.44, 0.52, 3, t_end=600.0, c2=0.004)
    assert not np.array_equal(sweep.tables["main"]["a2"], pendulum.tables["main"]["a2"])


@pytest.mark.parametrize(
    "call, ship, needle",
    [
        (lambda ship: pitchroll.run(ship=ship, t_end=10.0),
         {**SOFT, "colour": 3}, "unknown field `colour`"),
        (lambda ship: pitchroll.run(ship=ship, t_end=10.0),
         {**SOFT, "righting": {"polynomial": [2.0]}}, "polynomial"),
        (lambda ship: pitchroll.run(ship=ship, t_end=10.0, c2=0.01), SOFT, "both set c2"),
        (lambda ship: pitchroll.run(ship=ship, t_end=10.0), "missing.toml", "missing.toml"),
        (lambda ship: pitchroll.run(ship=ship, t_end=10.0, ramp="f1:0:0.01"), SOFT,
         "holds its parameters fixed"),
        (lambda ship: pitchroll.sweep("omega2", 0.4, 0.6, 3, ship=ship, c2=0.01), SOFT,
         "both set c2"),
    ],
)
def test_a_bad_ship_or_a_contradicting_keyword_is_refused_before_any_work(call, ship, needle):
    with pytest.raises(pitchroll.InvalidInput, match=needle):
        call(ship)


def test_a_ship_of_the_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match="ship must be"):
        pitchroll.run(ship=3, t_end=10.0)
