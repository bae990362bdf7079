"""pptc.controller: the PPTC law (24)-(26) against an independent vectorised implementation."""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from pptc.core import functions as F
from pptc.core.constraints import Constant, ExpApproach, Hyperbolic, Sinusoid, funnel, intermittent, unconstrained
from pptc.core.controller import PPTC, PPTCParams, design_constants, lemma4_sigma
from pptc.core.fuzzy import FuzzyBasis, basis_norm2
from pptc.core.systems import EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, example1, example2

from conftest import ex1_intermittent_controller, ex2_funnel_controller, ex2_intermittent_controller

INF = math.inf


# =========================================================================== independent law
def _per_state(v, n):
    return np.broadcast_to(np.asarray(v, dtype=float), (n,))


def reference_law(ctrl: PPTC, t, X, TH):
    """(24)-(26) as listed in pptc/core/controller.py's docstring, vectorised over samples.

    t: (N,), X: (n, N) plant states, TH: (n, N) estimates. Returns u (N,), dTheta/dt (n, N).
    Built only from pptc.functions, pptc.fuzzy.basis_norm2 and the problem data.
    """
    sysm, prm = ctrl.system, ctrl.params
    n = sysm.n
    m = prm.m if prm.m is not None else n // 2 + 1  # smallest m with 2m > n
    h = prm.h if prm.h is not None else n
    p_i = np.array([float(F.odd_exponent(v)) for v in sysm.p])
    p = p_i.max()
    P = p - p_i + 2.0
    nu = _per_state(prm.nu, n)
    gam = (p + 1.0) / P  # Lemma 4 with phi = z^{P_i}, gamma = (p+1)/P_i, psi = nu_i
    sigma = gam ** (-gam) * ((gam - 1.0) / nu) ** (gam - 1.0)  # 0^0 = 1 when p_i = 1
    c, a, r, delta = (_per_state(getattr(prm, k), n) for k in ("c", "a", "r", "delta"))
    t = np.asarray(t, dtype=float)
    yd, ydd = ctrl.reference.values(t)
    lr = F.kappa_log_rate(t, prm.T, prm.eps, h)
    Hm, mu, chi = [], [], []
    for i, con in enumerate(ctrl.constraints):
        xi = X[0] - yd if i == 0 else X[i]
        if con.intervals:
            S = F.stretch(t, con.intervals, con.sigma, con.q)
            L = con.lower.values(t)[0]
            H = con.upper.values(t)[0]
        else:
            S, L, H = np.zeros_like(t), np.ones_like(t), np.ones_like(t)
        hm = F.nmf_product(xi, S, L, H, m)
        mu_i, _ = F.nmf_mu_upsilon(xi, S, 0.0, L, 0.0, H, 0.0, m)
        Hm.append(hm), mu.append(mu_i), chi.append(xi / hm)
    levels = np.asarray(prm.fuzzy.levels)
    alpha = np.zeros_like(t)
    dth = np.empty((n, t.size))
    for i in range(n):
        z = chi[i] - alpha
        Zi = np.column_stack([X[j] for j in range(i + 1)] + [yd, ydd])
        cen = np.repeat(levels[:, None], i + 3, axis=1)
        n2 = basis_norm2(Zi, cen, np.full(levels.size, prm.fuzzy.width))
        Psi = np.sqrt(1.0 + TH[i] ** 2 * n2) / (4 * a[i]) + a[i]
        phi = ((P[i] - 1) * Psi / (p + 1)) ** ((p + 1) / (P[i] - 1)) * \
            (p_i[i] / ((P[i] - 1) * delta[i])) ** (p_i[i] / (P[i] - 1))
        kbar = c[i] + lr
        gl = prm.g_lower if prm.g_lower is not None else sysm.g_lower  # None: the system's known bound
        Gl = mu[i] * gl * (Hm[i + 1] ** p_i[i] if i + 1 < n else 1.0)
        Lam = ((sigma[i] * kbar / P[i] + phi) / Gl) ** (1.0 / p_i[i])
        alpha = -Lam * z
        dth[i] = r[i] / (4 * a[i]) * np.abs(z) ** (P[i] - 1) * n2 - kbar * TH[i]
    return alpha, dth


