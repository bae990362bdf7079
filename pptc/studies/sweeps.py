"""Sweeps: one scenario over a grid of design values and/or a random sample of initial states.

A sweep is a frozen, validated :class:`SweepSpec`: a base run (a name of
:data:`pptc.scenarios.RUNS`, or a :class:`~pptc.scenarios.Run` of your own), a grid over named
design values (the Cartesian product of ``grid``), and the initial states: a uniform random
sample of ``samples`` states in ``x0_box`` drawn from ``seed``, an explicit list ``x0s``, or the
base run's own x0. Every grid point is run from every initial state, each to its own horizon
``T + after_T`` (or a fixed ``t_final``)::

    from pptc.sweeps import SweepSpec, run_sweep

    spec = SweepSpec("fig7-case1", grid={"T": (1, 4, 8)}, x0_box=((-8, 8), (-6, 6)),
                     samples=1000, seed=1, after_T=10)
    table = run_sweep(spec, "sweeps/x.csv", workers=2)       # or scheduler="tcp://host:8786"
    table.column("settling_time")                            # one float per point, nan where undefined

or from the command line, ``python -m pptc sweep fig7-case1 --x0-box -8 8 -6 6 --samples 1000
--seed 1 --T 1 4 8 --workers 2 --out sweeps/x.csv``.

What a sweep guarantees:

* **One row per point, never lost.** Each point becomes one row of plain values (its index, its
  grid values and x0, status, message, the metrics of :func:`pptc.metrics.compute_metrics`,
  wall time, the worker); a point whose scenario cannot be built or whose simulation raises is a
  row with status ``failed`` and the exception in its message; a point that kills its worker
  process (a crash in a user's function, say) is found by running the suspects again one at a
  time and becomes a ``failed`` row that says so.
* **Incremental, resumable.** The table (CSV) is written as each chunk of points finishes: one
  ``write`` of complete lines, then ``fsync``. Ctrl-C or a kill loses at most the chunks in
  flight; running the same sweep again reads the table and skips every point it holds. A last
  line cut by a kill is dropped when the table is read (and removed when the sweep resumes).
* **Never reused silently.** The table's first lines (``#``, JSON) record the spec, its hash
  :attr:`SweepSpec.key`, the hash of the pptc source code (:func:`source_hash`) and the column
  types. A table made by another spec or by other code is refused (:class:`SweepMismatch`), not
  resumed; ``fresh=True`` replaces it.
* **Reproducible.** The sample is drawn once, in the calling process, from
  ``numpy.random.default_rng(seed)``: the same seed gives the same states whatever the number
  of workers or chunks, and the rows are the same numbers (the simulation is deterministic).

Execution: local processes through joblib (loky) by default, ``workers`` of them (1 runs in this
process, without isolation from a crash); or a Dask cluster through ``dask.distributed``
directly, given its scheduler address (the same task function runs there; joblib's Dask
backend was not used because it hangs when a worker dies, which this module must survive).
The cluster's workers must run the same pptc code: their :func:`source_hash` is checked
before anything is submitted.

Relation to :mod:`pptc.paramstudy`: its studies memoise in memory, per process, and fork two
workers; a sweep memoises on disk, keyed by the spec and the source hash, so a second
execution of a notebook (nbval, then the book build) resumes a finished table with nothing
left to do.
"""
from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import itertools
import json
import math
import os
import socket
import sys
import time
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..core.functions import integer, positive, real
from .variants import show, variant

__all__ = ["SweepSpec", "Point", "SweepTable", "SweepError", "SweepMismatch", "SweepInterrupted", "run_sweep",
           "read_table", "source_hash", "table_path", "default_workers", "AXES", "COLUMNS", "MAX_POINTS",
           "TABLE_FORMAT", "WORKERS_ENV", "RESIDUAL_BAND"]

TABLE_FORMAT = "pptc-sweep-table 1"  # first line of every table
# the design values a grid can vary: fields of pptc.controller.PPTCParams (a number applies to every
# step i, a tuple gives one value per step)
AXES = ("T", "eps", "c", "a", "r", "delta", "nu", "g_lower", "theta0", "m", "h")
MAX_POINTS = 1_000_000
WORKERS_ENV = "PPTC_WORKERS"  # how many processes: read by default_workers (pptc.paramstudy.workers too)
RESIDUAL_BAND = 1.2  # as pptc.paramstudy: the error has reached its residual level within 1.2 x that level
_TYPES = ("int", "float", "bool", "str")


class SweepError(ValueError):
    """A sweep that cannot start or go on (a table in use, a cluster that runs other code, ...)."""


class SweepMismatch(SweepError):
    """The table at ``out`` was made by another spec or by other pptc code: it is not resumed."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: ``done`` of ``total`` points are in the table at ``path`` (every row complete)."""

    def __init__(self, done: int, total: int, path, new: int):
        super().__init__(f"sweep interrupted: {done} of {total} points are in {path or 'memory'}")
        self.done, self.total, self.path, self.new = done, total, path, new


# --------------------------------------------------------------------------- the code's identity
def _package_files():
    root = Path(__file__).resolve().parents[1]  # the pptc package (this file is pptc/studies/sweeps.py)
    return root, sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)


@lru_cache(maxsize=1)
def source_hash() -> str:
    """SHA-256 over the relative path and the bytes of every ``.py`` file of the pptc package, and the
    solver's default tolerances in force (``$PPTC_TOL_SCALE`` changes them, and so the numbers).

    Computed once per process. A sweep table records it; a table made by other code, or at other default
    tolerances, is not resumed. (numpy and scipy versions are recorded too, but do not decide reuse.)
    """
    from ..sim.simulate import DEFAULT_ATOL, DEFAULT_RTOL, default_tolerances

    root, files = _package_files()
    h = hashlib.sha256()
    rtol, atol = default_tolerances()
    if (rtol, atol) != (DEFAULT_RTOL, DEFAULT_ATOL):  # the default's hash is the code's alone
        h.update(f"default tolerances rtol={rtol!r} atol={atol!r}\0".encode())
    for p in files:
        h.update(p.relative_to(root).as_posix().encode() + b"\0")
        h.update(p.read_bytes() + b"\0")
    return h.hexdigest()


