"""Theorem O1 read as "semi-global": may the design values depend on the set of initial states?

The Theorem (Section III-C) assumes x(0) in B_x (2), Assumptions 1-2 and the standing assumption of
(2), -L_i(t) < 0 < H_i(t); it then claims O1 (all signals semi-globally bounded) and O3 (y tracks
y_d within T). "Semi-global" lets the design values grow with the set of initial states. This module

* checks a run against the Theorem's hypotheses (:func:`hypotheses`): which one a run breaks, and
  by how much -- the claims page counts a run as evidence about O1-O3 only if it breaks none;
* computes the demand that step 1 makes on x_2 at t = 0 (:func:`start_demand`): with p_1 = 1,
  alpha_1 = -Lambda_1 z_1 of (24) carries the factor 1/script-H_2^{p_1} of G_1 (the same factor as
  chi_2 = x_2/script-H_2 of (19)), so z_2 = chi_2 - alpha_1 = (x_2 - d)/script-H_2 with
  d = alpha_1 script-H_2^{p_1}, which does not depend on x_2: x_2 is driven towards d, and while d
  lies beyond -L_2 (or H_2) nothing stops it at the boundary. d moves with x_1 and Theta_hat_1, so d
  at t = 0 outside the box is a race x_2 loses when e_1 does not shrink first (a guide, not a test:
  fig6-case1-boxA starts with d = -34.8 beyond -L_2(0) = -32.3);
* searches design values for one run's initial state (:func:`search`): a grid over c_1 and g_lower
  of (25) (the gain of step 1, which sets both that demand and the accuracy after T), then each other
  design value (c_2, r_i, a_i, nu_i, Theta_hat(0), T, eps, m, the fuzzy width) changed alone around
  the design that tracks best, and c_1 just either side of the largest value that starts
  (:func:`c1_limit`, from the demand, without simulating);
* turns the rows into the verdict the claims page quotes (:func:`verdict`).

Every run is labelled by the values it changes (``pptc.paramstudy.variant``); rows are memoised per
process. The search on fig6-case2-boxA (x0 = [1.4, 1.2], box A), 42 simulations, takes about 25 s on one
core (175 s at 1000x tighter tolerances, with the same outcome and sentence).
"""
from __future__ import annotations

import math

import numpy as np

from . import paramstudy as ps
from ..core.controller import PPTC
from ..sim.metrics import compute_metrics
from ..core.text import fmt
from .paramstudy import Verdict
from ..paper.scenarios import RUNS, Run
from ..sim.simulate import check_initial_state

__all__ = ["BASE", "C1_GRID", "G_GRID", "AROUND", "hypotheses", "start_demand", "c1_limit", "design_row", "search",
           "best", "verdict", "rows_markdown", "hypotheses_markdown", "bound47_x0"]

BASE = "fig6-case2-boxA"
C1_GRID = (1.0, 2.5, 5.0, 10.0, 25.0)  # c_1 of (25); 25 is printed
G_GRID = (0.1, 0.2, 0.3, 0.5, 1.0)  # g_lower of (25): not printed; 1 = inf g_i of Example 1
C2 = 25.0  # c_2 as printed, in the grid
# one value at a time around the best design of the grid (each a change of the design, not of the problem)
AROUND = (("c2", 2.5), ("c2", 250.0), ("r", 5.0), ("r", 500.0), ("r", 5000.0), ("a", 0.5), ("a", 2.0),
          ("nu", 0.1), ("nu", 10.0), ("theta0", 0.0), ("T", 2.0), ("T", 8.0), ("eps", 1e-3), ("m", 3),
          ("fuzzy_width", 4.0))
LIMIT_SIDES = (0.95, 1.05)  # c_1 at these multiples of the largest c_1 that starts (the demand's limit)
PERIOD = 8.0 * math.pi  # y_d of Example 1, sin(0.5 t) + 1.5 sin(0.25 t), repeats every 8 pi = 25.1 s
GROWTH_WINDOW = 10.0  # s: the end of a run against the same phase of y_d one period earlier
GROWTH_MAX = 1.05  # "bounded": no more than 5% growth of max |x|, |Theta_hat| from one period of y_d to the next


