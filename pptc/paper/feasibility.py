"""Can a scenario run as printed? Checks of a run's own data against its own constraints.

Four checks, each answered with numbers (no simulation is needed):

1. the initial state against every constraint active at t = 0 (as the simulator checks it);
2. every boundary positive wherever its constraint is active (sampled on the run's horizon);
3. exact tracking: the state trajectory x*(t) that makes y = y_d exactly, obtained by inverting
   the chain (1) along y_d, against the constraints while they are active;
4. for n >= 2, the escape threshold of x_1: where f_1(x_1) + g_1(x_1) H_2^{p_1} < 0, x_1 decreases
   whatever x_2 < H_2 does; if y_d goes below it while x_2 is constrained, tracking is impossible.

A boundary that is zero at t = 0 (H_2 = 1 - 2^{-0.3t} of Example 1) also gets a note: S_i(t) of
(15) is positive for every t in exact arithmetic, so H_2(0) = 0 rules out every x_2(0) > 0 even
when the constraint starts later; in double precision S_i(0) underflows to 0 when the interval
starts late enough, and the constraint is then numerically absent at t = 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..core.controller import PPTC
from ..core.functions import real
from ..core.text import fmt
from ..sim.simulate import check_initial_state

__all__ = ["Feasibility", "check_run", "ideal_states", "escape_threshold"]


@dataclass
class Feasibility:
    """The verdict on one run: ``ok`` when no check found a conflict."""

    run: str
    ok: bool
    issues: list = field(default_factory=list)  # sentences with numbers
    notes: list = field(default_factory=list)  # facts that do not stop the run
    numbers: dict = field(default_factory=dict)

    def as_dict(self):
        return {"run": self.run, "ok": self.ok, "issues": self.issues, "notes": self.notes, "numbers": self.numbers}


def ideal_states(system, reference, t):
    """x*(t) with y = y_d exactly: x_1* = y_d, x_{i+1}* = ((dx_i*/dt - f_i)/g_i)^{1/p_i}.

    dx_1*/dt is the reference's own derivative; higher derivatives are central differences on
    the grid ``t`` (so they are accurate to O(dt^2) where y_d is smooth, and spike where its
    derivative jumps).
    """
    t = np.asarray(t, dtype=float)
    n = system.n
    yd, ydd = reference.values(t)
    X = np.empty((n, t.size))
    X[0] = yd
    dx = ydd
    for i in range(n - 1):
        f = np.array([system.f[i](X[:, k]) for k in range(t.size)])
        g = np.array([system.g[i](X[:, k]) for k in range(t.size)])
        v = (dx - f) / g
        X[i + 1] = np.sign(v) * np.abs(v) ** (1.0 / system.p_float[i])
        dx = np.gradient(X[i + 1], t)
    return X


def escape_threshold(system, x2_max: float, lo: float = -50.0):
    """The largest x_1 < 0 with f_1(x_1) + g_1(x_1) x2_max^{p_1} = 0, or None.

    Below it, dx_1/dt < 0 for every x_2 <= x2_max (when f_1 + g_1 x2_max^{p_1} is increasing
    there, as in Example 1), so x_1 runs away downwards.
    """
    p1 = system.p_float[0]
    c = math.copysign(abs(x2_max) ** p1, x2_max)

    def h(x1):
        x = [x1] + [0.0] * (system.n - 1)
        return system.f[0](x) + system.g[0](x) * c

    grid = np.linspace(lo, 0.0, 2001)
    vals = np.array([h(v) for v in grid])
    sign_change = np.nonzero((vals[:-1] < 0) & (vals[1:] >= 0))[0]
    if sign_change.size == 0:
        return None
    k = sign_change[-1]
    return float(brentq(h, grid[k], grid[k + 1]))


def check_run(run, dt: float = 0.01) -> Feasibility:
    """Check one :class:`~pptc.scenarios.Run` against its own constraints (no simulation)."""
    for k in ("name", "system", "params", "constraints", "reference", "x0", "t_final"):
        if not hasattr(run, k):
            raise ValueError(f"`run` must be a pptc.scenarios.Run (with .{k}); got run={run!r}.")
    if not (0 < real(dt, "dt") <= 0.1):
        raise ValueError(f"`dt` must lie in (0, 0.1]; got dt={dt!r}.")
    ctrl = PPTC(run.system, run.params, run.constraints, run.reference)
    fz = Feasibility(run.name, True)
    status, msg = check_initial_state(ctrl, run.x0)
    if status != "ok":
        fz.ok = False
        fz.issues.append(f"initial state: {msg}")
    t = np.linspace(0.0, run.t_final, int(round(run.t_final / dt)) + 1)
    Xs = ideal_states(run.system, run.reference, t)
    breaks = [b for b in getattr(run.reference, "breaks", ()) if 0 < b < run.t_final]
    near_kink = np.zeros(t.size, bool)
    for b in breaks:
        near_kink |= np.abs(t - b) <= 3 * dt
    if breaks:
        fz.notes.append("dy_d/dt jumps at t = " + ", ".join(fmt(b, 4) for b in breaks) +
                        " (against Assumption 1): exact tracking would need an impulse in the higher states; "
                        f"samples within {3 * dt:g} s of a jump are left out of the exact-tracking check.")
    per_state = []
    for i, con in enumerate(ctrl.constraints):  # q resolved to n
        rec = {"state": i + 1, "constrained": con.active}
        if not con.active:
            per_state.append(rec)
            continue
        active = np.zeros(t.size, bool)
        for ts, te in con.intervals:
            active |= (t >= ts) & (t <= te)
        L, _ = con.lower.values(t)
        H, _ = con.upper.values(t)
        rec["min_L_active"] = float(L[active].min()) if active.any() else None
        rec["min_H_active"] = float(H[active].min()) if active.any() else None
        bad = active & ((L <= 0) | (H <= 0))
        if bad.any():
            k = int(np.argmax(bad))
            fz.ok = False
            fz.issues.append(f"state {i + 1}: a boundary is not positive while the constraint is active, first at "
                             f"t = {fmt(t[k], 4)} (L = {fmt(L[k], 4)}, H = {fmt(H[k], 4)}).")
        L0, H0 = L[0], H[0]
        if (L0 <= 0 or H0 <= 0) and not con.is_active(0.0):
            s0 = con.S(0.0)[0]
            xi0 = run.x0[0] - run.reference(0.0)[0] if i == 0 else run.x0[i]
            fz.notes.append(
                f"state {i + 1}: {'H' if H0 <= 0 else 'L'}_{i + 1}(0) = {fmt(min(L0, H0))}. In exact arithmetic "
                f"S_{i + 1}(0) > 0, so the stretched bound at t = 0 is 0 and excludes {('x_%d(0)' % (i + 1)) if i else 'e_1(0)'}"
                f" = {fmt(xi0, 4)}; in double precision S_{i + 1}(0) = {fmt(s0)}"
                + (", so the constraint is numerically absent at t = 0." if s0 == 0.0 else "."))
        # exact tracking inside the active intervals
        xi_star = np.zeros(t.size) if i == 0 else Xs[i]
        use = active & ~near_kink
        if use.any():
            marg = np.minimum(H - xi_star, xi_star + L)[use]
            rec["exact_tracking_min_margin"] = float(marg.min())
            frac = float(np.mean(marg <= 0))
            rec["exact_tracking_incompatible_fraction"] = frac
            rec["ideal_range"] = [float(xi_star[use].min()), float(xi_star[use].max())]
            if frac > 0:
                k = int(np.nonzero(use)[0][np.argmax(marg <= 0)])
                fz.ok = False
                fz.issues.append(
                    f"state {i + 1}: tracking y_d exactly needs x_{i + 1} in [{fmt(rec['ideal_range'][0])}, "
                    f"{fmt(rec['ideal_range'][1])}] while constrained, outside (-L_{i + 1}, H_{i + 1}) on "
                    f"{100 * frac:.1f}% of the active time, first at t = {fmt(t[k], 4)} (worst margin {fmt(marg.min())}).")
        per_state.append(rec)
    # escape threshold of x_1 below the x_2 upper bound
    if run.system.n >= 2 and ctrl.constraints[1].active:
        con = ctrl.constraints[1]
        H, _ = con.upper.values(t)
        active = np.zeros(t.size, bool)
        for ts, te in con.intervals:
            active |= (t >= ts) & (t <= te)
        if active.any():
            hmax = float(H[active].max())
            thr = escape_threshold(run.system, hmax)
            fz.numbers["x1_escape_threshold"] = thr
            if thr is not None:
                below = active & (Xs[0] < thr)
                fz.numbers["yd_below_threshold_fraction"] = float(below.sum() / active.sum())
                if below.any():
                    k = int(np.argmax(below))
                    fz.ok = False
                    fz.issues.append(
                        f"for x_1 < {fmt(thr, 4)}, dx_1/dt = f_1 + g_1 x_2^{{p_1}} < 0 for every x_2 < H_2 <= {fmt(hmax)}, "
                        f"so x_1 escapes downwards; y_d drops below {fmt(thr, 4)} while x_2 is constrained, first at "
                        f"t = {fmt(t[k], 4)} (min y_d {fmt(Xs[0][active].min())}).")
    fz.numbers["per_state"] = per_state
    return fz