def default_workers() -> int:
    """How many local processes: $PPTC_WORKERS (a positive integer), else min(2, cpu count)."""
    v = os.environ.get(WORKERS_ENV)
    if v:
        try:
            n = int(v)
        except ValueError:
            raise ValueError(f"${WORKERS_ENV} must be a positive integer; got {v!r}.") from None
        if n < 1:
            raise ValueError(f"${WORKERS_ENV} must be a positive integer; got {v!r}.")
        return n
    return max(1, min(2, os.cpu_count() or 1))


# --------------------------------------------------------------------------- the spec
def _real_value(name, v):
    """A grid value: a real number, or a tuple of them (one per step)."""
    if isinstance(v, (tuple, list, np.ndarray)):
        return tuple(real(x, name) for x in v)
    return real(v, name)


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its index, the grid values it sets, the sample index (-1: not drawn) and x0."""

    index: int
    changes: tuple  # ((axis, value), ...)
    sample: int
    x0: tuple


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep runs: a base run, a grid of design values, initial states, a horizon.

    Parameters
    ----------
    base : str or pptc.scenarios.Run
        A run name of :data:`pptc.scenarios.RUNS` (``python -m pptc list`` shows them) or a Run.
        A Run of your own is identified (in the spec's hash) by its name and its
        ``parameters()``: rename it when you change its functions.
    grid : dict or tuple of (axis, values)
        Axes of :data:`AXES` (fields of :class:`pptc.controller.PPTCParams`) and their values;
        the sweep runs their Cartesian product, the first axis outermost. A value is a number
        (every step i) or a tuple (one per step).
    x0_box : tuple of n (low, high) pairs, optional
        The box the initial states are drawn from, uniformly (low <= high, finite).
    samples : int
        How many initial states to draw from ``x0_box`` (0: none drawn).
    seed : int, optional
        Seed of ``numpy.random.default_rng``; required when ``samples`` > 0.
    x0s : tuple of initial states, optional
        Explicit initial states instead of a sample. Neither: the base run's x0.
    after_T : float, optional
        Horizon of each point: t_final = T + after_T (default 10 s).
    t_final : float, optional
        A fixed horizon instead (``after_T`` must then be None); it must exceed every T.
    tolerance : float, optional
        Settling tolerance on |e_1|; default the base run's own (5% of max |y_d| on its horizon),
        the same for every point so that settling times compare across T.
    label : str
        A short name for file names and summaries (default: the base run's name).
    """

    base: object
    grid: tuple = ()
    x0_box: tuple | None = None
    samples: int = 0
    seed: int | None = None
    x0s: tuple = ()
    after_T: float | None = 10.0
    t_final: float | None = None
    tolerance: float | None = None
    label: str = ""
    _run: object = field(init=False, repr=False, compare=False)
    _tol: float = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        from ..paper.scenarios import RUNS, Run

        base = self.base
        if isinstance(base, str):
            if base not in RUNS:
                import difflib

                close = difflib.get_close_matches(base, list(RUNS), n=2, cutoff=0.7)
                hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""
                raise ValueError(f"`base` must be a run name of pptc.scenarios.RUNS or a Run; got base={base!r}{hint}.")
            run = RUNS[base]
        elif isinstance(base, Run):
            run = base
        else:
            raise ValueError(f"`base` must be a run name of pptc.scenarios.RUNS or a pptc.scenarios.Run; got base={base!r}.")
        object.__setattr__(self, "_run", run)
        n = run.system.n
        # grid
        g = self.grid
        if isinstance(g, dict):
            g = tuple(g.items())
        if not isinstance(g, (tuple, list)):
            raise ValueError(f"`grid` must be a dict {{axis: values}} or a tuple of (axis, values); got grid={g!r}.")
        axes, seen = [], set()
        for item in g:
            try:
                name, values = item
            except (TypeError, ValueError):
                raise ValueError(f"`grid` must hold (axis, values) pairs; got {item!r} in grid={self.grid!r}.") from None
            if name not in AXES:
                raise ValueError(f"`grid` axis must be one of {', '.join(AXES)}; got axis {name!r}.")
            if name in seen:
                raise ValueError(f"`grid` names the axis {name!r} twice.")
            seen.add(name)
            if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
                raise ValueError(f"`grid` values of {name!r} must be a sequence of values; got {values!r}.")
            vals = []
            for v in values:
                try:
                    vv = _real_value(name, v)
                    p = replace(run.params, **{name: vv})
                except (ValueError, TypeError) as exc:
                    raise ValueError(f"`grid` value {name}={v!r} is not valid: {exc}") from None
                try:
                    replace(run, params=p).build()
                except ValueError as exc:
                    raise ValueError(f"`grid` value {name}={v!r} cannot build the base run's controller: {exc}") from None
                vals.append(vv)
            if not vals:
                raise ValueError(f"`grid` axis {name!r} has no values.")
            if len(set(map(repr, vals))) != len(vals):
                raise ValueError(f"`grid` axis {name!r} repeats a value; got {list(values)!r}.")
            axes.append((name, tuple(vals)))
        object.__setattr__(self, "grid", tuple(axes))
        # initial states
        samples = integer(self.samples, "samples", 0, MAX_POINTS)
        object.__setattr__(self, "samples", samples)
        if self.x0_box is not None:
            box = self.x0_box
            try:
                pairs = tuple((real(lo, "x0_box"), real(hi, "x0_box")) for lo, hi in box)
            except (TypeError, ValueError):
                raise ValueError(f"`x0_box` must hold {n} (low, high) pairs of real numbers, one per state; "
                                 f"got x0_box={box!r}.") from None
            if len(pairs) != n:
                raise ValueError(f"`x0_box` must hold {n} (low, high) pairs, one per state; got {len(pairs)} in "
                                 f"x0_box={box!r}.")
            for i, (lo, hi) in enumerate(pairs):
                if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                    raise ValueError(f"`x0_box` pair {i + 1} must be finite with low <= high; got ({lo!r}, {hi!r}).")
            object.__setattr__(self, "x0_box", pairs)
        if samples and self.x0_box is None:
            raise ValueError(f"`samples`={samples} needs `x0_box`, the box the initial states are drawn from.")
        if self.x0_box is not None and not samples:
            raise ValueError("`x0_box` is given but `samples` is 0: say how many initial states to draw.")
        if samples:
            if self.seed is None:
                raise ValueError(f"`seed` is required with `samples`={samples}, so that the sample can be drawn again.")
            object.__setattr__(self, "seed", integer(self.seed, "seed", 0, 2**63 - 1))
        elif self.seed is not None:
            object.__setattr__(self, "seed", integer(self.seed, "seed", 0, 2**63 - 1))
        x0s = self.x0s
        if isinstance(x0s, (str, bytes)) or not hasattr(x0s, "__iter__"):
            raise ValueError(f"`x0s` must be a sequence of initial states; got x0s={x0s!r}.")
        from ..sim.simulate import validate_x0

        x0s = tuple(tuple(float(v) for v in validate_x0(x, n)) for x in x0s)
        if x0s and samples:
            raise ValueError("give either `x0s` (explicit initial states) or `samples` drawn in `x0_box`, not both.")
        object.__setattr__(self, "x0s", x0s)
        # horizon
        if (self.after_T is None) == (self.t_final is None):
            raise ValueError(f"give exactly one of `after_T` (horizon T + after_T) and `t_final` (a fixed horizon); "
                             f"got after_T={self.after_T!r}, t_final={self.t_final!r}.")
        Ts = [float(v) for name, vals in self.grid if name == "T" for v in vals] or [float(run.params.T)]
        if self.after_T is not None:
            object.__setattr__(self, "after_T", positive(self.after_T, "after_T"))  # the core check
        else:
            tf = real(self.t_final, "t_final")
            if not (math.isfinite(tf) and tf > max(Ts)):
                raise ValueError(f"`t_final` must be finite and exceed every T (largest T = {max(Ts):g}); "
                                 f"got t_final={self.t_final!r}.")
            object.__setattr__(self, "t_final", tf)
        if self.tolerance is None:
            tol = float(run.tolerance)
        else:
            tol = positive(self.tolerance, "tolerance")  # the core check
        object.__setattr__(self, "_tol", float(tol))
        if not isinstance(self.label, str):
            raise ValueError(f"`label` must be a string; got label={self.label!r}.")
        total = self.n_points
        if total > MAX_POINTS:
            raise ValueError(f"the sweep has {total} points, more than MAX_POINTS = {MAX_POINTS}; split it.")

    # ---- what it is
    @property
    def run(self):
        """The base Run."""
        return self._run

    @property
    def n(self) -> int:
        return self._run.system.n

    @property
    def name(self) -> str:
        """The label, or the base run's name."""
        return self.label or self._run.name

    @property
    def resolved_tolerance(self) -> float:
        return self._tol

    @property
    def axes(self) -> tuple:
        return tuple(name for name, _ in self.grid)

    @property
    def n_points(self) -> int:
        k = math.prod(len(v) for _, v in self.grid) if self.grid else 1
        return k * (self.samples or len(self.x0s) or 1)

    def initial_states(self) -> list[tuple]:
        """The initial states every grid point is run from: the sample (drawn now, from the seed), the
        explicit ``x0s`` or the base run's x0."""
        if self.samples:
            rng = np.random.default_rng(self.seed)
            lo = np.array([a for a, _ in self.x0_box])
            hi = np.array([b for _, b in self.x0_box])
            x = lo + (hi - lo) * rng.random((self.samples, self.n))
            return [tuple(float(v) for v in row) for row in x]
        if self.x0s:
            return list(self.x0s)
        return [tuple(float(v) for v in self._run.x0)]

    def points(self) -> list[Point]:
        """Every point, in index order: the grid's product (first axis outermost), then the initial states."""
        x0s = self.initial_states()
        drawn = bool(self.samples)
        names = self.axes
        combos = itertools.product(*(vals for _, vals in self.grid)) if self.grid else [()]
        out = []
        for combo in combos:
            ch = tuple(zip(names, combo))
            for s, x0 in enumerate(x0s):
                out.append(Point(len(out), ch, s if drawn else (s if self.x0s else -1), x0))
        return out

    def horizon(self, T: float) -> float:
        return float(T) + self.after_T if self.after_T is not None else float(self.t_final)

    def point_run(self, point: Point):
        """The Run of one point (its grid values, x0 and horizon applied to the base run)."""
        run = self._run
        ch = dict(point.changes)
        T = ch.get("T", run.params.T)
        var = variant(run, **ch, x0=point.x0, t_final=self.horizon(T))  # the one variant builder
        label = ", ".join(f"{k} = {show(v)}" for k, v in point.changes)
        return replace(var, name=f"{run.name} [sweep point {point.index}{': ' + label if label else ''}]")

    def describe(self) -> dict:
        """The spec as plain JSON values (what its hash is taken over)."""
        from ..paper.records import sanitize

        run = self._run
        from ..paper.scenarios import RUNS

        base = run.name if isinstance(self.base, str) or RUNS.get(run.name) is run else {
            "name": run.name, "controller": run.controller, "parameters": sanitize(run.parameters())}
        return {
            "base": base,
            "grid": [[name, [list(v) if isinstance(v, tuple) else v for v in vals]] for name, vals in self.grid],
            "x0_box": [list(p) for p in self.x0_box] if self.x0_box is not None else None,
            "samples": self.samples, "seed": self.seed, "x0s": [list(x) for x in self.x0s],
            "after_T": self.after_T, "t_final": self.t_final, "tolerance": self._tol,
            "label": self.label, "points": self.n_points,
        }

    @property
    def key(self) -> str:
        """SHA-256 of :meth:`describe` (canonical JSON): what identifies the sweep."""
        text = json.dumps(self.describe(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


# --------------------------------------------------------------------------- the columns
METRIC_COLUMNS = (
    ("status", "str"), ("message", "str"),
    # the culprit of a run that did not end ok (pptc.sim.simulate.Culprit: kind, 0-based state, function, value,
    # the exception's type), or the sweep's own: kind "worker_died", or "raised" by function "simulation" or
    # "metrics" (an exception of the run or of its metrics); a summary reads its reason from these, not the message
    ("culprit_kind", "str"), ("culprit_state", "int"), ("culprit_function", "str"), ("culprit_value", "float"),
    ("culprit_error", "str"),
    ("tracks", "bool"), ("verdict", "str"),
    ("settling_time", "float"), ("settled_by_T", "bool"), ("max_abs_e1_after_T", "float"),
    ("abs_e1_0", "float"), ("abs_e1_at_T", "float"), ("residual", "float"), ("settling_residual", "float"),
    ("tolerance", "float"),
)
TAIL_COLUMNS = (
    ("abs_u0", "float"), ("peak_abs_u", "float"), ("energy", "float"), ("energy_after_T", "float"),
    ("t_end", "float"), ("complete", "bool"), ("warnings", "str"), ("rhs_evals", "int"), ("wall_time_s", "float"),
    ("worker", "str"),
)


def _columns(spec: SweepSpec) -> list[tuple[str, str]]:
    """(name, type) of every column of the spec's table."""
    n = spec.n
    cols = [("point", "int"), ("sample", "int")]
    cols += [(name, "str" if any(isinstance(v, tuple) for v in vals) else "float") for name, vals in spec.grid]
    if "T" not in spec.axes:
        cols.append(("T", "float"))
    cols += [(f"x0_{i + 1}", "float") for i in range(n)] + [("t_final", "float")]
    cols += list(METRIC_COLUMNS)
    cols += [(f"min_margin_{i + 1}", "float") for i in range(n)]
    cols += [(f"min_margin_refined_{i + 1}", "float") for i in range(n)]
    return cols + list(TAIL_COLUMNS)


COLUMNS = tuple(c for c, _ in METRIC_COLUMNS + TAIL_COLUMNS)  # the columns every table has (besides its own)


# --------------------------------------------------------------------------- one point
def _worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _fnum(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _culprit_cells(culprit=None, *, kind=None, function=None, error=None) -> dict:
    """The culprit columns of a row: from a Culprit, or the sweep's own kind/function/error."""
    if culprit is not None:
        kind, function, error = culprit.kind, culprit.function, culprit.error
    state = None if culprit is None else culprit.state
    # the culprit's value as it was: -inf from an overflowing f_1 is the finding (a table cell prints it as
    # repr(float) and reads it back), so it is not dropped as a non-finite metric would be
    value = None if culprit is None or culprit.value is None else float(culprit.value)
    return {"culprit_kind": kind or "", "culprit_state": state, "culprit_function": function or "",
            "culprit_value": value, "culprit_error": error or ""}  # "" as a str cell reads back


def _point_row(spec: SweepSpec, point: Point, status: str, message: str, metrics: dict | None, extra: dict,
               wall: float, culprit: dict | None = None) -> dict:
    n = spec.n
    ch = dict(point.changes)
    T = float(ch.get("T", spec.run.params.T))
    row = {"point": point.index, "sample": point.sample}
    for name, _ in spec.grid:
        v = ch[name]
        row[name] = json.dumps(list(v)) if isinstance(v, tuple) else float(v)
    row["T"] = T
    for i in range(n):
        row[f"x0_{i + 1}"] = float(point.x0[i])
    row["t_final"] = spec.horizon(T)
    m = metrics or {}
    st = m.get("settling_time")
    row.update({
        "status": str(status), "message": " ".join(str(message).split()), **(culprit or _culprit_cells()),
        "tracks": m.get("tracks"), "verdict": m.get("verdict") or status,
        "settling_time": _fnum(st), "settled_by_T": None if st is None else bool(st <= T + 1e-12),
        "max_abs_e1_after_T": _fnum(m.get("max_abs_e1_after_T")),
        "abs_e1_0": abs(float(point.x0[0]) - extra.get("yd0", math.nan)) if "yd0" in extra else None,
        "abs_e1_at_T": _fnum(extra.get("abs_e1_at_T")), "residual": _fnum(extra.get("residual")),
        "settling_residual": _fnum(extra.get("settling_residual")), "tolerance": spec.resolved_tolerance,
    })
    mm = m.get("min_margin") or [None] * n
    mr = m.get("min_margin_refined") or [None] * n
    for i in range(n):
        row[f"min_margin_{i + 1}"] = _fnum(mm[i])
    for i in range(n):
        row[f"min_margin_refined_{i + 1}"] = _fnum(mr[i])
    row.update({
        "abs_u0": _fnum(m.get("abs_u0")), "peak_abs_u": _fnum(m.get("peak_abs_u")), "energy": _fnum(m.get("energy")),
        "energy_after_T": _fnum(m.get("energy_after_T")), "t_end": _fnum(m.get("t_final", 0.0)),
        "complete": m.get("complete", False), "warnings": "; ".join(m.get("warnings") or []),
        "rhs_evals": int(m.get("rhs_evals", 0) or 0), "wall_time_s": float(wall), "worker": _worker_name(),
    })
    return row


def run_point(spec: SweepSpec, point: Point) -> dict:
    """Simulate one point and return its row. Never raises (an exception is a ``failed`` row)."""
    from ..sim.metrics import compute_metrics, settling_time

    start = time.perf_counter()
    extra = {}
    try:
        run = spec.point_run(point)
        extra["yd0"] = float(run.reference(0.0)[0])
        res = run.simulate()
    except Exception as exc:
        return _point_row(spec, point, "failed", f"the simulation raised {type(exc).__name__}: {exc}", None, extra,
                          time.perf_counter() - start,
                          _culprit_cells(kind="raised", function="simulation", error=type(exc).__name__))
    try:
        tol = spec.resolved_tolerance
        T = float(run.params.T)
        m = compute_metrics(res, tol=tol, T=T)
        t, e1 = res.t, res.e1
        if res.status == "ok" and t.size > 1 and np.all(np.isfinite(e1)):
            k = int(np.searchsorted(t, T - 1e-12))
            if k < t.size:
                extra["abs_e1_at_T"] = float(abs(e1[k]))
            half = t >= T + 0.5 * (t[-1] - T)
            if half.any():
                extra["residual"] = float(np.max(np.abs(e1[half])))
                extra["settling_residual"] = settling_time(t, e1, RESIDUAL_BAND * extra["residual"])
        return _point_row(spec, point, res.status, res.message, m, extra, time.perf_counter() - start,
                          _culprit_cells(res.culprit))
    except Exception as exc:
        return _point_row(spec, point, "failed", f"computing the metrics raised {type(exc).__name__}: {exc} (the run "
                          f"itself ended {res.status}: {res.message})", None, extra, time.perf_counter() - start,
                          _culprit_cells(kind="raised", function="metrics", error=type(exc).__name__))


_WATCHED = []


def _watch_parent(pid: int):
    """In a local worker process: exit when the sweep's process ``pid`` is gone (killed outright), instead of
    waiting idle for loky's timeout. Started once per worker, by its first task."""
    if _WATCHED or pid == os.getpid():
        return
    _WATCHED.append(pid)
    import threading

    def watch():
        while True:
            time.sleep(1.0)
            if os.getppid() != pid:
                os._exit(0)

    threading.Thread(target=watch, name="pptc-sweep-parent-watch", daemon=True).start()


def _run_chunk(spec: SweepSpec, chunk_id: int, points: tuple, code: str | None = None, parent: int | None = None):
    """The task every worker runs: ``(chunk_id, rows)``. ``code``, when given, must equal this
    process's :func:`source_hash` (a worker running other pptc code refuses); ``parent``, the pid of
    the sweep's process, is watched by a local worker (see :func:`_watch_parent`)."""
    if parent is not None and os.getppid() == parent:
        _watch_parent(parent)
    if code is not None and code != source_hash():
        raise SweepError(f"the worker {_worker_name()} runs pptc code {source_hash()[:12]}, not {code[:12]}.")
    return chunk_id, [run_point(spec, p) for p in points]


def _crash_row(spec, point, why: str) -> dict:
    return _point_row(spec, point, "failed", f"the worker process died while running this point ({why}); it was "
                      "run alone to be sure", None, {}, 0.0, _culprit_cells(kind="worker_died", function="worker"))


# --------------------------------------------------------------------------- the table file
def _fmt_cell(v, typ) -> str:
    if v is None:
        return ""
    if typ == "float":
        return repr(float(v))
    if typ == "int":
        return str(int(v))
    if typ == "bool":
        return "True" if v else "False"
    return str(v).replace("\r", " ").replace("\n", " ")


def _parse_cell(s: str, typ):
    if s == "":
        return "" if typ == "str" else None
    if typ == "float":
        return float(s)
    if typ == "int":
        return int(s)
    if typ == "bool":
        if s not in ("True", "False"):
            raise ValueError(f"not a bool: {s!r}")
        return s == "True"
    return s


def _lines(columns, rows) -> bytes:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for r in rows:
        w.writerow([_fmt_cell(r.get(c), t) for c, t in columns])
    return buf.getvalue().encode()


def _meta(spec: SweepSpec, columns) -> dict:
    import platform

    import scipy

    from .. import __version__

    return {"format": TABLE_FORMAT, "spec": spec.describe(), "spec_key": spec.key, "source_hash": source_hash(),
            "columns": [[c, t] for c, t in columns], "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "pptc": __version__, "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__}


def _header(meta: dict) -> bytes:
    head = (f"# {TABLE_FORMAT}: one row per point of a pptc sweep; lines starting with '#' are metadata "
            "(pptc.sweeps.read_table reads it all; pandas.read_csv(path, comment='#') reads the rows)\n")
    head += "# meta: " + json.dumps(meta, sort_keys=True, allow_nan=False) + "\n"
    head += ",".join(c for c, _ in meta["columns"]) + "\n"
    return head.encode()


class SweepTable:
    """A sweep's rows (plain values, sorted by point) and its metadata (``meta``: spec, hashes, columns).

    ``torn`` is True when the file's last line had been cut by a kill (it was left out).
    """

    def __init__(self, meta: dict, rows: list[dict], path=None, torn: bool = False):
        self.meta, self.path, self.torn = meta, (Path(path) if path is not None else None), torn
        self.columns = [c for c, _ in meta["columns"]]
        self.types = dict((c, t) for c, t in meta["columns"])
        seen, out = set(), []
        for r in sorted(rows, key=lambda r: r["point"]):
            if r["point"] not in seen:
                seen.add(r["point"])
                out.append(r)
        self.rows = out

    def __len__(self):
        return len(self.rows)

    def __repr__(self):
        return (f"SweepTable({self.meta['spec'].get('label') or self.meta['spec']['base']!r}: {len(self)} of "
                f"{self.meta['spec']['points']} points, {self.status_counts()})")

    @property
    def complete(self) -> bool:
        """Every point of the spec has its row."""
        return len(self) == self.meta["spec"]["points"]

    def column(self, name: str, rows=None) -> np.ndarray:
        """One column as an array: float (NaN for None) for numbers, bool columns as float 1/0/NaN, else objects."""
        if name not in self.types:
            raise ValueError(f"`name` must be a column of this table ({', '.join(self.columns)}); got name={name!r}.")
        rows = self.rows if rows is None else rows
        typ = self.types[name]
        vals = [r.get(name) for r in rows]
        if typ in ("float", "int", "bool"):
            return np.array([np.nan if v is None else float(v) for v in vals], dtype=float)
        return np.array(vals, dtype=object)

    def where(self, **equal) -> list[dict]:
        """The rows whose columns equal the given values (floats compared with a relative 1e-12)."""
        out = []
        for r in self.rows:
            ok = True
            for k, v in equal.items():
                w = r.get(k)
                if isinstance(v, float) and isinstance(w, float):
                    ok = abs(w - v) <= 1e-12 * max(1.0, abs(v))
                else:
                    ok = w == v
                if not ok:
                    break
            if ok:
                out.append(r)
        return out

    def status_counts(self) -> dict:
        c = {}
        for r in self.rows:
            c[r["status"]] = c.get(r["status"], 0) + 1
        return dict(sorted(c.items()))

    def to_pandas(self):
        """The rows as a pandas DataFrame (pandas is not a dependency of pptc)."""
        import pandas as pd

        return pd.DataFrame(self.rows, columns=self.columns)


def _read(path: Path):
    """(meta, rows, good_bytes, torn) of a table file; SweepError for a file that is not one."""
    data = path.read_bytes()
    lines = data.split(b"\n")
    if len(lines) < 4 or not lines[0].startswith(b"# " + TABLE_FORMAT.encode()) or not lines[1].startswith(b"# meta: "):
        raise SweepError(f"{str(path)!r} is not a pptc sweep table (its first line is not '# {TABLE_FORMAT}: ...'): "
                         "give another `out`, or remove the file.")
    try:
        meta = json.loads(lines[1][len(b"# meta: "):].decode())
    except (ValueError, UnicodeDecodeError) as exc:
        raise SweepError(f"the metadata line of {str(path)!r} is not JSON ({exc}).") from None
    columns = [tuple(c) for c in meta["columns"]]
    names = [c for c, _ in columns]
    if lines[2].decode().split(",") != names:
        raise SweepError(f"the header of {str(path)!r} does not match its metadata's columns.")
    pos = len(lines[0]) + len(lines[1]) + len(lines[2]) + 3
    body = lines[3:]
    # the last element is b"" when the file ends with a newline; anything else is a torn last line
    torn = body[-1] != b""
    body = body[:-1]
    rows, good = [], pos
    for k, raw in enumerate(body):
        last = k == len(body) - 1 and not torn
        try:
            cells = next(csv.reader([raw.decode()]))
            if len(cells) != len(columns):
                raise ValueError(f"{len(cells)} fields, not {len(columns)}")
            row = {c: _parse_cell(s, t) for (c, t), s in zip(columns, cells)}
        except (ValueError, UnicodeDecodeError, StopIteration) as exc:
            if last:  # a line cut exactly at a field boundary (a kill between the bytes of one write)
                torn = True
                break
            raise SweepError(f"line {k + 4} of {str(path)!r} is not a row of this table ({exc}); the file was edited "
                             "or damaged: remove it (or pass fresh=True / --fresh) to start again.") from None
        rows.append(row)
        good += len(raw) + 1
    return meta, rows, good, torn


def read_table(path) -> SweepTable:
    """The table at ``path`` (a last line cut by a kill is left out; ``table.torn`` says so)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"`path` must be a sweep table file; got path={str(path)!r}, which does not exist.")
    meta, rows, _, torn = _read(path)
    return SweepTable(meta, rows, path, torn)


def table_path(spec: SweepSpec, folder) -> Path:
    """Where the book keeps the table of ``spec``: ``folder/<name>-<spec key>-<source hash>.csv``
    (12 hex digits each), so that another spec or other code gets another file."""
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in spec.name)
    return Path(folder) / f"{safe}-{spec.key[:12]}-{source_hash()[:12]}.csv"


class _Writer:
    """The table file, locked for this sweep, appended one chunk at a time (one write, then fsync)."""

    def __init__(self, path: Path, spec: SweepSpec, columns, fresh: bool):
        from ..paper.records import atomic_path

        self.path, self.columns = path, columns
        meta = _meta(spec, columns)
        done_rows = []
        if path.exists() and not fresh:
            old_meta, done_rows, good, torn = _read(path)
            why = []
            if old_meta.get("spec_key") != meta["spec_key"]:
                why.append(f"its spec differs (spec hash {str(old_meta.get('spec_key'))[:12]}, this sweep's "
                           f"{meta['spec_key'][:12]})")
            if old_meta.get("source_hash") != meta["source_hash"]:
                why.append(f"it was made by other pptc code (source hash {str(old_meta.get('source_hash'))[:12]}, this "
                           f"code's {meta['source_hash'][:12]})")
            if why:
                raise SweepMismatch(f"the table {str(path)!r} is not this sweep's: {' and '.join(why)}; it is not "
                                    "resumed. Give another `out`, or fresh=True (--fresh) to replace it.")
            self.meta = old_meta
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(path) as tmp:
                tmp.write_bytes(_header(meta))
            self.meta, torn, good = meta, False, None
        self.fd = os.open(path, os.O_RDWR)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(self.fd)
            raise SweepError(f"the table {str(path)!r} is being written by another sweep; wait for it to finish "
                             "(or stop it) and run again to resume.") from None
        if torn:  # drop the line a kill cut short
            os.ftruncate(self.fd, good)
        os.lseek(self.fd, 0, os.SEEK_END)
        self.done_rows = done_rows

    def append(self, rows):
        if rows:
            os.write(self.fd, _lines(self.columns, rows))
            os.fsync(self.fd)

    def close(self):
        if self.fd is not None:
            try:
                fcntl.flock(self.fd, fcntl.LOCK_UN)
            finally:
                os.close(self.fd)
                self.fd = None


def _check_resumed(spec, points_by_index, rows):
    """A resumed row must be the point it says it is (its x0 and grid values)."""
    for r in rows:
        p = points_by_index.get(r["point"])
        bad = p is None or any(r.get(f"x0_{i + 1}") != p.x0[i] for i in range(spec.n))
        if not bad:
            for name, v in p.changes:
                w = r.get(name)
                bad |= (w != json.dumps(list(v))) if isinstance(v, tuple) else (w != float(v))
        if bad:
            raise SweepMismatch(f"row of point {r['point']} in the table does not hold that point's x0 and grid values "
                                "(the file was edited): pass fresh=True (--fresh) to start again.")


# --------------------------------------------------------------------------- execution
def _chunks(points, size):
    return [tuple(points[k:k + size]) for k in range(0, len(points), size)]


def _serial(spec, chunks):
    for i, ch in enumerate(chunks):
        yield _run_chunk(spec, i, ch)[1]


def _terminated_errors():
    from joblib.externals.loky.process_executor import BrokenProcessPool, TerminatedWorkerError

    return (TerminatedWorkerError, BrokenProcessPool)


LOKY_IDLE_S = 30  # loky workers left idle this long exit (also those of a sweep whose parent was killed)


def _parallel(**kw):
    from joblib import Parallel, parallel_config

    with parallel_config(backend="loky", idle_worker_timeout=LOKY_IDLE_S):
        return Parallel(**kw)


def _alone_loky(spec, points, n_jobs):
    """Run each point alone in a worker process: a point that kills its worker becomes a crash row."""
    from joblib import delayed

    for p in points:
        try:
            (_, rows), = _parallel(n_jobs=max(2, n_jobs))([delayed(_run_chunk)(spec, -1, (p,), None, os.getpid())])
        except _terminated_errors() as exc:
            rows = [_crash_row(spec, p, type(exc).__name__)]
        yield rows


def _loky(spec, chunks, workers):
    """Chunks in ``workers`` loky processes through joblib, each chunk's rows as it finishes.

    When a worker dies, joblib stops the whole call: the chunks handed out but not finished are the
    suspects; each is run again alone, and one that kills its worker again is split into points, each
    run alone; then the remaining chunks go on in parallel.
    """
    from joblib import delayed

    pending = list(range(len(chunks)))
    while pending:
        consumed, finished = [], set()

        def tasks(ids=tuple(pending)):
            for i in ids:
                consumed.append(i)
                yield delayed(_run_chunk)(spec, i, chunks[i], None, os.getpid())

        par = _parallel(n_jobs=workers, return_as="generator_unordered", batch_size=1, pre_dispatch="n_jobs")
        try:
            for i, rows in par(tasks()):
                finished.add(i)
                yield rows
            return
        except _terminated_errors():
            suspects = [i for i in consumed if i not in finished]
            for i in suspects:
                try:
                    (_, rows), = _parallel(n_jobs=max(2, workers))(
                        [delayed(_run_chunk)(spec, i, chunks[i], None, os.getpid())])
                except _terminated_errors():
                    for rows in _alone_loky(spec, chunks[i], workers):
                        yield rows
                    continue
                yield rows
            done = finished | set(suspects)
            pending = [i for i in pending if i not in done]


def _client(scheduler):
    """(client, owned) for a scheduler address or a distributed.Client."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - installed with the book's requirements
        raise SweepError("`scheduler` needs dask.distributed: pip install 'dask[distributed]'.") from None
    if isinstance(scheduler, Client):
        return scheduler, False
    try:
        return Client(scheduler, timeout=10, set_as_default=False), True
    except Exception as exc:
        raise SweepError(f"`scheduler`: cannot connect to {scheduler!r}: {type(exc).__name__}: {exc}") from None


def _check_cluster_code(client):
    """Every worker of the cluster runs this pptc code (else SweepError)."""
    hashes = client.run(source_hash)
    if not hashes:
        raise SweepError("the Dask cluster has no worker.")
    bad = {w: h for w, h in hashes.items() if h != source_hash()}
    if bad:
        w, h = next(iter(bad.items()))
        raise SweepError(f"{len(bad)} of {len(hashes)} Dask workers run other pptc code (worker {w}: source hash "
                         f"{h[:12]}, here {source_hash()[:12]}): install the same pptc on the cluster.")


def _dask(spec, chunks, client):
    """Chunks as dask.distributed tasks. The points of a task whose workers died (KilledWorker: the
    scheduler's ``allowed-failures`` retries were spent) are run again at the end, one at a time with
    nothing else on the cluster, so that a point is blamed only for a death it caused alone; one that
    still kills its worker becomes a crash row."""
    from distributed import as_completed

    try:
        from distributed.scheduler import KilledWorker
    except ImportError:  # pragma: no cover
        from distributed import KilledWorker
    code = source_hash()
    tag = f"pptc-sweep-{spec.key[:10]}-{os.getpid()}-{time.time_ns()}"
    futs = {}
    for i, ch in enumerate(chunks):
        f = client.submit(_run_chunk, spec, i, ch, code, key=f"{tag}-{i}", pure=False, retries=0)
        futs[f] = ch
    ac = as_completed(list(futs), loop=client.loop)
    suspects = []
    try:
        for f in ac:
            try:
                _, rows = f.result()
            except KilledWorker:
                suspects.extend(futs[f])
                continue
            yield rows
        for p in suspects:  # alone on the cluster, one after the other
            g = client.submit(_run_chunk, spec, -1, (p,), code, key=f"{tag}-{p.index}-alone", pure=False, retries=0)
            futs[g] = (p,)
            try:
                _, rows = g.result()
            except KilledWorker as exc:
                rows = [_crash_row(spec, p, f"dask: {type(exc).__name__}")]
            yield rows
    finally:
        for f in futs:
            if not f.done():
                f.cancel()


def _progress(total, initial, desc, enabled):
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    return tqdm(total=total, initial=initial, desc=desc, unit="run", file=sys.stderr, leave=False, smoothing=0.1)


def run_sweep(spec: SweepSpec, out=None, *, workers: int | None = None, scheduler=None, chunk_size: int | None = None,
              progress: bool | None = None, fresh: bool = False, on_chunk=None) -> SweepTable:
    """Run every point of ``spec`` not yet in the table at ``out``; return the whole table.

    Parameters
    ----------
    spec : SweepSpec
    out : path, optional
        The table (CSV). Created with its metadata if missing; resumed if it holds this spec's rows
        made by this code; refused (:class:`SweepMismatch`) if it holds another's. None: in memory.
    workers : int, optional
        Local worker processes (joblib, loky); default :func:`default_workers`. 1 runs in this
        process (no isolation from a crash).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``tcp://host:8786``) or client: the points run on that cluster.
    chunk_size : int, optional
        Points per task; default about 16 tasks per worker, at most 50 points each.
    progress : bool, optional
        A tqdm progress bar on stderr; default: when stderr is a terminal.
    fresh : bool
        Replace an existing table at ``out`` instead of resuming it.
    on_chunk : callable, optional
        Called with the rows of each finished chunk (after they are written).

    Raises
    ------
    ValueError
        for a bad argument; :class:`SweepMismatch` for a table of another spec or other code;
        :class:`SweepError` for a table in use, a cluster that cannot be reached or runs other code.
    SweepInterrupted
        on Ctrl-C (a KeyboardInterrupt): every row written so far is complete; run again to resume.
    """
    if not isinstance(spec, SweepSpec):
        raise ValueError(f"`spec` must be a pptc.sweeps.SweepSpec; got spec={spec!r}.")
    if scheduler is None:
        workers = default_workers() if workers is None else integer(workers, "workers", 1, 256)
    elif workers is not None:
        raise ValueError(f"`workers` applies to local processes; with `scheduler` the cluster decides; got "
                         f"workers={workers!r}.")
    if chunk_size is not None:
        chunk_size = integer(chunk_size, "chunk_size", 1, MAX_POINTS)
    if on_chunk is not None and not callable(on_chunk):
        raise ValueError(f"`on_chunk` must be callable; got on_chunk={on_chunk!r}.")
    columns = _columns(spec)
    points = spec.points()
    writer = None
    if out is not None:
        out = Path(out)
        if out.is_dir():
            raise ValueError(f"`out` must be a file path for the table; got out={str(out)!r}, a directory.")
        writer = _Writer(out, spec, columns, fresh)
        resumed = writer.done_rows
        meta = writer.meta
    else:
        resumed, meta = [], _meta(spec, columns)
    try:
        by_index = {p.index: p for p in points}
        _check_resumed(spec, by_index, resumed)
        done = {r["point"] for r in resumed}
        todo = [p for p in points if p.index not in done]
        rows = list(resumed)
        client = owned = None
        if scheduler is not None and todo:
            client, owned = _client(scheduler)
            _check_cluster_code(client)
            n_exec = max(1, len(client.scheduler_info().get("workers", {})) or 1)
        else:
            n_exec = workers or 1
        size = chunk_size or max(1, min(50, math.ceil(len(todo) / (16 * n_exec)))) if todo else 1
        chunks = _chunks(todo, size)
        bar = _progress(len(points), len(done), spec.name, sys.stderr.isatty() if progress is None else progress)
        counts = {}
        try:
            if not todo:
                stream = iter(())
            elif client is not None:
                stream = _dask(spec, chunks, client)
            elif workers == 1:
                stream = _serial(spec, chunks)
            else:
                stream = _loky(spec, chunks, workers)
            for chunk_rows in stream:
                if writer is not None:
                    writer.append(chunk_rows)
                rows.extend(chunk_rows)
                for r in chunk_rows:
                    counts[r["status"]] = counts.get(r["status"], 0) + 1
                if bar is not None:
                    bar.update(len(chunk_rows))
                    bar.set_postfix_str(", ".join(f"{k} {v}" for k, v in sorted(counts.items())), refresh=False)
                if on_chunk is not None:
                    on_chunk(chunk_rows)
        except KeyboardInterrupt:
            # count what the table holds: a Ctrl-C between a chunk's write and its bookkeeping here must not hide it
            done_now = len({r["point"] for r in rows})
            if writer is not None:
                try:
                    done_now = len(SweepTable(meta, _read(out)[1]).rows)
                except Exception:
                    pass
            raise SweepInterrupted(done_now, len(points), out, done_now - len(resumed)) from None
        finally:
            if bar is not None:
                bar.close()
            if owned:
                client.close()
    finally:
        if writer is not None:
            writer.close()
    return SweepTable(meta, rows, out)
