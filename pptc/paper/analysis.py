"""The backstepping proof along a run: every term of Steps 1..n, (11)-(14) and (23)-(47), measured.

The proof of the Theorem is a chain of inequalities. Along a simulated run the plant (1) is
known, so the "unknown" functions F_i of (28), (34), (39) can be evaluated exactly and every
inequality whose terms are computable can be checked at every sample:

* :func:`lemma3_check`, :func:`lemma3_xi_check`, :func:`lemma4_check`: the pure inequalities
  (12), (13), (14) over random draws (and the garbled reading of (12));
* :func:`step_terms`: every signal of Steps 1..n at every sample of a run (z_i, alpha_i,
  Lambda_i, mu_i, upsilon_i, G_i, psi_i, phi_i, F_i, dz_i/dt, V_i, dV_i/dt, ...), with the FLS
  weights Upsilon_i fitted on the run (the paper gives none: :func:`fls_fit`);
* :func:`inequality_table`: each inequality of the chain, "holds at k of N samples", worst margin;
* :func:`rho_along`: the rho of (43) along the run (it contains kbar_j, so it is not a constant);
* :func:`lyapunov_chain`: V_n against the bounds (45)-(47) of Lemma 1 / the Theorem;
* :func:`u_at_T`: the input around the prescribed time T (Remarks 3 and 11);
* :func:`barrier_growth`, :func:`barrier_sweep`: how alpha_i and Lambda_i grow as the next
  state's boundary closes in (G_i = mu_i g_i Hm_{i+1}^{p_i} in (23)-(25)).

Choices (none is printed in the paper; the book page states each):

* ``dalpha_{i-1}/dt`` is the derivative of the law's own alpha_{i-1} along the closed-loop
  vector field, ``d/ds law(t+s, x + s dx/dt, That + s dThat/dt)`` at s = 0, by second-order
  differences on a ladder of steps (1e-3 s down to 1e-4 times the local time scale), keeping per
  signal the rung where two successive steps agree best; one-sided next to the breakpoints
  (t = 0, T, interval ends, kinks of y_d) where the law is not smooth in t. The law uses
  ``math`` functions, so complex-step differentiation is not available.
* The FLS weights Upsilon_i: the least-squares fit of F_i on the run's own samples with the law's
  basis Pi_i(Z_i) (:mod:`pptc.fuzzy`, Z_i = [x_1..x_i, y_d, dy_d/dt]); Theta_i = ||Upsilon_i||^2
  and Delta_i = the largest residual. Alternatives: ``"zero"`` (Upsilon_i = 0, Delta_i = max |F_i|)
  and ``"minimax"`` (the weights with the smallest Delta_i). The proof needs only SOME Upsilon_i
  with a bounded error, so every choice is admissible; the bounds (45)-(47) depend on it.
* delta_i and nu_i: the run's (:class:`pptc.PPTCParams`).

Corrected forms used here (each with its reason in :data:`MISPRINTS_III`): (12) with
gamma^{-alpha/beta}; (28)'s last term z_1^{p+1}; (31)/(36) with z_i^{P_i-1} and the exponent
(p+1)/(P_i-1) in psi_i; (40)'s Psi_n as in (29); (42)'s constant kbar_j nu_j / P_j; (43) with
Theta_tilde_j^2; (45) with e^{-ct}.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.controller import PPTC
from ..core.functions import Psi, gain_Lambda, kappa, kappa_log_rate, nmf_mu_upsilon, phi, spow, xi_lemma3
from ..core.fuzzy import basis
from .errata import proof_notes
from .scenarios import Run
from ..core.text import fmt

__all__ = [
    "MISPRINTS_III",
    "lemma3_check",
    "lemma3_xi_check",
    "lemma3_sharp_xi",
    "lemma4_check",
    "kappa_rate_peak",
    "fls_fit",
    "step_terms",
    "refit",
    "fitted_constants",
    "transfer",
    "classify_rows",
    "can_fail_counts",
    "CAN_FAIL",
    "out_of_sample",
    "out_of_sample_markdown",
    "o1_circular_step",
    "ThetaPoly",
    "lyapunov_polys",
    "inequality_row",
    "inequality_table",
    "inequality_markdown",
    "rho_along",
    "lyapunov_chain",
    "u_at_T",
    "barrier_growth",
    "barrier_sweep",
    "v_jumps",
    "bound47_floor",
    "FIT_METHODS",
    "HOLD_RTOL",
    "FD_RTOL",
]

# erratum: eq12, eq28, eq28-p1, eq31, eq34-theta-dot, eq40, eq42, eq43, eq9, theta-tilde
MISPRINTS_III = proof_notes()
"""{key: note} of the misprints of Section III.B (the proof's list of pptc.paper.errata, in its order)."""

FIT_METHODS = ("lsq", "zero", "minimax", "minnorm")
HOLD_RTOL = 1e4 * np.finfo(float).eps  # rounding allowance, relative to the magnitude of every term summed
FD_RTOL = 1e-5  # accuracy of the finite-difference dz_i/dt, as checked by the (23) rows


# --------------------------------------------------------------------------- Lemmas 3 and 4
def _rng(seed):
    return np.random.default_rng(seed)


def _check_draws(n_draws):
    if isinstance(n_draws, bool) or int(n_draws) != n_draws or n_draws < 1:
        raise ValueError(f"`n_draws` must be a positive integer; got n_draws={n_draws!r}.")
    return int(n_draws)


_YOUNG_EXPONENTS = {
    "alpha/beta": lambda a, b: a / b,  # Young's inequality, the corrected (12)
    "beta": lambda a, b: b,  # the literal reading of the garbled exponent
    "1/beta": lambda a, b: 1.0 / b,
}


def lemma3_check(form: str = "alpha/beta", n_draws: int = 20000, seed: int = 0) -> dict:
    """Check (12) of Lemma 3 over random draws.

    ``|phi|^a |psi|^b <= gamma a/(a+b) |phi|^{a+b} + b gamma^{-e}/(a+b) |psi|^{a+b}`` with the
    exponent ``e = a/b`` (``form="alpha/beta"``, Young's inequality), ``e = b`` (``"beta"``, the
    literal reading of the garbled print) or ``e = 1/b`` (``"1/beta"``).

    Draws: a, b log-uniform on [0.1, 10], gamma log-uniform on [1e-3, 1e3], phi, psi normal
    times a log-uniform scale. Returns counts, the worst relative margin (RHS - LHS)/(LHS + RHS)
    and the draw that attains it; plus, for the corrected form, the smallest margin at the point
    of equality |psi| = gamma^{1/b} |phi| (sharpness).
    """
    # erratum: eq12
    if form not in _YOUNG_EXPONENTS:
        raise ValueError(f"`form` must be one of {sorted(_YOUNG_EXPONENTS)}; got form={form!r}.")
    n = _check_draws(n_draws)
    g = _rng(seed)
    a, b = 10 ** g.uniform(-1, 1, n), 10 ** g.uniform(-1, 1, n)
    gam = 10 ** g.uniform(-3, 3, n)
    ph = g.normal(size=n) * 10 ** g.uniform(-2, 2, n)
    ps = g.normal(size=n) * 10 ** g.uniform(-2, 2, n)
    e = _YOUNG_EXPONENTS[form](a, b)

    def sides(ph, ps):
        lhs = np.abs(ph) ** a * np.abs(ps) ** b
        rhs = gam * a / (a + b) * np.abs(ph) ** (a + b) + b * gam ** (-e) / (a + b) * np.abs(ps) ** (a + b)
        return lhs, rhs

    lhs, rhs = sides(ph, ps)
    rel = (rhs - lhs) / (np.abs(lhs) + np.abs(rhs))
    holds = rel >= -HOLD_RTOL
    k = int(np.argmin(rel))
    # equality of Young's inequality: gamma |phi|^{a+b} = gamma^{-a/b} |psi|^{a+b}
    ps_eq = gam ** (1.0 / b) * np.abs(ph)
    le, re = sides(ph, ps_eq)
    rel_eq = (re - le) / (le + re)
    return {
        "form": form,
        "draws": n,
        "holds": int(holds.sum()),
        "fails": int((~holds).sum()),
        "worst_rel_margin": float(rel[k]),
        "worst_draw": {"alpha": float(a[k]), "beta": float(b[k]), "gamma": float(gam[k]),
                       "phi": float(ph[k]), "psi": float(ps[k])},
        "at_equality_point_min_rel_margin": float(rel_eq.min()),
        "at_equality_point_max_rel_margin": float(rel_eq.max()),
    }


def _xi_ratio(ph, ps, p):
    """|phi^p - psi^p| / (|phi - psi| (|phi - psi|^{p-1} + |psi|^{p-1})), the constant (13) needs."""
    d = np.abs(ph - ps)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(spow(ph, p) - spow(ps, p)) / (d * (d ** (p - 1.0) + np.abs(ps) ** (p - 1.0)))


def lemma3_sharp_xi(p, n_angles: int = 200001) -> dict:
    """The smallest constant Xi for which (13) holds, found on a dense scan.

    The ratio of :func:`_xi_ratio` is homogeneous of degree 0 in (phi, psi), so its supremum is
    the maximum over the unit circle (phi, psi) = (cos th, sin th); ``n_angles`` points are used.
    Returns the sharp value, the printed Xi = p (2^{p-2} + 2) and the point of the maximum.
    """
    from ..core.functions import odd_exponent

    pf = float(odd_exponent(p, "p"))
    th = np.linspace(0.0, 2 * np.pi, int(n_angles), endpoint=False)
    r = _xi_ratio(np.cos(th), np.sin(th), pf)
    r = np.where(np.isfinite(r), r, -np.inf)
    k = int(np.argmax(r))
    return {"p": pf, "Xi_printed": float(xi_lemma3(pf)), "Xi_sharp": float(r[k]),
            "at": (float(np.cos(th[k])), float(np.sin(th[k])))}


def lemma3_xi_check(p, n_draws: int = 20000, seed: int = 0) -> dict:
    """Check (13) of Lemma 3, ``|phi^p - psi^p| <= Xi |phi-psi| (|phi-psi|^{p-1} + |psi|^{p-1})``,
    with the printed Xi = p (2^{p-2} + 2), over random draws of (phi, psi) (normal times a
    log-uniform scale), and report the sharp constant (:func:`lemma3_sharp_xi`)."""
    from ..core.functions import odd_exponent

    pf = float(odd_exponent(p, "p"))
    n = _check_draws(n_draws)
    g = _rng(seed)
    ph = g.normal(size=n) * 10 ** g.uniform(-3, 3, n)
    ps = g.normal(size=n) * 10 ** g.uniform(-3, 3, n)
    xi = float(xi_lemma3(pf))
    lhs = np.abs(spow(ph, pf) - spow(ps, pf))
    d = np.abs(ph - ps)
    rhs = xi * d * (d ** (pf - 1.0) + np.abs(ps) ** (pf - 1.0))
    rel = (rhs - lhs) / (lhs + rhs)
    holds = rel >= -HOLD_RTOL
    sharp = lemma3_sharp_xi(pf)
    return {"p": pf, "draws": n, "holds": int(holds.sum()), "fails": int((~holds).sum()),
            "worst_rel_margin": float(rel.min()), "Xi_printed": xi, "Xi_sharp": sharp["Xi_sharp"],
            "max_ratio_on_draws": float(np.nanmax(_xi_ratio(ph, ps, pf)))}


def lemma4_check(n_draws: int = 20000, seed: int = 0) -> dict:
    """Check (14) of Lemma 4, ``phi <= psi + (phi/gamma)^gamma ((gamma-1)/psi)^{gamma-1}``.

    Draws phi >= 0, psi > 0 log-uniform on [1e-3, 1e3], gamma uniform on [1, 6]. Also checks that
    it is sharp: equality at phi = gamma psi/(gamma - 1) (the minimum of RHS - phi). Returns counts
    and margins, and the margins at the points of equality.
    """
    n = _check_draws(n_draws)
    g = _rng(seed)
    ph = 10 ** g.uniform(-3, 3, n)
    ps = 10 ** g.uniform(-3, 3, n)
    gam = g.uniform(1.0, 6.0, n)

    def rhs(ph, ps, gam):
        return ps + (ph / gam) ** gam * ((gam - 1.0) / ps) ** (gam - 1.0)

    r = rhs(ph, ps, gam)
    rel = (r - ph) / (r + ph)
    holds = rel >= -HOLD_RTOL
    gq = gam[gam > 1.01]
    pq = ps[gam > 1.01]
    star = gq * pq / (gq - 1.0)
    rel_eq = (rhs(star, pq, gq) - star) / (rhs(star, pq, gq) + star)
    return {"draws": n, "holds": int(holds.sum()), "fails": int((~holds).sum()),
            "worst_rel_margin": float(rel.min()),
            "at_equality_point_max_abs_rel_margin": float(np.abs(rel_eq).max())}


# --------------------------------------------------------------------------- kappa_dot / kappa
def kappa_rate_peak(T: float, eps: float, h: int) -> dict:
    """The peak of kappa_dot/kappa of (6) on [0, T], in closed form and on a fine grid.

    kappa_dot/kappa = h s^{h-1}/(T (eps + s^h)), s = 1 - t/T. For h >= 2 it is largest where
    s^h = (h-1) eps, i.e. at t* = T (1 - ((h-1) eps)^{1/h}), with the value
    ((h-1) eps)^{(h-1)/h} / (T eps) (1/(T sqrt(eps)) for h = 2); it tends to 0 at T from the left.
    For h = 1 it increases up to 1/(T (1 + ... )) -> 1/(T eps) at T^- and drops to 0 after T.
    The closed form (t*, peak) is :func:`pptc.core.functions.kappa_log_rate_peak`'s; this adds the grid
    and the one-sided values at T.
    """
    from ..core.functions import kappa_log_rate_peak

    t_star, peak = kappa_log_rate_peak(T, eps, h)  # checks T, eps and h
    T, eps, h = float(T), float(eps), int(h)
    tt = np.linspace(0.0, T, 400001)[:-1]
    lr = kappa_log_rate(tt, T, eps, h)
    k = int(np.argmax(lr))
    left = float(kappa_log_rate(T * (1 - 1e-12), T, eps, h))
    # d/dt (kappa_dot/kappa) at T^-: -h(h-1) s^{h-2}/(T^2 eps) + O(s^{2h-2}) -> -2/(T^2 eps) for h = 2, 0 for h > 2
    slope_left = -2.0 / (T * T * eps) if h == 2 else (0.0 if h > 2 else math.nan)
    return {"T": float(T), "eps": float(eps), "h": h, "t_peak": t_star, "peak": peak,
            "t_peak_grid": float(tt[k]), "peak_grid": float(lr[k]), "at_T_left": left, "at_T_right": 0.0,
            "slope_at_T_left": slope_left}


# --------------------------------------------------------------------------- the FLS weights
def fls_fit(Pi, F, method: str = "lsq", delta: float | None = None) -> dict:
    """Weights Upsilon with F ~ Upsilon^T Pi (Lemma 2, (11)) on given samples.

    Parameters
    ----------
    Pi : array (N, m)
        Basis vectors at the samples.
    F : array (N,)
        Values of the function to approximate.
    method : "lsq", "zero", "minimax" or "minnorm"
        Least squares; Upsilon = 0; the smallest largest error (a linear programme); or the
        smallest Theta = ||Upsilon||^2 whose largest error is at most ``delta`` (a quadratic
        programme, SLSQP started from the least-squares weights, which are feasible for the default).
    delta : float, optional
        The error budget of ``"minnorm"`` (default: the least-squares fit's largest error, so that
        the two fits have the same Delta and "minnorm" the smallest Theta for it). Ignored otherwise.

    Returns
    -------
    dict with ``Upsilon`` (m,), ``Theta`` = ||Upsilon||^2, ``residual`` (N,) = F - Pi Upsilon
    (the Delta(Z) of (11)) and ``Delta`` = max |residual|.
    """
    if method not in FIT_METHODS:
        raise ValueError(f"`method` must be one of {FIT_METHODS}; got method={method!r}.")
    Pi, F = np.asarray(Pi, dtype=float), np.asarray(F, dtype=float)
    if Pi.ndim != 2 or F.shape != (Pi.shape[0],):
        raise ValueError(f"`Pi` must be (N, m) and `F` (N,); got shapes {Pi.shape} and {F.shape}.")
    if not (np.all(np.isfinite(Pi)) and np.all(np.isfinite(F))):
        raise ValueError("`Pi` and `F` must be finite.")
    if delta is not None and not (isinstance(delta, (int, float)) and not isinstance(delta, bool)
                                  and math.isfinite(delta) and delta > 0):
        raise ValueError(f"`delta` must be a positive finite number; got delta={delta!r}.")
    m = Pi.shape[1]
    if method == "zero":
        w = np.zeros(m)
    elif method == "lsq":
        w = np.linalg.lstsq(Pi, F, rcond=None)[0]
    elif method == "minnorm":
        w = _min_norm_weights(Pi, F, delta)
    else:
        from scipy.optimize import linprog

        N = Pi.shape[0]
        sc = max(float(np.max(np.abs(F))), 1e-300)
        f = F / sc
        # variables (w, s): minimise s subject to -s <= f - Pi w <= s
        A = np.block([[-Pi, -np.ones((N, 1))], [Pi, -np.ones((N, 1))]])
        bub = np.concatenate([-f, f])
        res = linprog(np.r_[np.zeros(m), 1.0], A_ub=A, b_ub=bub, bounds=[(None, None)] * m + [(0, None)],
                      method="highs")
        if not res.success:
            raise RuntimeError(f"minimax fit failed: {res.message}")
        w = res.x[:m] * sc
    resid = F - Pi @ w
    return {"method": method, "Upsilon": w, "Theta": float(w @ w), "residual": resid,
            "Delta": float(np.max(np.abs(resid)))}


def _min_norm_weights(Pi, F, delta):
    """argmin ||w||^2 subject to |F - Pi w| <= delta (SLSQP, scaled by max |F|; from the lsq weights)."""
    from scipy.optimize import minimize

    w_lsq = np.linalg.lstsq(Pi, F, rcond=None)[0]
    d_lsq = float(np.max(np.abs(F - Pi @ w_lsq)))
    d = d_lsq if delta is None else float(delta)
    sc = max(float(np.max(np.abs(F))), 1e-300)
    f, dd = F / sc, d / sc
    cons = [{"type": "ineq", "fun": lambda w: dd - (f - Pi @ w), "jac": lambda w: Pi},
            {"type": "ineq", "fun": lambda w: dd + (f - Pi @ w), "jac": lambda w: -Pi}]
    w0 = w_lsq / sc if d >= d_lsq else np.zeros(Pi.shape[1])
    res = minimize(lambda w: float(w @ w), w0, jac=lambda w: 2 * w, constraints=cons, method="SLSQP",
                   options={"maxiter": 1000, "ftol": 1e-12})
    w = res.x * sc
    # SLSQP may end a hair outside the budget (the returned Delta is the weights' own largest error anyway), or
    # report status 8 ("positive directional derivative") at a point where no step improves: both accepted when
    # the weights are feasible
    if res.status not in (0, 8) or float(np.max(np.abs(F - Pi @ w))) > d * (1 + 1e-6):
        raise RuntimeError(f"minimum-norm fit failed for delta={d!r}: {res.message}")
    return w


# --------------------------------------------------------------------------- along a run
def _resolve(source, result):
    """(controller, result, name) from a Run (simulated when result is None) or a PPTC + result."""
    if isinstance(source, Run):
        if source.controller != "pptc":
            raise ValueError(f"the analysis is of the proposed law; run {source.name!r} uses controller="
                             f"{source.controller!r}.")
        ctrl = source.build()
        if result is None:
            result = source.simulate()
        return ctrl, result, source.name
    if isinstance(source, PPTC):
        if result is None:
            raise ValueError("`result` is required when `source` is a controller (a Run can simulate itself).")
        return source, result, result.run or "run"
    raise ValueError(f"`source` must be a pptc.scenarios.Run or a pptc.PPTC controller; got {type(source).__name__}.")


def _breaks(ctrl, t_end):
    pts = {float(ctrl.params.T)}
    for con in ctrl.constraints:
        pts.update(con.ends())
    pts.update(float(b) for b in getattr(ctrl.reference, "breaks", ()))
    return np.array(sorted(b for b in pts if 0 < b <= t_end + 1e-9))


def _law_vec(ctrl, t, x, th):
    """law(full=True) as arrays (alpha, z, chi, u) at one point; nan where it is not finite."""
    try:
        s = ctrl.law(t, x, th, full=True)
    except (OverflowError, ValueError, ZeroDivisionError):
        n = ctrl.n
        return np.full(3 * n + 1, np.nan)
    return np.array(s["alpha"] + s["z"] + s["chi"] + [s["u"]], dtype=float)


def _along(ctrl, t, x, th, xd, thd, h, side):
    """d/ds of (alpha, z, chi, u) along (1, xdot, That_dot) at s = 0: second-order differences
    (central for side 0, one-sided forward/backward for side +1/-1)."""
    def at(s):
        s = (t + s) - t  # the offset t + s really has, so that time and state move together
        return _law_vec(ctrl, t + s, [a + s * b for a, b in zip(x, xd)], [a + s * b for a, b in zip(th, thd)])

    h = (t + h) - t if t + h != t else h
    if side == 0:
        return (at(h) - at(-h)) / (2 * h)
    f0 = at(0.0)
    if side > 0:
        return (-3 * f0 + 4 * at(h) - at(2 * h)) / (2 * h)
    return (3 * f0 - 4 * at(-h)) / (2 * h) + at(-2 * h) / (2 * h)


def _flow_derivative(ctrl, t, x, th, xd, thd, brk, tau, h_max=1e-3, rel=1e-4):
    """d/dt of the law's (alpha, z, chi, u) along the run, on a ladder of steps.

    Steps h_max, h_max/10, ... down to ``rel * tau`` (tau: the shortest time scale of the state and
    of the stretching functions at t); per component the estimate where two successive rungs agree
    best (truncation error falls, rounding error grows with smaller steps). One-sided next to a
    breakpoint (and at t = 0) so that no difference straddles a kink.
    """
    h_min = min(rel * tau, h_max * 1e-3)
    K = int(math.ceil(math.log10(h_max / h_min)))
    ests = []
    for k in range(K + 1):
        h = h_max * 10.0 ** (-k)
        side = 0
        if t - 2 * h < 0.0:
            side = 1
        if brk.size:
            d = brk - t
            j = int(np.argmin(np.abs(d)))
            if abs(d[j]) < 2 * h:
                side = 1 if d[j] <= 0 else -1
        ests.append(_along(ctrl, t, x, th, xd, thd, h, side))
    D = np.array(ests)
    err = np.abs(np.diff(D, axis=0))
    err = np.where(np.isfinite(err), err, np.inf)
    k = np.argmin(err, axis=0)
    return D[k + 1, np.arange(D.shape[1])]


def step_terms(source, result=None, *, fit: str = "lsq", fd_rel: float = 1e-4) -> dict:
    """Every term of Steps 1..n of Section III.B at every sample of a run.

    Parameters
    ----------
    source : Run or PPTC
        A scenario (simulated here unless ``result`` is given) or the controller of ``result``.
    result : SimulationResult, optional
    fit : "lsq", "zero" or "minimax"
        How the FLS weights Upsilon_i are chosen (:func:`fls_fit`): they fix Theta_i, Delta_i.
        :func:`refit` changes it without recomputing the rest.
    fd_rel : float
        Smallest finite-difference step for dalpha/dt, relative to the local time scale (the
        ladder of steps runs from 1e-3 s down to it; see :func:`_flow_derivative`).

    Returns
    -------
    dict of arrays, (n, N) per step unless said otherwise, named after the paper: ``t``, ``z``,
    ``alpha``, ``Lambda``, ``chi``, ``Hm``, ``mu``, ``ups`` (upsilon of (22)), ``f``, ``g``, ``G``,
    ``G_lower``, ``kbar``, ``pi2`` (||Pi_i||^2), ``Pi`` (list of (N, m) basis matrices), ``Psi``,
    ``phi``, ``psi`` (nan for i = n), ``F`` ((28), (34), (39)), ``alpha_dot`` (row i:
    dalpha_i/dt along the run), ``zdot`` ((23)), ``zdot_law`` (the law's z differentiated along
    the run), ``theta_hat``, ``theta_dot`` ((26)), ``lr`` (kappa_dot/kappa, (N,)), ``kappa``;
    the fit-dependent ``Theta`` (n,), ``Delta`` (n,), ``Delta_Z`` (the residual of (11)),
    ``theta_tilde``, ``rho_j`` (n,) = delta_j + Delta_j^{P_j}/P_j, ``V`` (V_1..V_n of (27), (33),
    (38)), ``Vdot`` (their derivatives along the run); constants ``p``, ``P``, ``p_i``, ``sigma``,
    ``Xi``, ``c``, ``a``, ``r``, ``delta``, ``nu``, ``g_lower``, ``T``, ``eps``, ``h``; and
    ``choices`` (sentences), ``run``, ``status``.
    """
    # erratum: eq31
    if fit not in FIT_METHODS:
        raise ValueError(f"`fit` must be one of {FIT_METHODS}; got fit={fit!r}.")
    if not (isinstance(fd_rel, float) and 0 < fd_rel < 1e-2):
        raise ValueError(f"`fd_rel` must be a float in (0, 0.01); got fd_rel={fd_rel!r}.")
    ctrl, res, name = _resolve(source, result)
    if res.t.size < 3:
        raise ValueError(f"run {name!r} has {res.t.size} sample(s) (status {res.status!r}): nothing to analyse.")
    n, sysm, par = ctrl.n, ctrl.system, ctrl.params
    t = np.asarray(res.t, dtype=float)
    N = t.size
    X, TH = np.asarray(res.x, dtype=float), np.asarray(res.theta, dtype=float)
    brk = _breaks(ctrl, float(t[-1]))
    nf = 3 * n + 1
    out_law = np.empty((nf, N))
    deriv = np.empty((nf, N))
    f, g, thdot, Hm, mu_law, Lam, S, Sd = (np.empty((n, N)) for _ in range(8))
    Bd = np.empty((4, n, N))  # L, dL/dt, H, dH/dt
    yd, ydd = np.empty(N), np.empty(N)
    for k in range(N):
        tk = float(t[k])
        xk, thk = X[:, k].tolist(), TH[:, k].tolist()
        s = ctrl.law(tk, xk, thk, full=True)
        out_law[:, k] = s["alpha"] + s["z"] + s["chi"] + [s["u"]]
        Hm[:, k], mu_law[:, k], Lam[:, k] = s["Hm"], s["mu"], s["Lambda"]
        thdot[:, k] = s["dtheta"]
        yd[k], ydd[k] = s["yd"], s["yd_dot"]
        xd = sysm.rhs(xk, s["u"])
        f[:, k] = [fi(xk) for fi in sysm.f]
        g[:, k] = [gi(xk) for gi in sysm.g]
        tau = 1.0
        for i, con in enumerate(ctrl.constraints):
            S[i, k], Sd[i, k] = con.S(tk)
            Bd[:, i, k] = con.bounds(tk)
            if S[i, k] > 0 and Sd[i, k] != 0:
                tau = min(tau, S[i, k] / abs(Sd[i, k]))
        for v, dv in zip(xk + thk, list(xd) + list(s["dtheta"])):
            if dv != 0:
                tau = min(tau, (1.0 + abs(v)) / abs(dv))
        deriv[:, k] = _flow_derivative(ctrl, tk, xk, thk, xd, s["dtheta"], brk, tau, rel=fd_rel)

    alpha, z, chi, u = out_law[:n], out_law[n:2 * n], out_law[2 * n:3 * n], out_law[3 * n]
    alpha_dot, zdot_law = deriv[:n], deriv[n:2 * n]
    p, P, sig = ctrl.p, np.array(ctrl.P), np.array(ctrl.sig)
    pf = np.array(ctrl.pf)
    c, a, r = np.array(ctrl.c), np.array(ctrl.a), np.array(ctrl.r)
    delta = np.broadcast_to(np.asarray(par.delta, dtype=float), (n,)).copy()
    nu = np.broadcast_to(np.asarray(par.nu, dtype=float), (n,)).copy()
    gl = float(par.g_lower)

    # (22): mu_i, upsilon_i of the mapping (mu = 1, upsilon = 0 where S_i = 0)
    xi = np.vstack([X[0] - yd, X[1:]])
    with np.errstate(all="ignore"):
        mu, ups = nmf_mu_upsilon(xi, S, Sd, Bd[0], Bd[1], Bd[2], Bd[3], m=ctrl.m)
    free = S == 0.0
    mu, ups = np.where(free, 1.0, mu), np.where(free, 0.0, ups)

    lr = kappa_log_rate(t, par.T, par.eps, ctrl.h)
    kap = kappa(t, par.T, par.eps, ctrl.h)
    kbar = c[:, None] + lr[None, :]
    # the law's fuzzy basis: Z_i = [x_1..x_i, y_d, dy_d/dt]
    Pis, pi2 = [], np.empty((n, N))
    for i in range(n):
        Z = np.column_stack([X[: i + 1].T, yd, ydd])
        B = basis(Z, par.fuzzy.centres(i + 3), np.full(len(par.fuzzy.levels), par.fuzzy.width))
        Pis.append(B)
        pi2[i] = (B**2).sum(axis=1)
    Ps = np.vstack([Psi(TH[i], pi2[i], a[i]) for i in range(n)])
    ph = np.vstack([phi(Ps[i], p, pf[i], delta[i]) for i in range(n)])
    Hnext = np.vstack([Hm[1:], np.ones((1, N))])
    G = mu * g * Hnext ** pf[:, None]
    Gl = mu * gl * Hnext ** pf[:, None]
    Lam_chk = np.vstack([gain_Lambda(kbar[i], sig[i], P[i], ph[i], Gl[i], pf[i]) for i in range(n)])
    Xi = np.array([xi_lemma3(v) for v in pf])
    psi = np.full((n, N), np.nan)
    for i in range(n - 1):  # (31)/(36), exponent (p+1)/(P_i-1)
        psi[i] = ((P[i] - 1) * Xi[i] ** ((p + 1) / (P[i] - 1))
                  + p * (Xi[i] * np.abs(Lam[i]) ** (pf[i] - 1)) ** ((p + 1) / p)) / (p + 1)

    # F_i of (28), (34), (39): mu_i fbar_i - D_i + (P_i-1) z_i/P_i [+ G_i psi_i z_i^{p_i}] [+ cross term],
    # D_1 = mu_1 dy_d/dt, D_i = dalpha_{i-1}/dt
    D = np.vstack([mu[0] * ydd, alpha_dot[:-1]]) if n > 1 else (mu[0] * ydd)[None, :]
    F = mu * f + ups - D + (P[:, None] - 1) * z / P[:, None]
    zp = np.vstack([spow(z[i], pf[i]) for i in range(n)])
    for i in range(n - 1):
        F[i] += G[i] * psi[i] * zp[i]
    for i in range(1, n):
        F[i] += (pf[i - 1] + 1) * G[i - 1] * zp[i] / (p + 1)
    # dz_i/dt of (23)
    nxt = np.vstack([chi[1:], u[None, :]])
    Gnext = G * np.vstack([spow(nxt[i], pf[i]) for i in range(n)])
    zdot = mu * f + ups - D + Gnext
    # magnitudes of the terms summed into F_i and dz_i/dt (the scale of their rounding)
    base_mag = np.abs(mu * f) + np.abs(ups) + np.abs(D)
    zdot_mag = base_mag + np.abs(Gnext)
    F_mag = base_mag + np.abs((P[:, None] - 1) * z / P[:, None])
    for i in range(n - 1):
        F_mag[i] += np.abs(G[i] * psi[i] * zp[i])
    for i in range(1, n):
        F_mag[i] += np.abs((pf[i - 1] + 1) * G[i - 1] * zp[i] / (p + 1))
    terms = {
        "run": name, "status": res.status, "t": t, "n": n, "N": N, "x": X, "e1": X[0] - yd, "yd": yd,
        "yd_dot": ydd, "u": u, "z": z, "alpha": alpha, "Lambda": Lam, "Lambda_check": Lam_chk, "chi": chi,
        "Hm": Hm, "S": S, "S_dot": Sd, "mu": mu, "mu_law": mu_law, "ups": ups, "f": f, "g": g, "G": G,
        "G_lower": Gl, "kbar": kbar, "lr": lr, "kappa": kap, "pi2": pi2, "Pi": Pis, "Psi": Ps, "phi": ph,
        "psi": psi, "F": F, "F_mag": F_mag, "alpha_dot": alpha_dot, "zdot": zdot, "zdot_mag": zdot_mag,
        "zdot_law": zdot_law, "theta_hat": TH,
        "theta_dot": thdot, "p": p, "P": P, "p_i": pf, "sigma": sig, "Xi": Xi, "c": c, "a": a, "r": r,
        "delta": delta, "nu": nu, "g_lower": gl, "T": float(par.T), "eps": float(par.eps), "h": int(ctrl.h),
        "breaks": brk, "fd_rel": fd_rel,
        "yd_breaks": np.array(sorted(float(b) for b in getattr(ctrl.reference, "breaks", ()) if 0 < b < t[-1])),
    }
    return refit(terms, fit)


_FIT_WORDS = {
    "lsq": "least-squares fit of F_i on the run's samples with the law's basis Pi_i(Z_i); "
           "Theta_i = ||Upsilon_i||^2, Delta_i = largest residual",
    "zero": "Upsilon_i = 0: Theta_i = 0, Delta_i = max |F_i| on the run",
    "minimax": "the weights with the smallest largest error on the run's samples "
               "(linear programme); Theta_i = ||Upsilon_i||^2, Delta_i = that error",
    "minnorm": "the weights with the smallest Theta_i = ||Upsilon_i||^2 whose largest error on the run's samples "
               "is at most the least-squares fit's (quadratic programme); Delta_i = their largest residual",
}


def _with_weights(terms: dict, Upsilon, Delta, constants: dict) -> dict:
    """``terms`` with the FLS weights ``Upsilon`` (list of (m_i,)) and error bounds ``Delta`` (n,): a new dict.

    Recomputes what depends on them: Theta_i, Delta_i(Z) (this run's residual F_i - Upsilon_i^T Pi_i),
    Theta_tilde_i, rho_j, V_i, dV_i/dt and the choices; ``constants`` says where they came from.
    """
    T_ = dict(terms)
    n, P, r, z = T_["n"], T_["P"], T_["r"], T_["z"]
    W = [np.asarray(w, dtype=float) for w in Upsilon]
    Theta = np.array([float(w @ w) for w in W])
    Delta = np.asarray(Delta, dtype=float)
    tt = Theta[:, None] - T_["theta_hat"]
    Vterm = np.abs(z) ** P[:, None] / P[:, None] + tt**2 / (2 * r[:, None])
    dVterm = (np.vstack([spow(z[i], P[i] - 1) for i in range(n)]) * T_["zdot"]
              - tt * T_["theta_dot"] / r[:, None])
    T_.update({
        "fit": constants["fit"], "Theta": Theta, "Delta": Delta,
        "Delta_Z": np.vstack([T_["F"][i] - T_["Pi"][i] @ W[i] for i in range(n)]),
        "Upsilon": W, "theta_tilde": tt, "rho_j": T_["delta"] + Delta**P / P,
        "V": np.cumsum(Vterm, axis=0), "Vdot": np.cumsum(dVterm, axis=0), "constants": dict(constants),
    })
    where = ("on this run's samples" if constants["in_sample"]
             else f"on run {constants['run']!r}, applied here unchanged (out of sample)")
    T_["choices"] = [
        "dalpha_{i-1}/dt: the law's alpha_{i-1} differentiated along the closed-loop vector field by second-order "
        "differences on a ladder of steps (1e-3 s down to "
        f"{T_['fd_rel']:g} times the local time scale), the best-agreeing rung per signal; one-sided at t = 0, "
        "at T, at the interval ends and at the kinks of y_d",
        f"Upsilon_i: {_FIT_WORDS[constants['fit']]}; fitted {where}",
        f"delta_i = {T_['delta'].tolist()}, nu_i = {T_['nu'].tolist()} (the run's; not printed)",
    ]
    return T_


def refit(terms: dict, fit: str) -> dict:
    """``terms`` of :func:`step_terms` with the FLS weights chosen by ``fit`` on its own samples (a new dict).

    Recomputes what depends on Upsilon_i: Theta_i, Delta_i, Delta_i(Z), Theta_tilde_i, rho_j,
    V_i and dV_i/dt, and the list of choices. ``constants`` records that they are in sample.
    """
    # erratum: theta-tilde
    if fit not in FIT_METHODS:
        raise ValueError(f"`fit` must be one of {FIT_METHODS}; got fit={fit!r}.")
    fits = [fls_fit(terms["Pi"][i], terms["F"][i], fit) for i in range(terms["n"])]
    return _with_weights(terms, [ft["Upsilon"] for ft in fits], [ft["Delta"] for ft in fits],
                         {"run": terms["run"], "fit": fit, "in_sample": True, "t_end": float(terms["t"][-1]),
                          "N": int(terms["N"])})


def fitted_constants(terms: dict) -> dict:
    """The FLS constants of ``terms`` (Upsilon_i, Theta_i, Delta_i and where they were fitted), to carry
    to another run with :func:`transfer`."""
    c = dict(terms["constants"])
    c.update({"Upsilon": [np.array(w) for w in terms["Upsilon"]], "Theta": np.array(terms["Theta"]),
              "Delta": np.array(terms["Delta"]), "n": int(terms["n"]), "P": np.array(terms["P"]),
              "p_i": np.array(terms["p_i"]), "m": [int(np.size(w)) for w in terms["Upsilon"]]})
    return c


def transfer(terms: dict, constants: dict) -> dict:
    """``terms`` of one run with the FLS constants fitted on another (:func:`fitted_constants`): out of sample.

    Upsilon_i and Delta_i are taken as they are (Lemma 2 asserts ONE Upsilon_i and ONE Delta_i for the
    function F_i on a compact set, so a fit that is Lemma 2's must serve every run of the same closed loop
    whose Z_i stays in that set); Delta_i(Z) is this run's residual F_i - Upsilon_i^T Pi_i, which may now exceed
    Delta_i. They carry over only between runs with the same n and powers p_i (the same F_i formulas, (28),
    (34), (39)) and basis sizes: anything else is a ValueError naming what differs.
    """
    for key in ("Upsilon", "Delta", "run", "fit", "n", "p_i"):
        if key not in constants:
            raise ValueError(f"`constants` must come from fitted_constants(); it lacks {key!r}.")
    if int(constants["n"]) != int(terms["n"]):
        raise ValueError(f"`constants` of run {constants['run']!r} are for n = {constants['n']} steps; run "
                         f"{terms['run']!r} has n = {terms['n']}: no Upsilon_i for its steps, and F_i of another "
                         "plant is another function.")
    if not np.array_equal(np.asarray(constants["p_i"]), np.asarray(terms["p_i"])):
        raise ValueError(f"`constants` of run {constants['run']!r} are for powers p_i = {np.asarray(constants['p_i']).tolist()}; "
                         f"run {terms['run']!r} has p_i = {np.asarray(terms['p_i']).tolist()}: P_i and F_i differ.")
    for i, w in enumerate(constants["Upsilon"]):
        if np.size(w) != terms["Pi"][i].shape[1]:
            raise ValueError(f"`constants`: Upsilon_{i + 1} has {np.size(w)} weights; run {terms['run']!r}'s basis "
                             f"has {terms['Pi'][i].shape[1]}.")
    same = (constants["run"] == terms["run"] and constants.get("N") == terms["N"]
            and constants.get("t_end") == float(terms["t"][-1]))
    return _with_weights(terms, constants["Upsilon"], constants["Delta"],
                         {"run": constants["run"], "fit": constants["fit"], "in_sample": bool(same),
                          "t_end": constants.get("t_end"), "N": constants.get("N")})


# --------------------------------------------------------------------------- inequality rows
class ThetaPoly:
    """A sum of keyed terms ``coef * Theta_j^k`` (k = 0, 1, 2), each coefficient an array over samples.

    Every side of (28)-(44) is such a sum in the constants Theta_j (through Theta_tilde_j =
    Theta_j - Theta_hat_j and the rho of (43)). With Theta_j ~ 1e15 (a least-squares fit on an
    ill-conditioned basis) evaluating each side first would lose every digit of the margin to
    rounding. So each term carries a key (its monomial Theta_j^k, or a name for a constant):
    adding two sums adds the coefficients of equal keys, and a key whose coefficients cancel
    exactly (a term that appears on both sides, computed the same way) leaves the sum. :meth:`size` is the magnitude of the terms left (each with the
    magnitude ``mag`` of what was summed to make its coefficient): the scale of the rounding of
    :meth:`value`.
    """

    __array_ufunc__ = None  # ndarray (op) ThetaPoly defers to the ThetaPoly's reflected operator
    _ids = iter(range(1 << 62))

    def __init__(self, terms: dict, n: int, N: int):
        self.terms, self.n, self.N = terms, n, N  # key -> (j, k, coef (N,), mag (N,))

    @classmethod
    def term(cls, coef, n, N, *, j: int = 0, k: int = 0, key=None, mag=None):
        """One term ``coef * Theta_j^k``. Terms in Theta (k >= 1) share the key of their monomial, so
        that all coefficients of Theta_j^k are summed together (and cancel where they are exact
        opposites); a constant (k = 0) keeps ``key`` (a fresh one when None)."""
        coef = np.broadcast_to(np.asarray(coef, dtype=float), (N,)).astype(float)
        mag = np.abs(coef) if mag is None else np.broadcast_to(np.asarray(mag, dtype=float), (N,)).astype(float)
        if k:
            key = ("Theta", int(j), int(k))
        elif key is None:
            key = ("leaf", next(cls._ids))
        return cls({key: (int(j), int(k), coef, mag)}, n, N)

    def _wrap(self, o):
        return o if isinstance(o, ThetaPoly) else ThetaPoly.term(o, self.n, self.N)

    def __add__(self, o):
        o = self._wrap(o)
        out = dict(self.terms)
        for key, (j, k, c, m) in o.terms.items():
            if key in out:
                j0, k0, c0, m0 = out[key]
                if (j0, k0) != (j, k):
                    raise ValueError(f"ThetaPoly key {key!r} used for two different powers.")
                cs = c0 + c
                if not np.any(cs):
                    del out[key]
                    continue
                out[key] = (j, k, cs, np.where(cs == 0.0, 0.0, m0 + m))
            else:
                out[key] = (j, k, c, m)
        return ThetaPoly(out, self.n, self.N)

    __radd__ = __add__

    def __neg__(self):
        return ThetaPoly({key: (j, k, -c, m) for key, (j, k, c, m) in self.terms.items()}, self.n, self.N)

    def __sub__(self, o):
        return self + (-self._wrap(o))

    def __rsub__(self, o):
        return self._wrap(o) - self

    def __mul__(self, s):
        if isinstance(s, ThetaPoly):
            raise TypeError("a product of two ThetaPoly is not needed by (28)-(44)")
        s = np.asarray(s, dtype=float)
        return ThetaPoly({key: (j, k, c * s, m * np.abs(s)) for key, (j, k, c, m) in self.terms.items()},
                         self.n, self.N)

    __rmul__ = __mul__

    def value(self, Theta):
        Th = np.asarray(Theta, dtype=float)
        out = np.zeros(self.N)
        for j, k, c, _ in sorted(self.terms.values(), key=lambda v: v[1]):  # constants, then Theta, Theta^2
            out = out + c * Th[j] ** k
        return out

    def size(self, Theta):
        """Magnitude of the terms left, sum |mag| |Theta_j|^k: the scale of the rounding of :meth:`value`."""
        Th = np.abs(np.asarray(Theta, dtype=float))
        out = np.zeros(self.N)
        for j, k, _, m in self.terms.values():
            out = out + m * Th[j] ** k
        return out


def inequality_row(eq: str, step, what: str, lhs, rhs, t, *, form: str = "corrected", kind: str = "<=",
                   mask=None, rtol: float = None, atol=0.0, Theta=None) -> dict:
    """One row of the inequality table: at how many samples ``lhs <= rhs`` (or ``==``) holds.

    ``lhs`` and ``rhs`` are arrays over the samples ``t``, or :class:`ThetaPoly` (then ``Theta``
    is required): the margin RHS - LHS is formed coefficient by coefficient before Theta is
    substituted. A sample holds when margin >= -(rtol * size + atol) (``kind="=="``: |margin| <=
    rtol * size + atol), where size is the magnitude of the terms that do not cancel exactly
    (:meth:`ThetaPoly.size`; |LHS| + |RHS| for plain arrays) and rtol defaults to :data:`HOLD_RTOL`;
    ``atol`` (a number or an array) allows for errors that are not rounding, e.g. of a finite
    difference. The relative margin is margin / size.
    Non-finite samples count as ``not_evaluable``; ``within_rounding`` counts the samples where
    |margin| <= the allowance (held, but not resolved); ``mask`` restricts the samples (e.g. t >= T).
    """
    if kind not in ("<=", "=="):
        raise ValueError(f"`kind` must be '<=' or '=='; got kind={kind!r}.")
    rtol = HOLD_RTOL if rtol is None else float(rtol)
    t = np.asarray(t, dtype=float)
    if isinstance(lhs, ThetaPoly) or isinstance(rhs, ThetaPoly):
        if Theta is None:
            raise ValueError("`Theta` is required when a side is a ThetaPoly.")
        n = (lhs if isinstance(lhs, ThetaPoly) else rhs).n
        L = lhs if isinstance(lhs, ThetaPoly) else ThetaPoly.term(lhs, n, t.size)
        R = rhs if isinstance(rhs, ThetaPoly) else ThetaPoly.term(rhs, n, t.size)
        M = R - L
        m = M.value(Theta)
        size = kept = M.size(Theta)
        lv, rv = L.value(Theta), R.value(Theta)
    else:
        lv, rv = (np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in (lhs, rhs))
        m = rv - lv
        size = kept = np.abs(lv) + np.abs(rv)
    tol = rtol * size + np.broadcast_to(np.asarray(atol, dtype=float), t.shape)
    sel = np.ones(t.shape, bool) if mask is None else np.asarray(mask, bool)
    if sel.shape != t.shape:
        raise ValueError(f"`mask` must have the shape of `t` {t.shape}; got {sel.shape}.")
    ok = sel & np.isfinite(lv) & np.isfinite(rv) & np.isfinite(m)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(kept > 0, m / np.where(kept > 0, kept, 1.0), 0.0)
    if kind == "<=":
        good = m >= -tol
        score = rel
    else:
        good = np.abs(m) <= tol
        score = -np.abs(rel)
    n_ok = int(ok.sum())
    row = {"eq": eq, "step": step, "what": what, "form": form, "kind": kind, "samples": n_ok,
           "holds": int((good & ok).sum()), "not_evaluable": int((sel & ~ok).sum()),
           "within_rounding": int((ok & (np.abs(m) <= tol)).sum()) if kind == "<=" else 0,
           "worst_margin": None, "worst_rel_margin": None, "t_worst": None, "rtol": rtol,
           "t_fail_first": None}
    if n_ok:
        idx = np.nonzero(ok)[0]
        k = idx[int(np.argmin(score[idx]))]
        row.update(worst_margin=float(m[k]), worst_rel_margin=float(rel[k]), t_worst=float(t[k]))
        bad = np.nonzero(ok & ~good)[0]
        if bad.size:
            row["t_fail_first"] = float(t[bad[0]])
    row["verdict"] = ("not evaluated" if not n_ok else "holds at every sample" if row["holds"] == n_ok
                      else f"fails at {n_ok - row['holds']} of {n_ok} samples")
    return row


def _zabs(z, e):
    return np.abs(z) ** e


def lyapunov_polys(terms: dict) -> dict:
    """V_i, dV_i/dt and the Theta-dependent products of (28)-(44) as keyed :class:`ThetaPoly`."""
    n, N = terms["n"], terms["N"]
    th, thd, r = terms["theta_hat"], terms["theta_dot"], terms["r"]
    P, z = terms["P"], terms["z"]

    def T(coef, key, j=0, k=0, mag=None):
        return ThetaPoly.term(coef, n, N, j=j, k=k, key=key, mag=mag)

    tt = [T(1.0, ("tt1", j), j, 1) + T(-th[j], ("tt0", j)) for j in range(n)]  # Theta_tilde_j
    tt_th = [T(th[j], ("ttth1", j), j, 1) + T(-th[j] ** 2, ("ttth0", j)) for j in range(n)]
    tt_thd = [T(thd[j], ("ttthd1", j), j, 1) + T(-th[j] * thd[j], ("ttthd0", j)) for j in range(n)]
    tt2 = [T(1.0, ("tt22", j), j, 2) + T(-2 * th[j], ("tt21", j), j, 1) + T(th[j] ** 2, ("tt20", j))
           for j in range(n)]  # Theta_tilde_j^2
    th2 = [T(1.0, ("th2", j), j, 2) for j in range(n)]  # Theta_j^2
    dV, V = [], []
    accd = accv = ThetaPoly({}, n, N)
    for j in range(n):
        A = spow(z[j], P[j] - 1)
        accd = accd + T(A * terms["zdot"][j], ("Azdot", j), mag=np.abs(A) * terms["zdot_mag"][j]) \
            - tt_thd[j] * (1.0 / r[j])
        accv = accv + T(np.abs(z[j]) ** P[j] / P[j], ("zP/P", j)) + tt2[j] * (1.0 / (2 * r[j]))
        dV.append(accd)
        V.append(accv)
    return {"tt": tt, "tt_th": tt_th, "tt_thd": tt_thd, "tt2": tt2, "th2": th2, "dV": dV, "V": V, "term": T}


def inequality_table(source=None, result=None, *, terms: dict | None = None, fit: str = "lsq") -> list:
    """Every computable inequality of (13), (14), (23), (28)-(47) along a run, one row each.

    Pass ``terms`` from :func:`step_terms` (or a Run / controller + result to compute them).
    Rows, in the order of the proof: per step (23) (dz_i/dt reproduced), (28) (an identity),
    the Young-type bound (29)/(35)/(40), the gain bound (30), Lemma 3 (13) at (chi_{i+1}, alpha_i),
    (31)/(36) (corrected and as printed), (34)/(39) and the closed step (32)/(37); then (41),
    (42) (corrected and printed, and the step (41) => (42)), (43) (corrected and printed), (44),
    (45) (corrected e^{-ct}, printed e^{-t}), (46), (47), Remark 8's |e_1| <= |z_1| and Lemma 4 as
    used in (42). See :func:`inequality_row`.
    """
    # erratum: eq28, eq28-p1, eq31, eq34-theta-dot, eq37, eq43, theta-tilde, eq42
    c = _ProofTerms(terms if terms is not None else step_terms(source, result, fit=fit))
    rows = []
    for i in range(c.n):
        rows += _step_rows(c, i)
    rows += _closing_rows(c)
    rows += _bound_rows(c)
    return classify_rows(rows, c.T_)


class _ProofTerms:
    """The arrays of :func:`step_terms` that the rows of :func:`inequality_table` compare, and the keyed terms of
    the Lyapunov polynomials (:func:`lyapunov_polys`) its sides are built from: equal keys with equal
    coefficients cancel exactly."""

    def __init__(self, T_):
        self.T_ = T_
        self.n, self.N, self.t, self.p, self.P, self.pf = T_["n"], T_["N"], T_["t"], T_["p"], T_["P"], T_["p_i"]
        self.z, self.G, self.chi, self.alpha, self.kbar = T_["z"], T_["G"], T_["chi"], T_["alpha"], T_["kbar"]
        self.r, self.a, self.Th = T_["r"], T_["a"], T_["Theta"]
        self.sig, self.ph, self.Delta, self.delta = T_["sigma"], T_["phi"], T_["Delta"], T_["delta"]
        self.rho_j = T_["rho_j"]
        L_ = lyapunov_polys(T_)
        self.tt, self.tt_th, self.tt_thd, self.tt2, self.th2, self.dV, self.K = (
            L_[k] for k in ("tt", "tt_th", "tt_thd", "tt2", "th2", "dV", "term"))
        n, z, P, p = self.n, self.z, self.P, self.p
        self.A = np.vstack([spow(z[i], P[i] - 1) for i in range(n)])  # z_i^{P_i - 1}
        self.zq = _zabs(z, p + 1)  # z_i^{p+1}
        self.zP = np.vstack([_zabs(z[i], P[i]) for i in range(n)])
        self.zero = ThetaPoly({}, n, self.N)
        self.nextv = np.vstack([self.chi[1:], T_["u"][None, :]]) if n > 1 else T_["u"][None, :]
        self.alph = np.vstack([self.alpha[:-1], T_["u"][None, :]])  # alpha_i, alpha_n = u
        # the finite-difference error of dalpha_{j-1}/dt enters dV_i/dt where the other side has no F_j
        fd_err = np.zeros((n, self.N))
        for j in range(1, n):
            ad = np.abs(T_["alpha_dot"][j - 1])
            fd_err[j] = np.abs(self.A[j]) * (FD_RTOL * ad + 1e-9 * float(np.max(ad)))
        self.fd_atol = np.cumsum(fd_err, axis=0)

    def row(self, *args, **kw):
        return inequality_row(*args, Theta=self.Th, **kw)

    def AF(self, i):  # z_i^{P_i-1} F_i, with the magnitude of the terms summed into F_i
        return self.K(self.A[i] * self.T_["F"][i], ("AF", i), mag=np.abs(self.A[i]) * self.T_["F_mag"][i])

    def Ga(self, i):  # G_i z_i^{P_i-1} alpha_i^{p_i}
        return self.K(self.G[i] * self.A[i] * spow(self.alph[i], self.pf[i]), ("Ga", i))

    def Gx(self, i):  # G_i z_i^{P_i-1} chi_{i+1}^{p_i}
        return self.K(self.G[i] * self.A[i] * spow(self.nextv[i], self.pf[i]), ("Gx", i))

    def Gpsi(self, i):  # G_i psi_i z_i^{p+1}
        return self.K(self.G[i] * self.T_["psi"][i] * self.zq[i], ("Gpsi", i))

    def Pz(self, i):  # (P_i - 1)/P_i z_i^{P_i}
        return self.K((self.P[i] - 1) / self.P[i] * self.zP[i], ("Pz", i))

    def rho(self, j):
        return self.K(self.rho_j[j], ("rho", j))

    def skz(self, j):  # sigma_j kbar_j/P_j z_j^{p+1}
        return self.K(self.sig[j] * self.kbar[j] / self.P[j] * self.zq[j], ("skz", j))

    def kz(self, j, kb=None):  # kbar_j/P_j z_j^{P_j}
        return self.K((self.kbar[j] if kb is None else kb) / self.P[j] * self.zP[j], ("kz", j))

    def cross(self, i):  # (p_i + 1)/(p + 1) G_i z_{i+1}^{p+1}
        return self.K((self.pf[i] + 1) / (self.p + 1) * self.G[i] * self.zq[i + 1], ("cross", i))

    def closed(self, i):  # -sum_{j<=i} (sigma kbar/P z^{p+1} - kbar/r Theta_tilde Theta_hat - rho_j)
        acc = self.zero
        for j in range(i + 1):
            acc = acc - self.skz(j) + self.tt_th[j] * (self.kbar[j] / self.r[j]) + self.rho(j)
        return acc


_STEP_NAME_EQ = {"young": {"1": "(29)", "i": "(35)", "n": "(40)"}, "lemma3": {"1": "(31)", "i": "(36)"}}


def _step_rows(c: _ProofTerms, i: int) -> list:
    """The rows of step i + 1 of the proof: (23), (28) for step 1, the Young bound, (30), Lemma 3 and (31)/(36)
    (corrected and printed) before the last step, (34)/(39) after step 1, and the closed step (32)/(37)."""
    # erratum: eq28, eq28-p1, eq31, eq34-theta-dot, eq37, theta-tilde
    T_, t, z, G, P, pf, p, A = c.T_, c.t, c.z, c.G, c.P, c.pf, c.p, c.A
    n, st = c.n, i + 1
    sn = "1" if i == 0 else ("n" if i == n - 1 else "i")
    rows = [inequality_row("(23)", st, r"$\dot z_i$ of (23) equals the law's $z_i$ "
                           "differentiated along the run", T_["zdot"][i], T_["zdot_law"][i], t,
                           kind="==", rtol=FD_RTOL, atol=1e-9 * float(np.max(np.abs(T_["zdot"][i]))))]
    if i == 0:  # (28): dV_1/dt = z^{P-1} F_1 + G(chi^p - alpha^p) z^{P-1} - tt dThat/r - (P-1)/P z^P - G psi z^{p+1} + G z^{P-1} alpha^p
        # erratum: eq28-p1, eq28, theta-tilde
        rhs28 = c.AF(0) + c.Gx(0) - c.Ga(0) - c.tt_thd[0] * (1.0 / c.r[0]) - c.Pz(0) + c.Ga(0)
        if n > 1:
            rhs28 = rhs28 - c.Gpsi(0)
        rows.append(c.row("(28)", 1, r"$\dot V_1$ equals its expansion (last term $z_1^{p+1}$)", c.dV[0], rhs28, t,
                          kind="=="))
    rhs = (c.tt[i] * (_zabs(z[i], P[i] - 1) * T_["pi2"][i] / (4 * c.a[i])) + c.Delta[i] ** P[i] / P[i] + c.Pz(i)
           + c.ph[i] * c.zq[i] + c.delta[i])
    rows.append(c.row(_STEP_NAME_EQ["young"][sn], st, r"$z_i^{P_i-1}\mathscr F_i$ by the FLS and Young's inequality",
                      c.AF(i), rhs, t))
    rows.append(inequality_row("(30)", st, r"$G_i z_i^{P_i-1}\alpha_i^{p_i}$ by the gain (25) (uses $g_i \ge \underline g$)", G[i] * A[i] * spow(c.alph[i], pf[i]),
                               -(c.sig[i] * c.kbar[i] / P[i] + c.ph[i]) * c.zq[i], t))
    if i < n - 1:
        rows += _lemma3_rows(c, i, sn)
    if i >= 1:  # (34) for a middle step, (39) for step n
        # erratum: eq34-theta-dot, theta-tilde
        rhs = c.closed(i - 1) - c.tt_thd[i] * (1.0 / c.r[i]) + c.AF(i) - c.Pz(i) + c.Ga(i)
        if i < n - 1:
            rhs = rhs + c.Gx(i) - c.Ga(i) - c.Gpsi(i)
        closed_steps = "Step 1" if st == 2 else f"Steps 1 to {st - 1}"
        rows.append(c.row("(34)" if i < n - 1 else "(39)", st, f"$\\dot V_{st}$ with {closed_steps} closed",
                          c.dV[i], rhs, t))
    if i < n - 1:  # (32) / (37)
        rows.append(c.row("(32)" if i == 0 else "(37)", st, f"$\\dot V_{st}$, Step {st} closed", c.dV[i],
                          c.closed(i) + c.cross(i), t, atol=c.fd_atol[i]))
    return rows


def _lemma3_rows(c: _ProofTerms, i: int, sn: str) -> list:
    """Lemma 3 (13) at (chi_{i+1}, alpha_i) and (31)/(36), corrected and as printed, for a step before the last."""
    # erratum: eq31
    T_, t, z, G, pf, p, A, alph = c.T_, c.t, c.z, c.G, c.pf, c.p, c.A, c.alph
    st, zn = i + 1, z[i + 1]
    dpow = spow(c.nextv[i], pf[i]) - spow(alph[i], pf[i])
    rhs = (pf[i] + 1) / (p + 1) * G[i] * c.zq[i + 1] + G[i] * T_["psi"][i] * c.zq[i]
    return [inequality_row("(13)", st, r"Lemma 3 at $(\chi_{i+1}, \alpha_i)$", np.abs(dpow),
                           T_["Xi"][i] * np.abs(zn) * (np.abs(zn) ** (pf[i] - 1) + np.abs(alph[i]) ** (pf[i] - 1)), t),
            inequality_row(_STEP_NAME_EQ["lemma3"][sn], st, r"$G_i z_i^{P_i-1}(\chi_{i+1}^{p_i} - \alpha_i^{p_i})$",
                           G[i] * A[i] * dpow, rhs, t),
            inequality_row(_STEP_NAME_EQ["lemma3"][sn], st, r"as printed: $z_i^{p_i-1}$ in place of $z_i^{P_i-1}$ "
                           r"($\psi_i$ corrected)", G[i] * spow(z[i], pf[i] - 1) * dpow, rhs, t, form="printed")]


def _closing_rows(c: _ProofTerms) -> list:
    """The rows after the n steps: (41), (42) (Lemma 4 corrected and printed, and the step (41) => (42)), (43)
    (corrected and printed) and (44); ``c.rho_poly`` and ``c.rho_c`` are kept for :func:`_bound_rows`."""
    # erratum: eq42, eq43, theta-tilde
    n, t, r, kbar, tt_th, th2, tt2, K = c.n, c.t, c.r, c.kbar, c.tt_th, c.th2, c.tt2, c.K
    rc = c.rho_c = rho_along(c.T_)
    dVn, fa = c.dV[-1], c.fd_atol[-1]
    r41 = c.closed(n - 1)
    base42 = c.zero
    for j in range(n):
        base42 = base42 - c.kz(j) + tt_th[j] * (kbar[j] / r[j]) + c.rho(j)
    C4 = K(rc["lemma4_corrected"], "lemma4")
    C4p = K(rc["lemma4_printed"], "lemma4 printed")
    r42, r42p = base42 + C4, base42 + C4p
    rows = [c.row("(41)", "n", r"$\dot V_n$ after the $n$ steps", dVn, r41, t, atol=fa),
            c.row("(42)", "n", r"$\dot V_n$, Lemma 4 with the constant $\bar\kappa_j\nu_j/P_j$", dVn, r42, t, atol=fa),
            c.row("(42)", "n", r"the step RHS(41) $\le$ RHS(42)", r41, r42, t),
            c.row("(42)", "n", r"as printed (constant $\nu_j/\sigma_j$): $\dot V_n$", dVn, r42p, t, form="printed",
                  atol=fa),
            c.row("(42)", "n", r"as printed: the step RHS(41) $\le$ RHS(42)", r41, r42p, t, form="printed")]
    # (43): rho(t) = sum(rho_j + C_j) + sum kbar_j Theta_j^2/(2 r_j)
    rho_poly = C4
    for j in range(n):
        rho_poly = rho_poly + c.rho(j) + th2[j] * (kbar[j] / (2 * r[j]))
    c.rho_poly = rho_poly
    r43, r43p = rho_poly, C4p
    for j in range(n):
        r43 = r43 - c.kz(j) - tt2[j] * (kbar[j] / (2 * r[j]))
        r43p = r43p + c.rho(j) + th2[j] * (kbar[j] / (2 * r[j])) - c.kz(j) - th2[j] * (kbar[j] / (2 * r[j]))
    rows += [c.row("(43)", "n", r"$\dot V_n$ with $\tilde\Theta_j\hat\Theta_j \le -\tilde\Theta_j^2/2 + \Theta_j^2/2$", dVn, r43, t,
                   atol=fa),
             c.row("(43)", "n", r"the step RHS(42) $\le$ RHS(43)", r42, r43, t),
             c.row("(43)", "n", r"as printed ($\Theta_j^2$ for $\tilde\Theta_j^2$, printed $\varrho$): $\dot V_n$", dVn, r43p, t,
                   form="printed", atol=fa)]
    # (44): -(c + kappa_dot/kappa) V_n + rho(t); (c + lr) in the same floating-point form as kbar_j, so
    # that where c_j = c the terms equal those of (43) bit for bit
    cmin = float(np.min(c.T_["c"]))
    cl = cmin + c.T_["lr"]
    r44 = rho_poly
    for j in range(n):
        r44 = r44 - c.kz(j, cl) - tt2[j] * (cl / (2 * r[j]))
    rows += [c.row("(44)", "n", r"$\dot V_n \le -(c + \dot\kappa/\kappa) V_n + \varrho(t)$", dVn, r44, t, atol=fa),
             c.row("(44)", "n", r"the step RHS(43) $\le$ RHS(44)", r43, r44, t)]
    return rows


def _bound_rows(c: _ProofTerms) -> list:
    """The bounds on V_n and z_1 that close the proof: (45) (corrected e^{-ct}, printed e^{-t}), (46), (47),
    Remark 8's |e_1| <= |z_1| and Lemma 4 (14) as used in (42). Needs :func:`_closing_rows` first (its rho)."""
    # erratum: eq9
    T_, t, z, pf = c.T_, c.t, c.z, c.pf
    ch = lyapunov_chain(T_, rho=c.rho_c)
    Vn = T_["V"][-1]
    after = t >= T_["T"] - 1e-12
    rows = [inequality_row("(45)", "n", r"$V_n \le$ Lemma 1's bound, $e^{-ct}$, $\varrho := \sup_t\varrho(t)$", Vn,
                           ch["bound45"], t),
            inequality_row("(45)", "n", r"as printed ($e^{-t}$), $\varrho := \sup_t\varrho(t)$", Vn, ch["bound45_printed"], t,
                           form="printed"),
            inequality_row("(46)", "n", r"$V_n \le \varepsilon V_n(0) + \bar\varrho/c$ for $t \ge T$", Vn,
                           np.full(t.shape, ch["bound46"]), t, mask=after),
            inequality_row("(47)", 1, r"$\lvert z_1\rvert \le [P_1(\varepsilon V_n(0) + \bar\varrho/c)]^{1/P_1}$ for $t \ge T$",
                           np.abs(z[0]), np.full(t.shape, ch["bound47"]), t, mask=after),
            inequality_row("Remark 8", 1, r"$\lvert e_1\rvert \le \lvert z_1\rvert$", np.abs(T_["e1"]), np.abs(z[0]), t)]
    for i in range(c.n):
        if pf[i] > 1:
            rows.append(inequality_row("(14)", i + 1, r"Lemma 4 as used in (42): $z_i^{P_i} \le \nu_i + \sigma_i z_i^{p+1}$",
                                       c.zP[i], T_["nu"][i] + c.sig[i] * c.zq[i], t))
    return rows


#: the classes of :func:`classify_rows`, from "cannot fail at all" to "can fail"
CAN_FAIL = ("identity", "holds by construction", "tests something")


def _worst(*classes):
    return max(classes, key=CAN_FAIL.index)


def _step_no(step, n):
    return n if step == "n" else int(step)


def classify_rows(rows, terms: dict) -> list:
    """Add ``can_fail`` (one of :data:`CAN_FAIL`) and ``can_fail_reason`` to each row of :func:`inequality_table`.

    Decided per row from what its two sides are made of and where its constants come from
    (``terms["constants"]``: fitted on these samples, or carried from another run by :func:`transfer`):

    * "identity": (23), (28), equal in exact arithmetic; the check measures the code and the finite
      differences of dalpha/dt, to the row's relative tolerance;
    * "holds by construction": a lemma true for all arguments ((13), (14), (31)/(36) and the steps
      (41) => (42) => (43) => (44), Remark 8); the FLS bound (29)/(35)/(40) when Delta_i is the largest residual
      on the same samples; (30) when g_i is constant and >= g_lower on the run; a sum of such rows ((32), (34),
      (37), (39), (41)-(44)); (45)-(47) when bar rho/c alone exceeds V_n at every sample (the bounds never fall
      below it, so the decay from V_n(0) is never tested), or when (44) holds by construction and V_n is
      continuous (Lemma 1);
    * "tests something": the same rows when Delta_i was fitted on another run (the residual here may exceed
      it), (30) where g_i varies (it tests g_i >= g_lower), (45)-(47) where y_d has kinks (V_n jumps, (44) is
      not integrable across them) and bar rho/c does not cover V_n, and the printed forms the lemmas do not imply.
    """
    n = int(terms["n"])
    cons = terms.get("constants", {"in_sample": True, "run": terms.get("run"), "fit": terms.get("fit")})
    ins = bool(cons["in_sample"])
    Delta, Theta = np.asarray(terms["Delta"]), np.asarray(terms["Theta"])
    g, gl = np.asarray(terms["g"]), float(terms["g_lower"])
    cmin = float(np.min(terms["c"]))
    kinks = np.asarray(terms.get("yd_breaks", ()))
    by_step = {}  # step number -> worst class of the rows that sum into dV_i
    for rw in rows:  # classify afresh (rows classified with other constants are re-decided)
        rw.pop("can_fail", None)
        rw.pop("can_fail_reason", None)
    for rw in rows:
        eq, st, form = rw["eq"], rw["step"], rw["form"]
        k = _step_no(st, n) if eq not in ("(47)", "Remark 8") else 1
        cls = reason = None
        if eq in ("(23)", "(28)"):
            cls = "identity"
            reason = (f"an identity in exact arithmetic ({'(22) differentiated' if eq == '(23)' else 'the expansion of dV_1/dt'}); "
                      f"the check measures the code and the finite-difference dalpha/dt, to a relative {rw['rtol']:.0e}")
        elif eq in ("(29)", "(35)", "(40)"):
            i = k - 1
            if ins:
                cls = "holds by construction"
                reason = (f"Young's inequality plus |Delta_{k}(Z)| <= Delta_{k}, and Delta_{k} = {Delta[i]:.3g} is the largest "
                          f"residual of the {cons['fit']} fit on these same samples (Theta_{k} = {Theta[i]:.3g})")
            else:
                cls = "tests something"
                reason = (f"Upsilon_{k}, Delta_{k} = {Delta[i]:.3g} and Theta_{k} = {Theta[i]:.3g} fitted on {cons['run']!r}: fails "
                          f"where this run's residual |F_{k} - Upsilon_{k}^T Pi_{k}| exceeds what Delta_{k} and Young's slack cover")
        elif eq == "(30)":
            gi = g[k - 1]
            if np.ptp(gi) == 0 and gi[0] >= gl:
                cls = "holds by construction"
                reason = f"(25) makes it exact for g_{k} = g_lower; here g_{k} = {gi[0]:.3g} is constant and >= g_lower = {gl:.3g}"
            else:
                cls = "tests something"
                reason = (f"holds where g_{k}(x) >= g_lower = {gl:.3g} (Assumption 2 with the design's g_lower); g_{k} varies "
                          f"along the run, min g_{k}/g_lower = {float(np.min(gi)) / gl:.3g}")
        elif eq == "(13)":
            cls, reason = "holds by construction", "Lemma 3 (13), true for all real arguments"
        elif eq == "(14)":
            cls, reason = "holds by construction", "Lemma 4 (14) with phi = z^{P_i}, true for all z"
        elif eq == "Remark 8":
            cls, reason = "holds by construction", "z_1 = e_1/H_1 with 0 < H_1 <= 1 by (17)-(19), at every state"
        elif eq in ("(31)", "(36)"):
            if form == "corrected":
                cls, reason = "holds by construction", "Lemma 3 and Young's inequality (12) with gamma = 1, for all arguments"
            else:
                cls, reason = "tests something", "the printed factor z_i^{p_i-1} is not what Lemma 3 bounds: no lemma implies it"
        rw["_k"] = k
        if cls is not None:
            rw["can_fail"], rw["can_fail_reason"] = cls, reason
            if eq in ("(29)", "(35)", "(40)", "(30)", "(31)", "(36)", "(23)") and form == "corrected":
                by_step[k] = _worst(by_step.get(k, "holds by construction"), cls if cls != "identity" else
                                    "holds by construction")
    upto = {}
    acc = "holds by construction"
    for k in range(1, n + 1):
        acc = _worst(acc, by_step.get(k, "holds by construction"))
        upto[k] = acc
    chain44 = upto[n]
    for rw in rows:
        if "can_fail" in rw:
            rw.pop("_k")
            continue
        eq, form, k = rw["eq"], rw["form"], rw.pop("_k")
        is_step = "step RHS" in rw["what"]
        src = (f"its Delta_j, Theta_j fitted on these samples" if ins
               else f"Delta_j, Theta_j fitted on {cons['run']!r}")
        if eq in ("(32)", "(34)", "(37)", "(39)", "(41)") or (eq in ("(42)", "(43)", "(44)") and not is_step):
            base = upto[k if eq not in ("(41)", "(42)", "(43)", "(44)") else n]
            if form == "printed" and eq == "(42)" and np.any(terms["p_i"] > 1):
                cls, reason = "tests something", "the printed constant nu_j/sigma_j is smaller than Lemma 4's kbar_j nu_j/P_j"
            elif form == "printed" and eq == "(43)":
                cls, reason = "tests something", "Theta_j^2 for Theta_tilde_j^2 drops a term no lemma bounds"
            else:
                cls = base
                reason = (f"the sum of (28) and the bounds (29)-(31) of steps 1..{k if eq in ('(32)', '(34)', '(37)', '(39)') else n}"
                          f"{' with Lemma 4 and the steps to ' + eq if eq in ('(42)', '(43)', '(44)') else ''}: "
                          + ("it holds whenever they do, and they hold by construction here" if cls != "tests something"
                             else f"as they do, it tests {src}"))
        elif is_step:
            if eq == "(42)" and form == "printed":
                if np.any(terms["p_i"] > 1):
                    cls, reason = "tests something", ("kbar_j/P_j (z^{P_j} - sigma_j z^{p+1}) reaches kbar_j nu_j/P_j (Lemma 4 "
                                                      "is sharp), above the printed nu_j/sigma_j")
                else:
                    cls, reason = "holds by construction", "every p_j = 1: both sides are equal up to the constant nu_j/sigma_j >= 0"
            else:
                cls = "holds by construction"
                reason = {"(42)": "Lemma 4 (14) times kbar_j/P_j, for all z_j",
                          "(43)": "Theta_tilde Theta_hat <= -Theta_tilde^2/2 + Theta^2/2, for all numbers",
                          "(44)": f"kbar_j = c_j + kappa_dot/kappa >= c = {cmin:.3g} + kappa_dot/kappa and V_n's terms >= 0"}[eq]
        elif eq in ("(45)", "(46)", "(47)"):
            rc = rho_along(terms)
            V = np.asarray(terms["V"][-1])
            nums = (f"bar rho/c = {rc['rho_sup'] / cmin:.3g} against V_n(0) = {float(V[0]):.3g} and max V_n = "
                    f"{float(np.max(V)):.3g}")
            rs_c = rc["rho_sup"] / cmin
            if rs_c >= float(np.max(V)):
                # (45) >= bar rho/(c eps kappa) >= bar rho/c since eps kappa <= 1, and (46) >= bar rho/c: the constant
                # part alone covers V_n, so the decay from V_n(0) is never tested
                cls = "holds by construction"
                reason = (f"the bound never falls below bar rho/c (eps kappa <= 1), and with these Theta_j (up to "
                          f"{float(np.max(Theta)):.3g}) and Delta_j {nums}: the row reduces to V_n <= bar rho/c and "
                          "never tests the decay from V_n(0)")
            elif kinks.size:
                cls = "tests something"
                reason = (f"V_n jumps at the kinks of y_d (t = {', '.join(f'{b:.4g}' for b in kinks)}), across which (44) "
                          f"does not integrate, so Lemma 1 does not imply it; {nums}")
            else:
                cls = chain44
                reason = ("Lemma 1 applied to (44) (V_n is continuous here): it holds whenever (44) does, "
                          + ("which holds by construction; " if cls != "tests something" else f"which tests {src}; ") + nums)
            if eq == "(45)" and form == "printed":
                if cmin >= 1:
                    reason = f"e^(-t) >= e^(-ct) for c = {cmin:.3g} >= 1, so weaker than the corrected (45): " + reason
                else:
                    cls, reason = "tests something", f"e^(-t) < e^(-ct) for c = {cmin:.3g} < 1: not implied by Lemma 1"
            if eq == "(47)":
                reason = "|z_1|^{P_1}/P_1 <= V_n and (46); " + reason
        else:
            cls, reason = "tests something", "not classified: no reason is known why it must hold"
        rw["can_fail"], rw["can_fail_reason"] = cls, reason
    return rows


def can_fail_counts(rows) -> dict:
    """{class: number of rows} over :data:`CAN_FAIL`, and per form ("corrected", "printed")."""
    out = {c: sum(r["can_fail"] == c for r in rows) for c in CAN_FAIL}
    out["by_form"] = {f: {c: sum(r["can_fail"] == c and r["form"] == f for r in rows) for c in CAN_FAIL}
                      for f in ("corrected", "printed")}
    return out


def out_of_sample(source: dict, targets: dict, fits=("lsq", "minnorm")) -> dict:
    """Fit Upsilon_i, Theta_i, Delta_i on one run and check the inequalities on others (out of sample).

    Parameters
    ----------
    source : dict
        :func:`step_terms` of the run the FLS weights are fitted on.
    targets : dict
        {name: step_terms} of the runs they are checked on. A run to which the constants cannot carry
        (another n or other powers p_i: :func:`transfer`) is reported with the reason instead of rows.
    fits : tuple of :data:`FIT_METHODS`
        The fits compared (default least squares and the smallest Theta with the same Delta).

    Returns
    -------
    dict with ``source`` (name), ``fits`` {fit: {"Theta", "Delta", "in_sample": rows of the source}},
    ``runs`` {fit: {name: {"rows": rows, "N", "residual_over_Delta" (n,) = max_t |F_i - Upsilon_i^T Pi_i| /
    Delta_i on that run}}}, ``not_transferable`` {name: reason}, and ``failing``: (fit, run, eq, step, fails,
    samples) for every corrected row that "tests something" and fails at a sample.
    """
    for f in fits:
        if f not in FIT_METHODS:
            raise ValueError(f"`fits` must hold names of {FIT_METHODS}; got {f!r}.")
    if not isinstance(targets, dict) or not targets:
        raise ValueError(f"`targets` must be a non-empty dict of name -> step_terms; got {type(targets).__name__}.")
    out = {"source": source["run"], "fits": {}, "runs": {}, "not_transferable": {}, "failing": []}
    for f in fits:
        S = source if (source.get("fit") == f and source.get("constants", {}).get("in_sample", True)) else refit(source, f)
        C = fitted_constants(S)
        out["fits"][f] = {"Theta": C["Theta"], "Delta": C["Delta"], "in_sample": inequality_table(terms=S)}
        per = out["runs"][f] = {}
        for name, T in targets.items():
            try:
                TT = transfer(T, C)
            except ValueError as err:
                out["not_transferable"][name] = str(err)
                continue
            rows = inequality_table(terms=TT)
            ratio = np.max(np.abs(TT["Delta_Z"]), axis=1) / np.where(C["Delta"] > 0, C["Delta"], np.inf)
            per[name] = {"rows": rows, "N": int(TT["N"]), "residual_over_Delta": ratio}
            for r in rows:
                if r["form"] == "corrected" and r["can_fail"] == "tests something" and r["holds"] < r["samples"]:
                    out["failing"].append((f, name, r["eq"], r["step"], r["samples"] - r["holds"], r["samples"]))
    return out


def out_of_sample_markdown(oos: dict, fit: str, caption: str = "") -> str:
    """One fit of :func:`out_of_sample` as a Markdown table: a row per corrected inequality that tests
    something out of sample, a column per run, "k of N" (samples at which it holds) in each cell; the
    last row gives max |F_i - Upsilon_i^T Pi_i| / Delta_i per step on each run."""
    if fit not in oos["runs"]:
        raise ValueError(f"`fit` must be one of {sorted(oos['runs'])}; got fit={fit!r}.")
    per = oos["runs"][fit]
    names = list(per)
    if not names:
        return caption + "\n\n(no run to which the constants transfer)\n"
    first = per[names[0]]["rows"]
    keep = [k for k, r in enumerate(first) if r["form"] == "corrected" and r["can_fail"] == "tests something"]
    head = "| eq. (step) | " + " | ".join(f"`{n}`" for n in names) + " |\n|---|" + "---|" * len(names) + "\n"
    lines = []
    for k in keep:
        r0 = first[k]
        cells = []
        for n in names:
            r = per[n]["rows"][k]
            c = f"{r['holds']} of {r['samples']}"
            cells.append(f"**{c}**" if r["holds"] < r["samples"] else c)
        lines.append(f"| {r0['eq']} ({r0['step']}) | " + " | ".join(cells) + " |")
    lines.append("| max residual / Delta_i | " + " | ".join(
        ", ".join(f"{v:.2g}" for v in per[n]["residual_over_Delta"]) for n in names) + " |")
    cap = f"{caption}\n\n" if caption else ""
    return cap + head + "\n".join(lines) + "\n"


def _cell(text) -> str:
    """Text for a Markdown table cell: pipes escaped (|z_1| would end the cell)."""
    return str(text).replace("|", "\\|")


def inequality_markdown(rows, caption: str = "") -> str:
    """The rows of :func:`inequality_table` as a Markdown table (equation numbers link to their targets).

    Columns: the inequality (linked) and its step; what it bounds (rows of a printed form say
    "as printed"); samples at which it holds (and how many of them only within the rounding allowance); the
    worst margin RHS - LHS, its relative size, and the time at which it occurs; whether it can fail
    (:func:`classify_rows`: "identity", "holds by construction", "tests something") and why.
    """
    head = ("| eq. (step) | what is bounded | holds at | worst RHS - LHS | relative | t (s) | can it fail? |\n"
            "|---|---|---|---|---|---|---|\n")
    lines = []
    for rw in rows:
        eq = rw["eq"]
        num = eq.strip("()")
        link = f"[{eq}](eq-{num})" if num.isdigit() else eq
        held = f"{rw['holds']} of {rw['samples']}"
        if rw.get("within_rounding"):
            held += f" ({rw['within_rounding']} only within rounding)"
        if rw["not_evaluable"]:
            held += f" ({rw['not_evaluable']} not evaluable)"
        if rw["kind"] == "==":
            held += f" (equality, relative {rw['rtol']:.0e})"
        what = rw["what"] if rw["form"] == "corrected" or rw["what"].startswith("as printed") else f"as printed: {rw['what']}"
        lines.append(f"| {link} ({rw['step']}) | {_cell(what)} | {held} | "
                     f"{fmt(rw['worst_margin'])} | {fmt(rw['worst_rel_margin'], 2)} | {fmt(rw['t_worst'], 4)} | "
                     + (f"{rw['can_fail']}: {_cell(rw['can_fail_reason'])} |" if "can_fail" in rw else "|"))
    cap = f"{caption}\n\n" if caption else ""
    return cap + head + "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- rho of (43), the chain (44)-(47)
def rho_along(terms: dict) -> dict:
    """The rho of (43) along the run (corrected and printed forms) and what makes it vary.

    rho(t) = sum_j (rho_j + C_j(t)) + sum_j kbar_j(t) Theta_j^2 / (2 r_j), with rho_j = delta_j +
    Delta_j^{P_j}/P_j and C_j the constant of (42): corrected kbar_j nu_j / P_j (0 where p_j = 1,
    where Lemma 4 is not needed), printed nu_j / sigma_j. kbar_j = c_j + kappa_dot/kappa varies
    with t, so rho does: Lemma 1 needs a constant, and its supremum (``rho_sup``) is one.
    ``affine`` = (A, B) with rho(t) = A + B kappa_dot/kappa.
    """
    # erratum: eq42
    n, kbar, P, pf, nu, sig = terms["n"], terms["kbar"], terms["P"], terms["p_i"], terms["nu"], terms["sigma"]
    Theta, r = terms["Theta"], terms["r"]
    need = (pf > 1)[:, None]
    c4 = np.sum(np.where(need, kbar * nu[:, None] / P[:, None], 0.0), axis=0)
    c4p = np.full(terms["N"], float(np.sum(nu / sig)))
    th_part = np.sum(kbar * Theta[:, None] ** 2 / (2 * r[:, None]), axis=0)
    base = float(np.sum(terms["rho_j"]))
    rho = base + c4 + th_part
    rho_p = base + c4p + th_part
    # rho = A + B kappa_dot/kappa exactly: w_j = Theta_j^2/(2 r_j) + [p_j > 1] nu_j/P_j
    w = Theta**2 / (2 * r) + np.where(pf > 1, nu / P, 0.0)
    affine = (base + float(np.sum(terms["c"] * w)), float(np.sum(w)))
    k = int(np.argmax(rho))
    t = terms["t"]
    return {
        "t": t, "rho": rho, "rho_printed": rho_p, "lemma4_corrected": c4, "lemma4_printed": c4p,
        "theta_part": th_part, "sum_rho_j": base, "rho_j": terms["rho_j"],
        "rho_sup": float(rho.max()), "rho_inf": float(rho.min()), "t_sup": float(t[k]),
        "rho_after_T": float(rho[t >= terms["T"]].max()) if np.any(t >= terms["T"]) else None,
        "rho_printed_sup": float(rho_p.max()),
        "varies": bool(rho.max() > rho.min() * (1 + 1e-12)),
        "theta_part_sup": float(th_part.max()), "theta_part_inf": float(th_part.min()), "affine": affine,
    }


def lyapunov_chain(terms: dict, rho: dict | None = None) -> dict:
    """V_n along the run against Lemma 1's bounds (45)-(47), with rho replaced by its supremum.

    Returns V_n, dV_n/dt, the right-hand side of (44), the bounds (45) (corrected e^{-ct} and
    printed e^{-t}), the comparison bound with the time-varying rho(t) (the solution of
    dW/dt = -(c + kappa_dot/kappa) W + rho(t), W(0) = V_n(0)), the constants (46), (47), the
    measured max |z_1| and |e_1| after T, and the ratio bound/measured. (V_n jumps where y_d has
    a kink: :func:`v_jumps`.)
    """
    # erratum: eq9
    rc = rho if rho is not None else rho_along(terms)
    t, Vn, dVn = terms["t"], terms["V"][-1], terms["Vdot"][-1]
    c = float(np.min(terms["c"]))
    eps, T = terms["eps"], terms["T"]
    kap = terms["kappa"]
    V0 = float(Vn[0])
    rs = rc["rho_sup"]
    b45 = (V0 * np.exp(-c * t) / (1 + eps) + rs / (c * eps)) / kap
    b45p = (V0 * np.exp(-t) / (1 + eps) + rs / (c * eps)) / kap
    # comparison bound with rho(t): kappa V_n <= Y with dY/dt = -c Y + kappa rho(t), Y(0) = kappa(0) V_n(0).
    # rho = A + B kappa_dot/kappa (affine in the log-rate), so kappa rho = A kappa + B kappa_dot and
    # Y(t) = e^{-ct} (Y(0) - B kappa(0)) + B kappa(t) + (A - B c) int_0^t e^{-c(t-s)} kappa(s) ds:
    # the large part B kappa is exact; the integral is by 5-point Gauss-Legendre on every interval.
    A_, B_ = rc["affine"]
    h_ = terms["h"]
    xg, wg = np.polynomial.legendre.leggauss(5)
    t0, t1 = t[:-1], t[1:]
    s = 0.5 * (t1 - t0)[:, None] * xg[None, :] + 0.5 * (t1 + t0)[:, None]
    seg = 0.5 * (t1 - t0) * np.sum(wg[None, :] * np.exp(-c * (t1[:, None] - s)) * kappa(s, T, eps, h_), axis=1)
    I = np.zeros_like(t)
    decay = np.exp(-c * np.diff(t))
    for k in range(1, t.size):
        I[k] = I[k - 1] * decay[k - 1] + seg[k - 1]
    Y = np.exp(-c * t) * (V0 * kap[0] - B_ * kap[0]) + B_ * kap + (A_ - B_ * c) * I
    Wc = Y / kap
    b46 = eps * V0 + rs / c
    P1 = float(terms["P"][0])
    b47 = (P1 * b46) ** (1.0 / P1)
    after = t >= T - 1e-12
    z1a = float(np.max(np.abs(terms["z"][0][after]))) if after.any() else None
    e1a = float(np.max(np.abs(terms["e1"][after]))) if after.any() else None
    return {
        "t": t, "V": Vn, "Vdot": dVn, "V0": V0, "rhs44": -(c + terms["lr"]) * Vn + rc["rho"],
        "bound45": b45, "bound45_printed": b45p, "comparison": Wc, "bound46": float(b46), "bound47": float(b47),
        "eps_V0": float(eps * V0), "rho_sup_over_c": float(rs / c), "c": c, "rho_sup": rs,
        "max_abs_z1_after_T": z1a, "max_abs_e1_after_T": e1a,
        "bound47_over_e1": (float(b47 / e1a) if e1a else None),
        "comparison_z1_bound_after_T": (float((P1 * np.max(Wc[after])) ** (1 / P1)) if after.any() else None),
        "holds45": int(np.sum(Vn <= b45 * (1 + HOLD_RTOL))), "N": int(t.size),
    }


def bound47_floor(terms: dict) -> dict:
    """The smallest value the bound (47) can take for ANY choice of the FLS weights, on this run.

    (47) reads |z_1| <= [P_1 (eps V_n(0) + rho/c)]^{1/P_1} with rho >= sum_j (delta_j +
    Delta_j^{P_j}/P_j) (the other parts of rho are >= 0) and V_n(0) >= sum_j |z_j(0)|^{P_j}/P_j.
    Delta_j is at least the minimax error Delta_j* of F_j with the law's basis on the run's
    samples (:func:`fls_fit` ``"minimax"``), and at least 0 for a perfect approximator. Returns
    both floors, the measured max |e_1| after T and the run's tolerance, if known.
    """
    n, P, delta, c = terms["n"], terms["P"], terms["delta"], float(np.min(terms["c"]))
    eps = terms["eps"]
    z0 = np.abs(terms["z"][:, 0])
    V0 = float(np.sum(z0**P / P))
    dstar = np.array([fls_fit(terms["Pi"][i], terms["F"][i], "minimax")["Delta"] for i in range(n)])
    P1 = float(P[0])

    def b(rho):
        return float((P1 * (eps * V0 + rho / c)) ** (1.0 / P1))

    after = terms["t"] >= terms["T"] - 1e-12
    return {"Delta_minimax": dstar, "rho_floor_basis": float(np.sum(delta + dstar**P / P)),
            "rho_floor_perfect": float(np.sum(delta)), "V0_floor": V0,
            "bound47_floor_basis": b(float(np.sum(delta + dstar**P / P))), "bound47_floor_perfect": b(float(np.sum(delta))),
            "max_abs_e1_after_T": float(np.max(np.abs(terms["e1"][after]))) if after.any() else None}


def v_jumps(source, result=None, *, eta: float = 1e-12) -> list:
    """Jumps of z_i and V_n at the kinks of y_d (Example 2 at 2 pi and 6 pi).

    The law's alpha_1 depends on dy_d/dt through ||Pi_1(Z_1)|| (Z_1 contains dy_d/dt), so where
    dy_d/dt jumps (against Assumption 1), alpha_1, z_2, ... and V_n jump. Evaluated with the law
    at t = b - eta and t = b + eta at the state of the first sample after b.
    """
    ctrl, res, _ = _resolve(source, result)
    P = np.array(ctrl.P)
    out = []
    for b in getattr(ctrl.reference, "breaks", ()):
        if not (res.t[0] < b < res.t[-1]):
            continue
        k = int(np.searchsorted(res.t, b))
        x, th = res.x[:, k].tolist(), res.theta[:, k].tolist()
        zl = np.array(ctrl.law(b - eta, x, th, full=True)["z"])
        zr = np.array(ctrl.law(b + eta, x, th, full=True)["z"])
        # Theta_hat is continuous: only the z-part of V_n jumps
        dV = float(np.sum((np.abs(zr) ** P - np.abs(zl) ** P) / P))
        out.append({"t": float(b), "z_left": zl.tolist(), "z_right": zr.tolist(), "dz": (zr - zl).tolist(),
                    "max_abs_dz": float(np.max(np.abs(zr - zl))), "dV": dV})
    return out



# --------------------------------------------------------------------------- u at T (Remarks 3, 11)
def _bump(t, u, lo, hi):
    """max |u - line| on [lo, hi], the line through u(lo) and u(hi): a bump above the local trend."""
    sel = (t >= lo) & (t <= hi)
    if sel.sum() < 3:
        return math.nan
    ts, us = t[sel], u[sel]
    line = us[0] + (us[-1] - us[0]) * (ts - ts[0]) / (ts[-1] - ts[0])
    return float(np.max(np.abs(us - line)))


def u_at_T(source, result=None, *, window: float = 0.1, eta: float = 1e-9) -> dict:
    """The input u around the prescribed time T (Remarks 3 and 11).

    Returns |u(0)|; u at T and at T -/+ eta (the law at the state of the sample at T: u is
    continuous there); the one-sided derivatives du/dt at T^- and T^+ along the run (the law
    differentiated along the closed-loop vector field) and their jump, which for h = 2 comes from
    the jump of d(kappa_dot/kappa)/dt at T (:func:`kappa_rate_peak`); max |u| on
    [T - window T, T + window T]; and the "fluctuation": the largest deviation of u from the
    straight line through its values at the ends of that window, beside the same measure on the
    next windows of equal width ([T + w, T + 3w], [T + 3w, T + 5w], w = window T) for comparison.
    """
    ctrl, res, name = _resolve(source, result)
    T = float(ctrl.params.T)
    w = window * T
    if not (res.t[-1] >= T + 5 * w):
        raise ValueError(f"run {name!r} ends at t = {res.t[-1]:.4g} s, before T + 5 window T = {T + 5 * w:.4g} s.")
    t, u = res.t, res.u
    k = int(np.argmin(np.abs(t - T)))
    x, th = res.x[:, k].tolist(), res.theta[:, k].tolist()
    s = ctrl.law(T, x, th, full=True)
    xd, thd = ctrl.system.rhs(x, s["u"]), s["dtheta"]
    y = np.abs(np.r_[x, th])
    yv = np.abs(np.r_[xd, thd])
    hk = 1e-6 * float(min(1.0, np.min((1.0 + y) / np.where(yv > 0, yv, np.inf))))
    n = ctrl.n
    dl = _along(ctrl, T, x, th, xd, thd, hk, -1)[3 * n]
    dr = _along(ctrl, T, x, th, xd, thd, hk, +1)[3 * n]
    ul = ctrl.law(T - eta, x, th)[0]
    ur = ctrl.law(T + eta, x, th)[0]
    near = (t >= T - w) & (t <= T + w)
    peak = kappa_rate_peak(T, ctrl.params.eps, ctrl.h)
    refs = [_bump(t, u, T + w, T + 3 * w), _bump(t, u, T + 3 * w, T + 5 * w)]
    bump = _bump(t, u, T - w, T + w)
    return {
        "run": name, "T": T, "h": ctrl.h, "kappa_rate_peak": peak["peak"], "t_kappa_rate_peak": peak["t_peak"],
        "abs_u0": float(abs(u[0])), "u_T": float(s["u"]), "u_T_left": float(ul), "u_T_right": float(ur),
        "du_dt_left": float(dl), "du_dt_right": float(dr), "du_dt_jump": float(dr - dl),
        "max_abs_u_near_T": float(np.max(np.abs(u[near]))), "fluctuation": bump, "fluctuation_ref": float(max(refs)),
        "fluctuation_over_u0": float(bump / abs(u[0])) if u[0] else None, "window": window,
    }


# --------------------------------------------------------------------------- the structure of alpha_i
def barrier_growth(source, result=None, *, state: int | None = None) -> dict:
    """alpha_i, Lambda_i and the request on x_{i+1} as x_{i+1} nears its boundary, along a run.

    ``state`` is the 1-based index k = i + 1 >= 2 of the state whose boundary matters (default: the
    state with the smallest mapping margin at the end of the run). With G_i = mu_i g_i Hm_k^{p_i}
    in (23)-(25), Lambda_i = Lt_i / Hm_k exactly, where Lt_i = [(sigma_i kbar_i/P_i + phi_i) /
    (mu_i g_lower)]^{1/p_i} does not depend on x_k. So z_k = chi_k - alpha_{k-1} = (x_k - x_k*)/Hm_k
    with the request x_k* = -Lt_i z_i: the mapping divides the error by Hm_k but does not move the
    request. Returns the arrays and the times at which x_k* lies outside the stretched bounds.
    """
    ctrl, res, name = _resolve(source, result)
    n = ctrl.n
    if state is None:
        state = int(np.argmin(res.Hm[:, -1])) + 1
    if isinstance(state, bool) or int(state) != state or not (2 <= state <= n):
        raise ValueError(f"`state` must be an integer in 2..{n} (the state x_k after alpha_(k-1)); got state={state!r}.")
    k = int(state) - 1
    i = k - 1
    Hm = res.Hm[k]
    Lam = np.empty(res.t.size)
    for j in range(res.t.size):
        Lam[j] = ctrl.law(float(res.t[j]), res.x[:, j].tolist(), res.theta[:, j].tolist(), full=True)["Lambda"][i]
    Lt = Lam * Hm
    request = -Lt * res.z[i]
    lo, hi = res.lo[k], res.hi[k]
    outside = (request > hi) | (request < lo)
    # the last time the request enters the bounds before the run's end (then outside until the end)
    if outside[-1]:
        inside_idx = np.nonzero(~outside)[0]
        t_out = float(res.t[inside_idx[-1] + 1]) if inside_idx.size else float(res.t[0])
    else:
        t_out = None
    bound = np.where(res.x[k] >= 0, hi, lo)  # the boundary x_k is heading for
    return {
        "run": name, "state": state, "status": res.status, "message": res.message, "t": res.t, "Hm": Hm,
        "gap_state": np.abs(bound - res.x[k]), "gap_request": np.abs(bound - request),
        "Lambda": Lam, "Lambda_tilde": Lt, "alpha": res.alpha[i], "chi": res.chi[k], "z_next": res.z[k],
        "x_next": res.x[k], "request": request, "lo": lo, "hi": hi, "u": res.u,
        "request_outside_since": t_out, "Hm_end": float(Hm[-1]), "request_end": float(request[-1]),
        "hi_end": float(hi[-1]), "lo_end": float(lo[-1]), "x_end": float(res.x[k][-1]),
        "max_abs_Lambda": float(np.max(np.abs(Lam))), "max_abs_u_last_second": float(
            np.max(np.abs(res.u[res.t >= res.t[-1] - 1.0]))),
    }


def barrier_sweep(controller, t: float, x, theta, state: int, decades=(1.0, 9.0), n_points: int = 33) -> dict:
    """The law at fixed (t, x without x_k, Theta_hat) as x_k approaches its stretched boundary.

    x_k is placed where Hm_k = 10^{-s}, s from ``decades[0]`` to ``decades[1]``, on the side of the
    boundary x_k currently lies on. Returns Hm_k, Lambda_{k-1}, alpha_{k-1}, chi_k, z_k, Lambda_k,
    u and the log-log slopes d log|.| / d log Hm_k (Lambda_{k-1} and chi_k: -1 exactly).
    """
    if not isinstance(controller, PPTC):
        raise ValueError(f"`controller` must be a pptc.PPTC; got {type(controller).__name__}.")
    n = controller.n
    if isinstance(state, bool) or int(state) != state or not (2 <= state <= n):
        raise ValueError(f"`state` must be an integer in 2..{n}; got state={state!r}.")
    k = int(state) - 1
    con = controller.constraints[k]
    S, _ = con.S(float(t))
    if S == 0.0:
        raise ValueError(f"x_{state} is not constrained at t = {t!r} (S_{state} = 0): no boundary to approach.")
    L, _, H, _ = con.bounds(float(t))
    side = 1.0 if x[k] > 0 else -1.0
    B = H if side > 0 else L
    s = np.linspace(decades[0], decades[1], int(n_points))
    hm = 10.0 ** (-s)
    m = controller.m
    xs = side * B * (1.0 - hm) ** (1.0 / (2 * m)) / S
    rows = {key: np.empty(s.size) for key in ("Hm", "Lambda_prev", "alpha_prev", "chi", "z", "Lambda", "u")}
    for j, v in enumerate(xs):
        xx = list(map(float, x))
        xx[k] = float(v)
        o = controller.law(float(t), xx, list(map(float, theta)), full=True)
        rows["Hm"][j] = o["Hm"][k]
        rows["Lambda_prev"][j] = o["Lambda"][k - 1]
        rows["alpha_prev"][j] = o["alpha"][k - 1]
        rows["chi"][j] = o["chi"][k]
        rows["z"][j] = o["z"][k]
        rows["Lambda"][j] = o["Lambda"][k]
        rows["u"][j] = o["u"]
    lh = np.log(rows["Hm"])
    slopes = {key: float(np.polyfit(lh, np.log(np.abs(rows[key])), 1)[0])
              for key in ("Lambda_prev", "alpha_prev", "chi", "z", "Lambda", "u")}
    return {"t": float(t), "state": state, "side": "upper" if side > 0 else "lower", "x_k": xs, **rows,
            "slopes": slopes}


# --------------------------------------------------------------------------- the O1 proof's circular step
def o1_circular_step(source, result=None, *, state: int | None = None, levels=(1e-1, 1e-2, 1e-3)) -> dict:
    """The step of the O1 proof that assumes what O2 proves, measured along a run.

    The proof of the Theorem (O1) reads: V_n bounded, so z_i and Theta_tilde_i are bounded; "from
    (24)-(26), alpha_i, u and Theta_hat_i are bounded"; then chi_i = z_i + alpha_{i-1} is bounded, and O2
    follows from bounded chi_i by (20). But (24)-(25) give alpha_i = -Lambda_i z_i with Lambda_i =
    Lt_i / Hm_{i+1} (:func:`barrier_growth`): Lambda_i grows like 1/Hm_{i+1}, and Hm_{i+1} -> 0 exactly as
    eta_{i+1} nears -L_{i+1} or H_{i+1}. A bound on z_i bounds alpha_i (hence chi_{i+1}) only together with a
    lower bound on Hm_{i+1}, that is with eta_{i+1} kept a margin inside (-L_{i+1}, H_{i+1}): O2 with a
    margin, which the proof derives afterwards from the boundedness of chi it is establishing.

    ``state`` is the 1-based k = i + 1 >= 2 (default: the state with the smallest Hm at the run's end).
    ``levels`` are relative margins of eta_k (1 - x_k/bound, the bound being H_k/S_k or -L_k/S_k on
    x_k's side) at which the first sample below each is reported: its t, Lambda_i, |alpha_i| and |z_i|.

    Returns the arrays (``t``, ``margin``, ``Lambda``, ``Lambda_tilde``, ``alpha``, ``z``, ``Hm``), ``max_abs_z``
    (|z_i| over the run), the range of Lt_i = Lambda_i Hm_k (``Lambda_tilde_min``/``_max``), ``at_levels``,
    ``min_margin`` (the run's), ``status`` and ``verdict`` (a sentence with the numbers).
    """
    ctrl, res, name = _resolve(source, result)
    n = ctrl.n
    if state is None:
        state = int(np.argmin(res.Hm[1:, -1])) + 2 if n > 1 else 2
    if isinstance(state, bool) or int(state) != state or not (2 <= state <= n):
        raise ValueError(f"`state` must be an integer in 2..{n} (the state x_k after alpha_(k-1)); got state={state!r}.")
    lv = np.asarray(levels, dtype=float)
    if lv.ndim != 1 or lv.size == 0 or not np.all((lv > 0) & (lv < 1)):
        raise ValueError(f"`levels` must be relative margins in (0, 1); got levels={levels!r}.")
    k = int(state) - 1
    i = k - 1
    t = np.asarray(res.t, dtype=float)
    x, lo, hi = res.x[k], res.lo[k], res.hi[k]
    with np.errstate(divide="ignore", invalid="ignore"):
        margin = np.where(x >= 0, np.where(np.isfinite(hi), 1.0 - x / hi, 1.0),
                          np.where(np.isfinite(lo), 1.0 - x / lo, 1.0))
    margin = np.clip(margin, 0.0, 1.0)
    Lam = np.array([ctrl.law(float(t[j]), res.x[:, j].tolist(), res.theta[:, j].tolist(), full=True)["Lambda"][i]
                    for j in range(t.size)])
    Hm = res.Hm[k]
    Lt = Lam * Hm
    z, alpha = res.z[i], res.alpha[i]
    fin = np.isfinite(Lam) & np.isfinite(alpha)
    at = []
    for level in lv:
        idx = np.nonzero(margin < level)[0]
        if idx.size:
            j = int(idx[0])
            at.append({"level": float(level), "t": float(t[j]), "margin": float(margin[j]), "Lambda": float(Lam[j]),
                       "abs_alpha": float(abs(alpha[j])), "abs_z": float(abs(z[j])), "Lambda_times_margin":
                       float(Lam[j] * margin[j])})
        else:
            at.append({"level": float(level), "t": None})
    out = {
        "run": name, "state": int(state), "step": i + 1, "status": res.status, "t": t, "margin": margin,
        "Lambda": Lam, "Lambda_tilde": Lt, "alpha": alpha, "z": z, "Hm": Hm,
        "max_abs_z": float(np.max(np.abs(z[fin]))), "Lambda_tilde_min": float(np.min(Lt[fin])),
        "Lambda_tilde_max": float(np.max(Lt[fin])), "Lambda_start": float(Lam[0]), "min_margin": float(np.min(margin)),
        "max_Lambda": float(np.max(Lam[fin])), "at_levels": at, "m": int(ctrl.m),
    }
    reached = [a for a in at if a["t"] is not None]
    s, st = i + 1, int(state)
    if reached:
        last = reached[-1]
        out["verdict"] = (
            f"Circular: the O1 step 'from (24)-(26), alpha_i and u are bounded' needs Hm_{st} bounded away from 0, "
            f"i.e. eta_{st} a margin inside its bounds, which is O2. Along {name} |z_{s}| is at most "
            f"{out['max_abs_z']:.3g} over the whole run, yet Lambda_{s} = Lt_{s}/Hm_{st} (Lt_{s} between "
            f"{out['Lambda_tilde_min']:.3g} and {out['Lambda_tilde_max']:.3g}) grows from {out['Lambda_start']:.3g} at "
            f"t = 0 to {last['Lambda']:.3g} when the margin of eta_{st} first falls below {last['level']:.0e} "
            f"(t = {last['t']:.4g} s), where |z_{s}| = {last['abs_z']:.2g} and |alpha_{s}| = {last['abs_alpha']:.3g}; "
            f"Lambda_{s} times the margin stays between {min(a['Lambda_times_margin'] for a in reached):.3g} and "
            f"{max(a['Lambda_times_margin'] for a in reached):.3g} (about Lt_{s}/(2m), m = {ctrl.m}): Lambda_{s} grows like "
            f"1/margin. The run ends '{res.status}'. A bound on z_{s} bounds alpha_{s} = -Lambda_{s} z_{s} only with a lower bound on the "
            f"margin of eta_{st}, which the proof derives afterwards from the boundedness of chi it is proving.")
    else:
        out["verdict"] = (
            f"Along {name} the margin of eta_{st} stays above {out['min_margin']:.3g} (never below {lv.max():.0e}), "
            f"so Lambda_{s} stays below {out['max_Lambda']:.3g} and |z_{s}| is at most {out['max_abs_z']:.3g}: bounded "
            f"here because O2 holds with that margin, which is what the O1 step assumes.")
    return out