def _random_inside(ctrl, rng, N, t_max, xi_max=3.0):
    """Random (t, x, theta) with every constrained xi_i S_i within 95 % of its bound."""
    t = rng.uniform(0, t_max, N)
    ends = [v for c in ctrl.constraints for v in c.ends()]
    if ends:  # half the points where S ramps, within 0.5 of an interval end
        k = N // 2
        t[:k] = np.clip(rng.choice(ends, k) + rng.uniform(-0.5, 0.5, k), 0, None)
    yd = ctrl.reference.values(t)[0]
    X = np.empty((ctrl.n, N))
    for i, con in enumerate(ctrl.constraints):
        u = rng.uniform(-1, 1, N)
        if con.intervals:
            S = con.S_array(t)
            L, H = con.lower.values(t)[0], con.upper.values(t)[0]
            with np.errstate(divide="ignore", over="ignore"):
                lim = np.where(u <= 0, np.minimum(0.95 * L / S, xi_max), np.minimum(0.95 * H / S, xi_max))
        else:
            lim = xi_max
        xi = u * lim
        X[i] = xi + yd if i == 0 else xi
    TH = rng.uniform(-1, 3, (ctrl.n, N))
    return t, X, TH


def _law_arrays(ctrl, t, X, TH):
    out = [ctrl.law(float(t[k]), X[:, k], TH[:, k]) for k in range(t.size)]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out]).T


FANCY = PPTCParams(T=2.5, eps=1e-3, c=(20.0, 7.0, 3.0)[:2], a=(1.0, 0.4), r=(50.0, 9.0), delta=(1.0, 2.5),
                   nu=(1.0, 0.3), m=3, g_lower=0.8, theta0=(0.1, -0.2), h=3,
                   fuzzy=FuzzyBasis((-2.0, 0.0, 1.5), 1.3))


def _cases():
    ex1_cons = ex1_intermittent_controller().constraints
    yield "ex1-fig3", ex1_intermittent_controller(), 50.0
    yield "ex1-fig3-fancy", PPTC(example1(), FANCY, ex1_cons, EXAMPLE1_REFERENCE), 50.0
    yield "ex1-p(3,5/3)", PPTC(example1(3, "5/3"), PPTCParams(T=4.0), ex1_cons, EXAMPLE1_REFERENCE), 50.0
    yield "ex1-p(7/5,1)-funnel", PPTC(
        example1(Fraction(7, 5), 1), PPTCParams(T=4.0, nu=0.5),
        (funnel(Hyperbolic(0.15, 3.5), Hyperbolic(0.15, 3.5), 2.0, 0.01, 2),
         intermittent(Sinusoid(1.0, 0.2, 1.0, 5.0), ExpApproach(1.0, 1.0), [(1, 3), (6, INF)], (0.01, 0.02, 0.03), 2)),
        EXAMPLE1_REFERENCE), 20.0
    yield "ex2-fig8", ex2_intermittent_controller(), 25.0
    yield "ex2-fig12", ex2_funnel_controller(), 25.0
    yield "ex2-mixed", PPTC(
        example2(), PPTCParams(T=3.0, c=(25.0, 10.0, 5.0), a=(1.0, 2.0, 0.5), m=4, theta0=0.0),
        (intermittent(Constant(0.2), Constant(0.3), [(1.0, 4.0), (2 * math.pi, 6 * math.pi)], 0.01, 3),
         unconstrained(3),
         intermittent(Sinusoid(8.0, 1.0), Constant(8.0), [(0.0, 5.0)], 0.01, 3)),
        EXAMPLE2_REFERENCE), 25.0


CASES = list(_cases())


@pytest.mark.parametrize("name, ctrl, t_max", CASES, ids=[c[0] for c in CASES])
def test_law_against_independent_implementation(name, ctrl, t_max, rng):
    t, X, TH = _random_inside(ctrl, rng, 400, t_max)
    u_ref, dth_ref = reference_law(ctrl, t, X, TH)
    assert np.all(np.isfinite(u_ref)) and np.all(np.isfinite(dth_ref))
    u, dth = _law_arrays(ctrl, t, X, TH)
    np.testing.assert_allclose(u, u_ref, rtol=1e-10, atol=0)
    np.testing.assert_allclose(dth, dth_ref, rtol=1e-10, atol=0)
    # the points really exercise the constraints: some active, and some ramping where S can ramp
    S = np.array([c.S_array(t) for c in ctrl.constraints if c.intervals])
    assert np.any(S == 1.0)
    if any(v > 0 for c in ctrl.constraints for v in c.ends()):
        assert np.any((S > 1e-3) & (S < 1))


