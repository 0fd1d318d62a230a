"""pitchroll from Python: the pitch–roll (spring-pendulum) ship model's experiments, run by
the Rust library at its engine's speed, their results as NumPy arrays.

    import pitchroll
    s = pitchroll.sweep("omega2", 0.44, 0.56, points=41)   # fig 1a's response curves
    omega2, a1, a2 = s.curve("A")
    b = pitchroll.basin(omega2=0.46, res=(60, 60))         # fig 2b's basins
    b.write(csv="basin.csv", png="basin.png", rrd="basin.rrd")

Every function takes the command line's flags as keyword arguments (``--t-end`` is
``t_end``, ``--from``/``--to`` are ``start``/``stop``), with the command line's defaults, and
gives the same numbers as the command line, bit for bit. Long calls release the GIL; Ctrl-C
raises ``KeyboardInterrupt`` within half a second (or, with ``partial=True``, returns what was
done, marked incomplete); ``progress=True`` shows a tqdm bar, a callable gets
``(done, planned)``; ``threads=N`` bounds the cores used. A value the library cannot take
raises :class:`InvalidInput` (a ``ValueError``) before any work, naming it.
"""

from __future__ import annotations

import json
import numbers
import os
from typing import Any, Dict, Mapping, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _pitchroll
from ._pitchroll import InvalidInput, __version__
from ._progress import ProgressArg, callback
from ._results import (
    AtlasResult,
    BasinResult,
    BifurcationResult,
    ContinuationResult,
    IntegrityResult,
    Result,
    RunResult,
    SeawayResult,
    SweepResult,
    TransientResult,
)

__all__ = [
    "IC_A",
    "IC_B",
    "InvalidInput",
    "PARAMETERS",
    "Parameter",
    "Result",
    "RunResult",
    "SweepResult",
    "TransientResult",
    "SeawayResult",
    "BasinResult",
    "AtlasResult",
    "BifurcationResult",
    "ContinuationResult",
    "IntegrityResult",
    "run",
    "sweep",
    "basin",
    "atlas",
    "bifurcation",
    "integrity",
    "continue_orbit",
    "transient",
    "seaway",
    "paper",
    "presets",
    "__version__",
]


class Parameter(NamedTuple):
    """One of the model's parameters, as the library's table gives it: every function's
    keyword of that ``name``, its default ``default``."""

    name: str
    """The keyword (and the command line's flag, ``--omega2``)."""
    symbol: str
    """Its symbol in figures and summaries (``ω₂``)."""
    meaning: str
    """What it is, in a few words."""
    description: str
    """Its description, as the command line's help gives it."""
    domain: str
    """The values it may take, in words."""
    default: float
    """Its default, every function's."""


PARAMETERS: Tuple[Parameter, ...] = tuple(Parameter(**p) for p in _pitchroll.parameters())
"""The model's parameters, in order: the keywords every function takes for the model, with
their defaults, made from the library's table of them."""

_DEFAULT: Dict[str, float] = {p.name: p.default for p in PARAMETERS}

IC_A: Tuple[float, float, float, float] = (0.2, 0.04, 0.1, 0.02)
"""The paper's initial condition A: (x, ẋ, φ, φ̇)."""
IC_B: Tuple[float, float, float, float] = (0.02, -0.04, 0.03, 0.02)
"""The paper's initial condition B."""

State = Sequence[float]


# -- arguments, checked for their type here, for their value by the library -----------------


