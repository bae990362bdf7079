"""pptc.functions: exponents, kappa (6), stretching S_i (15), NMF (16)-(19) and its derivative (22)."""
from __future__ import annotations

import math
import re
from fractions import Fraction

import numpy as np
import pytest

from pptc.core import functions as F
from pptc.core.constraints import Constant, Sinusoid, StateConstraint, unconstrained

INF = math.inf


# =========================================================================== odd exponents
@pytest.mark.parametrize(
    "p, expected",
    [
        (1, Fraction(1)),
        (3, Fraction(3)),
        ("5/3", Fraction(5, 3)),
        (Fraction(7, 5), Fraction(7, 5)),
        (1.6666666666666667, Fraction(5, 3)),  # within 1e-9 of 5/3
        (1.4 + 1e-12, Fraction(7, 5)),
        (3.0, Fraction(3)),
    ],
)
def test_odd_exponent_accepts(p, expected):
    f = F.odd_exponent(p)
    assert isinstance(f, Fraction)
    assert f == expected


@pytest.mark.parametrize(
    "p, why",
    [
        (2, "must be a ratio of odd integers"),
        (0.5, "must be at least 1"),
        ("4/3", "must be a ratio of odd integers"),
        ("3/2", "must be a ratio of odd integers"),
        (-1, "must be at least 1"),
        (float("nan"), "must be a ratio q1/q2 of positive odd integers"),
        (math.pi, "must be a ratio q1/q2 of positive odd integers"),  # no ratio within 1e-9
        (1.3, "must be a ratio of odd integers"),  # 13/10
        ("abc", "must be a ratio q1/q2 of positive odd integers"),
    ],
)
def test_odd_exponent_refuses_naming_argument_and_value(p, why):
    with pytest.raises(ValueError, match=re.escape(why)) as ei:
        F.odd_exponent(p, "p[1]")
    msg = str(ei.value)
    assert "`p[1]`" in msg
    assert f"got p[1]={p!r}" in msg


def test_spow_sign_preserving_and_odd(rng):
    x = rng.uniform(-10, 10, 200)
    for p in (1, 3, Fraction(5, 3), Fraction(7, 5), 1.0 / 3.0):
        y = F.spow(x, p)
        np.testing.assert_array_equal(np.sign(y), np.sign(x))
        np.testing.assert_allclose(F.spow(-x, p), -y, rtol=0, atol=0)
        np.testing.assert_allclose(np.abs(y), np.abs(x) ** float(p), rtol=1e-14)
    # the real x^{5/3} = (cube root of x)^5 for negative x as well
    np.testing.assert_allclose(F.spow(x, Fraction(5, 3)), np.cbrt(x) ** 5, rtol=1e-12)
    assert F.spow(-8.0, Fraction(1, 3)) == pytest.approx(-2.0, rel=1e-15)
    assert F.spow(0.0, 3) == 0.0


# =========================================================================== kappa (6)
@pytest.mark.parametrize("T, eps, h", [(4.0, 1e-4, 2), (3.0, 1e-4, 3), (1.5, 0.2, 1), (10.0, 0.01, 4)])
def test_kappa_known_values(T, eps, h):
    assert F.kappa(0.0, T, eps, h) == pytest.approx(1 / (1 + eps), rel=1e-15)
    assert F.kappa(T, T, eps, h) == pytest.approx(1 / eps, rel=1e-15)
    after = np.array([T + 1e-9, T + 0.5, 2 * T, 1e6])
    np.testing.assert_allclose(F.kappa(after, T, eps, h), 1 / eps, rtol=1e-15)
    # the closed form on [0, T]
    t = np.linspace(0, T, 11)
    np.testing.assert_allclose(F.kappa(t, T, eps, h), 1 / (eps + (1 - t / T) ** h), rtol=1e-15)


