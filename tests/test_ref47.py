"""pptc.baselines.ref47: the [47]-class comparison controller of Figs. 4 and 9.

Measured on real closed-loop runs of the two comparison set-ups, with the default parameters
(Example 1 with p = (1, 1), y_d = 0.5 sin t, x0 = [1, 1.2], T = 4, 20 s; Example 2 with its
reference, x0 = [1.1, 1.2, 1.1], T = 3, 25 s -- the set-ups and horizons of fig4-ref47 and
fig9-ref47):

* the Lyapunov inequality (L), dV/dt <= -(pi/(rT))(V^{1+r/2} + V^{1-r/2}) + rho, at every
  sample. The derivation holds for any fuzzy weights W_i and pointwise in t, so it is checked
  with W_i = 0 (delta_i = F_i, the tightest instance here: min slack 1.8 and 3.6) and with a
  ridge fit of F_i on Pi_i (Theta_i = ||W_i||^2 != 0, exercising the s_i, s2_i terms); dV/dt is
  evaluated from the plant's right-hand side, not from differenced samples. The same check on
  a law with k_a, k_b at a tenth of the proof's values fails: it is not vacuous.
* the settling argument: with rho_meas, the least constant for which (L) holds along the run,
  V stays in Omega_theta from T/theta on (theta = 1/2). The bound it gives on |e_1| is loose
  (sqrt(2 V*) ~ 21 and 25 against a measured 0.019 and 0.030), so tracking is judged by:
* max |e_1| on [T/theta, end] = [2T, end] within 5% of max |y_d| (0.025 and 0.05): the project's
  tracking criterion (pptc.scenarios.REL_TOL, by which the PPTC's g_lower was chosen), so Figs.
  4 and 9 judge both controllers by one yardstick. The default gain c = 6 is the smallest rung
  of its ladder that meets it; the rung below (c = 5) misses it on Example 1 (0.0267).

The law is re-implemented below, vectorised with numpy, from the module docstring's equations
and constants (re-derived here, not read from the controller).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from pptc.core.constraints import unconstrained
from pptc.core.fuzzy import FuzzyBasis, basis, basis_norm2
from pptc.sim.metrics import compute_metrics
from pptc.sim.simulate import simulate
from pptc.core.systems import EXAMPLE2_REFERENCE, SumOfSines, example1, example2

from pptc.core.baselines.ref47 import (Ref47, Ref47Params, gain_constants, residual_bound, settling_bound,
                                  sig)

REL_TOL = 0.05  # the project's tracking criterion: 5% of max |y_d|
THETA = 0.5  # split of (L) for the settling bound T/theta
YD_EX1 = SumOfSines((0.5,), (1.0,))
CASES = {
    # name: (system, reference, x0, T, horizon)
    "ex1": (example1(1, 1), YD_EX1, (1.0, 1.2), 4.0, 20.0),
    "ex2": (example2(), EXAMPLE2_REFERENCE, (1.1, 1.2, 1.1), 3.0, 25.0),
}


def make(case, **kw) -> Ref47:
    sysm, ref, _, T, _ = CASES[case]
    return Ref47(sysm, Ref47Params(T=T, **kw), ref)


def run(case, **kw):
    ctrl = make(case, **kw)
    _, _, x0, T, tf = CASES[case]
    return ctrl, simulate(ctrl, x0, tf)


@pytest.fixture(scope="module")
def runs():
    return {case: run(case) for case in CASES}


# =========================================================================== independent law
def _per(v, n):
    return np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()


def _sig(v, q):
    return np.sign(v) * np.abs(v) ** q


def independent_constants(prm: Ref47Params, n: int, gain_scale: float = 1.0) -> dict:
    """k_a, k_b, s, s2 from the docstring's formulas (k_a, k_b times ``gain_scale``)."""
    K = math.pi / (prm.r * prm.T)
    c, gam = gain_scale * _per(prm.c, n), _per(prm.gamma, n)
    k_a = c * K * (2 * n) ** (prm.r / 2) / 2 ** (1 + prm.r / 2)
    k_b = c * K / 2 ** (1 - prm.r / 2)
    s = _per(K * (1 - prm.r / 2) if prm.s is None else prm.s, n)
    s2 = K * (2 + prm.r) * (4 * n / gam) ** (prm.r / 2) if prm.s2 is None else _per(prm.s2, n)
    return {"K": K, "k_a": k_a, "k_b": k_b, "s": s, "s2": s2, "gamma": gam, "a": _per(prm.a, n)}


