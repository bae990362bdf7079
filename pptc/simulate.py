"""The closed-loop simulator: the only caller of the ODE solver.

State vector: ``[x_1, ..., x_n, Theta_hat_1, ..., Theta_hat_n]``. The solve is split at T
(where kappa has a kink), at every end of every constraint interval and at every kink of the
reference; a terminal event stops the run when a state reaches its stretched boundary
(``Hm_i`` of the mapping falls to ``boundary_tol``). Every signal is recomputed afterwards
from the solution by the controller's own law (never logged from inside the right-hand side).
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import odeint, solve_ivp

__all__ = ["SimulationResult", "simulate", "check_initial_state", "validate_x0", "sample_grid", "STATUSES"]

STATUSES = ("ok", "boundary", "infeasible", "failed")
_OUTSIDE = 1e150  # right-hand side returned for a trial state outside the bounds


@dataclass
class SimulationResult:
    """A closed-loop run: arrays are (samples,) or (n, samples)."""

    t: np.ndarray
    x: np.ndarray
    theta: np.ndarray
    u: np.ndarray
    yd: np.ndarray
    e1: np.ndarray
    z: np.ndarray
    alpha: np.ndarray
    chi: np.ndarray
    S: np.ndarray
    lo: np.ndarray  # effective lower bound of xi_i: -L_i/S_i (-inf where S_i = 0 or unconstrained)
    hi: np.ndarray  # effective upper bound H_i/S_i
    L: np.ndarray  # raw boundaries L_i(t) (nan where the state has no constraint)
    H: np.ndarray
    Hm: np.ndarray  # script-H_i = 1 - (eta/B)^{2m}: 1 free, 0 on the boundary
    kappa: np.ndarray
    status: str = "ok"
    message: str = ""
    nfev: int = 0
    wall_time: float = 0.0
    t_final: float = 0.0
    controller: str = "pptc"
    meta: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status == "ok"

    @property
    def n(self) -> int:
        return self.x.shape[0]

    def plot(self, axes=None, **kw):
        """Paper-style panels (y with y_d; the constrained state with its bounds; u)."""
        from .plotting import plot_result

        return plot_result(self, axes=axes, **kw)

    def metrics(self, tol: float | None = None):
        from .metrics import compute_metrics

        return compute_metrics(self, tol=tol)


def sample_grid(t_final: float, dt: float = 0.01, dense_levels: int = 4) -> np.ndarray:
    """Output times: every ``dt`` on [0, t_final], refined geometrically at the start.

    Level k (k = 1..dense_levels) adds samples every dt/10^k on [0, 0.1/10^(k-1)]: the initial
    transient (|u(0)|, peak |u| on [0, 0.1], its share of the control energy) is over within
    milliseconds, and the comparisons are about it. With 4 levels (dt/10^4 on [0, 0.1 ms]) the
    energy and peak |u| of every comparison run agree with 5 levels to 1%
    (tests/test_metrics_sampling.py).
    """
    grid = np.linspace(0.0, t_final, int(math.ceil(t_final / dt - 1e-9)) + 1)
    for k in range(1, int(dense_levels) + 1):
        t_dense = min(0.1 / 10 ** (k - 1), t_final)
        grid = np.union1d(grid, np.linspace(0.0, t_dense, int(round(t_dense / (dt / 10**k))) + 1))
    return grid


def validate_x0(x0, n: int) -> np.ndarray:
    """x0 as a float array of n finite entries, or ValueError naming it and its value."""
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.shape != (n,):
        raise ValueError(f"`x0` must have {n} entries (one per state); got x0={x0.tolist()!r}.")
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"`x0` must be finite; got x0={x0.tolist()!r}.")
    return x0


def check_initial_state(controller, x0) -> tuple[str, str]:
    """('ok', '') or ('infeasible', why) for x0 against every constraint active at t = 0."""
    yd, _ = controller.reference(0.0)
    for i, con in enumerate(controller.constraints):
        s, _ = con.S(0.0)
        if s == 0.0:
            continue
        L, _, H, _ = con.bounds(0.0)
        xi = x0[0] - yd if i == 0 else x0[i]
        label = "e_1(0)" if i == 0 else f"x_{i + 1}(0)"
        if L <= 0 or H <= 0:
            bad = "L" if L <= 0 else "H"
            val = L if L <= 0 else H
            return "infeasible", (
                f"state {i + 1}: the boundary {bad}_{i + 1}(0) = {val:.6g} is not positive while its "
                f"constraint is active (S_{i + 1}(0) = {s:.3g}), so no {label} satisfies "
                f"-L_{i + 1}(0) < {label} S_{i + 1}(0) < H_{i + 1}(0); {label} = {xi:.6g}."
            )
        eta = xi * s
        if not (-L < eta < H):
            side, by = ("above H", eta - H) if eta >= H else ("below -L", -L - eta)
            return "infeasible", (
                f"state {i + 1}: eta_{i + 1}(0) = {label} S_{i + 1}(0) = {xi:.6g} * {s:.3g} = {eta:.6g} lies {side} "
                f"(-L_{i + 1}(0) = {-L:.6g}, H_{i + 1}(0) = {H:.6g}) by {by:.6g}."
            )
    return "ok", ""


def _check_boundaries(controller, t_final, dt):
    """ValueError for a boundary <= 0 inside an active interval, sampled on (0, t_final].

    t = 0 is left to :func:`check_initial_state`: there a zero boundary (Example 1's printed
    H_2(0) = 0) makes the run infeasible, which is a finding about the data, not bad input.
    """
    t = np.arange(dt, t_final + dt / 2, dt)
    for i, con in enumerate(controller.constraints):
        if not con.active:
            continue
        for ts, te in con.intervals:
            for tk in t[(t >= ts) & (t <= te)]:
                L, _, H, _ = con.bounds(float(tk))
                if not (L > 0 and H > 0):
                    name, val = ("L", L) if not L > 0 else ("H", H)
                    raise ValueError(
                        f"`constraints[{i}]`: the boundary {name}_{i + 1}(t) must be positive where its constraint "
                        f"is active; got {name}_{i + 1}({tk:.6g}) = {val!r} inside [{ts:g}, {te:g}].")


def _append_until_event(sol, k, tt, yy, ts, ys):
    """Append the samples before terminal event ``k`` and the event point itself."""
    te_hit = float(sol.t_events[k][0])
    yh = sol.y_events[k][0]
    keep = tt < te_hit
    ts.append(np.append(tt[keep], te_hit))
    ys.append(np.column_stack([yy[:, keep], yh]))
    return te_hit, yh


def _breakpoints(controller, t_final):
    pts = {0.0, t_final}
    if controller.params.T < t_final:
        pts.add(float(controller.params.T))
    for con in controller.constraints:
        pts.update(v for v in con.ends() if 0 < v < t_final)
    pts.update(b for b in getattr(controller.reference, "breaks", ()) if 0 < b < t_final)
    return sorted(pts)


def simulate(
    controller,
    x0,
    t_final: float,
    *,
    dt: float = 0.01,
    method: str = "LSODA",
    rtol: float = 1e-6,
    atol: float = 1e-8,
    boundary_tol: float = 1e-9,
    max_step: float = math.inf,
    near_boundary: float = 1e-3,
    escape_limit: float = 1e6,
    max_nfev: int = 2_000_000,
    stall_nfev: int = 50_000,
    dense_levels: int = 4,
) -> SimulationResult:
    """Simulate the closed loop of ``controller`` (plant + law) from x0 on [0, t_final].

    Samples are ``dt`` apart, refined near t = 0 (see :func:`sample_grid`).

    Returns a :class:`SimulationResult` whose ``status`` is ``ok``, ``boundary`` (a state reached
    its stretched boundary: which, when), ``infeasible`` (x0 outside an active constraint: which,
    by how much; nothing is integrated) or ``failed`` (the solver's message).

    A solver that gives up with a state whose mapping margin Hm_i is below ``near_boundary``
    (1e-3: x_i within about 0.025% of its bound) has reached that boundary: status ``boundary``,
    and the message says the solver could not continue. A state reaching ``escape_limit`` in magnitude (a finite escape) stops the run with status
    ``failed``; so does a run that needs more than ``max_nfev`` right-hand-side evaluations, or
    whose solver makes ``stall_nfev`` evaluations without advancing in time.

    Raises
    ------
    ValueError
        for an x0 of the wrong length or with non-finite entries, or a bad t_final / dt.
    """
    n = controller.n
    x0 = validate_x0(x0, n)
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"`t_final` must be positive and finite; got t_final={t_final!r}.")
    if not (dt > 0 and dt <= 0.01 + 1e-15):
        raise ValueError(f"`dt` (output spacing) must lie in (0, 0.01]; got dt={dt!r}.")

    _check_boundaries(controller, t_final, dt)
    start = time.perf_counter()
    status, message = check_initial_state(controller, x0)
    if status != "ok":
        return _empty_result(controller, x0, status, message, time.perf_counter() - start)

    system, law = controller.system, controller.law
    nfev = [0]

    # furthest t reached by a right-hand-side call with a finite state, the evaluation count then,
    # and that state: where a failed solve really stopped (its t_eval samples end earlier)
    progress = [-math.inf, 0, None]

    def rhs(t, y):
        nfev[0] += 1
        if t > progress[0] + 1e-9:
            progress[0], progress[1] = t, nfev[0]
            progress[2] = y
        elif nfev[0] - progress[1] > stall_nfev:
            raise _Budget(f"the solver stalled near t = {progress[0]:.6g} s ({stall_nfev} evaluations "
                          f"without advancing; x = {np.array2string(y[:n], precision=4)}): a finite escape "
                          "or an extremely stiff transient")
        if nfev[0] > max_nfev:
            raise _Budget(f"more than max_nfev = {max_nfev} right-hand-side evaluations")
        yl = y.tolist()  # Python floats: the scalar law runs ~30% faster than on np.float64
        x = yl[:n]
        try:
            u, dth = law(t, x, yl[n:])
        except OverflowError:
            u = math.inf
        if not math.isfinite(u):
            # Outside the stretched bounds the law is undefined. A NaN here poisons the
            # solvers' step-size control; a huge finite derivative makes them reject the
            # trial step and shorten it instead.
            return np.full(2 * n, _OUTSIDE)
        d = system.rhs(x, u) + dth
        return np.array(d) if all(map(math.isfinite, d)) else np.full(2 * n, _OUTSIDE)

    margins = controller.margins

    def boundary_event(t, y):
        return min(margins(t, y[:n].tolist())) - boundary_tol

    boundary_event.terminal = True
    boundary_event.direction = -1

    def escape_event(t, y):
        return escape_limit - max(abs(v) for v in y[:n].tolist())

    escape_event.terminal = True
    escape_event.direction = -1
    events = [boundary_event, escape_event]

    y0 = np.concatenate([x0, controller.theta0])
    grid = sample_grid(t_final, dt, dense_levels)
    bps = _breakpoints(controller, t_final)
    ts, ys = [], []
    fallbacks = []
    t_end = t_final
    for a, b in zip(bps[:-1], bps[1:]):
        te = grid[(grid >= a) & (grid <= b)]
        if not ts or te.size == 0 or te[0] > a:
            te = np.unique(np.concatenate([[a], te]))
        sol = None
        progress[0], progress[1], progress[2] = -math.inf, nfev[0], None
        if method == "LSODA" and math.isinf(max_step):
            sol = _odeint(rhs, te, y0, rtol, atol, controller, n, boundary_tol, escape_limit)
        if sol is None:  # no fast path, or it met a boundary or trouble: solve_ivp with the event
            sol = _solve(rhs, (a, b), y0, method, te, events, rtol, atol, max_step)
        if method != "Radau" and (not sol.success or not np.all(np.isfinite(sol.y))):
            # LSODA steps past a barrier return non-finite values instead of locating the
            # event; redo this segment with Radau, which stops on the event.
            fallbacks.append(f"[{a:.6g}, {b:.6g}]")
            progress[0], progress[1], progress[2] = -math.inf, nfev[0], None
            sol = _solve(rhs, (a, b), y0, "Radau", te, events, rtol, atol, max_step)
        keep = slice(1, None) if ts and te[0] == a else slice(None)
        tt, yy = sol.t[keep], sol.y[:, keep]
        if sol.status == 1 and sol.t_events[1].size:  # finite escape
            te_hit, yh = _append_until_event(sol, 1, tt, yy, ts, ys)
            i = int(np.argmax(np.abs(yh[:n])))
            status = "failed"
            message = (f"x_{i + 1} left every bound: |x_{i + 1}| reached escape_limit = {escape_limit:g} at "
                       f"t = {te_hit:.6g} s (a finite escape of the closed loop).")
            t_end = te_hit
            break
        if sol.status == 1 and sol.t_events[0].size:  # boundary reached
            te_hit, yh = _append_until_event(sol, 0, tt, yy, ts, ys)
            hm = controller.margins(te_hit, yh[:n])
            i = int(np.argmin(hm))
            name = "e_1" if i == 0 else f"x_{i + 1}"
            status = "boundary"
            message = (f"state {i + 1} ({name}) reached its stretched boundary at t = {te_hit:.6g} s "
                       f"(mapping margin Hm_{i + 1} = {hm[i]:.3g}).")
            t_end = te_hit
            break
        if not sol.success or not np.all(np.isfinite(sol.y)):
            ok = np.all(np.isfinite(yy), axis=0)
            ts.append(tt[ok]), ys.append(yy[:, ok])
            t_end = float(sol.t[-1])
            y_last = sol.y[:, -1] if np.all(np.isfinite(sol.y[:, -1])) else y0
            yp = progress[2]
            if yp is not None and progress[0] > t_end and np.all(np.isfinite(yp)):
                # the solver got further than its last sample: report where it stopped
                t_end, y_last = float(progress[0]), np.array(yp)
            with np.errstate(all="ignore"):
                hm = controller.margins(t_end, y_last[:n].tolist())
            i = int(np.argmin(hm))
            where = (f"state at t = {t_end:.6g}: x = {np.array2string(y_last[:n], precision=4)}, "
                     f"Theta_hat = {np.array2string(y_last[n:], precision=4)}")
            if hm[i] < near_boundary:
                status = "boundary"
                message = (f"state {i + 1} reached its stretched boundary: the solver could not continue past "
                           f"t = {t_end:.6g} s with Hm_{i + 1} = {hm[i]:.3g} ({sol.message}); {where}.")
            else:
                status = "failed"
                message = (f"solver failed on [{a:.6g}, {b:.6g}] at t = {t_end:.6g}: {sol.message}; {where}; "
                           f"smallest mapping margin Hm_{i + 1} = {hm[i]:.3g}.")
            break
        ts.append(tt), ys.append(yy)
        y0 = sol.y[:, -1]
    t = np.concatenate(ts)
    Y = np.concatenate(ys, axis=1)
    res = _signals(controller, t, Y)
    res.status, res.message, res.nfev = status, message or "ok", nfev[0]
    res.t_final = t_end
    res.meta["radau_fallback_segments"] = fallbacks
    res.meta["T"] = float(controller.params.T)
    res.wall_time = time.perf_counter() - start
    return res


class _Budget(Exception):
    """Raised from the right-hand side when the evaluation budget is spent."""


class _Failed:
    """What solve_ivp would return, for a solver that raised (e.g. a non-finite Jacobian)."""

    def __init__(self, t0, y0, exc):
        self.t, self.y = np.array([t0]), np.asarray(y0, float)[:, None]
        self.status, self.success = -1, False
        self.message = f"{type(exc).__name__}: {exc}"
        self.t_events = [np.array([]), np.array([])]


class _Solved:
    """The part of solve_ivp's result that simulate() reads, for the odeint fast path."""

    status, success, message = 0, True, "odeint: integration successful."

    def __init__(self, t, y):
        self.t, self.y = t, y
        self.t_events = [np.array([]), np.array([])]


def _odeint(rhs, t_eval, y0, rtol, atol, controller, n, boundary_tol, escape_limit):
    """LSODA through odeint (far less per-step overhead than solve_ivp), or None.

    None when the solve failed, produced a non-finite value, or a sample lies within
    ``boundary_tol`` of a boundary: the caller then redoes the segment with solve_ivp and the
    terminal event, which locates the crossing. Samples are 0.01 s apart at most.
    """
    if t_eval.size < 2:
        return None
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a failed fast path is handled below: the caller redoes it
        try:
            Y, info = odeint(rhs, y0, t_eval, rtol=rtol, atol=atol, tfirst=True, full_output=True,
                             mxstep=20000)
        except (ValueError, FloatingPointError, OverflowError, ZeroDivisionError, _Budget):
            return None
    if info.get("message") != "Integration successful." or not np.all(np.isfinite(Y)):
        return None
    if np.max(np.abs(Y[:, :n])) >= escape_limit:
        return None
    margins = controller.margins
    for k in range(t_eval.size):
        if min(margins(float(t_eval[k]), Y[k, :n].tolist())) <= boundary_tol:
            return None
    return _Solved(t_eval, Y.T)


def _solve(rhs, span, y0, method, t_eval, event, rtol, atol, max_step):
    # the solver's own warnings ("repeated convergence failures") are not lost: a failed
    # solve comes back with its message, which simulate() puts in the result's status
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return solve_ivp(rhs, span, y0, method=method, t_eval=t_eval, events=event,
                             rtol=rtol, atol=atol, max_step=max_step)
        except (ValueError, FloatingPointError, OverflowError, ZeroDivisionError, _Budget) as exc:
            return _Failed(span[0], y0, exc)


def _signals(controller, t, Y) -> SimulationResult:
    """Recompute every signal from the solution by the controller's own law."""
    n = controller.n
    N = t.size
    keys = ("u", "yd", "kappa")
    sc = {k: np.empty(N) for k in keys}
    vec = {k: np.empty((n, N)) for k in ("z", "alpha", "chi", "S", "Hm", "lo", "hi", "L", "H")}
    for k in range(N):
        tk = float(t[k])
        yk = Y[:, k].tolist()
        s = controller.law(tk, yk[:n], yk[n:], full=True)
        for key in keys:
            sc[key][k] = s[key]
        for key in ("z", "alpha", "chi", "S", "Hm"):
            vec[key][:, k] = s[key]
        for i, con in enumerate(controller.constraints):
            if con.active:
                L, _, H, _ = con.bounds(tk)
                Si = s["S"][i]
                vec["L"][i, k], vec["H"][i, k] = L, H
                vec["lo"][i, k] = -L / Si if Si > 0 else -np.inf
                vec["hi"][i, k] = H / Si if Si > 0 else np.inf
            else:
                vec["L"][i, k] = vec["H"][i, k] = np.nan
                vec["lo"][i, k], vec["hi"][i, k] = -np.inf, np.inf
    x = Y[:n]
    return SimulationResult(
        t=t, x=x, theta=Y[n:], u=sc["u"], yd=sc["yd"], e1=x[0] - sc["yd"], kappa=sc["kappa"],
        controller=getattr(controller, "name", "pptc"), **{k: vec[k] for k in vec},
    )


def _empty_result(controller, x0, status, message, wall):
    n = controller.n
    Y = np.concatenate([x0, controller.theta0])[:, None]
    try:
        res = _signals(controller, np.array([0.0]), Y)
    except (ValueError, ZeroDivisionError, OverflowError):
        z = np.full((n, 1), np.nan)
        res = SimulationResult(t=np.array([0.0]), x=x0[:, None], theta=Y[n:], u=np.array([np.nan]),
                               yd=np.array([np.nan]), e1=np.array([np.nan]), z=z, alpha=z, chi=z, S=z,
                               lo=z, hi=z, L=z, H=z, Hm=z, kappa=np.array([np.nan]))
    res.status, res.message, res.wall_time, res.t_final = status, message, wall, 0.0
    return res
