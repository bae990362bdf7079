"""How much do the values the paper leaves out matter? Measured, not argued.

* :func:`choose_g_lower` is the rule behind the g_lower of every scenario;
* :func:`sweep` varies one unprinted design value of a run and records the metrics;
* :func:`run_sensitivity` runs the whole plan (:data:`PLAN`) on Example 1 and Example 2;
* :func:`box_ladder` measures the smallest x_2 box with which a variant of Figs. 3-6 works.

Every number the book shows about sensitivity comes from these functions at build time.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..core.constraints import unconstrained
from ..core.fuzzy import FuzzyBasis
from ..sim.metrics import compute_metrics

__all__ = ["G_LADDER", "BOX_LADDER", "PLAN", "choose_g_lower", "sweep", "run_sensitivity", "box_ladder",
]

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


def _scaled(b, k):
    """Boundary ``b`` multiplied by ``k`` (Constant, Sinusoid, ExpApproach, Hyperbolic)."""
    from ..core.constraints import Constant, ExpApproach, Hyperbolic, Sinusoid

    if isinstance(b, Constant):
        return Constant(b.c * k)
    if isinstance(b, (Sinusoid, ExpApproach, Hyperbolic)):
        return replace(b, offset=b.offset * k, amp=b.amp * k)
    raise ValueError(f"cannot scale a boundary of kind {type(b).__name__}; got {b!r}.")


def _row(run, parameter, value, res):
    m = compute_metrics(res, tol=run.tolerance)
    return {"run": run.name, "parameter": parameter, "value": value, "status": res.status,
            "message": res.message, **m}


def _with(run, parameter, value):
    """The run with one unprinted design value replaced."""
    p = run.params
    if parameter in ("g_lower", "delta", "nu", "m", "theta0"):
        return replace(run, params=replace(p, **{parameter: value}))
    if parameter == "sigma":
        return replace(run, constraints=tuple(replace(c, sigma=value) for c in run.constraints))
    if parameter == "fuzzy_width":
        return replace(run, params=replace(p, fuzzy=replace(p.fuzzy, width=value)))
    if parameter == "fuzzy_rules":
        lv = tuple(float(v) for v in np.linspace(-3.0, 3.0, int(value)))
        return replace(run, params=replace(p, fuzzy=FuzzyBasis(levels=lv, width=p.fuzzy.width)))
    if parameter == "bound_scale":
        return replace(run, constraints=tuple(
            c if not c.active else replace(c, lower=_scaled(c.lower, value), upper=_scaled(c.upper, value))
            for c in run.constraints))
    raise ValueError(f"`parameter` must be one of {sorted(PLAN)}; got parameter={parameter!r}.")


def sweep(run, parameter: str, values) -> list[dict]:
    """Simulate ``run`` once per value of one unprinted parameter; one metrics row each."""
    return [_row(run, parameter, v, _with(run, parameter, v).simulate()) for v in values]


def run_sensitivity(runs, plan=None) -> list[dict]:
    """The whole plan on each run; rows as :func:`sweep` gives them."""
    plan = PLAN if plan is None else plan
    rows = []
    for run in runs:
        for parameter, values in plan.items():
            rows.extend(sweep(run, parameter, values))
    return rows


def choose_g_lower(run, ladder=G_LADDER):
    """The rule for g_lower: the largest value on ``ladder`` with which ``run`` *unconstrained*
    ends ok and tracks, max |e_1| after T <= 5% of max |y_d|. Returns (value or None, rows)."""
    free = replace(run, constraints=tuple(unconstrained(c.q) for c in run.constraints))
    tol = run.tolerance
    rows = []
    for v in sorted(ladder, reverse=True):  # largest first: stop at the first that tracks
        r = sweep(free, "g_lower", [v])[0]
        rows.append(r)
        if r["status"] == "ok" and r["max_abs_e1_after_T"] is not None and r["max_abs_e1_after_T"] <= tol:
            return v, rows
    return None, rows


def box_ladder(run, ladder=BOX_LADDER, stop_at_first: bool = False, side: str = "both") -> list[dict]:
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
        rows.append(_row(run, "x2_box", k, r.simulate()))
        if stop_at_first and rows[-1]["status"] == "ok":
            break
    return rows
