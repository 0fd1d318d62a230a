"""`ship=`: a ship's righting curve and roll damping, from a file or a dict of its keys, in
`run` and `continue_orbit` — the command line's `--ship` numbers, bit for bit."""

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
        (lambda ship: pitchroll.continue_orbit("omega2", 0.4, 0.6, ship=ship, with_sweep=5),
         SOFT, "no sweep beside it"),
    ],
)
def test_a_bad_ship_or_a_contradicting_keyword_is_refused_before_any_work(call, ship, needle):
    with pytest.raises(pitchroll.InvalidInput, match=needle):
        call(ship)


def test_a_ship_of_the_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match="ship must be"):
        pitchroll.run(ship=3, t_end=10.0)