def _real(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, not {type(value).__name__} ({value!r})")
    return float(value)


def _optional_real(name: str, value: Any) -> Optional[float]:
    return None if value is None else _real(name, value)


def _count(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be a whole number, not {type(value).__name__} ({value!r})")
    if value < 0:
        raise InvalidInput(f"{name} = {value}: must be a whole number, at least 0")
    return int(value)


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, not {type(value).__name__} ({value!r})")
    return bool(value)


def _text(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str, not {type(value).__name__} ({value!r})")
    return value


def _state(name: str, value: Any) -> Tuple[float, float, float, float]:
    values = np.asarray(value, dtype=object) if not isinstance(value, np.ndarray) else value
    if values.shape != (4,):
        raise InvalidInput(
            f"{name} = {value!r}: an initial condition is 4 numbers (x, xdot, phi, phidot)"
        )
    x, xdot, phi, phidot = (_real(f"{name}[{i}]", v) for i, v in enumerate(values.tolist()))
    return (x, xdot, phi, phidot)


def _states(name: str, value: Any) -> list:
    if value is None:
        return []
    if isinstance(value, np.ndarray):
        if value.ndim != 2 or value.shape[1] != 4:
            raise InvalidInput(
                f"{name}: an array of initial conditions has shape (n, 4), not {value.shape}"
            )
        return [_state(f"{name}[{i}]", row) for i, row in enumerate(value)]
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise TypeError(
            f"{name} must be a list of (x, xdot, phi, phidot) or an (n, 4) array, "
            f"not {type(value).__name__}"
        )
    return [_state(f"{name}[{i}]", ic) for i, ic in enumerate(value)]


def _pair(name: str, value: Any) -> Tuple[float, float]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != 2:
        raise TypeError(f"{name} must be a pair (low, high), not {value!r}")
    return (_real(f"{name}[0]", value[0]), _real(f"{name}[1]", value[1]))


def _resolution(value: Any) -> Tuple[int, int]:
    if isinstance(value, str):
        n, sep, m = value.lower().partition("x")
        if not sep or not n.strip().isdigit() or not m.strip().isdigit():
            raise InvalidInput(f"res = {value!r}: expected NxM, e.g. '40x40', or (40, 40)")
        return int(n), int(m)
    if not isinstance(value, Sequence) or len(value) != 2:
        raise TypeError(f"res must be (nx, ny) or 'NxM', not {value!r}")
    return _count("res[0]", value[0]), _count("res[1]", value[1])


def _plane(value: Any) -> Tuple[str, str]:
    if isinstance(value, str):
        u, sep, v = value.partition(",")
        if not sep:
            raise InvalidInput(
                f"plane = {value!r}: two of x, xdot, phi, phidot, e.g. 'x,phi' or ('x', 'phi')"
            )
        return u.strip(), v.strip()
    if not isinstance(value, Sequence) or len(value) != 2:
        raise TypeError(f"plane must be ('x', 'phi') or 'x,phi', not {value!r}")
    return _text("plane[0]", value[0]), _text("plane[1]", value[1])


def _plane_grid(plane, x_range, y_range, res, ic) -> Dict[str, Any]:
    return {
        "coordinates": _plane(plane),
        "x_range": _pair("x_range", x_range),
        "y_range": _pair("y_range", y_range),
        "res": _resolution(res),
        "ic": _state("ic", ic),
    }


def _range(name: str, value: Any) -> Tuple[str, float, float, int]:
    if isinstance(value, str):
        parts = value.split(":")
        if len(parts) != 4:
            raise InvalidInput(
                f"{name} = {value!r}: expected param:from:to:points, e.g. 'omega2:0.40:0.60:81'"
            )
        try:
            value = (parts[0], float(parts[1]), float(parts[2]), int(parts[3]))
        except ValueError:
            raise InvalidInput(f"{name} = {value!r}: from and to numbers, points whole") from None
    if not isinstance(value, Sequence) or len(value) != 4:
        raise TypeError(f"{name} must be (param, start, stop, points), not {value!r}")
    return (
        _text(f"{name}[0]", value[0]),
        _real(f"{name}[1]", value[1]),
        _real(f"{name}[2]", value[2]),
        _count(f"{name}[3]", value[3]),
    )


def _threads(value: Any) -> Optional[int]:
    if value is None:
        return None
    threads = _count("threads", value)
    if threads == 0:
        raise InvalidInput("threads = 0: at least 1 (or None: every core)")
    return threads


def _model(**given: Any) -> Dict[str, float]:
    return {p.name: _real(p.name, given[p.name]) for p in PARAMETERS}


def _integration(
    t_end, dt, steady_fraction, capsize_angle, method="rk4", rtol=None, atol=None
) -> Dict[str, Any]:
    return {
        "t_end": _real("t_end", t_end),
        "dt": _real("dt", dt),
        "steady_fraction": _real("steady_fraction", steady_fraction),
        "capsize_angle": _optional_real("capsize_angle", capsize_angle),
        "method": _text("method", method),
        "rtol": _optional_real("rtol", rtol),
        "atol": _optional_real("atol", atol),
    }


def _call(native, args: Dict[str, Any], label: str, progress, threads, partial):
    return _call_native(
        lambda report, threads_, partial_: native(args, report, threads_, partial_),
        label,
        progress,
        threads,
        partial,
    )


def _call_native(call, label: str, progress, threads, partial):
    threads_, partial_ = _threads(threads), _flag("partial", partial)
    report, close = callback(progress, label)
    try:
        return call(report, threads_, partial_)
    finally:
        close()


def _ramp(value: Any) -> Optional[Tuple[str, float, float]]:
    if value is None:
        return None
    if isinstance(value, str):
        parts = value.split(":")
        if len(parts) != 3:
            raise InvalidInput(f"ramp = {value!r}: expected param:from:to, e.g. 'f1:0:0.03'")
        try:
            value = (parts[0], float(parts[1]), float(parts[2]))
        except ValueError:
            raise InvalidInput(f"ramp = {value!r}: from and to must be numbers") from None
    if isinstance(value, (bytes, str)) or not isinstance(value, Sequence) or len(value) != 3:
        raise TypeError(f"ramp must be (param, from, to) or 'param:from:to', not {value!r}")
    return (_text("ramp[0]", value[0]), _real("ramp[1]", value[1]), _real("ramp[2]", value[2]))


DEFAULT_VIEWER = "rerun+http://127.0.0.1:9876/proxy"
"""The viewer ``live=True`` streams to: a Rerun viewer on this machine, its default port."""


def _live(value: Any) -> Optional[str]:
    if value is None or value is False:
        return None
    if value is True:
        return DEFAULT_VIEWER
    return _text("live", value)


ShipArg = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]
"""``ship=``: a ship file's path (``--ship FILE.toml``), or a dict of the same keys."""


def _ship(value: Any) -> Optional[Dict[str, Optional[str]]]:
    if value is None:
        return None
    if isinstance(value, (str, os.PathLike)):
        return {"path": os.fspath(value), "json": None}
    if isinstance(value, Mapping):
        try:
            return {"path": None, "json": json.dumps(dict(value))}
        except (TypeError, ValueError) as e:
            raise TypeError(f"ship: the dict's values must be numbers, text and lists ({e})") from None
    raise TypeError(
        f"ship must be a ship file's path or a dict of its keys, not {type(value).__name__}"
    )


def _path_arg(name: str, value: Any) -> Optional[str]:
    if value is None:
        return None
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name} must be a path, not {type(value).__name__} ({value!r})")
    return os.fspath(value)


# -- the experiments ------------------------------------------------------------------------


def run(
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    method: str = "rk4",
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    ic: State = IC_A,
    ramp: Union[None, str, Tuple[str, float, float]] = None,
    log_every: int = 1,
    realtime: Optional[float] = None,
    lyapunov: bool = False,
    lyapunov_spectrum: bool = False,
    pitch_scale: float = 30.0,
    trail: float = 60.0,
    rrd: Optional["os.PathLike[str] | str"] = None,
    live: Union[None, bool, str] = None,
    progress: ProgressArg = False,
    partial: bool = False,
) -> RunResult:
    """One run (``pitchroll run``) from ``ic``, diagnosed as the command line diagnoses it,
    every ``log_every``-th step kept: ``result.t``, ``result.x``, ``result.xdot``,
    ``result.phi``, ``result.phidot`` (arrays), ``result.sections``, ``result.summary``.

    ``rrd`` records the run into that file, ``live`` streams it to a Rerun viewer (a
    ``rerun+http://…/proxy`` URL, or ``True`` for one on this machine's default port) as
    ``--rrd`` and ``--connect`` do; ``realtime`` paces it at that many time units a second,
    for watching. ``ramp`` drifts one parameter over the run, ``(param, from, to)`` or
    ``"f1:0:0.03"``. ``lyapunov`` adds the largest Lyapunov exponent, ``lyapunov_spectrum``
    all four. ``method="dop853"`` integrates by the adaptive DOP853 (``rtol``, ``atol``;
    ``dt`` is then the output step) instead of the paper's RK4, as ``--method`` does, here
    and in ``sweep``, ``basin`` and ``bifurcation``. ``ship`` runs a ship's righting curve and
    roll damping in place of the pendulum's (``--ship``: a ship file's path, or a dict of its
    keys; its ``[damping] linear`` is ``c2``, and a ``c2`` other than the default beside it is
    refused; capsize at its curve's angle of vanishing stability unless ``capsize_angle``
    says otherwise). The model's parameters and the run's settings are the other keywords."""
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(
            t_end, dt, steady_fraction, capsize_angle, method, rtol, atol
        ),
        "ic": _state("ic", ic),
        "ramp": _ramp(ramp),
        "log_every": _count("log_every", log_every),
        "realtime": _optional_real("realtime", realtime),
        "lyapunov": _flag("lyapunov", lyapunov),
        "lyapunov_spectrum": _flag("lyapunov_spectrum", lyapunov_spectrum),
        "pitch_scale": _real("pitch_scale", pitch_scale),
        "trail": _real("trail", trail),
    }
    report, close = callback(progress, "run (time units)")
    try:
        native = _pitchroll.run(
            args,
            _path_arg("rrd", rrd),
            _live(live),
            report,
            _flag("partial", partial),
        )
    finally:
        close()
    return RunResult(native, args)