# --------------------------------------------------------------------------- the Theorem's hypotheses
def _check_run(run) -> Run:
    if not isinstance(run, Run):
        raise ValueError(f"`run` must be a pptc.scenarios.Run; got run={run!r}.")
    if run.controller != "pptc":
        raise ValueError(f"`run` must be a run of the proposed scheme (controller 'pptc'); got "
                         f"run.controller={run.controller!r} (run {run.name!r}).")
    return run


def hypotheses(run: Run, result=None, dt: float = 0.01) -> dict:
    """The Theorem's hypotheses checked on ``run`` (and on its ``result``, where one is given).

    * ``standing``: -L_i(t) < 0 < H_i(t) of (2) for every state with a constraint interval, at t = 0
      and every ``dt`` on [0, t_final] (the mapping (19) divides by L_i, H_i at every t, as S_i > 0
      mathematically even where it underflows to 0 in double precision);
    * ``x0``: x(0) in B_x, the feasibility check of :func:`pptc.simulate.check_initial_state`;
    * ``assumption1``: dy_d/dt bounded and continuous: its jump at each break of y_d (the right-hand
      value against the left-hand limit, a one-sided difference 1e-9 s before the break) and max
      |dy_d/dt| on the grid;
    * ``assumption2``: the design g_lower of (25) at most inf g_i (the system's known bound), and with a
      result the smallest g_i(x) met along the run against it.

    Returns ``{"meets": bool, "breaks": [(hypothesis, sentence, value), ...], "min_bound": ...,
    "dyd_jumps": [(t, jump), ...], "max_abs_dyd": ..., "g_min": ...}``.
    """
    run = _check_run(run)
    if not (isinstance(dt, (int, float)) and not isinstance(dt, bool) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"`dt` must be a positive number of seconds; got dt={dt!r}.")
    ctl = run.build()
    t = np.arange(0.0, run.t_final + 0.5 * dt, dt)
    breaks, min_bound = [], None
    for i, con in enumerate(ctl.constraints):
        if not con.intervals:
            continue
        L, _ = con.lower.values(t)
        H, _ = con.upper.values(t)
        L, H = np.broadcast_to(np.asarray(L, float), t.shape), np.broadcast_to(np.asarray(H, float), t.shape)
        for side, v in (("L", L), ("H", H)):
            k = int(np.argmin(v))
            if min_bound is None or v[k] < min_bound[2]:
                min_bound = (f"{side}_{i + 1}", float(t[k]), float(v[k]))
            if not v[k] > 0:
                breaks.append(("standing", f"{side}_{i + 1}({fmt(t[k])}) = {fmt(v[k])}, against -L_i(t) < 0 < H_i(t) of (2) "
                                           "(the mapping (19) is undefined there)", float(v[k])))
    status, why = check_initial_state(ctl, run.x0)
    if status != "ok":
        breaks.append(("x0", f"x(0) = {ps._show(tuple(run.x0))} not in B_x ({_outside_words(ctl, run.x0)})", None))
    ref = run.reference
    jumps = []
    for b in getattr(ref, "breaks", ()) or ():
        if 0.0 < b <= run.t_final:
            jumps.append((float(b), float(abs(ref(b)[1] - ref(b - 1e-9)[1]))))
    _, ydd = ref.values(t) if hasattr(ref, "values") else (None, np.array([ref(s)[1] for s in t]))
    max_dyd = float(np.max(np.abs(ydd)))
    big = [(b, j) for b, j in jumps if j > 1e-6]  # the one-sided difference of a continuous dy_d: ~1e-9 |d2y_d/dt2|
    if big:
        js = sorted({fmt(j) for _, j in big})
        breaks.append(("assumption1", f"dy_d/dt jumps by {' and '.join(js)} at t = {', '.join(fmt(b) for b, _ in big)} s, "
                                      "against Assumption 1's continuous dy_d/dt", max(j for _, j in big)))
    if not math.isfinite(max_dyd):
        breaks.append(("assumption1", "dy_d/dt is not bounded on the horizon", max_dyd))
    g_sys = run.system.g_lower
    if g_sys is not None and ctl.g_lower > g_sys:  # the controller refuses this: holds by construction
        breaks.append(("assumption2", f"design g_lower = {fmt(ctl.g_lower)} above inf g_i = {fmt(g_sys)}", ctl.g_lower))
    g_min = None
    if result is not None and getattr(result, "g", None) is not None and np.size(result.g):
        g = np.asarray(result.g, float)
        g = g[np.isfinite(g)]
        if g.size:
            g_min = float(g.min())
            if g_min < ctl.g_lower:
                breaks.append(("assumption2", f"g_i(x) falls to {fmt(g_min)} below the design g_lower = "
                                              f"{fmt(ctl.g_lower)} along the run", g_min))
    return {"meets": not breaks, "breaks": breaks, "min_bound": min_bound, "dyd_jumps": jumps,
            "max_abs_dyd": max_dyd, "g_min": g_min}


