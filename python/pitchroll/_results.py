"""The results of pitchroll's experiments: their tables as NumPy arrays, their summary, and
their files, written by the library's own writers (the same bytes as the command line's)."""

from __future__ import annotations

import functools
import json
import os
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ._pitchroll import NativeResult, NativeRun

PathLike = "str | os.PathLike[str]"


def _column(values: Any) -> np.ndarray:
    """A column as an array: the native arrays as they are (views of the memory the library
    filled), a list of text as an array of str."""
    if isinstance(values, np.ndarray):
        return values
    return np.asarray(values, dtype=str)


class Result:
    """An experiment's result.

    Its main table's columns — the columns of the CSV the command line writes, named as there
    — are attributes (``result.a2``) and items (``result["a2"]``), each a NumPy array;
    ``tables`` holds every table, companions included (a basin's ``attractors``).
    """

    def __init__(self, native: NativeResult, args: Dict[str, Any]) -> None:
        self._native = native
        self._args = args
        self.tables: Dict[str, Dict[str, np.ndarray]] = {
            (companion or "main"): {name: _column(v) for name, v in columns.items()}
            for companion, columns in native.tables()
        }

    # -- what it is ------------------------------------------------------------------------

    @property
    def kind(self) -> str:
        """The experiment's kind, as the command's name: ``sweep``, ``basin``, …"""
        return self._native.kind

    @property
    def title(self) -> str:
        """What is plotted, and the fixed parameters (the figure's title)."""
        return self._native.title

    @functools.cached_property
    def spec(self) -> Optional[Dict[str, Any]]:
        """The experiment's full specification (what its shards' parts carry):
        ``{"experiment": kind, "spec": {...}}``; ``None`` for a continuation, which does not
        split into parts."""
        spec = self._native.spec
        return None if spec is None else json.loads(spec)

    @property
    def planned(self) -> int:
        """The points (runs, cells) the experiment planned."""
        return self._native.completeness[0]

    @property
    def present(self) -> int:
        """The points the result holds: fewer than planned when it was interrupted."""
        return self._native.completeness[1]

    @property
    def complete(self) -> bool:
        """Whether every planned point is present."""
        planned, present = self._native.completeness
        return present == planned

    @property
    def summary(self) -> Dict[str, Any]:
        """The result's summary: the JSON document ``--json`` writes, for the experiments that
        write one; otherwise its title and how complete it is."""
        document = self._native.json()
        if document is not None:
            return json.loads(document)
        return {
            "kind": self.kind,
            "title": self.title,
            "planned": self.planned,
            "present": self.present,
            "complete": self.complete,
        }

    @property
    def report(self) -> Optional[str]:
        """What the command line prints after the experiment (a basin's attractors), if any."""
        return self._native.report()

    # -- its numbers -----------------------------------------------------------------------

    @property
    def columns(self) -> List[str]:
        """The main table's column names, in the CSV's order."""
        return list(self.tables["main"])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.tables["main"][name]

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("_") or name == "tables":
            raise AttributeError(name)
        try:
            return self.tables["main"][name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no attribute or column {name!r}; "
                f"its columns: {', '.join(self.columns)}"
            ) from None

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self.columns))

    def to_pandas(self, table: str = "main"):
        """A table as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame(self.tables[table])

    # -- its files -------------------------------------------------------------------------

    def write(
        self,
        *,
        csv: Optional[PathLike] = None,
        png: Optional[PathLike] = None,
        rrd: Optional[PathLike] = None,
        json: Optional[PathLike] = None,
    ) -> List[str]:
        """Writes the files named: the CSV (and companion tables beside it, e.g.
        ``NAME.attractors.csv``), the figure, the Rerun recording, the JSON document — the
        files the command line writes for the same experiment, byte for byte. Every file is
        checked before any is written (an unusable one raises ``OSError``, a figure not named
        ``.png`` ``InvalidInput``), and each is written whole under its name or not at all.
        Returns the paths written."""
        if csv is None and png is None and rrd is None and json is None:
            from ._pitchroll import InvalidInput

            raise InvalidInput("write needs at least one of csv=, png=, rrd=, json=")
        written = self._native.write(
            csv=_path(csv), png=_path(png), rrd=_path(rrd), json=_path(json)
        )
        return [os.fspath(p) for p in written]

    def __reduce__(self):
        # What the result holds, whole: unpickling restores it without computing anything.
        return (_restore_result, (type(self), self.kind, self._args, self._native.state()))

    def __repr__(self) -> str:
        state = "complete" if self.complete else f"{self.present} of {self.planned} points"
        return f"<pitchroll.{type(self).__name__} ({state}): {self.title}>"


def _restore_result(cls: type, kind: str, args: Dict[str, Any], state: bytes) -> "Result":
    from ._pitchroll import restore

    return cls(restore(kind, args, state), args)


def _path(path: Optional[PathLike]) -> Optional[str]:
    return None if path is None else os.fspath(path)


class SweepResult(Result):
    """A sweep's result: one row per (parameter value, initial condition) — ``value``, ``ic``,
    ``a1``, ``a2``, ``pitch_harmonic``, ``roll_harmonic``, ``pitch_mean`` (the harmonic
    amplitudes of x at Ω and φ at Ω/2 and x's mean; NaN for a run that went to its end),
    ``regime``, ``period``, ``ended_at`` (and ``lyapunov`` when asked for)."""

    def curve(self, ic: str) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(value, a1, a2)`` of one initial condition's (or pass's) rows, in table order."""
        rows = self.ic == ic
        if not rows.any():
            raise KeyError(f"no rows for ic {ic!r}; there are {sorted(set(self.ic))}")
        return self.value[rows], self.a1[rows], self.a2[rows]


class BasinResult(Result):
    """A basin's result: one row per cell (``u``, ``v``, ``attractor``, ``a2``, ``regime``,
    ``ended_at``), the horizontal coordinate ``u`` varying fastest; its attractors in
    ``tables["attractors"]``."""

    @property
    def shape(self) -> Tuple[int, int]:
        """``(ny, nx)``: the grid's rows (vertical values) and columns (horizontal values)."""
        spec = self.spec["spec"]
        return spec["v"]["points"], spec["u"]["points"]

    @property
    def labels(self) -> np.ndarray:
        """The attractor of each cell as an ``(ny, nx)`` array, row ``j`` at the ``j``-th
        vertical value from the lowest (``plt.imshow(b.labels, origin="lower")``); a view of
        the ``attractor`` column."""
        return self.attractor.reshape(self.shape)

    @property
    def axes(self) -> Tuple[np.ndarray, np.ndarray]:
        """``(u_values, v_values)``: the grid's horizontal and vertical values."""
        ny, nx = self.shape
        return self.u[:nx], self.v[::nx][:ny]

    @property
    def attractors(self) -> Dict[str, np.ndarray]:
        """The attractors found, one row each: ``id``, ``description``, ``regime``,
        ``period``, ``a1``, ``a2``, ``no_roll``, ``mirror_of``, ``cells``, ``fraction``."""
        return self.tables["attractors"]


class AtlasResult(Result):
    """An atlas's result: one row per (cell, initial condition) of the parameter plane —
    ``x``, ``y`` (the two parameters' values), ``ic``, ``a1``, ``a2``, ``regime``, ``period``
    (and ``lyapunov`` when asked for)."""


class BifurcationResult(Result):
    """A bifurcation diagram's result: one row per steady stroboscopic section of each
    parameter value's run — ``value``, ``x``, ``phi``."""


class IntegrityResult(Result):
    """A safe-basin integrity study's result: one row per value of the parameter — ``value``,
    ``safe_fraction`` (the share of the plane's cells whose run does not capsize), and the
    integrity measures relative to the first value's: ``gim`` (the safe basin's area), ``lim``
    (from the attractor to the nearest capsizing cell) and ``if`` (the integrity factor: the
    largest safe disc; ``result["if"]``, as ``if`` is a Python keyword), NaN where
    undefined."""


class RunResult:
    """One run (``pitchroll run``): its logged samples as NumPy arrays — ``t``, ``x``,
    ``xdot``, ``phi``, ``phidot`` (and ``step``), views of the memory the run filled, read-only
    — its stroboscopic sections (``sections``: ``k``, ``t``, ``x``, ``xdot``, ``phi``,
    ``phidot``), its amplitude spectra, and its summary (``summary``: what ``--json`` writes:
    a1, a2, regime, period, Lyapunov exponents, how it ended, …)."""

    def __init__(self, native: NativeRun, args: Dict[str, Any]) -> None:
        self._native = native
        self._args = args
        self.samples: Dict[str, np.ndarray] = native.samples()
        for column in self.samples.values():
            column.setflags(write=False)
        self.sections: Dict[str, np.ndarray] = native.sections()

    @functools.cached_property
    def summary(self) -> Dict[str, Any]:
        """The run's summary, as ``pitchroll run --json`` writes it."""
        return json.loads(self._native.summary)

    @property
    def complete(self) -> bool:
        """``False`` when the run was interrupted (``partial=True`` and Ctrl-C)."""
        return self.summary["ending"]["reason"] != "interrupted"

    @property
    def columns(self) -> List[str]:
        return list(self.samples)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.samples[name]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_") or name in ("samples", "sections"):
            raise AttributeError(name)
        if name in self.samples:
            return self.samples[name]
        try:
            return self.summary[name]
        except KeyError:
            raise AttributeError(
                f"RunResult has no attribute, column or summary entry {name!r}; its columns: "
                f"{', '.join(self.columns)}; its summary: {', '.join(self.summary)}"
            ) from None

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self.columns) | set(self.summary))

    def __len__(self) -> int:
        return len(self._native)

    @property
    def spectra(self) -> Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """``(omega, x, phi)``: the amplitude spectra of x and φ over the steady window, at
        the angular frequencies ``omega``."""
        return self._native.spectra()

    def to_pandas(self, table: str = "samples"):
        """The samples (or ``table="sections"``) as a pandas DataFrame (pandas must be
        installed)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame({"samples": self.samples, "sections": self.sections}[table])

    def write(
        self,
        *,
        csv: Optional[PathLike] = None,
        rrd: Optional[PathLike] = None,
        json: Optional[PathLike] = None,
    ) -> List[str]:
        """Writes the files named, as ``pitchroll run --csv … --rrd … --json …`` writes them:
        the samples' CSV with its sections beside it (``NAME.sections.csv``), the Rerun
        recording (the same entities, values and timelines as the run's own), the summary.
        Every file is checked before any is written; each is written whole or not at all.
        Returns the paths written."""
        if csv is None and rrd is None and json is None:
            from ._pitchroll import InvalidInput

            raise InvalidInput("write needs at least one of csv=, rrd=, json=")
        written = self._native.write(csv=_path(csv), rrd=_path(rrd), json=_path(json))
        return [os.fspath(p) for p in written]

    def __reduce__(self):
        return (_restore_run, (self._args, self._native.state()))

    def __repr__(self) -> str:
        s = self.summary
        period = f", period {s['period']}" if s.get("period") else ""
        return (
            f"<pitchroll.RunResult: {len(self)} samples, {s['ending']['reason']} at "
            f"t = {s['t_reached']:g}; a1 = {s['a1']:.6f}, a2 = {s['a2']:.6f}, "
            f"{s['regime']}{period}>"
        )


class ContinuationResult(Result):
    """Periodic orbits continued through a parameter (``pitchroll continue``): the main
    table's rows are the branches' points (``value``, ``branch``, ``period``, ``a1``, ``a2``,
    ``stable``, ``max_abs_multiplier``, ``multipliers``), ``bifurcations`` the folds, flips
    and Neimark–Sacker points found on them, ``sweep`` (with ``with_sweep``) the sweep's
    points drawn over them."""

    @property
    def bifurcations(self) -> Dict[str, np.ndarray]:
        """The bifurcations: ``kind``, ``value``, ``branch``, ``period``, ``a1``, ``a2``,
        ``multipliers``."""
        return self.tables["bifurcations"]

    @property
    def sweep(self) -> Optional[Dict[str, np.ndarray]]:
        """The sweep run beside the continuation (``with_sweep``), else ``None``."""
        return self.tables.get("sweep")

    def branch(self, branch: int) -> Dict[str, np.ndarray]:
        """The points of one branch, by its id (the ``branch`` column), in continuation
        order."""
        rows = self.tables["main"]["branch"] == branch
        return {name: column[rows] for name, column in self.tables["main"].items()}

    @property
    def document(self) -> Dict[str, Any]:
        """The branches and bifurcations as the JSON document ``--json`` writes."""
        return json.loads(self._native.json())


class TransientResult(Result):
    """Transients toward the attractors over an ensemble (``pitchroll transient``): the main
    table holds a row per trajectory (its start, where it ended, its lifetime at each δ,
    censored or not); ``attractors``, ``survival`` (the survival function with its
    confidence band), ``escape`` (the escape rate at each δ, with its interval) and
    ``saddle`` (the states near the chaotic saddle) are the companion tables, ``document``
    the JSON ``--json`` writes."""

    @property
    def attractors(self) -> Dict[str, np.ndarray]:
        """The attractors reached: orbits found by Newton, with their Floquet rates."""
        return self.tables["attractors"]

    @property
    def survival(self) -> Dict[str, np.ndarray]:
        """The survival of the transient at each δ, with its bootstrap band."""
        return self.tables["survival"]

    @property
    def escape(self) -> Dict[str, np.ndarray]:
        """The escape rate at each δ, with its confidence interval."""
        return self.tables["escape"]

    @property
    def saddle(self) -> Dict[str, np.ndarray]:
        """The sprinkler's states near the saddle."""
        return self.tables["saddle"]

    @property
    def document(self) -> Dict[str, Any]:
        """The escape rates, attractors and counts as the JSON document ``--json`` writes."""
        return json.loads(self._native.json())


class SeawayResult(Result):
    """The probability of dangerous roll in an irregular sea (``pitchroll seaway``): the main
    table holds a row per realisation (its failure time, ``nan`` when it did not fail, the
    time it left the model's domain, its largest |φ| and its forcing's significant
    amplitude); ``exposure`` (the probability of a failure by each exposure time, with its
    Wilson and Clopper–Pearson intervals) and ``survival`` (P(no failure by t), Kaplan–Meier,
    with Greenwood's standard error), ``upcrossings`` (the rate of upcrossings of |φ|
    through each level), ``selfcheck`` (the no-roll plane's σ_x, σ_ẋ and zeros' rate
    against their closed forms) and ``spectra`` (Welch's spectra of x and φ beside the
    forcing's and pitch's linear response) are the companion tables; ``summary`` holds them with the
    tail rate."""

    @property
    def exposure(self) -> Dict[str, np.ndarray]:
        """The probability of a failure by each exposure time, with its intervals."""
        return self.tables["exposure"]

    @property
    def survival(self) -> Dict[str, np.ndarray]:
        """The survival function, P(no failure by t), with Greenwood's standard error."""
        return self.tables["survival"]

    @property
    def upcrossings(self) -> Dict[str, np.ndarray]:
        """The rate of upcrossings of |φ| through each level, pooled over the realisations,
        with its standard error."""
        return self.tables["upcrossings"]

    @property
    def spectra(self) -> Dict[str, np.ndarray]:
        """The spectra at the bins ``omega``: the forcing's ``forcing_S``, pitch's linear
        response ``linear_pitch_H2S`` and the same seen through the estimates' window
        (``linear_pitch_windowed``), and Welch's estimates pooled over the realisations of x
        (``pitch``), φ (``roll``) and the self-check's x (``check_pitch``)."""
        return self.tables["spectra"]

    @property
    def selfcheck(self) -> Dict[str, np.ndarray]:
        """The self-check on the no-roll plane: σ_x, σ_ẋ and the rate of zero upcrossings of
        x, each with its standard error, its closed form, its z-score and its relative
        difference."""
        return self.tables["selfcheck"]


def _restore_run(args: Dict[str, Any], state: bytes) -> RunResult:
    return RunResult(NativeRun.restore(args, state), args)