def sweep(
    param: str,
    start: float,
    stop: float,
    points: int = 81,
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    method: str = "rk4",
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    ics: Union[None, Sequence[State], np.ndarray] = None,
    continuation: str = "none",
    lyapunov: bool = False,
    full_length: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> SweepResult:
    """Frequency-response curves (``pitchroll sweep``): a1, a2, regime and period of every
    run as ``param`` (``omega1``, ``omega2``, ``c1``, ``c2``, ``f1``, ``f2`` or ``omega``) goes
    from ``start`` to ``stop`` in ``points`` values, from each initial condition in ``ics``
    (default: the paper's A and B, labelled ``A``, ``B``, … in the ``ic`` column).

    ``continuation`` (``none``, ``up``, ``down``, ``both``) starts each point from the
    previous one's final state (hysteresis and its jumps); ``lyapunov`` adds each point's
    largest Lyapunov exponent; ``full_length`` runs every point to ``t_end`` as the paper
    does, rather than ending a run once it has settled on a periodic orbit. The model's
    parameters and the run's settings are the other keywords (``capsize_angle`` in degrees,
    default 90; a ship's, with ``ship`` as in :func:`run`, its curve's angle of vanishing
    stability)."""
    args = {
        "param": _text("param", param),
        "start": _real("start", start),
        "stop": _real("stop", stop),
        "points": _count("points", points),
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(
            t_end, dt, steady_fraction, capsize_angle, method, rtol, atol
        ),
        "ics": _states("ics", ics),
        "continuation": _text("continuation", continuation),
        "lyapunov": _flag("lyapunov", lyapunov),
        "full_length": _flag("full_length", full_length),
    }
    return SweepResult(_call(_pitchroll.sweep, args, "sweep", progress, threads, partial), args)


def basin(
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    method: str = "rk4",
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    plane: Union[str, Tuple[str, str]] = ("x", "phi"),
    x_range: Tuple[float, float] = (-0.6, 0.6),
    y_range: Tuple[float, float] = (-0.6, 0.6),
    res: Union[str, Tuple[int, int]] = (40, 40),
    ic: State = IC_A,
    recurrence: bool = False,
    full_length: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> BasinResult:
    """Basins of attraction (``pitchroll basin``) on a plane of initial conditions: two of
    ``x``, ``xdot``, ``phi``, ``phidot`` (``plane``, horizontal then vertical) over
    ``x_range`` × ``y_range`` on an ``res = (nx, ny)`` grid, the other two coordinates those
    of ``ic``. Each cell's run is labelled with the attractor its steady sections reach; the
    attractors are told apart by their sections and regime (``result.attractors``), the cells'
    labels are ``result.labels``, an ``(ny, nx)`` array.

    ``recurrence`` labels a cell as soon as it follows an attractor pilot cells found (much
    faster at low damping); ``full_length`` runs every cell to ``t_end``. ``ship`` runs a ship,
    as in :func:`run`."""
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(
            t_end, dt, steady_fraction, capsize_angle, method, rtol, atol
        ),
        "plane": _plane_grid(plane, x_range, y_range, res, ic),
        "recurrence": _flag("recurrence", recurrence),
        "full_length": _flag("full_length", full_length),
    }
    return BasinResult(_call(_pitchroll.basin, args, "basin", progress, threads, partial), args)


def atlas(
    x: Union[str, Tuple[str, float, float, int]],
    y: Union[str, Tuple[str, float, float, int]],
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    ics: Union[None, Sequence[State], np.ndarray] = None,
    continuation: str = "none",
    lyapunov: bool = False,
    full_length: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> AtlasResult:
    """A parameter plane's regimes (``pitchroll atlas``): every cell of the grid ``x`` × ``y``
    — each ``(param, start, stop, points)`` or ``"param:start:stop:points"`` — run from each
    initial condition (default: A and B), with its regime, period, a1 and a2.
    ``continuation="rows"`` starts each cell from its left neighbour's final state. ``ship``
    runs a ship, as in :func:`run`."""
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "x": _range("x", x),
        "y": _range("y", y),
        "ics": _states("ics", ics),
        "continuation": _text("continuation", continuation),
        "lyapunov": _flag("lyapunov", lyapunov),
        "full_length": _flag("full_length", full_length),
    }
    return AtlasResult(_call(_pitchroll.atlas, args, "atlas", progress, threads, partial), args)


def bifurcation(
    param: str,
    start: float,
    stop: float,
    points: int = 121,
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    method: str = "rk4",
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    ic: State = IC_A,
    continuation: bool = False,
    full_length: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> BifurcationResult:
    """A stroboscopic bifurcation diagram (``pitchroll bifurcation``): the steady sections of
    the run from ``ic`` at each of ``points`` values of ``param``, one row per section.
    ``continuation`` starts each value from the previous one's final state. ``ship`` runs a
    ship, as in :func:`run`."""
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(
            t_end, dt, steady_fraction, capsize_angle, method, rtol, atol
        ),
        "range": _range("range", (param, start, stop, points)),
        "ic": _state("ic", ic),
        "continuation": _flag("continuation", continuation),
        "full_length": _flag("full_length", full_length),
    }
    return BifurcationResult(
        _call(_pitchroll.bifurcation, args, "bifurcation", progress, threads, partial), args
    )


def integrity(
    param: str,
    start: float,
    stop: float,
    points: int = 21,
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    plane: Union[str, Tuple[str, str]] = ("x", "phi"),
    x_range: Tuple[float, float] = (-0.6, 0.6),
    y_range: Tuple[float, float] = (-0.6, 0.6),
    res: Union[str, Tuple[int, int]] = (40, 40),
    ic: State = IC_A,
    full_length: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> IntegrityResult:
    """Safe-basin integrity (``pitchroll integrity``): the share of the plane's initial
    conditions that do not capsize (beyond ``capsize_angle``, default 40°) at each of
    ``points`` values of ``param`` — the basin's integrity curve and its erosion. ``ship``
    runs a ship, as in :func:`run` (capsize at 40° or at its curve's angle of vanishing
    stability, whichever is smaller)."""
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "range": _range("range", (param, start, stop, points)),
        "plane": _plane_grid(plane, x_range, y_range, res, ic),
        "full_length": _flag("full_length", full_length),
    }
    return IntegrityResult(
        _call(_pitchroll.integrity, args, "integrity", progress, threads, partial), args
    )


def continue_orbit(
    param: str,
    start: float,
    stop: float,
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    from_ic: Optional[State] = None,
    period: int = 1,
    with_sweep: Union[None, bool, int] = None,
    full_length: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> ContinuationResult:
    """Periodic orbits continued through ``param`` from ``start`` to ``stop``
    (``pitchroll continue``; pseudo-arclength, stable and unstable alike), with their
    Floquet multipliers and the folds, flips and Neimark–Sacker points found on them,
    switching onto the period-doubled branches. It starts from the no-roll orbit (Newton from
    rest), or with ``from_ic`` from the orbit of ``period`` forcing periods near where the
    run from that initial condition is at ``t_end``. ``with_sweep`` (a number of values, or
    ``True`` for 81) also runs the paper's sweep over the range, to draw over the branches.
    ``ship`` continues a ship's orbits, as in :func:`run` (its own sweep beside them with
    ``with_sweep``)."""
    if with_sweep is True:
        with_sweep = 81
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "param": _text("param", param),
        "start": _real("start", start),
        "stop": _real("stop", stop),
        "from_ic": None if from_ic is None else _state("from_ic", from_ic),
        "period": _count("period", period),
        "with_sweep": None
        if with_sweep is None or with_sweep is False
        else _count("with_sweep", with_sweep),
        "full_length": _flag("full_length", full_length),
    }
    return ContinuationResult(
        _call(_pitchroll.continue_orbit, args, "continuation", progress, threads, partial), args
    )


def _spread(value: Any) -> Tuple[float, float, float, float]:
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return (float(value),) * 4
    return _state("spread", value)


def _deltas(value: Any) -> list:
    if value is None:
        return list(_pitchroll.defaults()["deltas"])
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return [_real("delta", value)]
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(f"delta must be a number or a list of numbers, not {value!r}")
    return [_real(f"delta[{i}]", d) for i, d in enumerate(value)]


def transient(
    *,
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    f1: float = _DEFAULT["f1"],
    f2: float = _DEFAULT["f2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    n: int = 1000,
    spread: Union[float, State] = 0.05,
    seed: int = 1,
    ic: State = IC_A,
    grid: bool = False,
    plane: Union[str, Tuple[str, str]] = ("x", "phi"),
    x_range: Tuple[float, float] = (-0.6, 0.6),
    y_range: Tuple[float, float] = (-0.6, 0.6),
    res: Union[str, Tuple[int, int]] = (40, 40),
    ics: Union[None, Sequence[State], np.ndarray] = None,
    delta: Union[None, float, Sequence[float]] = None,
    resamples: int = 1000,
    tail_from: Optional[float] = None,
    saddle_at: Optional[float] = None,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> TransientResult:
    """Transients toward the attractors (``pitchroll transient``): an ensemble of
    trajectories — ``n`` drawn uniformly (``seed``) in the box ``ic ± spread`` (one
    half-width, or four), or with ``grid`` the plane's grid (``plane``, ``x_range``,
    ``y_range``, ``res``), or the initial conditions ``ics`` given — each run until it ends on
    a stable periodic orbit (found by Newton), capsizes, or reaches ``t_end`` (censored). Its
    lifetime at each distance ``delta`` (default the command line's, 0.2 … 0.005) is the last
    section time it was farther than δ from its orbit; the survival of the transients, their
    escape rates with bootstrap intervals (``resamples``; the tail from ``tail_from``, default
    the median lifetime) and the saddle's states (at ``saddle_at``, default ``t_end``/4) are
    the companion tables. ``ship`` runs a ship, as in :func:`run`."""
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega
        ),
        "ship": _ship(ship),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "plane": _plane_grid(plane, x_range, y_range, res, ic),
        "n": _count("n", n),
        "spread": _spread(spread),
        "seed": _count("seed", seed),
        "grid": _flag("grid", grid),
        "ics": None if ics is None else _states("ics", ics),
        "delta": _deltas(delta),
        "resamples": _count("resamples", resamples),
        "tail_from": _optional_real("tail_from", tail_from),
        "saddle_at": _optional_real("saddle_at", saddle_at),
    }
    return TransientResult(
        _call(_pitchroll.transient, args, "transient", progress, threads, partial), args
    )


_SEA = _pitchroll.defaults()


def seaway(
    *,
    fs: float,
    peak: Optional[float] = None,
    gamma: float = _SEA["sea_gamma"],
    sigma_a: float = _SEA["sea_sigma_a"],
    sigma_b: float = _SEA["sea_sigma_b"],
    components: int = _SEA["sea_components"],
    band: Optional[Tuple[float, float]] = None,
    spacing: str = "equal-energy-jitter",
    amplitudes: str = "deterministic",
    sea_seed: int = 0,
    f2_ratio: float = 0.0,
    allow_repetition: bool = False,
    realisations: int = 1000,
    ic: State = (0.0, 0.0, 0.01, 0.0),
    threshold: float = _SEA["seaway_threshold"],
    exposure: Union[None, float, Sequence[float]] = None,
    confidence: float = _SEA["seaway_confidence"],
    levels: Sequence[float] = tuple(_SEA["seaway_levels"]),
    spin_up: float = 0.0,
    tail_from: Optional[float] = None,
    self_check: int = _SEA["seaway_self_check"],
    omega1: float = _DEFAULT["omega1"],
    omega2: float = _DEFAULT["omega2"],
    c1: float = _DEFAULT["c1"],
    c2: float = _DEFAULT["c2"],
    omega: float = _DEFAULT["omega"],
    ship: ShipArg = None,
    t_end: float = 3000.0,
    dt: float = 0.01,
    method: str = "rk4",
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> SeawayResult:
    """The probability of dangerous roll in an irregular sea (``pitchroll seaway``): the
    sea state — a JONSWAP spectrum of the forcing of significant amplitude ``fs`` (4√m0),
    peak ``peak`` (default ``omega``), ``gamma``, cut into ``components`` harmonics over
    ``band`` (default 0.5·peak to 4·peak) — drawn ``realisations`` times (realisation r from
    stream r of ``sea_seed``), each run from ``ic`` to ``t_end`` or to its first |φ| beyond
    ``threshold`` degrees (a failure). ``result.exposure`` holds the probability of a failure
    by each ``exposure`` time (default ``t_end``) with Wilson's and Clopper–Pearson's
    intervals at ``confidence``, ``result.survival`` the survival function,
    ``result.upcrossings`` the rate of upcrossings of |φ| through each of ``levels``
    (degrees), counted from ``spin_up``; ``result.summary["tail"]`` the failures' rate past
    ``tail_from`` (default ``spin_up``) with Garwood's interval and a Kolmogorov–Smirnov test
    of a constant rate. The first ``self_check`` realisations also run on the no-roll plane
    from pitch's stationary linear response: ``result.selfcheck`` (and
    ``result.summary["self_check"]``) holds their σ_x, σ_ẋ and rate of zero upcrossings
    against the closed forms ∫|H|²S, ∫Ω²|H|²S and Rice's, with z-scores. The sea replaces
    f1·cos Ωt (so ``f1`` and ``f2`` are not keywords here); ``f2_ratio`` puts that multiple of
    the force on pitch on roll. The same numbers as the command line, bit for bit."""
    real = _real("omega", omega)
    sea = {
        "spectrum": {
            "significant": _real("fs", fs),
            "peak": real if peak is None else _real("peak", peak),
            "gamma": _real("gamma", gamma),
            "sigma_below": _real("sigma_a", sigma_a),
            "sigma_above": _real("sigma_b", sigma_b),
        },
        "components": _count("components", components),
        "band": None if band is None else _pair("band", band),
        "spacing": _text("spacing", spacing),
        "amplitudes": _text("amplitudes", amplitudes),
        "seed": _count("sea_seed", sea_seed),
        "roll_ratio": _real("f2_ratio", f2_ratio),
    }
    if exposure is not None and isinstance(exposure, numbers.Real):
        exposure = [exposure]
    args = {
        "model": _model(
            omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=_DEFAULT["f1"], f2=_DEFAULT["f2"],
            omega=omega,
        ),
        "ship": _ship(ship),
        "integration": _integration(t_end, dt, 0.1, None, method, rtol, atol),
        "sea": json.dumps(sea),
        "realisations": _count("realisations", realisations),
        "ic": _state("ic", ic),
        "threshold": _real("threshold", threshold),
        "exposure": None
        if exposure is None
        else [_real(f"exposure[{i}]", t) for i, t in enumerate(exposure)],
        "confidence": _real("confidence", confidence),
        "levels": [_real(f"levels[{i}]", level) for i, level in enumerate(levels)],
        "spin_up": _real("spin_up", spin_up),
        "tail_from": None if tail_from is None else _real("tail_from", tail_from),
        "self_check": _count("self_check", self_check),
        "allow_repetition": _flag("allow_repetition", allow_repetition),
    }
    return SeawayResult(
        _call(_pitchroll.seaway, args, "seaway", progress, threads, partial), args
    )


def presets() -> Dict[str, str]:
    """The paper's panels, ``{id: what it shows}``, in the paper's order (``pitchroll paper
    --list``)."""
    return dict(_pitchroll.presets())


def paper(
    id: str,
    *,
    resolution: Optional[int] = None,
    full_length: bool = False,
    continuation: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> Result:
    """One of the paper's panels (``pitchroll paper ID``; :func:`presets` lists them): the
    experiment the panel shows, with the paper's parameters. ``resolution`` replaces the
    preset's own values per sweep and cells per basin side (coarser is faster);
    ``continuation`` gives the response curves' variant (fig1a–d, fig6a–d) with their
    periodic orbits continued; ``full_length`` runs every point to T as the paper does.
    ``result.write(csv=…, png=…, rrd=…)`` writes what ``pitchroll paper`` writes for it."""
    args = {
        "id": _text("id", id),
        "resolution": None if resolution is None else _count("resolution", resolution),
        "full_length": _flag("full_length", full_length),
        "continuation": _flag("continuation", continuation),
    }
    native = _call_native(
        lambda report, threads_, partial_: _pitchroll.paper(
            args["id"],
            args["resolution"],
            args["full_length"],
            args["continuation"],
            report,
            threads_,
            partial_,
        ),
        f"paper {id}",
        progress,
        threads,
        partial,
    )
    return Result(native, args)