def reference_law(ctrl: Ref47, t, X, TH, gain_scale: float = 1.0):
    """alpha_i (n, N), z_i (n, N) and dTheta_hat/dt (n, N), vectorised over N samples."""
    prm, n = ctrl.params, ctrl.n
    k = independent_constants(prm, n, gain_scale)
    t = np.asarray(t, dtype=float)
    yd, ydd = ctrl.reference.values(t)
    levels = np.asarray(prm.fuzzy.levels)
    widths = np.full(levels.size, prm.fuzzy.width)
    prev = yd
    A, Zs, D = np.empty((n, t.size)), np.empty((n, t.size)), np.empty((n, t.size))
    for i in range(n):
        z = X[i] - prev
        Zi = np.column_stack([X[j] for j in range(i + 1)] + [yd, ydd])
        N2 = basis_norm2(Zi, np.repeat(levels[:, None], i + 3, axis=1), widths)
        h = N2 / (2 * k["a"][i] ** 2)
        alpha = -(k["k_a"][i] * _sig(z, 1 + prm.r) + k["k_b"][i] * _sig(z, 1 - prm.r)
                  + z / 2 + z * TH[i] * h) / ctrl.g_lower  # the resolved design value
        D[i] = k["gamma"][i] * z**2 * h - k["s"][i] * TH[i] - k["s2"][i] * _sig(TH[i], 1 + prm.r)
        A[i], Zs[i], prev = alpha, z, alpha
    return A, Zs, D


def _random_states(ctrl, rng, N):
    n = ctrl.n
    t = rng.uniform(0.0, 25.0, N)
    X = rng.uniform(-3.0, 3.0, (n, N))
    TH = rng.uniform(0.0, 5.0, (n, N))
    X[0, :5] = ctrl.reference.values(t[:5])[0]  # z_1 = 0 exactly: sig(0)^(1-r) = 0
    TH[:, 5:8] = 0.0
    return t, X, TH


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("kw", [{}, {"g_lower": 0.1, "r": 0.3, "c": (1.0, 2.0, 3.0), "gamma": 5.0, "a": 0.7,
                                     "s": 3.0, "s2": 40.0}])
