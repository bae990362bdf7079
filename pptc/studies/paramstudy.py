"""What the values the paper leaves out do, and its claims about parameters, measured.

The paper prints T, eps, c_i, a_i, r_i and Theta_hat_i(0) but not g_lower of (25), m of (17),
delta_i of (29), nu_i of Lemma 4, the fuzzy basis of Lemma 2, sigma of (15) for Figs. 3-12,
Example 2's boundaries, several initial states, the horizons, [47]'s gains or a settling
tolerance (:data:`pptc.scenarios.COMMON_CHOICES` and each run's ``choices`` say what we chose).
Each study below varies one of them, or one claim's parameters, on the scenario runs and
returns one row per simulation; each ``verdict_*`` function turns rows into a
:class:`Verdict`, a sentence with its numbers. The book's parameters page draws the rows
(:mod:`pptc.paramplots`) and prints the verdicts; :mod:`pptc.claims` links to them.

* :func:`g_lower_study` -- g_lower of (25), the value that decides between divergence and tracking;
* :func:`design_study` -- delta_i, nu_i, m, sigma of (15), the fuzzy widths and rule counts;
* :func:`bound_study` -- every boundary times k: Example 2's chosen boundaries, and the claim
  (abstract, Remark 8) that the tracking error does not depend on the boundaries;
* :func:`x0_study` -- the unprinted initial states of Figs. 5, 7 and 11, and Remark 9(4)'s
  "even arbitrary bounded initial values";
* :func:`horizon_study` -- the unprinted horizons (a run's first t seconds, no re-simulation);
* :func:`tolerance_study` -- the settling tolerance (recomputed from the same runs);
* :func:`ref47_study` -- the gain c of the [47] comparison controller;
* :func:`remark10_study` -- Remark 10: "increasing r_i and eps, or decreasing nu_i" improves tracking;
* :func:`settling_study` -- is the settling time set by T or by the gains c_i (abstract)?

The sensitivity plan (formerly ``pptc.sensitivity``; ``python -m pptc sensitivity`` runs it):

* :func:`choose_g_lower` is the rule behind the g_lower of every scenario;
* :func:`sweep` varies one unprinted design value of a run (a key of :data:`PLAN`) and records the metrics;
* :func:`run_sensitivity` runs the whole plan on Example 1 and Example 2;
* :func:`box_ladder` measures the smallest x_2 box with which a variant of Figs. 3-6 works.

Every variant is built by :func:`variant` (:mod:`pptc.studies.variants`, re-exported here); numbers in
sentences are printed by :func:`fmt` / :func:`fmt_known` (:mod:`pptc.core.text`, re-exported here).

Simulations are memoised per process by (run name, changes), so a value shared by two studies
(the chosen value of every sweep) is simulated once.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from ..core.constraints import unconstrained
from ..core.text import fmt, fmt_known  # the book's one formatter, re-exported (the pages call ps.fmt_known)
from ..sim.metrics import compute_metrics, settling_time
from ..paper.scenarios import RUNS, Run
from .sweeps import WORKERS_ENV, default_workers  # one rule for how many processes any study uses
from .variants import variant  # the one variant builder, re-exported
from .variants import show as _show  # a changed value as a run name shows it (claims.py and the pages use it)

__all__ = [
    "Verdict", "variant", "simulate_variant",
    "G_LADDER", "BOX_LADDER", "PLAN", "plan_variant", "choose_g_lower", "sweep", "run_sensitivity", "box_ladder", "study", "grid", "truncate", "clear_cache", "rows_markdown", "fmt", "fmt_known",
    "prefetch", "workers",
    "G_LOWER_VALUES", "DESIGN_VALUES", "BOUND_SCALES", "BOUND_RUNS", "X0_VALUES", "HORIZONS", "TOLERANCES",
    "TOLERANCE_RUNS", "REF47_C", "REMARK10", "SETTLING_C", "SETTLING_T",
    "g_lower_study", "g_lower_slopes", "design_study", "bound_study", "x0_study", "horizon_study", "tolerance_study",
    "ref47_study", "remark10_study", "settling_study",
    "verdict_g_lower", "verdict_design", "verdict_ex2_bounds", "verdict_bound_independence", "verdict_x0",
    "verdict_remark9_x0", "verdict_horizon", "verdict_tolerance", "verdict_ref47", "verdict_remark10",
    "verdict_settling", "verdict_ref20_settling",
]


# --------------------------------------------------------------------------- verdicts
@dataclass(frozen=True)
class Verdict:
    """A measured verdict on one claim or choice.

    ``holds`` is True, False, a short qualifier string ("partly", "only with ..."), or None
    (not decided here); ``sentence`` says it with its numbers; ``numbers`` holds them.
    """

    holds: object
    sentence: str
    numbers: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.sentence, str) or not self.sentence:
            raise ValueError(f"`sentence` must be a non-empty string; got sentence={self.sentence!r}.")
        if not (self.holds is None or isinstance(self.holds, (bool, str))):
            raise ValueError(f"`holds` must be True, False, a string or None; got holds={self.holds!r}.")

    @property
    def word(self) -> str:
        """'holds', 'does not hold', 'not decided' or the qualifier itself."""
        if self.holds is True:
            return "holds"
        if self.holds is False:
            return "does not hold"
        if self.holds is None:
            return "not decided"
        return str(self.holds)


# --------------------------------------------------------------------------- variants
def _key(var: Run):
    """What identifies a simulation: the variant itself, whatever it is called (two changes that give
    the same run, such as the chosen value of two different sweeps, share one simulation)."""
    return repr(replace(var, name="", label=""))


RESIDUAL_BAND = 1.2  # "has reached its residual error": |e_1| <= 1.2 x its max over the second half after T

_ROWS: dict = {}
_RESULTS: dict = {}


def clear_cache() -> None:
    """Forget every memoised simulation."""
    _ROWS.clear()
    _RESULTS.clear()


def _simulate(run: Run):
    """``run.simulate()``; a raised exception becomes a 'failed' result with its message."""
    try:
        return run.simulate()
    except Exception as exc:  # a crash of one variant is a finding about that variant
        from ..sim.simulate import failed_result

        return failed_result(run.x0, f"the simulation raised {type(exc).__name__}: {exc}", T=run.params.T,
                             run=run.name)


def _row(run: Run, var: Run, res, changes: dict) -> dict:
    tol = var.tolerance
    m = compute_metrics(res, tol=tol)
    tracks = m["tracks"] is True  # the one tracking verdict, pptc.sim.metrics.tracking
    z0 = res.z[0][0] if res.z.size and np.isfinite(res.z[0][0]) else None
    # the run's residual error: max |e_1| over the second half of [T, end]; and when it is reached
    # (|e_1| stays within RESIDUAL_BAND times it): the settling time to the run's own accuracy
    resid = st_res = None
    if res.status == "ok" and res.t.size > 1 and np.all(np.isfinite(res.e1)):
        T = float(var.params.T)
        half = res.t >= T + 0.5 * (res.t[-1] - T)
        if half.any():
            resid = float(np.max(np.abs(res.e1[half])))
            st_res = settling_time(res.t, res.e1, RESIDUAL_BAND * resid)
    return {"run": run.name, "variant": var.name, "changes": dict(changes), "status": res.status,
            "message": res.message, "T": float(var.params.T), "tracks": tracks,
            # the settling time of a run that does not track after T (or did not end ok) is not defined
            "settling": m["settling_time"] if tracks else None, "abs_z1_0": None if z0 is None else abs(float(z0)),
            "residual": resid, "settling_residual": st_res,
            **{k: m[k] for k in ("tolerance", "max_abs_e1_after_T", "abs_u0", "peak_abs_u", "energy", "min_margin",
                                 "t_final", "settling_time")}}


def simulate_variant(run: Run, keep: bool = False, **changes):
    """Simulate ``variant(run, **changes)`` once per process: ``(row, result or None)``.

    The row holds the status, ``tracks`` (ended ok with max |e_1| after T within the run's
    tolerance, 5% of max |y_d|), ``settling`` (the settling time, defined only for a run that
    tracks), the metrics of :func:`pptc.metrics.compute_metrics` and |z_1(0)|. With
    ``keep=True`` the result itself is kept too (it is large: keep it only where it is needed).
    """
    var = variant(run, **changes)
    key = _key(var)
    if key in _ROWS and (not keep or key in _RESULTS):
        return {**_ROWS[key], "changes": dict(changes), "variant": var.name}, _RESULTS.get(key)
    res = _simulate(var)
    _ROWS[key] = _row(run, var, res, changes)
    if keep:
        _RESULTS[key] = res
    return dict(_ROWS[key]), (res if keep else None)


_PENDING: list = []


def _work(k: int) -> dict:
    """Simulate the k-th pending variant (in a forked worker: the variants are inherited, not pickled)."""
    run, var, changes = _PENDING[k]
    return _row(run, var, _simulate(var), changes)


def workers() -> int:
    """How many processes the studies use: $PPTC_WORKERS, else min(2, cpu count); 1 means serial
    (:func:`pptc.sweeps.default_workers`, the one rule for every parallel run of the library)."""
    return default_workers()


def prefetch(items) -> None:
    """Simulate every (run, changes) of ``items`` not memoised yet, in :func:`workers` processes.

    The rows land in the memo that :func:`simulate_variant` reads, so a study then assembles its
    rows without simulating. Workers are forked (Linux): the runs, which hold plain functions,
    are inherited rather than pickled; only the rows come back. Falls back to serial
    simulation where fork is not available.
    """
    import multiprocessing as mp

    todo, seen = [], set()
    for run, changes in items:
        var = variant(run, **changes)
        key = _key(var)
        if key in _ROWS or key in seen:
            continue
        seen.add(key)
        todo.append((key, run, var, changes))
    n = workers()
    if len(todo) < 2 or n == 1 or "fork" not in mp.get_all_start_methods():
        for key, run, var, changes in todo:
            _ROWS[key] = _row(run, var, _simulate(var), changes)
        return
    from concurrent.futures import ProcessPoolExecutor

    _PENDING[:] = [(run, var, changes) for _, run, var, changes in todo]
    try:
        with ProcessPoolExecutor(max_workers=min(n, len(todo)), mp_context=mp.get_context("fork")) as pool:
            # longest first would need the durations; interleaving by index keeps both workers busy
            rows = list(pool.map(_work, range(len(todo)), chunksize=1))
    finally:
        _PENDING.clear()
    for (key, _, _, _), row in zip(todo, rows):
        _ROWS[key] = row


def study(run: Run, name: str, values, **fixed) -> list[dict]:
    """One row per value of ``name`` (with the ``fixed`` changes too); row['value'] is the value."""
    prefetch([(run, {**fixed, name: v}) for v in values])
    out = []
    for v in values:
        row, _ = simulate_variant(run, **fixed, **{name: v})
        out.append({**row, "value": v, "parameter": name})
    return out


def grid(run: Run, axes: dict, **fixed) -> list[dict]:
    """One row per point of the Cartesian product of ``axes`` ({name: values}), in order."""
    names = list(axes)
    prefetch([(run, {**fixed, **dict(zip(names, point))}) for point in itertools.product(*(axes[k] for k in names))])
    out = []
    for point in itertools.product(*(axes[k] for k in names)):
        ch = dict(zip(names, point))
        row, _ = simulate_variant(run, **fixed, **ch)
        out.append({**row, **{f"value_{k}": v for k, v in ch.items()}})
    return out


def truncate(result, t_end: float):
    """The first ``t_end`` seconds of a result (its samples with t <= t_end), as a result.

    The closed loop is causal, so these are the samples a run with horizon ``t_end`` would give
    (up to the solver restart at the old horizon's breakpoints). The status is 'ok' when the run
    was still going at ``t_end``, else the run's own.
    """
    k = int(np.searchsorted(result.t, t_end, side="right"))
    kw = {}
    for f in fields(result):
        v = getattr(result, f.name)
        if isinstance(v, np.ndarray):
            kw[f.name] = v[..., :k]
    out = replace(result, **kw)
    if result.t_final >= t_end:
        out.status, out.message, out.t_final = "ok", "ok", float(min(t_end, result.t[k - 1]))
        out.culprit = None
    return out


# --------------------------------------------------------------------------- the sensitivity plan
# (formerly pptc.sensitivity): one unprinted design value at a time, one metrics row per simulation
G_LADDER = (1.0, 0.5, 0.2, 0.1, 0.05)
BOX_LADDER = (1.0, 1.5, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0)

PLAN = {
    "g_lower": G_LADDER,
    "delta": (0.1, 0.5, 1.0, 2.0, 10.0),
    "nu": (0.1, 1.0, 10.0),
    "m": (2, 3, 4),
    "sigma": (0.005, 0.01, 0.03),
    "fuzzy_width": (1.0, 2.0, 4.0),
    "fuzzy_rules": (3, 7, 11),
    "bound_scale": (0.5, 1.0, 2.0),  # every constraint boundary times this (Example 2's are all chosen)
}


def plan_variant(run: Run, parameter: str, value) -> Run:
    """:func:`variant` of ``run`` with one value of the plan (a key of :data:`PLAN`) changed."""
    if parameter not in PLAN:
        raise ValueError(f"`parameter` must be one of {sorted(PLAN)}; got parameter={parameter!r}.")
    return variant(run, **{parameter: value})


def _plan_row(run: Run, parameter, value, res) -> dict:
    m = compute_metrics(res, tol=run.tolerance)
    return {"run": run.name, "parameter": parameter, "value": value, "status": res.status,
            "message": res.message, **m}


def sweep(run: Run, parameter: str, values) -> list[dict]:
    """Simulate ``run`` once per value of one unprinted parameter of :data:`PLAN`; one metrics row each
    (``run``, ``parameter``, ``value``, ``status``, ``message`` and :func:`pptc.metrics.compute_metrics`)."""
    return [_plan_row(run, parameter, v, plan_variant(run, parameter, v).simulate()) for v in values]


def run_sensitivity(runs, plan=None) -> list[dict]:
    """The whole plan on each run; rows as :func:`sweep` gives them."""
    plan = PLAN if plan is None else plan
    rows = []
    for run in runs:
        for parameter, values in plan.items():
            rows.extend(sweep(run, parameter, values))
    return rows


def choose_g_lower(run: Run, ladder=G_LADDER):
    """The rule for g_lower: the largest value on ``ladder`` with which ``run`` *unconstrained*
    ends ok and tracks, max |e_1| after T <= 5% of max |y_d|. Returns (value or None, rows)."""
    free = replace(run, constraints=tuple(unconstrained(c.q) for c in run.constraints))
    rows = []
    for v in sorted(ladder, reverse=True):  # largest first: stop at the first that tracks
        r = sweep(free, "g_lower", [v])[0]
        rows.append(r)
        if r["tracks"] is True:  # pptc.sim.metrics.tracking, to the run's tolerance
            return v, rows
    return None, rows


def box_ladder(run: Run, ladder=BOX_LADDER, stop_at_first: bool = False, side: str = "both") -> list[dict]:
    """Rebuild the x_2 constraint of a Figs. 3-6 variant with each box scale k on ``ladder``.

    The variant's x_2 boundaries must be those of :func:`pptc.scenarios.x2_box`; its intervals
    and H_2 amplitude are kept. ``side="both"`` scales L_2 and H_2 by k, ``side="lower"`` only
    L_2 (H_2 as in the variant). One metrics row per k (``value`` = k).
    """
    from ..paper.scenarios import x2_box

    if side not in ("both", "lower"):
        raise ValueError(f"`side` must be 'both' or 'lower'; got side={side!r}.")
    c2 = run.constraints[1]
    amp = c2.upper.amp / c2.upper.offset
    rows = []
    for k in ladder:
        lo, hi = x2_box(k, amp, c2.upper.offset if side == "lower" else None)
        r = replace(run, constraints=(run.constraints[0], replace(c2, lower=lo, upper=hi)))
        rows.append(_plan_row(run, "x2_box", k, r.simulate()))
        if stop_at_first and rows[-1]["status"] == "ok":
            break
    return rows


# --------------------------------------------------------------------------- tables
def rows_markdown(rows, columns) -> str:
    """Rows as a Markdown table; ``columns`` is a list of (header, key or function of a row).

    ``None`` prints as 'n/a' (not defined for that run), a run that was not simulated has no row.
    """
    head = "| " + " | ".join(h for h, _ in columns) + " |"
    lines = [head, "|" + "---|" * len(columns)]
    for r in rows:
        cells = []
        for _, k in columns:
            v = k(r) if callable(k) else r.get(k)
            if isinstance(v, list):
                v = ", ".join(fmt(x, 3, none="n/a") for x in v)
            elif isinstance(v, bool):
                v = "yes" if v else "no"
            elif isinstance(v, (int, float)) or v is None:
                v = fmt(v, 3, none="n/a")  # 3 significant digits, as every table of the book
            cells.append(str(v).replace("|", "\\|").replace("\n", " "))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- g_lower
G_LOWER_VALUES = {"Example 1": (1.0, 0.5, 0.3, 0.2, 0.15, 0.1, 0.07, 0.05, 0.03),
                  "Example 2": (1.0, 0.7, 0.5, 0.3, 0.2, 0.15)}
G_LOWER_RUNS = {"Example 1": "fig3-variant", "Example 2": "fig8"}


def g_lower_study(values=None) -> list[dict]:
    """g_lower of (25) on each example: its unconstrained run (the rule's) and its constrained run.

    Rows carry ``example`` and ``setting`` ('unconstrained' or the run name). Example 1's
    constrained run is fig3-variant (Fig. 3 with the x_2 box x8), Example 2's is fig8.
    """
    values = G_LOWER_VALUES if values is None else values
    prefetch([(RUNS[name], {**fixed, "g_lower": v}) for ex, name in G_LOWER_RUNS.items()
              for fixed in ({"free": True}, {}) for v in values[ex]])
    out = []
    for ex, name in G_LOWER_RUNS.items():
        run = RUNS[name]
        for setting, fixed in (("unconstrained", {"free": True}), (name, {})):
            for r in study(run, "g_lower", values[ex], **fixed):
                out.append({**r, "example": ex, "setting": setting})
    return out


def g_lower_slopes(rows) -> dict:
    """Per example: the log-log slope of |u(0)| against g_lower on its unconstrained rows, and sum_i 1/p_i.

    With z_1(0) dominating, alpha_1 is proportional to 1/g_lower, z_2 ~ -alpha_1, and each further step
    multiplies by Lambda_i ~ g_lower^{-1/p_i} (25), so |u(0)| ~ g_lower^{-sum 1/p_i}.
    """
    out = {}
    for ex, name in G_LOWER_RUNS.items():
        pts = [(r["value"], r["abs_u0"]) for r in rows if r["example"] == ex and r["setting"] == "unconstrained"
               and r["abs_u0"]]
        slope = -float(np.polyfit(np.log([g for g, _ in pts]), np.log([u for _, u in pts]), 1)[0])
        out[ex] = (slope, float(sum(1.0 / p for p in RUNS[name].system.p_float)))
    return out


def _chosen(example):
    from ..paper.scenarios import G_LOWER_EX1, G_LOWER_EX2

    return G_LOWER_EX1 if example == "Example 1" else G_LOWER_EX2


def _outcome(row) -> str:
    if row["status"] != "ok":
        return {"failed": "fails (the solver stops: a finite escape)", "boundary": "reaches a boundary",
                "infeasible": "cannot start"}.get(row["status"], row["status"])
    return "tracks" if row["tracks"] else "ends ok but misses the 5% tolerance"


def _groups(rows, key="value") -> str:
    """'fails for g_lower = 1 to 0.5, ends ok but misses ... for 0.3 to 0.15, tracks for 0.1 to 0.03'."""
    rs = sorted(rows, key=lambda r: -r[key])
    parts, k = [], 0
    while k < len(rs):
        j = k
        while j + 1 < len(rs) and _outcome(rs[j + 1]) == _outcome(rs[k]):
            j += 1
        a, b = rs[k][key], rs[j][key]
        parts.append(f"{_outcome(rs[k])} for {fmt(a)}" + (f" to {fmt(b)}" if j > k else ""))
        k = j + 1
    return ", ".join(parts)


def verdict_g_lower(rows) -> Verdict:
    """The rule's outcome on the ladder, the range in which each example tracks, and the price in |u(0)|."""
    parts, nums = [], {}
    for ex in G_LOWER_RUNS:
        free = [r for r in rows if r["example"] == ex and r["setting"] == "unconstrained"]
        con = [r for r in rows if r["example"] == ex and r["setting"] != "unconstrained"]
        g0 = _chosen(ex)
        at = {r["value"]: r for r in free}
        tracking = sorted(r["value"] for r in free if r["tracks"])
        largest = max(tracking) if tracking else None
        smallest = min(r["value"] for r in free)
        u = [r["abs_u0"] for r in free if r["abs_u0"]]
        nums[ex] = {"chosen": g0, "largest_tracking": largest,
                    "constrained_tracking": sorted(r["value"] for r in con if r["tracks"]),
                    "abs_u0_range": [min(u), max(u)] if u else None}
        parts.append(
            f"{ex}: the unconstrained run {_groups(free)}; the value used, {fmt(g0)}, is the largest that tracks, with "
            f"max |e_1| after T = {fmt(at[g0]['max_abs_e1_after_T'])} and |u(0)| = {fmt(at[g0]['abs_u0'])}; at "
            f"{fmt(smallest)} the error is {fmt(at[smallest]['max_abs_e1_after_T'])} for |u(0)| = "
            f"{fmt(at[smallest]['abs_u0'])}. The constrained run {con[0]['run']} {_groups(con)}")
    holds = all(nums[ex]["largest_tracking"] == _chosen(ex) for ex in nums)
    lead = ("The rule reproduces the values used, and g_lower decides between divergence and tracking: " if holds
            else "The rule does not reproduce the values used on this ladder: ")
    return Verdict(holds, lead + ". ".join(parts) + ".", nums)


# --------------------------------------------------------------------------- delta, nu, m, sigma, fuzzy basis
DESIGN_VALUES = {"delta": (0.1, 0.5, 1.0, 2.0, 10.0), "nu": (0.1, 1.0, 10.0), "m": (2, 3, 4),
                 "sigma": (0.005, 0.01, 0.03), "fuzzy_width": (1.0, 2.0, 4.0), "fuzzy_rules": (3, 7, 11)}
DESIGN_CHOSEN = {"delta": 1.0, "nu": 1.0, "m": 2, "sigma": 0.01, "fuzzy_width": 2.0, "fuzzy_rules": 7}
DESIGN_RUNS = ("fig3-variant", "fig8")
DESIGN_WORDS = {"delta": "delta_i of (29)", "nu": "nu_i of Lemma 4", "m": "m of (17)",
                "sigma": "sigma of (15)", "fuzzy_width": "fuzzy spread iota", "fuzzy_rules": "fuzzy rule count"}


def design_study(values=None, runs=DESIGN_RUNS) -> list[dict]:
    """delta_i, nu_i, m, sigma of (15), fuzzy width and rule count, one at a time, on each run."""
    values = DESIGN_VALUES if values is None else values
    prefetch([(RUNS[name], {p: v}) for name in runs for p, vals in values.items() for v in vals])
    return [r for name in runs for p, vals in values.items() for r in study(RUNS[name], p, vals)]


def _rel(a, b):
    return None if a is None or b in (None, 0) else a / b - 1.0


def verdict_design(rows, parameter: str) -> Verdict:
    """How far max |e_1| after T and |u(0)| move, relative to the chosen value, when ``parameter`` varies."""
    rs = [r for r in rows if r["parameter"] == parameter]
    if not rs:
        raise ValueError(f"no rows for parameter={parameter!r}.")
    parts, nums, statuses = [], {}, set()
    worst_e = 0.0
    for name in dict.fromkeys(r["run"] for r in rs):
        mine = [r for r in rs if r["run"] == name]
        base = next(r for r in mine if r["value"] == DESIGN_CHOSEN[parameter])
        de = [_rel(r["max_abs_e1_after_T"], base["max_abs_e1_after_T"]) for r in mine]
        du = [_rel(r["abs_u0"], base["abs_u0"]) for r in mine]
        statuses |= {r["status"] for r in mine}
        de_ok = [abs(v) for v in de if v is not None]
        du_ok = [abs(v) for v in du if v is not None]
        worst_e = max([worst_e] + de_ok)
        nums[name] = {"values": [r["value"] for r in mine], "rel_e1T": de, "rel_u0": du,
                      "statuses": [r["status"] for r in mine]}
        parts.append(f"on {name} max |e_1| after T moves by at most {fmt(100 * max(de_ok, default=0), 2)}% and |u(0)| by "
                     f"{fmt(100 * max(du_ok, default=0), 2)}% ({', '.join(r['status'] for r in mine)})")
    vals = sorted({r["value"] for r in rs})
    holds = worst_e < 0.1 and statuses == {"ok"}
    lead = "The choice matters little" if holds else "The choice matters"
    return Verdict(holds, f"{lead}: with {DESIGN_WORDS[parameter]} from {fmt(vals[0])} to {fmt(vals[-1])} "
                          f"(chosen {fmt(DESIGN_CHOSEN[parameter])}), " + "; ".join(parts) + ".",
                   {"parameter": parameter, **nums})


# --------------------------------------------------------------------------- boundaries
BOUND_SCALES = (0.75, 0.9, 1.0, 1.5, 2.0, 4.0, 8.0)
BOUND_RUNS = ("fig3-variant", "fig7-upper", "fig8", "fig10", "fig12")


def bound_study(scales=BOUND_SCALES, runs=BOUND_RUNS) -> list[dict]:
    """Every active boundary times k, and the unconstrained run as k = inf, on each run."""
    prefetch([(RUNS[name], {"bound_scale": k}) for name in runs for k in scales]
             + [(RUNS[name], {"free": True}) for name in runs])
    out = []
    for name in runs:
        out += study(RUNS[name], "bound_scale", scales)
        free, _ = simulate_variant(RUNS[name], free=True)
        out.append({**free, "value": math.inf, "parameter": "bound_scale"})
    return out


def _by_run(rows):
    d = {}
    for r in rows:
        d.setdefault(r["run"], []).append(r)
    return d


def verdict_ex2_bounds(rows, names=("fig8", "fig10")) -> Verdict:
    """Chosen boundaries (Example 2's, Fig. 12's funnel: not printed): which scales of them work."""
    parts, nums = [], {}
    for name in names:
        rs = [r for r in _by_run(rows).get(name, []) if math.isfinite(r["value"])]
        ok = [r["value"] for r in rs if r["tracks"]]
        no = [(r["value"], "ok, misses the tolerance" if r["status"] == "ok" else r["status"]) for r in rs
              if not r["tracks"]]
        nums[name] = {"tracks": ok, "not": no}
        parts.append(f"{name} tracks with the chosen boundaries times {', '.join(fmt(v) for v in ok)}"
                     + (f" and not times {', '.join(f'{fmt(v)} ({s})' for v, s in no)}" if no else ""))
    holds = "partly" if any(nums[n]["not"] for n in nums) else True
    lead = ("The chosen boundaries work, but not every scale of them does: " if holds != True else
            "The chosen boundaries work, and so does every scale of them tried: ")
    return Verdict(holds, lead + "; ".join(parts) + f". So the verdicts of {', '.join(names)} are about these chosen "
                   "boundaries.", nums)


def verdict_bound_independence(rows) -> Verdict:
    """Abstract and Remark 8: the tracking error no longer depends on the constraint boundaries."""
    parts, nums, spread = [], {}, 0.0
    for name, rs in _by_run(rows).items():
        free = next(r for r in rs if math.isinf(r["value"]))
        e_free = free["max_abs_e1_after_T"]
        fin = [r for r in rs if math.isfinite(r["value"]) and r["status"] == "ok"]
        rel = {r["value"]: _rel(r["max_abs_e1_after_T"], e_free) for r in fin}
        stopped = [(r["value"], r["status"]) for r in rs if math.isfinite(r["value"]) and r["status"] != "ok"]
        k_small = min(rel)
        z0 = [r["abs_z1_0"] for r in fin if r["abs_z1_0"] is not None]
        nums[name] = {"e1T_unconstrained": e_free, "rel_change": rel, "stopped": stopped,
                      "abs_z1_0_range": [min(z0), max(z0)] if z0 else None}
        spread = max(spread, max(abs(v) for v in rel.values()))
        parts.append(f"{name}: {fmt(100 * rel[k_small], 2)}% from the unconstrained {fmt(e_free)} at x{fmt(k_small)}, "
                     f"{fmt(100 * abs(rel[max(rel)]), 2)}% at x{fmt(max(rel))}"
                     + (f", and x{', x'.join(fmt(v) for v, _ in stopped)} end {'/'.join(sorted({s for _, s in stopped}))}"
                        if stopped else ""))
    holds = "only for wide boundaries" if spread > 0.02 else True
    return Verdict(holds, "Not independent: max |e_1| after T approaches its unconstrained value as the boundaries "
                          "widen, but moves when they are narrow (change against the unconstrained run: "
                   + "; ".join(parts) + "). The bound (47) itself contains V_n(0), which grows with |z_1(0)| = "
                                        "|chi_1(0)|, and chi_1(0) depends on the boundaries through (19).", nums)


# --------------------------------------------------------------------------- initial states
X0_VALUES = {
    "fig5-variant": ((0.5, 0.4), (-2.0, 0.4), (-1.0, 0.4), (1.0, 0.4), (2.0, 0.4), (0.5, -10.0), (0.5, 3.0)),
    "fig7-upper": ((3.0, 2.0), (-3.0, 2.0), (-1.0, 2.0), (1.0, 2.0), (3.5, 2.0)),
    "fig7-case4": ((-7.5, -5.2), (-10.0, -5.2), (-15.0, -5.2), (7.5, 5.2), (15.0, 5.2), (30.0, 5.2)),
    "fig11-outside-variant": ((1.8, 1.2, 1.1), (3.0, 1.2, 1.1), (5.0, 1.2, 1.1), (-3.0, 1.2, 1.1)),
}


def x0_study(values=None) -> list[dict]:
    """The unprinted initial states: each run with each x0 (the first is the one used)."""
    values = X0_VALUES if values is None else values
    prefetch([(RUNS[name], {"x0": x}) for name, xs in values.items() for x in xs])
    return [{**r, "x0": r["value"]} for name, xs in values.items() for r in study(RUNS[name], "x0", xs)]


def verdict_x0(rows, name: str) -> Verdict:
    """What the unprinted x0 of run ``name`` decides."""
    rs = [r for r in rows if r["run"] == name]
    ok = [r for r in rs if r["tracks"]]
    no = [r for r in rs if not r["tracks"]]
    used = rs[0]
    e = [r["max_abs_e1_after_T"] for r in ok]
    sentence = (f"{name} with x0 = {_show(used['x0'])} (used) ends {used['status']}; of {len(rs)} initial states "
                f"{len(ok)} track" + (f" (max |e_1| after T from {fmt(min(e))} to {fmt(max(e))})" if e else "")
                + (", and " + "; ".join(f"x0 = {_show(r['x0'])} ends {r['status']}"
                                        + (f" at t = {fmt(r['t_final'])} s" if r["status"] != "ok" else "")
                                        for r in no) if no else ""))
    holds = True if not no else "partly"
    lead = "The choice decides the outcome: " if no else "The choice does not matter: "
    return Verdict(holds, lead + sentence + ".", {"tracks": [r["x0"] for r in ok], "not": [(r["x0"], r["status"]) for r in no]})


def verdict_remark9_x0(rows) -> Verdict:
    """Remark 9(4): with a deferred funnel the error "with large initial values (even arbitrary bounded
    initial values) can enter the constraint boundaries within t_0"."""
    rs = [r for r in rows if r["run"] == "fig7-case4"]
    ok = [r["x0"][0] for r in rs if r["tracks"] and r["min_margin"][0] is not None and r["min_margin"][0] > 0]
    no = [r for r in rs if not r["tracks"]]
    holds = not no
    s = (f"{'Holds' if holds else 'Does not hold'}: with the funnel deferred to t_0 = 2 (Fig. 7, lower), x_1(0) = "
         f"{', '.join(fmt(v) for v in sorted(ok))} enter the funnel and track"
         + ("" if holds else "; but " + "; ".join(f"x_1(0) = {fmt(r['x0'][0])} ends {r['status']} at t = "
                                                  f"{fmt(r['t_final'])} s ({r['message'][:90]})" for r in no)
            + ": Example 1's f_1 = x_1 e^(-0.5 x_1) grows like e^(|x_1|/2) for negative x_1, so not every bounded "
              "initial value can be brought in"))
    return Verdict(holds, s + ".", {"ok": ok, "not": [(r["x0"], r["status"]) for r in no]})


# --------------------------------------------------------------------------- horizon and tolerance
HORIZONS = (10.0, 15.0, 17.0, 20.0, 30.0, 40.0, 50.0)
HORIZON_RUNS = ("fig3", "fig3-variant", "fig5-variant")


def horizon_study(horizons=HORIZONS, runs=HORIZON_RUNS) -> list[dict]:
    """Each run's first t seconds for each horizon t (one simulation per run, truncated)."""
    out = []
    for name in runs:
        _, res = simulate_variant(RUNS[name], keep=True)
        tol = RUNS[name].tolerance
        for h in horizons:
            if h > RUNS[name].t_final:
                continue
            tr = truncate(res, h)
            m = compute_metrics(tr, tol=tol)
            e1T = m["max_abs_e1_after_T"]
            out.append({"run": name, "value": h, "parameter": "horizon", "status": tr.status, "tolerance": tol,
                        "max_abs_e1_after_T": e1T, "tracks": bool(tr.status == "ok" and e1T is not None and e1T <= tol),
                        "min_margin": m["min_margin"], "t_final": tr.t_final})
    return out


def verdict_horizon(rows) -> Verdict:
    """Whether a run's verdict depends on the unprinted horizon."""
    parts, nums, depends = [], {}, False
    for name, rs in _by_run(rows).items():
        st = [(r["value"], r["status"], r["tracks"]) for r in rs]
        nums[name] = st
        if len({(s, t) for _, s, t in st}) > 1:
            depends = True
            first_bad = next(h for h, s, t in st if not (s == "ok" and t))
            last_good = max((h for h, s, t in st if s == "ok" and t), default=None)
            parts.append(f"{name} ends ok and tracks with a horizon of {fmt(last_good)} s but not with "
                         f"{fmt(first_bad)} s or longer")
        else:
            parts.append(f"{name} gives the same verdict ({st[0][1]}) for every horizon from {fmt(rs[0]['value'])} "
                         f"to {fmt(rs[-1]['value'])} s")
    lead = "The horizon decides a verdict: " if depends else "The horizon does not change a verdict: "
    return Verdict("partly" if depends else True, lead + "; ".join(parts) + ".", nums)


TOLERANCES = (0.01, 0.02, 0.05, 0.1)
TOLERANCE_RUNS = ("fig3-variant", "fig5-variant", "fig7-upper", "fig7-case1", "fig8", "fig10", "fig12")


def tolerance_study(fractions=TOLERANCES, runs=TOLERANCE_RUNS) -> list[dict]:
    """Settling time and tracking after T for each tolerance (fraction of max |y_d|), from one run each."""
    out = []
    for name in runs:
        run = RUNS[name]
        _, res = simulate_variant(run, keep=True)
        scale = run.tolerance / 0.05  # max |y_d| on the horizon
        after = res.t >= run.params.T - 1e-12
        e1T = float(np.max(np.abs(res.e1[after]))) if res.status == "ok" else None
        for f in fractions:
            tol = f * scale
            tracks = bool(e1T is not None and e1T <= tol)
            st = settling_time(res.t, res.e1, tol) if res.status == "ok" else None
            out.append({"run": name, "value": f, "parameter": "tolerance", "tolerance": tol, "status": res.status,
                        "T": run.params.T, "max_abs_e1_after_T": e1T, "tracks": tracks,
                        "settling": st if tracks else None})
    return out


def verdict_tolerance(rows) -> Verdict:
    """How the settling tolerance moves the verdicts 'tracks within T'."""
    nums, parts = {}, []
    for f in sorted({r["value"] for r in rows}):
        rs = [r for r in rows if r["value"] == f]
        ok = [r for r in rs if r["tracks"] and r["settling"] is not None and r["settling"] <= r["T"]]
        st = [r["settling"] for r in ok]
        nums[f] = {"within_T": [r["run"] for r in ok], "settling_range": [min(st), max(st)] if st else None}
        parts.append(f"at {fmt(100 * f)}% of max |y_d|, {len(ok)} of {len(rs)} runs track within T"
                     + (f" (settling {fmt(min(st))} to {fmt(max(st))} s)" if st else ""))
    n5 = len(nums.get(0.05, {}).get("within_T", []))
    n1 = len(nums.get(0.01, {}).get("within_T", []))
    holds = True if n1 == n5 else "partly"
    return Verdict(holds, ("The tolerance decides the verdicts 'tracks within T': " if holds is not True else
                           "The tolerance does not change the verdicts: ") + "; ".join(parts) + ".", nums)


# --------------------------------------------------------------------------- [47]'s gains
REF47_C = (1.0, 2.0, 4.0, 6.0, 8.0)
REF47_RUNS = ("fig4-ref47-g1", "fig9-ref47-g1")


def ref47_study(values=REF47_C, runs=REF47_RUNS) -> list[dict]:
    """[47]'s gain c (g_lower = 1), with the proposed unconstrained run of the same figure for reference."""
    prefetch([(RUNS[name], {"ref47_c": c}) for name in runs for c in values]
             + [(RUNS[name.replace("-ref47-g1", "-unconstrained")], {}) for name in runs])
    out = []
    for name in runs:
        out += study(RUNS[name], "ref47_c", values)
        ours, _ = simulate_variant(RUNS[name.replace("-ref47-g1", "-unconstrained")])
        out.append({**ours, "value": None, "parameter": "proposed"})
    return out


def verdict_ref47(rows) -> Verdict:
    """How [47]'s unprinted gain c moves the comparison of |u(0)| with the proposed scheme."""
    parts, nums = [], {}
    for name, rs in _by_run(rows).items():
        if name.endswith("-unconstrained"):
            continue
        ours = next(r for r in rows if r["run"] == name.replace("-ref47-g1", "-unconstrained"))
        tr = [r for r in rs if r["tracks"]]
        ratios = {r["value"]: ours["abs_u0"] / r["abs_u0"] for r in tr if r["abs_u0"]}
        smallest = min(ratios) if ratios else None
        nums[name] = {"tracking_c": sorted(ratios), "ratio_proposed_over_ref47": ratios}
        parts.append(f"{name.split('-')[0]}: [47] tracks for c >= {fmt(smallest)} on the ladder, and there the "
                     f"proposed |u(0)| = {fmt(ours['abs_u0'])} is "
                     f"{', '.join(f'{fmt(v, 2)}x' for v in ratios.values())} [47]'s (c = "
                     f"{', '.join(fmt(c) for c in ratios)})")
    return Verdict("partly", "The choice of c moves the ratio of initial inputs but not its side: " + "; ".join(parts)
                   + ". The comparison verdicts therefore use the smallest c that tracks.", nums)


# --------------------------------------------------------------------------- Remark 10
REMARK10 = {"r": (5.0, 50.0, 500.0), "eps": (1e-5, 1e-4, 1e-2), "nu": (0.1, 1.0, 10.0)}
REMARK10_RUNS = ("fig3-variant", "fig8")


def remark10_study(axes=None, runs=REMARK10_RUNS) -> list[dict]:
    """The grid r_i x eps x nu_i on Example 1 (fig3-variant); r_i x eps on Example 2 (fig8: p_i = 1,
    so sigma_i = 1 and nu_i cannot act, which :func:`pptc.controller.lemma4_sigma` shows)."""
    axes = REMARK10 if axes is None else axes
    plan = []
    for name in runs:
        ax = {k: v for k, v in axes.items()
              if not (k == "nu" and all(float(p) == 1.0 for p in RUNS[name].system.p_float))}
        plan += [(RUNS[name], dict(zip(ax, pt))) for pt in itertools.product(*ax.values())]
    prefetch(plan)
    out = []
    for name in runs:
        run = RUNS[name]
        ax = dict(axes)
        if all(float(p) == 1.0 for p in run.system.p_float):
            ax.pop("nu", None)
        out += grid(run, ax)
    return out


def _direction(rows, key, up: bool):
    """Per run: max |e_1| after T at the smallest and the largest value of ``key``, other values at the printed/chosen ones."""
    ref = {"r": 50.0, "eps": 1e-4, "nu": 1.0}
    out = {}
    for name, rs in _by_run(rows).items():
        sel = [r for r in rs if f"value_{key}" in r and all(r.get(f"value_{k}", v) == v for k, v in ref.items() if k != key)]
        if not sel:
            continue
        sel.sort(key=lambda r: r[f"value_{key}"])
        e = [r["max_abs_e1_after_T"] for r in sel]
        out[name] = {"values": [r[f"value_{key}"] for r in sel], "e1T": e}
    return out


def verdict_remark10(rows) -> Verdict:
    """Remark 10: tracking improves with larger r_i and eps, or smaller nu_i. Measured one at a time
    (others at the printed r = 50, eps = 1e-4 and the chosen nu = 1), and over the whole grid."""
    nums, parts, verdicts = {}, [], []
    for key, up, word in (("r", True, "increasing r_i"), ("eps", True, "increasing eps"), ("nu", False, "decreasing nu_i")):
        d = _direction(rows, key, up)
        nums[key] = d
        sub = []
        for name, v in d.items():
            e = v["e1T"] if up else v["e1T"][::-1]
            rel = _rel(e[-1], e[0])
            verdicts.append(rel is not None and rel < -0.01)
            sub.append(f"{name}: {fmt(e[0])} -> {fmt(e[-1])} ({'+' if rel >= 0 else ''}{fmt(100 * rel, 2)}%)")
        parts.append(f"{word} from {fmt(v['values'][0] if up else v['values'][-1])} to "
                     f"{fmt(v['values'][-1] if up else v['values'][0])} moves max |e_1| after T " + ", ".join(sub))
    spread = {}
    for name, rs in _by_run(rows).items():
        e = [r["max_abs_e1_after_T"] for r in rs if r["status"] == "ok"]
        spread[name] = (min(e), max(e), len(rs), sum(r["status"] == "ok" for r in rs))
    nums["grid"] = spread
    grid_txt = "; ".join(f"over all {n} runs of {name} ({k} ok) it stays in [{fmt(a)}, {fmt(b)}]"
                         for name, (a, b, n, k) in spread.items())
    holds = True if all(verdicts) else ("partly" if any(verdicts) else False)
    lead = {True: "Holds", False: "Does not hold", "partly": "Holds only in part"}[holds]
    return Verdict(holds, f"{lead} (an improvement means at least 1% smaller): " + "; ".join(parts) + "; "
                   + grid_txt + ". Only nu_i acts on Example 1, and in the opposite direction; after T the law has "
                                "kbar_i = c_i, so eps acts only before T.", nums)


# --------------------------------------------------------------------------- settling time: T or c_i?
SETTLING_C = (25.0, 5.0, 1.0, 0.2)
SETTLING_T = (0.1, 1.0, 4.0, 8.0)
SETTLING_RUNS = {"Example 1": ("fig3", SETTLING_C, SETTLING_T), "Example 2": ("fig8", (25.0, 5.0, 1.0), (0.1, 1.0, 3.0, 8.0))}


def settling_study(runs=None) -> list[dict]:
    """Each example's unconstrained run over c_i x T, and [20] (no kappa: kbar_i = c_i) at each c_i."""
    runs = SETTLING_RUNS if runs is None else runs
    prefetch([(RUNS[name], {"free": True, "c": c, "T": T}) for name, cs, Ts in runs.values() for c in cs for T in Ts]
             + [(RUNS[name], {"free": True, "controller": "ref20", "c": c}) for name, cs, _ in runs.values() for c in cs])
    out = []
    for ex, (name, cs, Ts) in runs.items():
        for r in grid(RUNS[name], {"c": cs, "T": Ts}, free=True):
            out.append({**r, "example": ex, "controller": "pptc"})
        for c in cs:
            # [20] is the PPTC law without kappa; its metrics "after T" use the run's printed T
            r, _ = simulate_variant(RUNS[name], free=True, controller="ref20", c=c)
            out.append({**r, "example": ex, "controller": "ref20", "value_c": c, "value_T": RUNS[name].params.T})
    return out


def verdict_settling(rows) -> Verdict:
    """Abstract: the settling-time bound "does not depend upon ... control parameters". Measured: the time
    at which the error reaches its own residual level, against T, and that residual level, against c_i."""
    parts, nums, before_T, dep_c = [], {}, True, False
    for ex in dict.fromkeys(r["example"] for r in rows):
        rs = [r for r in rows if r["example"] == ex and r["controller"] == "pptc"]
        cs = sorted({r["value_c"] for r in rs}, reverse=True)
        Ts = sorted({r["value_T"] for r in rs})
        tab = {(r["value_c"], r["value_T"]): r for r in rs}
        st = [r["settling_residual"] for r in rs if r["settling_residual"] is not None]
        late = [(r["value_c"], r["value_T"]) for r in rs
                if r["settling_residual"] is None or r["settling_residual"] > r["value_T"]]
        never = sorted({r["value_c"] for r in rs if r["settling_residual"] == 0.0})
        before_T &= not late
        res_c = {c: [tab[c, T]["residual"] for T in Ts] for c in cs}
        tracks_c = [c for c in cs if all(tab[c, T]["tracks"] for T in Ts)]
        dep_c |= len(tracks_c) < len(cs)
        spread_T = max((max(v) - min(v)) / min(v) for v in res_c.values())
        c0, T_print = cs[0], RUNS[SETTLING_RUNS[ex][0]].params.T
        fast, slow = tab[c0, Ts[0]], tab[c0, T_print]
        nums[ex] = {"settling_residual_range": [min(st), max(st)], "late": late, "residual_by_c": res_c,
                    "tracking_c": tracks_c, "spread_over_T": spread_T}
        parts.append(
            f"{ex}: over c_i = {', '.join(fmt(c) for c in cs)} and T = {', '.join(fmt(T) for T in Ts)} s the error "
            f"reaches its residual level at {fmt(min(st))} to {fmt(max(st))} s, "
            + ("always before T" if not late else f"after T for (c_i, T) = {', '.join(f'({fmt(c)}, {fmt(T)})' for c, T in late)}")
            + (f" (0 s for c_i = {', '.join(fmt(c) for c in never)}: there the residual exceeds the initial error, "
               "which never decays)" if never else "")
            + f"; with the printed c_i = {fmt(c0)} it does so at {fmt(slow['settling_residual'])} s for the printed "
              f"T = {fmt(T_print)} s, and at {fmt(fast['settling_residual'])} s for T = {fmt(Ts[0])} s (|u(0)| "
              f"{fmt(slow['abs_u0'])} -> {fmt(fast['abs_u0'])}); but the residual level itself is "
            + ", ".join(f"{fmt(min(res_c[c]))} for c_i = {fmt(c)}" for c in cs)
            + f" (tolerance {fmt(rs[0]['tolerance'])}, T changes it by at most {fmt(100 * spread_T, 2)}%), so only "
              f"c_i = {', '.join(fmt(c) for c in tracks_c)} tracks within the tolerance")
    holds = "for the time, not for the accuracy" if before_T and dep_c else (True if before_T else False)
    lead = {True: "Holds", False: "Does not hold"}.get(holds, "Holds for the time, not for the accuracy")
    return Verdict(holds, f"{lead}: " + "; ".join(parts)
                   + ". With the printed gains the error settles long before T, so T is not what sets the settling "
                     "time; after T the law has kbar_i = c_i, and the residual error (rho/c in Lemma 1) is set by c_i "
                     "(and g_lower), not by T. ('Residual level': max |e_1| over the second half of [T, end]; "
                     "'reaches': |e_1| stays within 1.2 times it.)", nums)


def verdict_ref20_settling(rows) -> Verdict:
    """After Fig. 5: the settling time "can be arbitrarily set, while it depends on the control parameters in [20]"."""
    parts, nums = [], {}
    for ex in dict.fromkeys(r["example"] for r in rows):
        rs = [r for r in rows if r["example"] == ex]
        T0 = RUNS[SETTLING_RUNS[ex][0]].params.T
        Tmin = min(r["value_T"] for r in rs if r["controller"] == "pptc")
        pairs = []
        for r in rs:
            if r["controller"] != "ref20":
                continue
            ours = {T: next(q for q in rs if q["controller"] == "pptc" and q["value_c"] == r["value_c"] and q["value_T"] == T)
                    for T in (T0, Tmin)}
            pairs.append((r["value_c"], r["settling_residual"], ours[T0]["settling_residual"],
                          ours[Tmin]["settling_residual"], r["residual"], ours[T0]["residual"]))
        nums[ex] = pairs
        parts.append(f"{ex}: " + "; ".join(
            f"c_i = {fmt(c)}: [20] reaches its residual at {fmt(s20)} s, the proposed scheme at {fmt(s0)} s with the "
            f"printed T = {fmt(T0)} s and at {fmt(s1)} s with T = {fmt(Tmin)} s (residuals {fmt(r20)} and {fmt(r0)})"
            for c, s20, s0, s1, r20, r0 in pairs))
    same = all(abs((s0 or 0) - (s20 or 0)) <= max(0.25 * (s20 or 0), 0.01)
               for v in nums.values() for _, s20, s0, _, _, _ in v)
    holds = "only for T below the gains' own settling time" if same else "partly"
    return Verdict(holds, ("Holds only for T shorter than the gains' own settling time: with the printed T, [20] (the same "
                           "law with kappa = 1) and the proposed scheme settle alike (within 25%), at times that barely depend on "
                           "c_i; a T of 0.1 s makes the proposed scheme faster. " if same else "Holds in part: ")
                   + " | ".join(parts) + ".", nums)