@pytest.mark.parametrize("T, eps, h", [
    (4.0, 1e-4, 2),
    (3.0, 1e-4, 3),
    (10.0, 0.01, 4),
    (1.5, 0.2, 1),  # h = 1: s**(h-1) would be 0**0 = 1 after T
])
def test_kappa_rates_vanish_after_T(T, eps, h):
    """kappa = 1/eps is constant on (T, inf), so kappa_dot = kappa_dot/kappa = 0 there."""
    after = np.array([T + 1e-9, T + 0.5, 2 * T, 1e6])
    np.testing.assert_array_equal(F.kappa_dot(after, T, eps, h), 0.0)
    np.testing.assert_array_equal(F.kappa_log_rate(after, T, eps, h), 0.0)


@pytest.mark.parametrize("T, eps, h", [(4.0, 1e-4, 2), (3.0, 1e-4, 3), (1.5, 0.2, 1)])
def test_kappa_nondecreasing_and_continuous(T, eps, h):
    dt = 1e-5 * T
    t = np.arange(0.0, 2 * T, dt)
    k = F.kappa(t, T, eps, h)
    d = np.diff(k)
    assert np.all(d >= 0.0)
    # continuity: no step larger than the largest slope times the grid step (+1 % slack for
    # the slope varying within a step)
    assert d.max() <= 1.01 * F.kappa_dot(t, T, eps, h).max() * dt
    # both sides of T agree
    assert F.kappa(T - 1e-12 * T, T, eps, h) == pytest.approx(F.kappa(T + 1e-12 * T, T, eps, h), rel=1e-9)


@pytest.mark.parametrize("T, eps, h", [(4.0, 1e-4, 2), (3.0, 1e-4, 3), (1.5, 0.2, 1), (2.0, 0.05, 4)])
def test_kappa_dot_against_central_differences(T, eps, h):
    step = 1e-6 * T
    # on s = 1 - t/T in [0.01, 1]; after T: test_kappa_rates_vanish_after_T
    t = np.linspace(0.0, 0.99 * T, 3001)[1:]
    fd = (F.kappa(t + step, T, eps, h) - F.kappa(t - step, T, eps, h)) / (2 * step)
    kd = F.kappa_dot(t, T, eps, h)
    # kappa varies on the scale T d, d = min(s, eps^(1/h)) >= 0.01 here, so the relative
    # truncation error is ~ (step / (T d))^2 <= 1e-8; rounding ~ 1e-16 / (step / (T d)) <= 1e-8.
    # kappa_dot > 0 on [0, T), so a purely relative tolerance.
    assert np.all(kd > 0)
    np.testing.assert_allclose(fd, kd, rtol=1e-6, atol=0)


@pytest.mark.parametrize("h", [2, 3, 4])
def test_kappa_dot_continuous_at_T_for_h_at_least_2(h):
    """Left limit of kappa_dot at T is 0 = its value after T: near T, kappa_dot ~ h s^(h-1)/(T eps^2)."""
    T, eps = 4.0, 1e-4
    for s in (1e-6, 1e-9, 1e-12):
        v = float(F.kappa_dot(T * (1 - s), T, eps, h))
        assert v == pytest.approx(h * s ** (h - 1) / (T * eps**2), rel=1e-3)
    assert F.kappa_dot(T * (1 - 1e-14), T, eps, h) < 1e-5


@pytest.mark.parametrize("T, eps, h", [(4.0, 1e-4, 2), (3.0, 1e-4, 3), (1.5, 0.2, 1)])
def test_kappa_log_rate_is_kappa_dot_over_kappa(T, eps, h):
    t = np.linspace(0, 2 * T, 2001)
    np.testing.assert_allclose(F.kappa_log_rate(t, T, eps, h),
                               F.kappa_dot(t, T, eps, h) / F.kappa(t, T, eps, h), rtol=1e-13, atol=0)


