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

import numbers
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _pitchroll
from ._pitchroll import InvalidInput, __version__
from ._progress import ProgressArg, callback
from ._results import AtlasResult, BasinResult, BifurcationResult, IntegrityResult, Result, SweepResult

__all__ = [
    "IC_A",
    "IC_B",
    "InvalidInput",
    "Result",
    "SweepResult",
    "BasinResult",
    "AtlasResult",
    "BifurcationResult",
    "IntegrityResult",
    "sweep",
    "basin",
    "atlas",
    "bifurcation",
    "integrity",
    "__version__",
]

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


def _model(omega1, omega2, c1, c2, f1, f2, omega) -> Dict[str, float]:
    given = dict(omega1=omega1, omega2=omega2, c1=c1, c2=c2, f1=f1, f2=f2, omega=omega)
    return {name: _real(name, value) for name, value in given.items()}


def _integration(t_end, dt, steady_fraction, capsize_angle) -> Dict[str, Optional[float]]:
    return {
        "t_end": _real("t_end", t_end),
        "dt": _real("dt", dt),
        "steady_fraction": _real("steady_fraction", steady_fraction),
        "capsize_angle": _optional_real("capsize_angle", capsize_angle),
    }


def _call(native, args: Dict[str, Any], label: str, progress, threads, partial):
    report, close = callback(progress, label)
    try:
        return native(args, report, _threads(threads), _flag("partial", partial))
    finally:
        close()


# -- the experiments ------------------------------------------------------------------------


def sweep(
    param: str,
    start: float,
    stop: float,
    points: int = 81,
    *,
    omega1: float = 1.0,
    omega2: float = 0.51,
    c1: float = 0.005,
    c2: float = 0.005,
    f1: float = 0.004,
    f2: float = 0.0,
    omega: float = 1.04,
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
    default 90)."""
    args = {
        "param": _text("param", param),
        "start": _real("start", start),
        "stop": _real("stop", stop),
        "points": _count("points", points),
        "model": _model(omega1, omega2, c1, c2, f1, f2, omega),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "ics": _states("ics", ics),
        "continuation": _text("continuation", continuation),
        "lyapunov": _flag("lyapunov", lyapunov),
        "full_length": _flag("full_length", full_length),
    }
    return SweepResult(_call(_pitchroll.sweep, args, "sweep", progress, threads, partial))


def basin(
    *,
    omega1: float = 1.0,
    omega2: float = 0.51,
    c1: float = 0.005,
    c2: float = 0.005,
    f1: float = 0.004,
    f2: float = 0.0,
    omega: float = 1.04,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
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
    faster at low damping); ``full_length`` runs every cell to ``t_end``."""
    args = {
        "model": _model(omega1, omega2, c1, c2, f1, f2, omega),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "plane": _plane_grid(plane, x_range, y_range, res, ic),
        "recurrence": _flag("recurrence", recurrence),
        "full_length": _flag("full_length", full_length),
    }
    return BasinResult(_call(_pitchroll.basin, args, "basin", progress, threads, partial))


def atlas(
    x: Union[str, Tuple[str, float, float, int]],
    y: Union[str, Tuple[str, float, float, int]],
    *,
    omega1: float = 1.0,
    omega2: float = 0.51,
    c1: float = 0.005,
    c2: float = 0.005,
    f1: float = 0.004,
    f2: float = 0.0,
    omega: float = 1.04,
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
    ``continuation="rows"`` starts each cell from its left neighbour's final state."""
    args = {
        "model": _model(omega1, omega2, c1, c2, f1, f2, omega),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "x": _range("x", x),
        "y": _range("y", y),
        "ics": _states("ics", ics),
        "continuation": _text("continuation", continuation),
        "lyapunov": _flag("lyapunov", lyapunov),
        "full_length": _flag("full_length", full_length),
    }
    return AtlasResult(_call(_pitchroll.atlas, args, "atlas", progress, threads, partial))


def bifurcation(
    param: str,
    start: float,
    stop: float,
    points: int = 121,
    *,
    omega1: float = 1.0,
    omega2: float = 0.51,
    c1: float = 0.005,
    c2: float = 0.005,
    f1: float = 0.004,
    f2: float = 0.0,
    omega: float = 1.04,
    t_end: float = 3000.0,
    dt: float = 0.01,
    steady_fraction: float = 0.1,
    capsize_angle: Optional[float] = None,
    ic: State = IC_A,
    continuation: bool = False,
    full_length: bool = False,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
    partial: bool = False,
) -> BifurcationResult:
    """A stroboscopic bifurcation diagram (``pitchroll bifurcation``): the steady sections of
    the run from ``ic`` at each of ``points`` values of ``param``, one row per section.
    ``continuation`` starts each value from the previous one's final state."""
    args = {
        "model": _model(omega1, omega2, c1, c2, f1, f2, omega),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "range": _range("range", (param, start, stop, points)),
        "ic": _state("ic", ic),
        "continuation": _flag("continuation", continuation),
        "full_length": _flag("full_length", full_length),
    }
    return BifurcationResult(
        _call(_pitchroll.bifurcation, args, "bifurcation", progress, threads, partial)
    )


def integrity(
    param: str,
    start: float,
    stop: float,
    points: int = 21,
    *,
    omega1: float = 1.0,
    omega2: float = 0.51,
    c1: float = 0.005,
    c2: float = 0.005,
    f1: float = 0.004,
    f2: float = 0.0,
    omega: float = 1.04,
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
    ``points`` values of ``param`` — the basin's integrity curve and its erosion."""
    args = {
        "model": _model(omega1, omega2, c1, c2, f1, f2, omega),
        "integration": _integration(t_end, dt, steady_fraction, capsize_angle),
        "range": _range("range", (param, start, stop, points)),
        "plane": _plane_grid(plane, x_range, y_range, res, ic),
        "full_length": _flag("full_length", full_length),
    }
    return IntegrityResult(
        _call(_pitchroll.integrity, args, "integrity", progress, threads, partial)
    )
