"""When y_d goes below x_1's escape threshold while x_2 is constrained (Example 1's failure), from a run's data.

A measure of a :class:`pptc.paper.scenarios.Run` (its system, reference and constraints; no simulation), on the
paper floor because it uses :func:`pptc.paper.feasibility.escape_threshold`. The measures of a simulated result
live in :mod:`pptc.sim.measures`.
"""
from __future__ import annotations

import numpy as np

from .feasibility import escape_threshold

__all__ = ["escape_window"]


def escape_window(run, dt: float = 0.01) -> dict | None:
    """When y_d goes below the escape threshold of x_1 while x_2 is constrained (Example 1's failure).

    The threshold is :func:`pptc.feasibility.escape_threshold` for the largest H_2 while x_2 is
    constrained: below it dx_1/dt < 0 for every admissible x_2, so x_1 cannot follow y_d down.
    Returns None when x_2 is never constrained or there is no threshold; else ``threshold``,
    ``h2_max``, ``t_first`` (the first sample, on a ``dt`` grid over the run's horizon, with x_2
    constrained and y_d below the threshold; None if never), ``yd_min`` (the least y_d while x_2
    is constrained) and ``fraction`` (the share of the constrained samples below the threshold).
    """
    if run.system.n < 2 or not run.constraints[1].active:
        return None
    con = run.constraints[1]
    t = np.linspace(0.0, run.t_final, int(round(run.t_final / dt)) + 1)
    active = np.zeros(t.size, bool)
    for ts, te in con.intervals:
        active |= (t >= ts) & (t <= te)
    if not active.any():
        return None
    H = np.asarray(con.upper.values(t)[0], float)
    h2 = float(H[active].max())
    thr = escape_threshold(run.system, h2)
    if thr is None:
        return None
    yd = np.asarray(run.reference.values(t)[0], float)
    below = active & (yd < thr)
    return {"threshold": thr, "h2_max": h2, "t_first": float(t[np.argmax(below)]) if below.any() else None,
            "yd_min": float(yd[active].min()), "fraction": float(below.sum() / active.sum())}