def _outside_words(ctl, x0) -> str:
    """'x_2(0) = 1.2 against (-1.84, 0)' for every state whose constraint is active at t = 0 and not met."""
    yd = ctl.reference(0.0)[0]
    out = []
    for i, con in enumerate(ctl.constraints):
        s_, _ = con.S(0.0)
        if s_ == 0.0:
            continue
        L, _, H, _ = con.bounds(0.0)
        xi = float(x0[0]) - yd if i == 0 else float(x0[i])
        if not (L > 0 and H > 0 and -L < xi * s_ < H):
            name = "e_1(0)" if i == 0 else f"x_{i + 1}(0)"
            out.append(f"{name}{'' if s_ == 1.0 else f' S_{i + 1}(0)'} = {fmt(xi * s_)} against "
                       f"(-L_{i + 1}(0), H_{i + 1}(0)) = ({fmt(-L)}, {fmt(H)})")
    return "; ".join(out)


def hypotheses_markdown(table: dict) -> str:
    """``{run name: hypotheses(...)}`` as a Markdown table: run, meets, what it breaks."""
    lines = ["| run | meets the Theorem's hypotheses | breaks |", "|---|---|---|"]
    for n, h in table.items():
        why = "; ".join(s for _, s, _ in h["breaks"]) or "-"
        lines.append(f"| {n} | {'yes' if h['meets'] else 'no'} | {why.replace('|', '/')} |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- the demand of step 1 at t = 0
def start_demand(run: Run) -> dict:
    """What step 1 asks of x_2 at t = 0: d = alpha_1(0) script-H_2(0)^{p_1}, against x_2's box.

    alpha_1 = -Lambda_1 z_1 (24), Lambda_1 = ((sigma_1 kbar_1/P_1 + phi_1)/(mu_1 g_lower script-H_2^{p_1}))^{1/p_1}
    (25): with p_1 = 1, alpha_1 and chi_2 = x_2/script-H_2 (19) both scale with 1/script-H_2, so
    z_2 = (x_2 - d)/script-H_2 drives x_2 towards d, through the boundary -L_2 (or H_2) if d stays beyond it
    until x_2 arrives (d moves with x_1 and Theta_hat_1: a guide to the start, not a test). Returns
    alpha_1(0), script-H_2(0), d, the box (-L_2(0), H_2(0)) (None when x_2 is not constrained at t = 0)
    and ``inside`` (None then).
    """
    run = _check_run(run)
    if run.system.n < 2:
        raise ValueError(f"`run` needs at least two states (x_2's box); got n={run.system.n} (run {run.name!r}).")
    ctl: PPTC = run.build()
    x0 = np.asarray(run.x0, float)
    d = ctl.law(0.0, x0, np.asarray(ctl.theta0, float), full=True)
    a1, hm2 = float(d["alpha"][0]), float(d["Hm"][1])
    p1 = float(run.system.p_float[0])
    demand = a1 * hm2 ** p1 if math.isfinite(a1) else None
    bd = d["bounds"][1]
    if bd is None or d["S"][1] < 1.0 - 1e-12:
        return {"alpha1": a1, "Hm2": hm2, "demand": demand, "box": None, "inside": None}
    box = (-float(bd[0]), float(bd[2]))
    inside = demand is not None and box[0] < demand < box[1]
    return {"alpha1": a1, "Hm2": hm2, "demand": demand, "box": box, "inside": bool(inside)}


def c1_limit(run: Run, g_lower: float, lo: float = 1e-3, hi: float = 1e3, rel: float = 1e-6) -> float | None:
    """The largest c_1 (c_2 kept) whose :func:`start_demand` lies inside x_2's box at t = 0, for this g_lower.

    The demand grows with c_1 (kbar_1 = c_1 + kappa_dot/kappa in Lambda_1), so bisection on [lo, hi];
    None when even ``lo`` asks too much, ``hi`` when ``hi`` still fits."""
    run = _check_run(run)
    if not (isinstance(g_lower, (int, float)) and not isinstance(g_lower, bool) and math.isfinite(g_lower)
            and g_lower > 0):
        raise ValueError(f"`g_lower` must be a positive number; got g_lower={g_lower!r}.")
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ValueError(f"`lo` and `hi` must satisfy 0 < lo < hi < inf; got lo={lo!r}, hi={hi!r}.")
    c2 = _c2(run)

    def fits(c1):
        return bool(start_demand(ps.variant(run, c=(c1, c2), g_lower=g_lower))["inside"])

    if not fits(lo):
        return None
    if fits(hi):
        return hi
    while hi - lo > rel * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fits(mid) else (lo, mid)
    return lo


def _c2(run):
    c = run.params.c
    return float(c[1]) if isinstance(c, tuple) else float(c)


# --------------------------------------------------------------------------- one design, the search
_ROWS: dict = {}


def _changes(run, c1, g_lower, extra):
    ch = {"c": (float(c1), _c2(run)), "g_lower": float(g_lower)}
    for k, v in extra:
        if k == "c2":
            ch["c"] = (float(c1), float(v))
        else:
            ch[k] = v
    return ch


def _label(c1, g, extra, c2):
    parts = [f"c = [{c1:g}, {dict(extra).get('c2', c2):g}]", f"g_lower = {g:g}"]
    parts += [f"{k} = {ps._show(v)}" for k, v in extra if k != "c2"]
    return ", ".join(parts)


def _stop(res) -> str:
    """'x_2 at its lower boundary' and the like, for a run that reached one; '' otherwise."""
    if res.status != "boundary" or res.Hm.size == 0:
        return ""
    hm = np.asarray(res.Hm, float)[:, -1]
    i = int(np.nanargmin(hm))
    xi = res.e1[-1] if i == 0 else res.x[i][-1]
    return f"{'e_1' if i == 0 else f'x_{i + 1}'} at its {'upper' if xi > 0 else 'lower'} boundary"


def design_row(run: Run, c1: float, g_lower: float, extra: tuple = ()) -> dict:
    """Simulate ``run`` with c = (c1, c_2), g_lower and the ``extra`` (name, value) changes; one row.

    The row: ``label`` (the values), the changes, ``status``, ``t_final``, ``stop`` (which state reached
    which boundary), the demand of :func:`start_demand` and ``inside``, ``max_abs_e1_after_T``,
    ``tolerance``, ``tracks`` (ended ok with max |e_1| after T within 5% of max |y_d|), ``bounded`` (ended ok
    and max |x|, |Theta_hat| over the last 10 s are at most GROWTH_MAX = 1.05 times their max over the same
    phase of y_d one period (8 pi s) earlier: no growth from one period to the next), the largest |x|, |Theta_hat|, |u| and ``growth``, that ratio.
    """
    run = _check_run(run)
    if not isinstance(extra, tuple) or not all(isinstance(e, tuple) and len(e) == 2 for e in extra):
        raise ValueError(f"`extra` must be a tuple of (name, value) pairs; got extra={extra!r}.")
    changes = _changes(run, c1, g_lower, extra)  # ps.variant validates names and values
    var = ps.variant(run, **changes)
    key = ps._key(var)
    if key in _ROWS:
        return dict(_ROWS[key])
    res = ps._simulate(var)
    m = compute_metrics(res, tol=var.tolerance)
    e1T = m["max_abs_e1_after_T"]
    ok = res.status == "ok"
    dem = start_demand(var)
    big = growth = None
    if ok:
        x, th, u = np.abs(res.x), np.abs(res.theta), np.abs(res.u)
        big = {"x": float(np.max(x)), "theta": float(np.max(th)), "u": float(np.max(u))}
        t, T = res.t, float(var.params.T)
        w = min(GROWTH_WINDOW, t[-1] - PERIOD - T)  # the last w s against the same phase of y_d one period before
        if w > 0:
            last = t >= t[-1] - w
            before = (t >= t[-1] - w - PERIOD) & (t <= t[-1] - PERIOD)
            growth = float(max(np.max(x[:, last]) / np.max(x[:, before]), np.max(th[:, last]) / np.max(th[:, before])))
    row = {"label": _label(c1, g_lower, extra, _c2(run)), "c1": float(c1), "c2": float(changes["c"][1]),
           "g_lower": float(g_lower), "extra": dict(extra), "status": res.status, "t_final": float(res.t_final),
           "stop": _stop(res), "demand": dem["demand"], "box": dem["box"], "inside": dem["inside"],
           "max_abs_e1_after_T": e1T if ok else None, "tolerance": var.tolerance,
           "tracks": bool(ok and e1T is not None and e1T <= var.tolerance),
           "bounded": bool(ok and growth is not None and growth <= GROWTH_MAX),
           "max_abs_x": None if big is None else big["x"], "max_abs_theta": None if big is None else big["theta"],
           "max_abs_u": None if big is None else big["u"], "growth": growth}
    _ROWS[key] = row
    return dict(row)


def best(rows) -> dict | None:
    """The row that ends ok with the smallest max |e_1| after T (None when none ends ok)."""
    ok = [r for r in rows if r["status"] == "ok" and r["max_abs_e1_after_T"] is not None]
    return min(ok, key=lambda r: r["max_abs_e1_after_T"]) if ok else None


def search(run: Run | None = None, c1_grid=C1_GRID, g_grid=G_GRID, around=AROUND, sides=LIMIT_SIDES) -> list[dict]:
    """The design search for ``run``'s initial state (default fig6-case2-boxA): rows of :func:`design_row`.

    Stage 1: every c_1 of ``c1_grid`` with every g_lower of ``g_grid`` (c_2 and the rest as in the run).
    Stage 2: around the stage-1 design that tracks best (:func:`best`), each (name, value) of ``around``
    alone. Stage 3: c_1 at ``sides`` times :func:`c1_limit` for that design's g_lower. Each row has
    ``stage`` 1, 2 or 3.
    """
    run = RUNS[BASE] if run is None else _check_run(run)
    for name, vals in (("c1_grid", c1_grid), ("g_grid", g_grid)):
        if not (isinstance(vals, tuple) and vals and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                          and math.isfinite(v) and v > 0 for v in vals)):
            raise ValueError(f"`{name}` must be a non-empty tuple of positive numbers; got {name}={vals!r}.")
    rows = [{**design_row(run, c1, g), "stage": 1} for g in g_grid for c1 in c1_grid]
    b = best(rows)
    if b is None:
        return rows
    for item in around:
        rows.append({**design_row(run, b["c1"], b["g_lower"], (item,)), "stage": 2})
    lim = c1_limit(run, b["g_lower"])
    if lim is not None:
        for k in sides:
            rows.append({**design_row(run, round(k * lim, 3), b["g_lower"]), "stage": 3, "c1_limit": lim})
    return rows