def test_law_against_independent_implementation(case, kw, rng):
    n = CASES[case][0].n
    if "c" in kw:
        kw = dict(kw, c=kw["c"][:n])
    ctrl = make(case, **kw)
    t, X, TH = _random_states(ctrl, rng, 400)
    A, Zs, D = reference_law(ctrl, t, X, TH)
    for k in range(t.size):
        u, dth = ctrl.law(float(t[k]), X[:, k].tolist(), TH[:, k].tolist())
        assert isinstance(dth, list) and len(dth) == n  # the simulator concatenates lists
        assert abs(u - A[-1, k]) <= 1e-10 * max(1.0, abs(A[-1, k]))
        np.testing.assert_allclose(dth, D[:, k], rtol=1e-10, atol=1e-10)
        s = ctrl.law(float(t[k]), X[:, k], TH[:, k], full=True)
        np.testing.assert_allclose(s["alpha"], A[:, k], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(s["z"], Zs[:, k], rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("case", sorted(CASES))
def test_law_along_the_run_matches_independent_implementation(case, runs):
    ctrl, res = runs[case]
    A, Zs, _ = reference_law(ctrl, res.t, res.x, res.theta)
    np.testing.assert_allclose(res.u, A[-1], rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(res.z, Zs, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(res.alpha, A, rtol=1e-10, atol=1e-10)


def test_constants_match_docstring_formulas():
    for n in (1, 2, 3, 5):
        prm = Ref47Params(T=2.5, r=0.4, c=1.5, gamma=7.0)
        k, ref = gain_constants(prm, n), independent_constants(prm, n)
        for key in ("k_a", "k_b", "s", "s2"):
            np.testing.assert_allclose(k[key], ref[key], rtol=1e-14)
        assert k["K"] == pytest.approx(math.pi / (0.4 * 2.5), rel=1e-15)


def test_sig_is_odd_continuous_and_zero_at_zero():
    assert sig(0.0, 0.5) == 0.0 and sig(-0.0, 1.5) == 0.0
    assert sig(4.0, 0.5) == 2.0 and sig(-4.0, 0.5) == -2.0
    assert abs(sig(1e-300, 0.5)) < 1e-149  # continuous at 0


def test_law_continuous_at_zero_error():
    ctrl = make("ex1")
    yd, _ = ctrl.reference(1.0)
    u0, _ = ctrl.law(1.0, [yd, 0.3], [0.1, 0.1])
    for d in (1e-8, -1e-8, 1e-12, -1e-12):
        u, _ = ctrl.law(1.0, [yd + d, 0.3], [0.1, 0.1])
        assert abs(u - u0) < 200 * math.sqrt(abs(d))  # Hoelder-1/2 continuity of sig^(1-r)


# =========================================================================== the derivation's inequalities
def test_termwise_domination_constants(rng):
    """k_a |z|^{2+r} = c K (2n)^{r/2} v^{1+r/2}, k_b |z|^{2-r} = c K v^{1-r/2}, v = z^2/2 (equalities)."""
    for n, r, c in ((2, 0.5, 1.0), (3, 0.2, 2.5), (4, 0.9, 1.0)):
        prm = Ref47Params(T=3.0, r=r, c=c)
        k = gain_constants(prm, n)
        z = rng.uniform(-5, 5, 200)
        v = z**2 / 2
        K = math.pi / (r * 3.0)
        np.testing.assert_allclose(k["k_a"][0] * np.abs(z) ** (2 + r), c * K * (2 * n) ** (r / 2) * v ** (1 + r / 2),
                                   rtol=1e-12)
        np.testing.assert_allclose(k["k_b"][0] * np.abs(z) ** (2 - r), c * K * v ** (1 - r / 2), rtol=1e-12)


def test_adaptive_law_inequalities_hold_and_s_min_is_tight(rng):
    """Theta_tilde Theta_hat^{1+r} <= -(2^{-(1+r)}/(2+r))|Theta_tilde|^{2+r} + (2/(2+r)) Theta^{2+r},
    s_min w >= K w^{1-r/2} - K r/2 (equality at w = 1), and the s2_min step."""
    for r in (0.1, 0.5, 0.9):
        Th = rng.uniform(0, 10, 5000)
        Th_hat = rng.uniform(0, 10, 5000)
        Tt = Th - Th_hat
        lhs = Tt * Th_hat ** (1 + r)
        rhs = -(2 ** (-(1 + r)) / (2 + r)) * np.abs(Tt) ** (2 + r) + (2 / (2 + r)) * Th ** (2 + r)
        assert np.all(lhs <= rhs + 1e-9 * (1 + np.abs(rhs)))
        assert np.all(Tt * Th_hat <= -Tt**2 / 2 + Th**2 / 2 + 1e-9)
        prm = Ref47Params(T=4.0, r=r)
        K = math.pi / (r * 4.0)
        w = np.concatenate([rng.uniform(0, 10, 1000), [1.0]])
        gap = prm.s_min * w - (K * w ** (1 - r / 2) - K * r / 2)
        assert np.all(gap >= -1e-12)
        assert gap[-1] == pytest.approx(0.0, abs=1e-12)  # the weighted AM-GM is tight at w = 1
        for n, g in ((2, 50.0), (3, 2.0)):
            s2 = prm.s2_min(n, g)
            # (s2/gamma) 2^{-(1+r)}/(2+r) |Tt|^{2+r} == K (2n)^{r/2} (Tt^2/(2 gamma))^{1+r/2} at s2 = s2_min
            a = s2 / g * 2 ** (-(1 + r)) / (2 + r) * np.abs(Tt) ** (2 + r)
            b = K * (2 * n) ** (r / 2) * (Tt**2 / (2 * g)) ** (1 + r / 2)
            np.testing.assert_allclose(a, b, rtol=1e-12)


def _alpha_rate(ctrl, t, X, TH, Xd, THd, gain_scale, h=1e-6):
    """d alpha_i/dt along the flow: central difference of the law in (t, x, Theta_hat)."""
    Ap, _, _ = reference_law(ctrl, t + h, X + h * Xd, TH + h * THd, gain_scale)
    Am, _, _ = reference_law(ctrl, t - h, X - h * Xd, TH - h * THd, gain_scale)
    return (Ap - Am) / (2 * h)


def lyapunov_along_run(ctrl, res, gain_scale: float = 1.0, ridge: float | None = None):
    """V, dV/dt, K (V^{1+r/2} + V^{1-r/2}) and the pointwise rho(t) of (L) along a run.

    The derivation holds for *any* fuzzy weights W_i (Theta_i = ||W_i||^2, delta_i = F_i - W_i^T Pi_i),
    and pointwise in t with eps_i replaced by |delta_i(t)|. ``ridge=None`` takes W_i = 0 (so
    delta_i = F_i, Theta_i = 0); a number takes the ridge fit of F_i on Pi_i along the run.
    F_i = f_i - d(alpha_{i-1})/dt + g_{i-1} z_{i-1} needs d(alpha_{i-1})/dt: a central difference of
    the law along the flow. dV/dt uses dz_i/dt = dx_i/dt - d(alpha_{i-1})/dt with the plant's
    right-hand side, never differenced samples. ``gain_scale`` evaluates the law with k_a, k_b
    scaled (only for the check of the check). Samples within 1e-5 s of a kink of y_d are left out.
    """
    sysm, prm, n = ctrl.system, ctrl.params, ctrl.n
    t = res.t
    keep = np.ones(t.size, bool)
    for b in getattr(ctrl.reference, "breaks", ()):  # the central difference straddles the kink there
        keep &= np.abs(t - b) > 1e-5
    t, X, TH = t[keep], res.x[:, keep], res.theta[:, keep]
    A, Zs, THd = reference_law(ctrl, t, X, TH, gain_scale)
    Xd = np.array([sysm.rhs(X[:, k].tolist(), float(A[-1, k])) for k in range(t.size)]).T
    Ad = _alpha_rate(ctrl, t, X, TH, Xd, THd, gain_scale)
    yd, ydd = ctrl.reference.values(t)
    k = independent_constants(prm, n)
    levels = np.asarray(prm.fuzzy.levels)
    Theta, delta = np.zeros(n), np.empty((n, t.size))
    V, dV = np.zeros(t.size), np.zeros(t.size)
    for i in range(n):
        prev_rate = ydd if i == 0 else Ad[i - 1]
        f_i = np.array([sysm.f[i](X[:, j].tolist()) for j in range(t.size)])
        cross = 0.0 if i == 0 else np.array([sysm.g[i - 1](X[:, j].tolist()) for j in range(t.size)]) * Zs[i - 1]
        F = f_i - prev_rate + cross
        W = np.zeros(levels.size)
        if ridge is not None:
            Zi = np.column_stack([X[j] for j in range(i + 1)] + [yd, ydd])
            Pi = basis(Zi, np.repeat(levels[:, None], i + 3, axis=1), np.full(levels.size, prm.fuzzy.width))
            W = np.linalg.solve(Pi.T @ Pi + ridge * np.eye(levels.size), Pi.T @ F)
            F = F - Pi @ W
        Theta[i], delta[i] = float(W @ W), F
        Tt = Theta[i] - TH[i]
        V += Zs[i] ** 2 / 2 + Tt**2 / (2 * k["gamma"][i])
        dV += Zs[i] * (Xd[i] - prev_rate) - Tt * THd[i] / k["gamma"][i]
    rho_t = np.array([ctrl.rho(Theta, np.abs(delta[:, j])) for j in range(t.size)])
    decay = k["K"] * (V ** (1 + prm.r / 2) + V ** (1 - prm.r / 2))
    return t, V, dV, decay, rho_t


@pytest.mark.parametrize("ridge", [None, 10.0])
@pytest.mark.parametrize("case", sorted(CASES))
def test_lyapunov_inequality_on_closed_loop_run(case, ridge, runs):
    ctrl, res = runs[case]
    assert res.status == "ok", res.message
    assert res.theta.min() >= -1e-9  # Theta_hat_i stays >= 0, which the domination step needs
    t, V, dV, decay, rho_t = lyapunov_along_run(ctrl, res, ridge=ridge)
    slack = -decay + rho_t - dV
    assert np.all(slack >= -1e-9 * (np.abs(dV) + decay + rho_t)), (float(slack.min()), float(t[np.argmin(slack)]))


@pytest.mark.parametrize("case", sorted(CASES))
def test_settling_into_residual_set_with_measured_rho(case, runs):
    """rho_meas = max_t [dV/dt + K (V^{1+r/2} + V^{1-r/2})] is the least constant for which (L)
    holds along the run; the settling argument then puts V in Omega_theta from T/theta on."""
    ctrl, res = runs[case]
    t, V, dV, decay, rho_t = lyapunov_along_run(ctrl, res)
    rho_meas = max(0.0, float(np.max(dV + decay)))
    assert rho_meas <= float(np.max(rho_t))
    Vstar = ctrl.residual_bound(rho_meas, THETA)
    after = t >= ctrl.settling_bound(THETA)
    assert after.any() and np.all(V[after] <= Vstar * (1 + 1e-9))
    e1_after = np.abs(res.e1[res.t >= ctrl.settling_bound(THETA)])
    assert np.all(e1_after <= math.sqrt(2 * Vstar))


def test_lyapunov_check_has_teeth():
    """With k_a, k_b at a tenth of the proof's least values (c = 0.1: the controller's constants
    overridden after validation, the test's law scaled alike), (L) fails at some sample of the
    Example 1 run, so the check above is not vacuous."""
    ctrl = make("ex1", c=1.0)
    ctrl._ka = tuple(0.1 * v for v in ctrl._ka)
    ctrl._kb = tuple(0.1 * v for v in ctrl._kb)
    _, _, x0, _, _ = CASES["ex1"]
    res = simulate(ctrl, x0, 8.0)
    A, _, _ = reference_law(ctrl, res.t, res.x, res.theta, 0.1)
    np.testing.assert_allclose(res.u, A[-1], rtol=1e-10, atol=1e-10)
    _, V, dV, decay, rho_t = lyapunov_along_run(ctrl, res, 0.1)
    assert np.any(dV > -decay + rho_t)


# =========================================================================== tracking and simulator signals
# The comparisons with thresholds below are far from them against the solver's error: max |e_1| after T/theta
# is 0.757 (ex1) and 0.574 (ex2) of 5% of max |y_d|, 1.068 of it at c = 5 (each to 2e-6 of itself at rtol 1e-9
# to 1.1e-6); max V after T/theta is 1.9e-6 (to 1.2%) and 0.0493 (to 1e-4) of V*; the slack of (L) is at least
# 0.748 of |dV| + decay + rho (to 1e-7).
@pytest.mark.parametrize("case", sorted(CASES))
def test_tracking_within_tolerance_after_settling_bound(case, runs):
    ctrl, res = runs[case]
    assert res.status == "ok", res.message
    tol = REL_TOL * float(np.max(np.abs(res.yd)))
    after = res.t >= ctrl.settling_bound(THETA)
    assert float(np.max(np.abs(res.e1[after]))) <= tol


def test_rung_below_default_gain_misses_tolerance():
    ctrl, res = run("ex1", c=5.0)
    assert res.status == "ok"
    tol = REL_TOL * float(np.max(np.abs(res.yd)))
    after = res.t >= ctrl.settling_bound(THETA)
    assert float(np.max(np.abs(res.e1[after]))) > tol


@pytest.mark.parametrize("case", sorted(CASES))
def test_simulator_signals(case, runs):
    ctrl, res = runs[case]
    n = ctrl.n
    assert res.controller == "ref47"
    np.testing.assert_array_equal(res.Hm, np.ones((n, res.t.size)))
    np.testing.assert_array_equal(res.S, np.zeros((n, res.t.size)))
    np.testing.assert_array_equal(res.kappa, np.ones(res.t.size))
    np.testing.assert_allclose(res.chi[0], res.e1, atol=1e-15)  # chi = (e_1, x_2, ..., x_n)
    np.testing.assert_array_equal(res.chi[1:], res.x[1:])
    assert np.all(np.isinf(res.lo)) and np.all(np.isinf(res.hi))
    m = compute_metrics(res)
    assert m["abs_u0"] == pytest.approx(abs(res.u[0])) and m["energy"] > 0


def test_interface_shape():
    ctrl = make("ex2")
    assert ctrl.name == "ref47" and ctrl.n == 3 and ctrl.params.T == 3.0
    assert ctrl.theta0 == (0.1, 0.1, 0.1) and isinstance(ctrl.theta0, tuple)
    assert len(ctrl.constraints) == 3 and not any(c.active for c in ctrl.constraints)
    assert all(c == unconstrained(q=3) for c in ctrl.constraints)
    assert ctrl.margins(1.0, [5.0, -3.0, 2.0]) == [1.0, 1.0, 1.0]
    assert ctrl.kappa_terms(0.3) == (1.0, 0.0)
    s = ctrl.law(0.5, [1.0, 0.2, -0.4], [0.1, 0.2, 0.3], full=True)
    for key in ("u", "dtheta", "z", "alpha", "chi", "eta", "Hm", "mu", "S", "yd", "yd_dot", "kappa"):
        assert key in s
    assert s["Hm"] == [1.0] * 3 and s["mu"] == [1.0] * 3 and s["S"] == [0.0] * 3 and s["kappa"] == 1.0
    assert s["u"] == s["alpha"][-1]
    d = ctrl.describe()
    assert d["controller"] == "ref47" and d["design"]["c"] == 6.0
    assert d["design"]["s"] == [pytest.approx(ctrl.params.s_min)] * 3
    assert len(d["constants"]["k_a"]) == 3


# =========================================================================== settling bound and residual set
def test_settling_bound():
    assert settling_bound(4.0, 0.5) == 8.0
    assert make("ex2").settling_bound(0.25) == 12.0
    with pytest.raises(ValueError, match=r"`theta` must lie in the open interval \(0, 1\); got theta=1\.0\."):
        settling_bound(4.0, 1.0)
    with pytest.raises(ValueError, match=r"`theta` must lie in the open interval \(0, 1\); got theta=0\."):
        settling_bound(4.0, 0)
    with pytest.raises(ValueError, match=r"`T` must be a positive finite number; got T=-1\.0\."):
        settling_bound(-1.0, 0.5)


def test_rho_zero_settles_before_T():
    """The comparison system dV/dt = -K(V^{1+r/2} + V^{1-r/2}) reaches 0 at (2T/pi) arctan V0^{r/2} < T."""
    from scipy.integrate import solve_ivp

    T, r = 4.0, 0.5
    K = math.pi / (r * T)
    for V0 in (1e-2, 1.0, 1e4):
        tstar = 2 * T / math.pi * math.atan(V0 ** (r / 2))
        assert tstar < T
        ev = lambda t, v: v[0] - 1e-10  # noqa: E731
        ev.terminal = True
        sol = solve_ivp(lambda t, v: [-K * (max(v[0], 0) ** (1 + r / 2) + max(v[0], 0) ** (1 - r / 2))],
                        (0, T), [V0], events=ev, rtol=1e-10, atol=1e-14)
        assert sol.t_events[0].size == 1 and sol.t_events[0][0] <= tstar + 1e-6


def test_residual_bound():
    T, r, th = 4.0, 0.5, 0.5
    K = (1 - th) * math.pi / (r * T)
    for rho in (1e-6, 0.3, 7.0, 1e5):
        V = residual_bound(rho, th, T, r)
        assert K * (V ** (1 + r / 2) + V ** (1 - r / 2)) == pytest.approx(rho, rel=1e-12)
    assert residual_bound(0.0, th, T, r) == 0.0
    assert residual_bound(1.0, 0.2, T, r) < residual_bound(1.0, 0.8, T, r)
    with pytest.raises(ValueError, match=r"`rho` must be a non-negative finite number; got rho=-1\.0\."):
        residual_bound(-1.0, th, T, r)
    with pytest.raises(ValueError, match=r"`r` must lie in the open interval \(0, 1\); got r=1\.5\."):
        residual_bound(1.0, th, T, 1.5)


# =========================================================================== validation
@pytest.mark.parametrize("kw, match", [
    ({"T": 0.0}, r"`T` must be a positive finite number; got T=0\.0\."),
    ({"T": -3}, r"`T` must be a positive finite number; got T=-3\."),
    ({"T": math.inf}, r"`T` must be a positive finite number; got T=inf\."),
    ({"T": 4.0, "r": 1.0}, r"`r` must lie in the open interval \(0, 1\); got r=1\.0\."),
    ({"T": 4.0, "r": 0}, r"`r` must lie in the open interval \(0, 1\); got r=0\."),
    ({"T": 4.0, "r": -0.2}, r"`r` must lie in the open interval \(0, 1\); got r=-0\.2\."),
    ({"T": 4.0, "g_lower": 0.0}, r"`g_lower` must be a positive finite number; got g_lower=0\.0\."),
    ({"T": 4.0, "a": -1.0}, r"`a` must be greater than 0; got a=-1\.0\."),
    ({"T": 4.0, "gamma": (1.0, 0.0)}, r"`gamma` must be greater than 0; got gamma=\(1\.0, 0\.0\)\."),
    ({"T": 4.0, "s": 0.0}, r"`s` must be greater than 0; got s=0\.0\."),
    ({"T": 4.0, "s": 1.0}, r"`s` must be at least s_min = \(pi/\(r T\)\)\(1 - r/2\) = 1\.1781 for T=4\.0, "
                           r"r=0\.5 \(below it \(L\) is not proved\); got s=1\.0\."),
    ({"T": 4.0, "s2": -2.0}, r"`s2` must be greater than 0; got s2=-2\.0\."),
    ({"T": 4.0, "c": 0.5}, r"`c` must be at least 1; got c=0\.5\."),
    ({"T": 4.0, "theta0": -0.1}, r"`theta0` must be at least 0; got theta0=-0\.1\."),
    ({"T": 4.0, "a": "big"}, r"`a` must hold finite numbers; got a='big'\."),
    ({"T": 4.0, "gamma": ()}, r"`gamma` must be a number or a non-empty sequence of numbers; got gamma=\(\)\."),
    ({"T": 4.0, "fuzzy": None}, r"`fuzzy` must be a pptc\.fuzzy\.FuzzyBasis; got fuzzy=None\."),
])
def test_bad_params(kw, match):
    with pytest.raises(ValueError, match=match):
        Ref47Params(**kw)


def test_params_frozen_and_defaults():
    p = Ref47Params(T=4.0)
    # g_lower None: the system's known bound (1 for both examples), see pptc.controller.resolve_g_lower
    assert (p.r, p.g_lower, p.a, p.gamma, p.s, p.s2, p.c, p.theta0) == (0.5, None, 1.0, 50.0, None, None, 6.0, 0.1)
    assert p.fuzzy == FuzzyBasis()
    with pytest.raises(AttributeError):
        p.T = 3.0  # type: ignore[misc]


def test_strict_feedback_only():
    with pytest.raises(ValueError, match=r"\[47\] is for strict-feedback systems: every p_i must be 1; got p_2=3\."):
        Ref47(example1(), Ref47Params(T=4.0), YD_EX1)
    with pytest.raises(ValueError, match=r"every p_i must be 1; got p_1=5/3, p_2=3\."):
        Ref47(example1("5/3", 3), Ref47Params(T=4.0), YD_EX1)


def test_controller_level_validation():
    with pytest.raises(ValueError, match=r"`s2` must be at least s2_min = \(pi/\(r T\)\)\(2 \+ r\)\(4n/gamma_i\)\^\(r/2\) "
                                         r"= 2\.48365 for step 1 \(n=2, gamma_1=50\.0\); got s2=1\.0\."):
        Ref47(example1(1, 1), Ref47Params(T=4.0, s2=1.0), YD_EX1)
    with pytest.raises(ValueError, match=r"`c` must be one number or 2 numbers; got c=\(1\.0, 2\.0, 3\.0\)\."):
        Ref47(example1(1, 1), Ref47Params(T=4.0, c=(1.0, 2.0, 3.0)), YD_EX1)
    with pytest.raises(ValueError, match=r"`reference` \(y_d with its derivative\) is required\."):
        Ref47(example1(1, 1), Ref47Params(T=4.0))
    with pytest.raises(ValueError, match=r"`params` must be a Ref47Params; got params=None\."):
        Ref47(example1(1, 1), None, YD_EX1)