@pytest.mark.parametrize("T, eps, match", [
    (0.0, 1e-4, r"`T` must be positive and finite; got T=0\.0"),
    (-1.0, 1e-4, r"`T` must be positive and finite; got T=-1\.0"),
    (4.0, 0.0, r"`eps` must lie in \(0, 1\); got eps=0\.0"),
    (4.0, 1.0, r"`eps` must lie in \(0, 1\); got eps=1\.0"),
])
def test_kappa_bad_parameters(T, eps, match):
    for fn in (F.kappa, F.kappa_dot, F.kappa_log_rate):
        with pytest.raises(ValueError, match=match):
            fn(1.0, T, eps)


# =========================================================================== stretching S_i (15)
STRETCH_CASES = [
    # (intervals, sigma, q)
    ([(2.0, 3.0), (5.0, 6.0)], 0.01, 2),  # Fig. 1
    ([(2.0, 3.0), (5.0, 6.0)], 0.03, 2),
    ([(8.0, 18.0), (32.0, 42.0)], 0.01, 2),
    ([(8.0, INF)], 0.01, 2),  # open-ended
    ([(0.0, INF)], 0.01, 3),  # t_s = 0, never ends: S = 1 everywhere
    ([(0.0, 1.0), (1.5, 2.5), (4.0, 4.5)], (0.02, 0.05, 0.01, 0.03), 3),  # t_s = 0, per-gap sigmas
    ([(1.0, 2.0), (2.0, 3.0)], 0.01, 2),  # touching intervals
    ([(1.0, 1.0), (2.0, 4.0)], 0.02, 1),  # a degenerate interval, q = 1
]


def _grid_inside(intervals, n=50, closed=True):
    pts = []
    for ts, te in intervals:
        if te == ts and not closed:
            continue  # [t_s, t_s) is empty
        hi = te if math.isfinite(te) else ts + 30.0
        pts.append(np.linspace(ts, hi, n, endpoint=closed and math.isfinite(te)))
    return np.concatenate(pts)


@pytest.mark.parametrize("intervals, sigma, q", STRETCH_CASES)
def test_stretch_is_one_inside_every_interval(intervals, sigma, q):
    """Property 1 of (15): S = 1 on every closed interval [t_s, t_e]; dS/dt = 0 on [t_s, t_e).

    (At t_e itself (15) switches to the next piece; for a gap its Gamma has a nonzero slope
    2q ((t_e - t_s')/2)^(2q-1)/sigma there, so only the value, not the derivative, is 1/0.)
    """
    con = StateConstraint(Constant(1.0), Constant(1.0), tuple(intervals), sigma, q)
    t = _grid_inside(intervals)
    np.testing.assert_array_equal(F.stretch(t, intervals, sigma, q), 1.0)
    np.testing.assert_array_equal(con.S_array(t), 1.0)
    for s in t:
        assert con.S(float(s))[0] == 1.0
    t = _grid_inside(intervals, closed=False)
    S, dS = F.stretch(t, intervals, sigma, q, derivative=True)
    np.testing.assert_array_equal(S, 1.0)
    np.testing.assert_array_equal(dS, 0.0)
    for s in t:
        assert con.S(float(s)) == (1.0, 0.0)


@pytest.mark.parametrize("intervals, sigma, q", STRETCH_CASES)
def test_stretch_in_zero_one_and_small_far_from_intervals(intervals, sigma, q):
    t = np.linspace(0, 60, 6001)
    S = F.stretch(t, intervals, sigma, q)
    assert np.all((S >= 0) & (S <= 1))
    # Property 2: S -> 0 away from the intervals (here: more than 1 from every interval)
    dist = np.min([np.where((t >= a) & (t <= b), 0.0, np.minimum(np.abs(t - a), np.abs(t - b)))
                   for a, b in intervals], axis=0)
    far = dist > 1.0
    if far.any():
        assert S[far].max() < math.exp(-1.0 / max(np.atleast_1d(sigma)))


