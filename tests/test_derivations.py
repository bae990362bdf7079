"""pptc.derivations: the sympy derivations of (6)-(10), (15), (17)-(22) and the numbers they lead to.

Each symbolic result is checked against an independent numeric computation (pptc.functions,
finite differences, root finding), so that a wrong derivation cannot pass.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

from pptc.paper import derivations as D
from pptc.core import functions as F
from pptc.core.constraints import Constant, Sinusoid, intermittent
from pptc.core.systems import EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, example1, example2

INF = math.inf
FIG1 = ((2.0, 3.0), (5.0, 6.0))


# =========================================================================== kappa (6)
@pytest.mark.parametrize("h", [1, 2, 3, 4])
def test_kappa_is_C_h_minus_1_and_its_h_th_derivative_jumps(h):
    sm = D.kappa_smoothness(h)
    assert sm.continuous_up_to == h - 1
    j = sm.first_jump
    assert j.order == h
    # d^h/dt^h of 1/(eps + s^h) at s = 0 is -h!/eps^2 (-1/T)^h; after T kappa is constant
    expected = -sp.factorial(h) / D.eps**2 * (-1 / D.T) ** h
    assert sp.simplify(j.left - expected) == 0
    assert j.right == 0
    # kappa(T) = 1/eps from both sides
    assert sp.simplify(sm.jumps[0].left - 1 / D.eps) == 0


def test_kappa_second_derivative_at_T_against_finite_differences():
    T_, e_ = 1.0, 0.1
    left = float(D.kappa_smoothness(2).first_jump.left.subs({D.T: T_, D.eps: e_}))
    d = 1e-4
    k = lambda s: float(F.kappa(s, T_, e_, 2))
    fd_left = (k(T_) - 2 * k(T_ - d) + k(T_ - 2 * d)) / d**2
    fd_right = (k(T_ + 2 * d) - 2 * k(T_ + d) + k(T_)) / d**2
    assert left == pytest.approx(-200.0)
    assert fd_left == pytest.approx(left, rel=1e-2)
    assert fd_right == pytest.approx(0.0, abs=1e-9)


def test_kappa_values_at_0_and_T_and_rate_closed_form():
    for h in (1, 2, 3):
        k = D.kappa_expr(h)
        assert sp.simplify(k.subs(D.t, 0) - 1 / (1 + D.eps)) == 0
        assert sp.simplify(k.subs(D.t, D.T) - 1 / D.eps) == 0
        assert sp.simplify(sp.diff(k, D.t) - D.kappa_rate_expr(h)) == 0
        f = sp.lambdify(D.t, D.kappa_rate_expr(h).subs({D.T: 4.0, D.eps: 1e-4}))
        tt = np.linspace(0, 3.99, 50)
        np.testing.assert_allclose(f(tt), F.kappa_dot(tt, 4.0, 1e-4, h), rtol=1e-12)


@pytest.mark.parametrize("T_, e_, h", [(4.0, 1e-4, 2), (3.0, 1e-4, 3), (1.0, 0.01, 2), (2.0, 1e-3, 4)])
def test_kappa_log_rate_peak_against_dense_grid(T_, e_, h):
    tp, peak = D.kappa_log_rate_peak(T_, e_, h)
    tt = np.linspace(0, T_, 400001)
    r = F.kappa_log_rate(tt, T_, e_, h)
    k = int(np.argmax(r))
    assert r[k] == pytest.approx(peak, rel=1e-6)
    assert tt[k] == pytest.approx(tp, abs=2 * T_ / 400000)
    s_star, val = D.kappa_log_rate_peak_symbolic(h)
    assert float(val.subs({D.T: T_, D.eps: e_})) == pytest.approx(peak, rel=1e-12)
    assert T_ * (1 - float(s_star.subs(D.eps, e_))) == pytest.approx(tp, rel=1e-12)


def test_kappa_log_rate_peak_h1_is_the_left_limit_at_T():
    tp, peak = D.kappa_log_rate_peak(4.0, 1e-4, 1)
    assert tp == 4.0 and peak == pytest.approx(2500.0)
    assert float(F.kappa_log_rate(4.0 - 1e-9, 4.0, 1e-4, 1)) == pytest.approx(peak, rel=1e-4)
    assert float(F.kappa_log_rate(4.0, 4.0, 1e-4, 1)) == 0.0


def test_singular_scaling_values_and_log_rate():
    k, r = D.singular_scaling(np.array([0.0, 2.0, 3.96, 4.0, 5.0]), 4.0)
    np.testing.assert_allclose(k[:3], [1.0, 2.0, 100.0])
    np.testing.assert_allclose(r[:3], [0.25, 0.5, 25.0])
    assert np.all(np.isinf(k[3:])) and np.all(np.isinf(r[3:]))
    # the log-rate is d ln kappa / dt
    tt = np.linspace(0.1, 3.9, 20)
    d = 1e-6
    fd = (np.log(D.singular_scaling(tt + d, 4.0)[0]) - np.log(D.singular_scaling(tt - d, 4.0)[0])) / (2 * d)
    np.testing.assert_allclose(fd, D.singular_scaling(tt, 4.0)[1], rtol=1e-6)


def test_h2_peak_of_6_equals_singular_rate_at_the_same_time():
    tp, peak = D.kappa_log_rate_peak(4.0, 1e-4, 2)
    assert float(D.singular_scaling(tp, 4.0)[1]) == pytest.approx(peak, rel=1e-12)


@pytest.mark.parametrize("call, match", [
    (lambda: D.kappa_expr(0), r"`h` must be a positive integer; got h=0"),
    (lambda: D.kappa_log_rate_peak(-1.0, 1e-4), r"`T` must be positive and finite; got T=-1.0"),
    (lambda: D.kappa_log_rate_peak(4.0, 1.5), r"`eps` must lie in \(0, 1\); got eps=1.5"),
    (lambda: D.singular_scaling(1.0, 0.0), r"`T` must be positive and finite; got T=0.0"),
    (lambda: D.smoothness(D.t, D.t, D.t, 0, -1), r"`max_order` must be a nonnegative integer; got max_order=-1"),
])
def test_kappa_helpers_refuse_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# =========================================================================== Lemma 1
def test_every_step_of_lemma1_holds_symbolically():
    steps = D.lemma1_derivation()
    assert set(steps) == {"8", "variation", "comparison", "9 printed gap", "after T", "limit", "counterexample"}
    for name, st in steps.items():
        assert st.holds, (name, st.residual)


def test_printed_9_is_below_the_correct_one_exactly_when_c_below_1():
    gap = D.lemma1_derivation()["9 printed gap"].expr
    val = lambda c_, t_: float(gap.subs({D.V0: 1, D.eps: 1e-4, D.c: c_, D.t: t_}))
    assert val(0.1, 2.0) > 0 and val(0.5, 10.0) > 0
    assert val(1.0, 2.0) == 0
    assert val(2.0, 2.0) < 0


def test_limit_is_rho_over_c():
    lim = D.lemma1_derivation()["limit"].expr
    assert sp.simplify(lim - D.rho / D.c) == 0


@pytest.fixture(scope="module")
def case():
    return D.Lemma1Case(V0=1.0, c=0.1, rho=1e-6, T=4.0, eps=1e-4, h=2)


def test_lemma1_case_meets_7_with_equality(case):
    tt = np.concatenate([np.linspace(0.01, 3.9, 40), np.linspace(3.95, 3.999, 10), np.linspace(4.01, 40, 40)])
    assert np.max(np.abs(case.residual(tt))) < 1e-5
    assert float(case.V(0.0)) == pytest.approx(1.0)


def test_lemma1_case_breaks_printed_bound_but_not_corrected(case):
    tt = np.linspace(0, 40, 4001)
    V = case.V(tt)
    assert np.all(V <= case.bound(tt, "corrected") * (1 + 1e-10))
    assert np.all(V <= case.bound(tt, "sharp") * (1 + 1e-9))
    ratio = V / case.bound(tt, "printed")
    assert ratio.max() > 5.0  # V exceeds (10) as printed by more than 5x (at t = 4.69)
    assert 4.0 < tt[np.argmax(ratio)] < 5.5
    after = tt >= case.T
    assert np.all(V[after] <= case.claim_after_T())  # the lemma's conclusion still holds


def test_printed_bound_holds_when_c_at_least_1():
    cs = D.Lemma1Case(V0=1.0, c=2.0, rho=1e-6)
    tt = np.linspace(0, 20, 2001)
    assert np.all(cs.V(tt) <= cs.bound(tt, "printed") * (1 + 1e-10))


def test_lemma1_case_validation():
    with pytest.raises(ValueError, match=r"`c` must be positive and finite; got c=-0.1"):
        D.Lemma1Case(c=-0.1)
    with pytest.raises(ValueError, match=r"`eps` must lie in \(0, 1\); got eps=0"):
        D.Lemma1Case(eps=0)
    with pytest.raises(ValueError, match=r"`form` must be 'printed', 'corrected' or 'sharp'; got form='x'"):
        D.Lemma1Case().bound(1.0, "x")


# =========================================================================== stretching (15)
@pytest.mark.parametrize("intervals, sigma, q", [
    (FIG1, 0.02, 2), (FIG1, (0.01, 0.03, 0.02), 3), (((1.0, INF),), 0.05, 1), (((0.0, 1.0), (2.0, 2.5)), 0.1, 2)])
def test_log_stretch_is_ln_of_stretch_where_representable(intervals, sigma, q):
    tt = np.linspace(0, 8, 8001)
    g = D.log_stretch(tt, intervals, sigma, q)
    S = F.stretch(tt, intervals, sigma, q)
    ok = S > 1e-300
    np.testing.assert_allclose(np.exp(g[ok]), S[ok], rtol=1e-12, atol=0)
    assert np.all(S[g < D.LOG_TINY - 1] == 0)


def test_log_stretch_exact_value_of_example1_x2_at_0():
    assert float(D.log_stretch(0.0, ((8.0, INF),), 0.01, 2)) == pytest.approx(-409600.0)
    assert float(F.stretch(0.0, ((8.0, INF),), 0.01, 2)) == 0.0
    assert np.all(np.isneginf(D.log_stretch([0.0, 1.0], (), 0.01, 2)))


def test_stretch_smoothness_fig1():
    out = D.stretch_smoothness(FIG1, 0.01, 2)
    assert [k for k, _ in out] == ["start of the first interval", "end of an interval, a gap follows",
                                   "start of an interval after a gap", "end of the last interval"]
    assert [s.continuous_up_to for _, s in out] == [3, 0, 0, 3]
    assert [s.first_jump.order for _, s in out] == [4, 1, 1, 4]
    # S' jumps by -2q |half|^{2q-1} / sigma = -400 at both gap ends (0 -> -400 at 3, 400 -> 0 at 5)
    assert out[1][1].first_jump.jump == -400 and out[2][1].first_jump.jump == -400
    # and the library's own derivative shows it: 0 inside, -400 at t_e (the gap piece holds there)
    _, dS = F.stretch(np.array([3.0 - 1e-12, 3.0]), FIG1, 0.01, 2, derivative=True)
    assert dS[0] == 0.0 and dS[1] == pytest.approx(-400.0)


def test_stretch_smoothness_end_pieces_are_C_2q_minus_1():
    for q in (1, 2, 3):
        out = D.stretch_smoothness(((1.0, 2.0),), 0.05, q)
        assert [s.continuous_up_to for _, s in out] == [2 * q - 1, 2 * q - 1]


@pytest.mark.parametrize("sigma", [0.01, 0.02, 0.03])
def test_stretch_fall_times_against_root_finding(sigma):
    falls = D.stretch_fall_times(FIG1, sigma, 2, 0.01)
    S = lambda s: float(F.stretch(s, FIG1, sigma, 2)) - 0.01
    for f in falls:
        if f.kind.startswith("after"):
            root = brentq(S, f.t_break + 1e-12, f.t_break + 0.99)
        else:
            root = brentq(S, max(f.t_break - 0.99, 0.0), f.t_break - 1e-12)
        assert f.t_level == pytest.approx(root, abs=1e-9)


def test_fig1_claim_smaller_sigma_falls_faster():
    per = [D.stretch_fall_times(FIG1, s, 2, 0.01) for s in (0.01, 0.02, 0.03)]
    for k in range(4):
        d = [p[k].duration for p in per]
        assert d[0] < d[1] < d[2]


def test_stretch_fall_time_none_when_gap_minimum_stays_above_level():
    falls = D.stretch_fall_times(((0.0, 1.0), (1.2, 2.0)), 1.0, 1, 0.5)  # min S in the gap: e^{-0.01}
    assert falls[0].duration is None and falls[0].t_level is None


def test_underflow_time_is_where_double_S_becomes_nonzero():
    tu = D.underflow_time(((8.0, INF),), 0.01, 2)
    assert tu == pytest.approx(8.0 - (0.01 * -D.LOG_TINY) ** 0.25)
    assert float(F.stretch(tu - 1e-3, ((8.0, INF),), 0.01, 2)) == 0.0
    assert float(F.stretch(tu + 1e-3, ((8.0, INF),), 0.01, 2)) > 0.0
    assert D.underflow_time(((0.0, INF),), 0.01, 2) is None
    assert D.underflow_time(((1.0, INF),), 0.01, 2) is None  # S(0) = e^-100 is representable


def test_stretch_helpers_refuse_bad_input():
    with pytest.raises(ValueError, match=r"`intervals` must be ordered, disjoint pairs"):
        D.log_stretch(0.0, ((3.0, 4.0), (1.0, 2.0)))
    with pytest.raises(ValueError, match=r"`sigma` must be positive and finite; got sigma=-1"):
        D.stretch_fall_times(FIG1, -1)
    with pytest.raises(ValueError, match=r"`q` must be a positive integer; got q=1.5"):
        D.stretch_smoothness(FIG1, 0.01, 1.5)
    with pytest.raises(ValueError, match=r"`level` must lie in \(0, 1\); got level=2"):
        D.stretch_fall_times(FIG1, 0.01, 2, 2)


# =========================================================================== preliminaries
def test_reference_kinks_example2():
    k1, k2 = D.reference_kinks(EXAMPLE2_REFERENCE)
    assert k1.t == pytest.approx(2 * math.pi) and k2.t == pytest.approx(6 * math.pi)
    assert (k1.dy_left, k1.dy_right) == pytest.approx((1.0, 0.5))
    assert (k2.dy_left, k2.dy_right) == pytest.approx((0.5, 1.0))
    assert abs(k1.jump_y) < 1e-15 and abs(k2.jump_y) < 1e-15
    assert D.reference_kinks(EXAMPLE1_REFERENCE) == ()


def test_reference_bounds():
    b = D.reference_bounds(EXAMPLE1_REFERENCE, 50.0)
    assert b["max_abs_yd_dot"] == pytest.approx(0.875)  # 0.5 + 1.5 * 0.25, reached at t = 0
    assert 2.1 < b["max_abs_yd"] < 2.5


def test_g_range_examples():
    assert D.g_range(example1(), -3, 3, 5) == ((1.0, 1.0), (1.0, 1.0))
    g = D.g_range(example2(), -3, 3, 7)
    assert g[2] == pytest.approx((20.0, 200.0))  # (1 + x_1^2)/0.05 on |x_1| <= 3
    with pytest.raises(ValueError, match=r"`samples` must be at least 2; got samples=1"):
        D.g_range(example1(), -1, 1, 1)


def test_stretched_bounds():
    con = intermittent(Sinusoid(1.25, -0.1), Sinusoid(1.25, 0.1), [(8, 18), (32, 42)], 0.01, 2)
    tt = np.array([0.0, 7.9, 8.0, 12.0, 18.0 + 1e-4, 25.0, 40.0])
    lo, hi = D.stretched_bounds(con, tt)
    L, _ = con.lower.values(tt)
    H, _ = con.upper.values(tt)
    S = con.S_array(tt)
    inside = (tt >= 8) & (tt < 18) | (tt >= 32) & (tt < 42)
    np.testing.assert_allclose(lo[inside], -L[inside])
    np.testing.assert_allclose(hi[inside], H[inside])
    assert np.isinf(hi[0]) and np.isinf(lo[5])  # S underflows far from the intervals
    np.testing.assert_allclose(hi[4], H[4] / S[4])
    free = D.stretched_bounds(intermittent(Constant(1.0), Constant(1.0), [], 0.01, 2), tt)
    assert np.all(np.isinf(free[0])) and np.all(np.isinf(free[1]))


# =========================================================================== NMF (16)-(22)
@pytest.mark.parametrize("m", [1, 2, 3])
def test_nmf_derivation_matches_printed_22(m):
    st = D.nmf_derivation(m)
    assert st["mu"].holds and st["upsilon"].holds
    assert not st["mu if (18) as printed"].holds


@pytest.mark.parametrize("m", [1, 2, 3])
def test_nmf_smoothness_at_eta_0(m):
    sm = D.nmf_smoothness(m)
    assert sm.continuous_up_to == 2 * m - 1
    L_, H_ = sp.symbols("L H", positive=True)
    assert sp.simplify(sm.first_jump.jump - sp.factorial(2 * m) * (1 / L_ ** (2 * m) - 1 / H_ ** (2 * m))) == 0
    assert D.nmf_smoothness(m, printed_18=True).continuous_up_to == 0


@pytest.mark.parametrize("m", [1, 2, 3])
def test_symbolic_mu_upsilon_equal_the_library(rng, m):
    f = D.nmf_mu_upsilon_symbolic(m)
    n = 500
    xi, S = rng.uniform(-1, 1, n), rng.uniform(0.01, 1, n)
    Sd, B, Bd = rng.normal(size=n), rng.uniform(1.2, 3, n), rng.normal(size=n)
    mu, up = f(xi, S, Sd, B, Bd)
    mu2, up2 = F.nmf_mu_upsilon(xi, S, Sd, B, Bd, B, Bd, m)
    np.testing.assert_allclose(mu, mu2, rtol=1e-12)
    np.testing.assert_allclose(up, up2, rtol=1e-10, atol=1e-14)


def _signal(dt):
    tt = np.arange(0.0, 8.0 + 1e-9, dt)
    xi = 0.8 * np.sin(1.3 * tt) + 0.3 * np.cos(0.7 * tt)
    return tt, xi, 1.04 * np.cos(1.3 * tt) - 0.21 * np.sin(0.7 * tt)


def test_nmf_rate_check_converges_at_high_order():
    con = intermittent(Sinusoid(1.25, -0.1), Sinusoid(1.25, 0.1), FIG1, 0.03, 2)
    a = D.nmf_rate_check(*_signal(2e-4), con, 2)
    b = D.nmf_rate_check(*_signal(1e-4), con, 2)
    order = math.log2(a.max_abs_error / b.max_abs_error)
    assert 2.5 < order < 4.5  # fourth-order differences, not yet asymptotic next to the gap ends
    assert b.max_rel_error < 1e-5
    assert a.excluded > 0


def test_nmf_rate_check_detects_a_wrong_derivative():
    con = intermittent(Sinusoid(1.25, -0.1), Sinusoid(1.25, 0.1), FIG1, 0.03, 2)
    tt, xi, xd = _signal(1e-4)
    good = D.nmf_rate_check(tt, xi, xd, con, 2)
    bad = D.nmf_rate_check(tt, xi, 1.01 * xd, con, 2)
    assert bad.max_rel_error > 100 * good.max_rel_error


def test_nmf_rate_check_refuses_bad_input():
    con = intermittent(Constant(1.0), Constant(1.0), FIG1, 0.03, 2)
    with pytest.raises(ValueError, match="uniform grid"):
        D.nmf_rate_check(np.array([0, 1, 2, 3, 5.0]), np.zeros(5), np.zeros(5), con)
    with pytest.raises(ValueError, match="at least one interval"):
        D.nmf_rate_check(np.arange(5.0), np.zeros(5), np.zeros(5), intermittent(Constant(1.0), Constant(1.0), []))


def test_nmf_roundtrip():
    chi = np.concatenate([-np.logspace(6, -6, 25), [0.0], np.logspace(-6, 6, 25)])
    for S in (1.0, 0.5, 1e-3):
        r = D.nmf_roundtrip_errors(chi, S, 1.2, 0.8, 2)
        assert r["max_rel_error"] < 1e-6 and r["inside"] and r["increasing"]


# =========================================================================== the gain term kappa_dot/kappa
def test_log_rate_smoothness_at_T():
    assert D.kappa_log_rate_smoothness(1).continuous_up_to == -1  # jumps from 1/(T eps) to 0
    j2 = D.kappa_log_rate_smoothness(2)
    assert j2.continuous_up_to == 0 and sp.simplify(j2.first_jump.left + 2 / (D.T**2 * D.eps)) == 0
    assert D.kappa_log_rate_smoothness(3).continuous_up_to == 1
    assert sp.simplify(sp.diff(sp.log(D.kappa_expr(3)), D.t) - D.kappa_log_rate_expr(3)) == 0


def test_log_rate_half_peak_window_h2_closed_form():
    T_, e_ = 4.0, 1e-4
    lo, hi = D.kappa_log_rate_peak_width(T_, e_, 2)
    # 2s/(T(eps + s^2)) = 1/(2 T sqrt(eps))  <=>  s = sqrt(eps) (2 -/+ sqrt(3))
    r = math.sqrt(e_)
    assert hi == pytest.approx(T_ * (1 - r * (2 - math.sqrt(3))), rel=1e-10)
    assert lo == pytest.approx(T_ * (1 - r * (2 + math.sqrt(3))), rel=1e-10)
    lo1, hi1 = D.kappa_log_rate_peak_width(T_, e_, 1)
    assert hi1 == T_ and float(F.kappa_log_rate(lo1, T_, e_, 1)) == pytest.approx(0.5 / (T_ * e_), rel=1e-8)


def test_kappa_derivative_table_has_one_row_per_exponent():
    rows = D.kappa_derivative_table((1, 2, 5)).splitlines()
    assert len(rows) == 5
    assert rows[2].startswith("| 1 | 0 |") and rows[4].startswith("| 5 | 4 |")
    assert r"\frac{120}{T^{5} \varepsilon^{2}}" in rows[4]


def test_homogeneous_solution_meets_7_strictly_and_tends_to_0(case):
    tt = np.linspace(0.05, 60.0, 300)
    d = 1e-6
    Vh = case.V_homogeneous
    dV = (Vh(tt + d) - Vh(tt - d)) / (2 * d)
    rhs = -case.c * Vh(tt) - F.kappa_log_rate(tt, case.T, case.eps, case.h) * Vh(tt)
    np.testing.assert_allclose(dV, rhs, rtol=1e-5, atol=1e-12)  # (7) with rho = 0 ...
    assert np.all(dV < rhs + case.rho)  # ... so strictly with rho > 0
    assert float(Vh(100.0)) < 1e-3 * case.rho / case.c


# =========================================================================== underflow and tables
def test_underflow_intervals_example1_e1():
    ivs = ((8.0, 18.0), (32.0, 42.0))
    out = D.underflow_intervals(ivs, 0.01, 2, 50.0)
    assert len(out) == 3 and out[0][0] == 0.0 and out[-1][1] == 50.0
    for a, b in out:  # S is 0 inside each (1 ms from an edge), positive outside
        mid = 0.5 * (a + b)
        assert float(F.stretch(mid, ivs, 0.01, 2)) == 0.0
        for edge, side in ((a, -1), (b, 1)):
            if 0 < edge < 50:
                assert float(F.stretch(edge + side * 1e-3, ivs, 0.01, 2)) > 0.0
                assert float(F.stretch(edge - side * 1e-3, ivs, 0.01, 2)) == 0.0
    fig1 = D.underflow_intervals(FIG1, 0.01, 2, 8.0)  # Fig. 1's short gap never underflows; the ends do
    assert len(fig1) == 2 and fig1[0][0] == 0.0 and fig1[0][1] < 2.0 and fig1[1][0] > 6.0 and fig1[1][1] == 8.0
    assert D.underflow_intervals((), 0.01, 2, 5.0) == ((0.0, 5.0),)


def test_fall_times_table_and_smoothness_table():
    tab = D.fall_times_table(FIG1, (0.01, 0.03), (2,), 0.01).splitlines()
    assert len(tab) == 2 + 4
    assert "| 0.0117 | 0.0365 |" in tab[3]
    tq = D.fall_times_table(FIG1, (0.01,), (1, 3), 0.01).splitlines()
    assert "$2n = 2$" in tq[0] and "$2n = 6$" in tq[0]
    sm = D.stretch_smoothness_table(FIG1, 0.01, 2).splitlines()
    assert len(sm) == 2 + 4 and "| 0 | -400 |" in sm[3] and "| 3 |" in sm[2]