def test_law_full_signals_consistent(ex1_ctrl, rng):
    t, X, TH = _random_inside(ex1_ctrl, rng, 50, 50.0)
    for k in range(t.size):
        s = ex1_ctrl.law(float(t[k]), X[:, k], TH[:, k], full=True)
        u, dth = ex1_ctrl.law(float(t[k]), X[:, k], TH[:, k])
        assert s["u"] == u and s["dtheta"] == dth and s["alpha"][-1] == u
        assert s["z"][0] == s["chi"][0]
        assert s["z"][1] == pytest.approx(s["chi"][1] - s["alpha"][0], rel=1e-15, abs=1e-300)
        for i in range(2):
            assert s["alpha"][i] == pytest.approx(-s["Lambda"][i] * s["z"][i], rel=1e-15, abs=1e-300)
            assert s["Lambda"][i] > 0
        assert s["kappa"] == pytest.approx(F.kappa(t[k], 4.0, 1e-4, 2), rel=1e-14)
        assert ex1_ctrl.margins(float(t[k]), X[:, k]) == s["Hm"]


def test_kappa_terms_match_functions(ex1_ctrl):
    for t in np.linspace(0, 8, 81):
        k, lr = ex1_ctrl.kappa_terms(float(t))
        assert k == pytest.approx(F.kappa(t, 4.0, 1e-4, 2), rel=1e-13)
        assert lr == pytest.approx(F.kappa_log_rate(t, 4.0, 1e-4, 2), rel=1e-13, abs=0)


def test_margins_zero_on_boundary_and_law_infinite_outside(ex1_ctrl):
    """Hm_i = 0 where eta_i reaches its bound; outside, Lambda is infinite (no finite u)."""
    t = 10.0  # both constraints active, S = 1
    yd, _ = ex1_ctrl.reference(t)
    L1, _, H1, _ = ex1_ctrl.constraints[0].bounds(t)
    assert ex1_ctrl.margins(t, [yd + H1, 0.0])[0] == pytest.approx(0.0, abs=1e-15)
    assert ex1_ctrl.margins(t, [yd - L1, 0.0])[0] == pytest.approx(0.0, abs=1e-15)
    assert ex1_ctrl.margins(t, [yd + 1.01 * H1, 0.0])[0] < 0
    u, _ = ex1_ctrl.law(t, [yd + 1.01 * H1, 0.0], [0.1, 0.1])
    assert not math.isfinite(u)


# =========================================================================== Lemma 4: sigma_i
LEMMA4_CASES = [(3, 3, 1.0), (Fraction(5, 3), 3, 0.5), (3, 5, 2.0), (Fraction(7, 5), Fraction(7, 5), 1.0),
                (5, 5, 0.1), (Fraction(9, 7), 3, 3.0)]


@pytest.mark.parametrize("p_i, p, nu", LEMMA4_CASES)
def test_lemma4_sigma_bound_holds_and_is_tight(p_i, p, nu):
    p_i, p = float(p_i), float(p)
    P = p - p_i + 2
    sig = lemma4_sigma(p_i, p, nu)
    z = np.concatenate([np.linspace(0, 10, 20001), np.logspace(-6, 4, 2001)])
    lhs, rhs = z**P, nu + sig * z ** (p + 1)
    assert np.all(lhs <= rhs * (1 + 1e-12))
    # sigma_i is the smallest constant: sup_z (z^P - nu) / z^{p+1}, found numerically
    res = minimize_scalar(lambda lz: -(math.exp(P * lz) - nu) / math.exp((p + 1) * lz),
                          bounds=(-10, 10), method="bounded", options={"xatol": 1e-12})
    assert -res.fun == pytest.approx(sig, rel=1e-9)
    # equality at the minimiser z*^P = gamma nu / (gamma - 1), gamma = (p+1)/P
    g = (p + 1) / P
    zs = (g * nu / (g - 1)) ** (1 / P)
    assert zs**P == pytest.approx(nu + sig * zs ** (p + 1), rel=1e-12)
    # any smaller constant fails there
    assert zs**P > nu + 0.999 * sig * zs ** (p + 1)


@pytest.mark.parametrize("p, nu", [(1, 1.0), (3, 0.5), (Fraction(5, 3), 2.0)])
def test_lemma4_sigma_is_one_for_p_i_one(p, nu):
    """p_i = 1: P_i = p + 1, z^{p+1} <= nu + sigma z^{p+1} needs sigma >= 1 (sup not attained)."""
    assert lemma4_sigma(1, p, nu) == 1.0
    p = float(p)
    z = np.logspace(-3, 3, 1001)
    assert np.all(z ** (p + 1) <= nu + z ** (p + 1))
    big = 1e3 * nu ** (1 / (p + 1))
    assert big ** (p + 1) > nu + 0.999 * big ** (p + 1)  # no sigma < 1 works