@pytest.mark.parametrize("intervals, sigma, q", STRETCH_CASES)
def test_stretch_continuous_at_every_interval_end(intervals, sigma, q):
    con = StateConstraint(Constant(1.0), Constant(1.0), tuple(intervals), sigma, q)
    d = 1e-10
    for end in {v for iv in intervals for v in iv if math.isfinite(v)}:
        (left, right), (dl, dr) = F.stretch(np.array([end - d, end + d]), intervals, sigma, q, derivative=True)
        at = float(F.stretch(end, intervals, sigma, q))
        # a continuous S moves at most |S'| d within d of the end (S' is continuous on each
        # side); a jump of (15) would be O(1)
        tol = 2 * d * (abs(dl) + abs(dr)) + 1e-14
        assert tol < 1e-3
        assert left == pytest.approx(right, abs=tol)
        assert at == pytest.approx(right, abs=tol)
        assert at == pytest.approx(1.0, abs=tol)  # both limits are 1 (property 1)
        assert con.S(end - d)[0] == pytest.approx(con.S(end + d)[0], abs=tol)
        assert con.S(end)[0] == pytest.approx(1.0, abs=tol)


@pytest.mark.parametrize("intervals, sigma, q", STRETCH_CASES)
def test_stretch_derivative_against_finite_differences(intervals, sigma, q):
    t = np.linspace(0, 12, 4801)
    ends = np.array([v for iv in intervals for v in iv if math.isfinite(v)])
    step = 1e-6
    t = t[np.min(np.abs(t[:, None] - ends[None, :]), axis=1) > 10 * step] if ends.size else t
    t = t[t > 10 * step]
    S, dS = F.stretch(t, intervals, sigma, q, derivative=True)
    fd = (F.stretch(t + step, intervals, sigma, q) - F.stretch(t - step, intervals, sigma, q)) / (2 * step)
    # central differences, step 1e-6: truncation ~ step^2 |S'''| / 6, rounding ~ 1e-16 / step;
    # both below 1e-6 of the largest slope on this grid
    scale = max(np.abs(dS).max(), 1e-300)
    np.testing.assert_allclose(fd, dS, rtol=1e-5, atol=1e-6 * scale)
    # and the scalar path's derivative is the same function
    con = StateConstraint(Constant(1.0), Constant(1.0), tuple(intervals), sigma, q)
    dS_scalar = np.array([con.S(float(s))[1] for s in t])
    np.testing.assert_allclose(dS_scalar, dS, rtol=1e-12, atol=1e-250)


def test_stretch_gap_formula_matches_paper():
    """Gamma_{j+1} of (15) printed: ((t - (te+ts')/2)^{2q} - ((te-ts')/2)^{2q}) / sigma."""
    ivs, sig, q = [(2.0, 3.0), (5.0, 6.0)], 0.02, 2
    t = np.array([3.2, 4.0, 4.7, 1.6, 6.3])
    gam = np.array([((3.2 - 4) ** 4 - 1) / sig, ((4.0 - 4) ** 4 - 1) / sig, ((4.7 - 4) ** 4 - 1) / sig,
                    -((1.6 - 2) ** 4) / sig, -((6 - 6.3) ** 4) / sig])
    np.testing.assert_allclose(F.stretch(t, ivs, sig, q), np.exp(gam), rtol=1e-12)


def test_stretch_empty_interval_list_is_zero():
    t = np.linspace(0, 20, 201)
    np.testing.assert_array_equal(F.stretch(t, [], 0.01, 2), 0.0)
    S, dS = F.stretch(t, [], 0.01, 2, derivative=True)
    np.testing.assert_array_equal(S, 0.0)
    np.testing.assert_array_equal(dS, 0.0)
    con = unconstrained(2)
    assert not con.active
    for s in t:
        assert con.S(float(s)) == (0.0, 0.0)
    np.testing.assert_array_equal(con.S_array(t), 0.0)
    S2, dS2 = con.S_array(t, derivative=True)
    np.testing.assert_array_equal(S2, 0.0)
    np.testing.assert_array_equal(dS2, 0.0)


