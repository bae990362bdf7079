"""Numbers from a :class:`~pptc.simulate.SimulationResult` (result in, dict out; no solving)."""
from __future__ import annotations


import numpy as np

__all__ = ["compute_metrics", "settling_time", "constraint_margins", "METRIC_KEYS"]

METRIC_KEYS = ("settling_time", "tolerance", "max_abs_e1_after_T", "min_margin", "peak_abs_u",
               "peak_abs_u_0_01", "abs_u0", "energy", "wall_time_s", "rhs_evals", "t_final")


def settling_time(t, e1, tol: float):
    """First time after which |e_1| <= tol up to the end of the run; None if never."""
    t, e = np.asarray(t), np.abs(np.asarray(e1))
    if t.size == 0 or not np.all(np.isfinite(e)):
        return None
    bad = np.nonzero(e > tol)[0]
    if bad.size == 0:
        return float(t[0])
    k = bad[-1] + 1
    return float(t[k]) if k < t.size else None


def constraint_margins(result):
    """Per state, min over samples inside a constraint interval of min(H - xi, xi + L).

    ``xi`` is e_1 for the first state, x_i otherwise. Negative: violated. None where the state
    is never constrained during the run.
    """
    out = []
    for i in range(result.n):
        xi = result.e1 if i == 0 else result.x[i]
        inside = result.S[i] >= 1.0 - 1e-12  # S_i = 1 exactly on every interval (15)
        if not np.any(inside) or np.all(np.isnan(result.L[i])):
            out.append(None)
            continue
        m = np.minimum(result.H[i][inside] - xi[inside], xi[inside] + result.L[i][inside])
        out.append(float(m.min()))
    return out


def _energy(t, u):
    if t.size < 2:
        return 0.0
    return float(np.sum(0.5 * (u[1:] ** 2 + u[:-1] ** 2) * np.diff(t)))


def compute_metrics(result, tol: float | None = None, T: float | None = None) -> dict:
    """settling_time (to ``tol``), max |e_1| on [T, end], min margins, peak |u| (all, [0, 0.1]),
    |u(0)|, energy = int u^2 dt, wall time, right-hand-side evaluations."""
    if T is None:
        T = result.meta.get("T")
    if tol is None:  # the scenario's own tolerance (5% of max |y_d|), else 0.05
        tol = result.meta.get("tolerance", 0.05)
    t, e1, u = result.t, result.e1, result.u
    finite = t.size > 1 and np.all(np.isfinite(u)) and np.all(np.isfinite(e1))
    after = t >= (T if T is not None else 0.0) - 1e-12
    early = t <= 0.1 + 1e-12
    return {
        # a run that stopped early has no settling time: "settled up to the end" would be about
        # a truncated run; max |e_1| after T still describes the part that was run
        "settling_time": settling_time(t, e1, tol) if finite and result.status == "ok" else None,
        "tolerance": tol,
        "max_abs_e1_after_T": float(np.max(np.abs(e1[after]))) if finite and after.any() else None,
        "min_margin": constraint_margins(result) if finite else [None] * result.n,
        "peak_abs_u": float(np.max(np.abs(u))) if finite else None,
        "peak_abs_u_0_01": float(np.max(np.abs(u[early]))) if finite and early.any() else None,
        "abs_u0": float(abs(u[0])) if np.isfinite(u[0]) else None,
        "energy": _energy(t, u) if finite else None,
        "wall_time_s": float(result.wall_time),
        "rhs_evals": int(result.nfev),
        "t_final": float(result.t_final),
    }