def test_design_constants():
    k = design_constants((1, 3), PPTCParams(nu=1.0, delta=2.0))
    assert k["p"] == 3.0 and k["P"] == [4.0, 2.0]
    assert k["sigma"] == [1.0, pytest.approx(0.25, rel=1e-15)]  # (2/(2*1))^1 (2/4)^2
    assert k["Xi"] == [pytest.approx(1 * (2 ** -1 + 2)), pytest.approx(3 * (2 + 2))]  # Lemma 3
    assert k["phi_exp"] == [pytest.approx(4 / 3), pytest.approx(4.0)]
    assert k["phi_coef"] == [pytest.approx((1 / (3 * 2)) ** (1 / 3)), pytest.approx((3 / 2) ** 3)]


# =========================================================================== bad input
@pytest.mark.parametrize("kw, match", [
    (dict(T=0), r"`T` must be positive; got T=0\."),
    (dict(T=-1), r"`T` must be positive; got T=-1\."),
    (dict(T=math.inf), r"`T` must be positive; got T=inf\."),
    (dict(eps=0), r"`eps` must lie in \(0, 1\); got eps=0\."),
    (dict(eps=1), r"`eps` must lie in \(0, 1\); got eps=1\."),
    (dict(eps=1.5), r"`eps` must lie in \(0, 1\); got eps=1\.5\."),
    (dict(m=0), r"`m` must be a positive integer; got m=0\."),
    (dict(m=1.5), r"`m` must be a positive integer; got m=1\.5\."),
    (dict(g_lower=0), r"`g_lower` must be positive; got g_lower=0\."),
    (dict(g_lower=-1.0), r"`g_lower` must be positive; got g_lower=-1\.0\."),
    (dict(delta=0), r"`delta` must be positive and finite; got delta=0\."),
    (dict(delta=-1.0), r"`delta` must be positive and finite; got delta=-1\.0\."),
    (dict(delta=(1.0, 0.0)), r"`delta` must be positive and finite; got delta=\(1\.0, 0\.0\)\."),
    (dict(c=-25.0), r"`c` must be positive and finite; got c=-25\.0\."),
    (dict(nu=0.0), r"`nu` must be positive and finite; got nu=0\.0\."),
    (dict(h=0), r"`h` must be a positive integer; got h=0\."),
    (dict(theta0=math.nan), r"`theta0` must be finite; got theta0=nan\."),
    (dict(fuzzy=None), r"`fuzzy` must be a FuzzyBasis; got fuzzy=None\."),
])
def test_bad_params(kw, match):
    with pytest.raises(ValueError, match=match):
        PPTCParams(**kw)


def test_pptc_wrong_number_of_constraints():
    with pytest.raises(ValueError, match=r"`constraints` must hold one StateConstraint per state \(2\); got 1\."):
        PPTC(example1(), PPTCParams(), [unconstrained(2)], EXAMPLE1_REFERENCE)
    with pytest.raises(ValueError, match=r"`constraints` must hold one StateConstraint per state \(3\); got 4\."):
        PPTC(example2(), PPTCParams(), [unconstrained(3)] * 4, EXAMPLE2_REFERENCE)
    with pytest.raises(ValueError, match=r"`constraints\[1\]` must be a StateConstraint; got 'none'\."):
        PPTC(example1(), PPTCParams(), [unconstrained(2), "none"], EXAMPLE1_REFERENCE)


@pytest.mark.parametrize("system, m", [(example1(), 1), (example2(), 1)])
def test_pptc_needs_2m_greater_than_n(system, m):
    with pytest.raises(ValueError, match=rf"`m` must satisfy 2m > n \(17\); got m={m} for n={system.n}\."):
        PPTC(system, PPTCParams(m=m), None, EXAMPLE1_REFERENCE)


def test_pptc_needs_reference_and_per_state_params():
    with pytest.raises(ValueError, match=r"`reference` \(y_d with its derivative\) is required\."):
        PPTC(example1(), PPTCParams())
    with pytest.raises(ValueError, match=r"`c` must be one number or 2 numbers; got c=\(1\.0, 2\.0, 3\.0\)\."):
        PPTC(example1(), PPTCParams(c=(1.0, 2.0, 3.0)), None, EXAMPLE1_REFERENCE)


def test_default_m_is_smallest_with_2m_above_n():
    assert PPTCParams().resolved_m(2) == 2 and PPTCParams().resolved_m(3) == 2 and PPTCParams().resolved_m(4) == 3
    assert PPTC(example2(), PPTCParams(), None, EXAMPLE2_REFERENCE).m == 2