@pytest.mark.parametrize("intervals, sigma, q", STRETCH_CASES)
def test_scalar_S_agrees_with_vectorised_stretch(intervals, sigma, q):
    con = StateConstraint(Sinusoid(1.0, 0.1), Constant(1.0), tuple(intervals), sigma, q)
    ends = np.array([v for iv in intervals for v in iv if math.isfinite(v)])
    t = np.concatenate([np.linspace(0, 50, 5001), ends, ends + 1e-7, np.maximum(ends - 1e-7, 0)])
    S_vec, dS_vec = F.stretch(t, intervals, sigma, q, derivative=True)
    S_sc = np.array([con.S(float(s)) for s in t])
    # the scalar path flushes exp(Gamma) < exp(-745) to 0; the vectorised one may keep a subnormal
    np.testing.assert_allclose(S_sc[:, 0], S_vec, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(S_sc[:, 1], dS_vec, rtol=1e-12, atol=1e-250)
    S_arr, dS_arr = con.S_array(t, derivative=True)
    np.testing.assert_array_equal(S_arr, S_vec)
    np.testing.assert_array_equal(dS_arr, dS_vec)


@pytest.mark.parametrize("sigma, q, match", [
    (0.0, 2, r"`sigma` must be positive and finite; got sigma=0\.0"),
    (-0.01, 2, r"`sigma` must be positive and finite; got sigma=-0\.01"),
    (0.01, 0, r"`q` \(the exponent 2q of \(15\)\) must be a positive integer; got q=0"),
    (0.01, 1.5, r"must be a positive integer; got q=1\.5"),
])
def test_stretch_bad_parameters(sigma, q, match):
    with pytest.raises(ValueError, match=match):
        F.stretch(1.0, [(2.0, 3.0)], sigma, q)


# =========================================================================== NMF (16)-(19)
def _inside_points(rng, N, S_lo=0.05):
    S = rng.uniform(S_lo, 1.0, N)
    S[: N // 10] = 1.0
    L = rng.uniform(0.2, 3.0, N)
    H = rng.uniform(0.2, 3.0, N)
    frac = rng.uniform(-0.999, 0.999, N)
    xi = np.where(frac <= 0, frac * L / S, frac * H / S)
    return xi, S, L, H


@pytest.mark.parametrize("m", [1, 2, 3, 5])
def test_nmf_inverse_inverts_nmf(rng, m):
    xi, S, L, H = _inside_points(rng, 400)
    chi = F.nmf(xi, S, L, H, m)
    assert np.all(np.isfinite(chi))
    back = F.nmf_inverse(chi, S, L, H, m)
    np.testing.assert_allclose(back, xi, rtol=1e-10, atol=1e-14)
    # chi = xi / Hm with Hm = nmf_product in (0, 1]
    Hm = F.nmf_product(xi, S, L, H, m)
    assert np.all((Hm > 0) & (Hm <= 1))
    np.testing.assert_allclose(chi, xi / Hm, rtol=1e-15)
    # and the branch: Hm = 1 - (xi S / B)^{2m}, B = L below zero, H above
    B = np.where(xi * S <= 0, L, H)
    np.testing.assert_allclose(Hm, 1 - (xi * S / B) ** (2 * m), rtol=1e-14, atol=1e-16)


def test_nmf_with_S_zero_is_identity(rng):
    xi = rng.uniform(-100, 100, 50)
    np.testing.assert_array_equal(F.nmf(xi, 0.0, 1.0, 1.0, 2), xi)
    np.testing.assert_array_equal(F.nmf_inverse(xi, 0.0, 1.0, 1.0, 2), xi)
    mu, ups = F.nmf_mu_upsilon(xi, 0.0, 0.0, 1.0, 0.3, 1.0, -0.2, 2)
    np.testing.assert_array_equal(mu, 1.0)
    np.testing.assert_array_equal(ups, 0.0)


@pytest.mark.parametrize("m", [1, 2, 3])
def test_nmf_strictly_increasing_and_blows_up_at_bounds(m):
    L, H, S = 0.7, 1.3, 0.5
    xi = np.linspace(-L / S * (1 - 1e-9), H / S * (1 - 1e-9), 20001)
    chi = F.nmf(xi, S, L, H, m)
    assert np.all(np.diff(chi) > 0)
    # approaching H/S: chi ~ (H/S) / (2m d) with d the relative distance to the bound
    for d in (1e-3, 1e-6, 1e-9):
        up = float(F.nmf(H / S * (1 - d), S, L, H, m))
        lo = float(F.nmf(-L / S * (1 - d), S, L, H, m))
        assert up == pytest.approx(H / S / (2 * m * d), rel=10 * m * d + 1e-6)
        assert lo == pytest.approx(-L / S / (2 * m * d), rel=10 * m * d + 1e-6)
    # on and beyond the bound: +-inf with the sign of xi
    assert F.nmf(H / S, S, L, H, m) == math.inf
    assert F.nmf(-L / S, S, L, H, m) == -math.inf
    assert F.nmf(2 * H / S, S, L, H, m) == math.inf
    assert F.nmf(-5 * L / S, S, L, H, m) == -math.inf


def _trajectory(t):
    """A smooth made-up trajectory with eta = xi S crossing zero, strictly inside the bounds."""
    xi = 0.5 * np.sin(1.3 * t) + 0.2
    dxi = 0.65 * np.cos(1.3 * t)
    S = 0.5 + 0.4 * np.sin(t)
    dS = 0.4 * np.cos(t)
    L = 1.2 + 0.3 * np.cos(2 * t)
    dL = -0.6 * np.sin(2 * t)
    H = 1.0 + 0.2 * np.sin(3 * t + 1)
    dH = 0.6 * np.cos(3 * t + 1)
    return xi, dxi, S, dS, L, dL, H, dH


@pytest.mark.parametrize("m", [1, 2, 3])
def test_mu_upsilon_against_finite_difference_of_chi(m):
    t = np.linspace(0.0, 10.0, 2001)
    xi, dxi, S, dS, L, dL, H, dH = _trajectory(t)
    assert np.max(np.abs(xi * S) / np.where(xi * S <= 0, L, H)) < 0.8  # inside, so chi is smooth
    assert np.any(xi * S < 0) and np.any(xi * S > 0)  # both branches of N_i

    def chi_at(s):
        a, _, b, _, c, _, d, _ = _trajectory(s)
        return F.nmf(a, b, c, d, m)

    step = 1e-5
    fd = (chi_at(t + step) - chi_at(t - step)) / (2 * step)
    mu, ups = F.nmf_mu_upsilon(xi, S, dS, L, dL, H, dH, m)
    pred = mu * dxi + ups
    # central differences with step 1e-5: truncation ~ 1e-10 |chi'''|, rounding ~ 1e-11;
    # chi and its derivatives are O(1) here
    np.testing.assert_allclose(fd, pred, rtol=1e-7, atol=1e-8)
    # the test is sensitive to upsilon: without it the error is O(1)
    assert np.max(np.abs(fd - mu * dxi)) > 1e-2


def test_mu_at_least_one_inside(rng):
    xi, S, L, H = _inside_points(rng, 300)
    mu, _ = F.nmf_mu_upsilon(xi, S, 0.0, L, 0.0, H, 0.0, 2)
    assert np.all(mu >= 1.0)


# =========================================================================== (22) along the closed loop
def _derivative_check(ctrl, res):
    """Per constrained state: (mask of checked samples, relative error, relative error without upsilon, S).

    d chi_i/dt from result.chi by the fourth-order central stencil
    (-f_{k+2} + 8 f_{k+1} - 8 f_{k-1} + f_{k-2}) / (12 h), against mu_i dxi_i/dt + upsilon_i
    of (22) from nmf_mu_upsilon, with dxi_i/dt from the plant's right-hand side at the
    recorded (x, u) and dy_d/dt from the reference.
    """
    t = res.t
    ydd = ctrl.reference.values(t)[1]
    dx = np.array([ctrl.system.rhs(res.x[:, k], float(res.u[k])) for k in range(t.size)]).T
    breaks = [0.0, ctrl.params.T] + list(getattr(ctrl.reference, "breaks", ()))
    for c in ctrl.constraints:
        breaks += c.ends()
    hs = np.diff(t)
    k = np.arange(2, t.size - 2)
    uniform = np.all([np.abs(hs[k + a] - hs[k]) < 1e-12 for a in (-2, -1, 1)], axis=0)
    h = hs[k]
    out = []
    for i, con in enumerate(ctrl.constraints):
        if not con.active:
            continue
        S, dS = con.S_array(t, derivative=True)
        L, dL = con.lower.values(t)
        H, dH = con.upper.values(t)
        xi = res.e1 if i == 0 else res.x[i]
        dxi = dx[0] - ydd if i == 0 else dx[i]
        mu, ups = F.nmf_mu_upsilon(xi, S, dS, L, dL, H, dH, ctrl.m)
        chi = res.chi[i]
        fd = (-chi[k + 2] + 8 * chi[k + 1] - 8 * chi[k - 1] + chi[k - 2]) / (12 * h)
        sel = uniform & (S[k] > 1e-6) & (res.Hm[i][k] > 1e-3)
        for b in breaks:  # the stencil must not straddle a kink of dy_d/dt, of S_i' or of kappa
            sel &= np.abs(t[k] - b) > 2.5 * h
        scale = np.abs(mu[k] * dxi[k]) + np.abs(ups[k])
        rel = np.abs(fd - (mu[k] * dxi[k] + ups[k])) / scale
        rel_no_ups = np.abs(fd - mu[k] * dxi[k]) / scale
        out.append((i, sel, rel, rel_no_ups, S[k]))
    return out


# Tolerance: the runs are integrated at rtol 1e-10 and sampled every h = 2 ms. The stencil's
# truncation error h^4 |chi^(5)| / 30 and the interpolant's error ~ 1e-10 |chi| / h are both
# below 1e-5 of the derivative's own scale |mu dxi/dt| + |upsilon| (measured: at most 3e-6).
# A wrong mu or upsilon (a missing term, a factor 2, a wrong branch) errs by O(1).
REL_TOL_22 = 1e-4


@pytest.mark.parametrize("which", ["ex1", "ex2"])
def test_mu_upsilon_along_closed_loop(which, request, ex1_ctrl, ex2_ctrl):
    ctrl, res = (ex1_ctrl, request.getfixturevalue("ex1_run_fine")) if which == "ex1" else \
        (ex2_ctrl, request.getfixturevalue("ex2_run_fine"))
    assert res.status == "ok", res.message
    checks = _derivative_check(ctrl, res)
    assert checks, "no constrained state"
    sensitivity = []
    for i, sel, rel, rel_no_ups, S in checks:
        ramp = sel & (S < 1.0)
        active = sel & (S == 1.0)
        assert ramp.sum() >= 100, f"state {i + 1}: too few ramping samples ({ramp.sum()})"
        if which == "ex1":
            assert active.sum() >= 1000, f"state {i + 1}: too few active samples"
        assert rel[sel].max() < REL_TOL_22, f"state {i + 1}: max relative error {rel[sel].max():.3g}"
        sensitivity.append(rel_no_ups[ramp].max())
    # upsilon matters where S ramps (for ex1's e_1 it is tiny, e_1 ~ 0 by t = 8): dropping it
    # must fail the same tolerance by far for at least one state of the run
    assert max(sensitivity) > 100 * REL_TOL_22