def rows_markdown(rows) -> str:
    """The search as a Markdown table, one row per design."""
    cols = [("stage", "stage"), ("design (changes against fig6-case2-boxA)", "label"), ("status", "status"),
            ("ends at t (s)", "t_final"), ("stopped by", lambda r: r["stop"] or "-"),
            ("x_2 asked at t = 0", "demand"), ("inside x_2's box", "inside"),
            ("max abs e_1 after T", "max_abs_e1_after_T"), ("tracks", "tracks"), ("bounded", "bounded"),
            ("max abs x", "max_abs_x"), ("max abs Theta_hat", "max_abs_theta"), ("max abs u", "max_abs_u")]
    return ps.rows_markdown(rows, cols)


# --------------------------------------------------------------------------- the verdict
def verdict(rows, run: Run | None = None, near: str | None = "fig6-case1-boxA") -> Verdict:
    """What the search says of O1 (bounded) and O3 (tracks) for the run's initial state.

    ``holds`` is 'only with design values chosen for the initial state' when some design ends ok and
    bounded while the run's own design does not, True when the run's own design does, False when no
    design does. The sentence gives the run's own design, the three outcomes with the range of the demand
    |d| of :func:`start_demand` in each (x_2's boundary within 10 ms, at a boundary later, ok), the largest
    c_1 that starts (:func:`c1_limit`), and tracking: the designs that track, or the closest, against the
    own design from the initial state of ``near`` (a run with the same box, nearer y_d).
    """
    run = RUNS[BASE] if run is None else _check_run(run)
    if not rows:
        raise ValueError("`rows` must hold the rows of search(); got none.")
    f = ps.fmt_known  # simulated values: one digit fewer on a rounding edge
    n = len(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    bnd = [r for r in ok if r["bounded"]]
    trk = [r for r in ok if r["tracks"]]
    own = design_row(run, *_own(run))
    early = [r for r in rows if r["status"] == "boundary" and r["t_final"] < 0.01]
    late = [r for r in rows if r["status"] == "boundary" and r["t_final"] >= 0.01]
    other = n - len(ok) - len(early) - len(late)
    out_early = [r for r in early if r["inside"] is False]
    b = best(rows)
    holds = True if own["bounded"] else ("only with design values chosen for the initial state" if bnd else False)
    lim = next((r["c1_limit"] for r in rows if "c1_limit" in r), None)

    def span(rs):
        d = [abs(r["demand"]) for r in rs if r["demand"] is not None]
        return f"{fmt(min(d))} to {fmt(max(d))}" if d else "n/a"

    box = own["box"]
    s = (f"From x0 = {ps._show(tuple(run.x0))}, {run.name}'s own design ({own['label']}) ends {own['status']} at "
         f"t = {f(own['t_final'], 2)} s ({own['stop'] or own['status']}): step 1 asks x_2 for d = {fmt(own['demand'])} at "
         f"t = 0 (alpha_1 script-H_2, the x_2 at which z_2 = 0 for the x_1, Theta_hat of t = 0), beyond its box "
         f"({fmt(box[0])}, {fmt(box[1])}). "
         f"Of {n} designs searched, {len(ok)} end ok, {len(bnd)} of them bounded (max |x|, |Theta_hat| over the last "
         f"{GROWTH_WINDOW:g} s at most {GROWTH_MAX:g} times their max one period of y_d earlier), {len(trk)} track. "
         f"The step-1 gain, seen in |d|, sorts the outcomes: {len(early)} designs reach x_2's lower boundary within 10 ms "
         f"({len(out_early)} of them with d outside the box, |d| = {span(out_early)}")
    if len(out_early) < len(early):
        s += f"; {len(early) - len(out_early)} with d inside, where Theta_hat_1 grows at once (a large r_i)"
    s += f"); the {len(ok)} that end ok have |d| = {span(ok)}"
    if late:
        ts = [r["t_final"] for r in late]
        s += (f"; {len(late)} with |d| = {span(late)} end later, at t = {f(min(ts))} to {f(max(ts))} s with "
              f"{_common_stop(late)}: near the trough of y_d (-2.17) the weak gain lets x_1 drift below y_d, and "
              "f_1 = x_1 e^(-0.5 x_1) grows faster than x_2 follows")
    s += "" if not other else f"; {other} end otherwise"
    s += ". "
    if lim is not None and b is not None:
        s += f"At g_lower = {fmt(b['g_lower'])} the demand fits the box for c_1 up to {fmt(lim)}. "
    if bnd:
        s += (f"Bounded: O1 holds for this x0 with design values chosen for it, e.g. {b['label']} (largest |x| "
              f"{f(b['max_abs_x'])}, |Theta_hat| {f(b['max_abs_theta'])}, |u| {f(b['max_abs_u'])}). ")
    if trk:
        s += f"Tracking: {len(trk)} designs track, e.g. {trk[0]['label']}."
    elif b is not None:
        s += (f"Tracking: none of the {n} designs tracks; the closest is {b['label']}, max |e_1| after T "
              f"{f(b['max_abs_e1_after_T'])} against {f(b['tolerance'])}")
        nr = None
        if near is not None:
            nr = design_row(_check_run(RUNS[near]), *_own(run))
            s += (f", while the own design, which tracks from {near}'s x0 = {ps._show(tuple(RUNS[near].x0))} "
                  f"(max |e_1| after T {f(nr['max_abs_e1_after_T'])}; it starts although its d = {fmt(nr['demand'])} lies "
                  f"beyond the box too, as e_1(0) = {fmt(RUNS[near].x0[0] - run.reference(0.0)[0])} shrinks before x_2 "
                  "arrives), cannot start from this x0")
        s += (": the step-1 gain that starts is too small to track, and the gain that tracks cannot start. Here the "
              "design values would have to shrink, not grow, with the set of initial states: x_2's box caps the "
              "step-1 gain times e_1(0).")
    nums = {"designs": n, "ok": len(ok), "bounded": len(bnd), "tracks": len(trk), "early": len(early),
            "early_outside": len(out_early), "late": len(late), "c1_limit": lim, "best": b, "own": own}
    return Verdict(holds, s, nums)


def _own(run):
    c = run.params.c
    c1 = float(c[0]) if isinstance(c, tuple) else float(c)
    return c1, float(run.params.g_lower)


def _common_stop(rows) -> str:
    stops = sorted({r["stop"] for r in rows if r["stop"]})
    return " or ".join(stops) if stops else "at a boundary"


# --------------------------------------------------------------------------- (47) against the initial state
def bound47_x0(run: Run, x0s) -> list[dict]:
    """The floor of (47)'s bound after T from each initial state of ``x0s``, with ``run``'s design.

    (47): |z_1| <= [P_1 (eps V_n(0) + rho/c)]^{1/P_1} for t >= T, c = min c_i. Its floor, whatever the
    unprinted FLS weights: V_n(0) >= sum_j |z_j(0)|^{P_j}/P_j (the Theta_tilde terms are >= 0) and
    rho >= sum_j delta_j (the other parts of rho are >= 0), as :func:`pptc.analysis.bound47_floor` takes
    them; z_j(0) from the law (24) at t = 0, Theta_hat(0) as in the run. No simulation. One row per x0:
    ``x0``, ``z0``, ``V0_floor``, ``eps_V0`` (eps V_n(0) floor), ``rho_over_c`` and ``bound47_floor``.
    """
    run = _check_run(run)
    ctl = run.build()
    P = np.asarray(ctl.P, float)
    eps = float(run.params.eps)
    c = float(min(ctl.c))
    delta = run.params.delta
    rho = float(np.sum(np.broadcast_to(np.asarray(delta, float), (ctl.n,))))
    rows = []
    for x0 in x0s:
        x = np.asarray(x0, float)
        if x.shape != (ctl.n,) or not np.all(np.isfinite(x)):
            raise ValueError(f"each entry of `x0s` must hold {ctl.n} finite numbers; got {x0!r}.")
        d = ctl.law(0.0, x, np.asarray(ctl.theta0, float), full=True)
        z0 = np.abs(np.asarray(d["z"], float))
        if not np.all(np.isfinite(z0)):
            raise ValueError(f"x0 = {tuple(x0)!r} lies outside a constraint active at t = 0 (z(0) is not finite).")
        V0 = float(np.sum(z0**P / P))
        b = float((P[0] * (eps * V0 + rho / c)) ** (1.0 / P[0]))
        rows.append({"x0": tuple(float(v) for v in x), "z0": z0.tolist(), "V0_floor": V0, "eps_V0": eps * V0,
                     "rho_over_c": rho / c, "bound47_floor": b})
    return rows
