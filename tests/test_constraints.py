"""pptc.constraints: boundaries L_i, H_i of (2), constraint intervals, Remark 9 presets."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pptc.core import functions as F
from pptc.core.constraints import (Constant, Custom, ExpApproach, Hyperbolic, Sinusoid, StateConstraint,
                              deferred, full_state, funnel, intermittent, unconstrained)

INF = math.inf

BOUNDARIES = [
    Constant(0.7),
    Sinusoid(1.25, -0.1),
    Sinusoid(1.0, 0.2, 1.0, 5.0),
    Sinusoid(3.0, 2.9, 2.5, -1.0),
    ExpApproach(1.0, 1.0, 2.0, 0.3),
    ExpApproach(8.0, 7.2, 2.0, 0.3),
    Hyperbolic(0.15, 3.5, 1.0),
    Custom(lambda t: 2.0 + math.cos(t), lambda t: -math.sin(t), "2 + cos t"),
]


@pytest.mark.parametrize("b", BOUNDARIES, ids=lambda b: b.describe())
def test_boundary_rate_is_derivative_of_value(b):
    t = np.linspace(0.0, 20.0, 401)[1:]
    step = 1e-6
    val, rate = b.values(t)
    fd = (b.values(t + step)[0] - b.values(t - step)[0]) / (2 * step)
    # central differences, step 1e-6, on O(1) smooth functions: error ~ 1e-10
    np.testing.assert_allclose(rate, fd, rtol=1e-6, atol=1e-8)
    for s, v, r in zip(t[::40], val[::40], rate[::40]):
        assert b(float(s)) == (pytest.approx(v, rel=1e-15), pytest.approx(r, rel=1e-15, abs=1e-300))


def test_boundary_known_values():
    assert Constant(0.7)(3.0) == (0.7, 0.0)
    v, r = Sinusoid(1.0, 0.2, 1.0, 5.0)(2.0)  # 1 + 0.2 sin(5 + t)
    assert v == pytest.approx(1 + 0.2 * math.sin(7.0)) and r == pytest.approx(0.2 * math.cos(7.0))
    v, r = ExpApproach(1.0, 1.0, 2.0, 0.3)(10.0)  # H_2 = 1 - 2^{-0.3 t}
    assert v == pytest.approx(1 - 2 ** (-3.0)) and r == pytest.approx(2 ** (-3.0) * 0.3 * math.log(2))
    assert ExpApproach(1.0, 1.0, 2.0, 0.3)(0.0)[0] == 0.0  # the printed H_2(0) = 0
    v, r = Hyperbolic(0.15, 3.5, 1.0)(0.0)  # funnel 0.15 + 3.5/(t+1)
    assert v == pytest.approx(3.65) and r == pytest.approx(-3.5)


@pytest.mark.parametrize("b", BOUNDARIES[:7], ids=lambda b: b.describe())
def test_boundaries_positive_for_t_positive(b):
    t = np.linspace(1e-3, 100.0, 20001)
    assert np.all(b.values(t)[0] > 0)


# --------------------------------------------------------------------------- bad boundaries
@pytest.mark.parametrize("make, match", [
    (lambda: Constant(0), r"a constraint boundary must be positive; got c=0\."),
    (lambda: Constant(-1), r"a constraint boundary must be positive; got c=-1\."),
    (lambda: Constant(math.nan), r"`c` must be a finite number; got c=nan\."),
    (lambda: Sinusoid(1.0, 1.0), r"must stay positive \(\|amp\| < offset\); got offset=1\.0, amp=1\.0\."),
    (lambda: Sinusoid(1.0, -1.5), r"must stay positive \(\|amp\| < offset\); got offset=1\.0, amp=-1\.5\."),
    (lambda: Sinusoid(-1.0, 0.5), r"got offset=-1\.0, amp=0\.5\."),
    (lambda: ExpApproach(1.0, 1.5), r"needs offset > 0, amp <= offset, base > 1 and rate > 0; got offset=1\.0, amp=1\.5"),
    (lambda: ExpApproach(1.0, 0.5, base=1.0), r"got offset=1\.0, amp=0\.5, base=1\.0, rate=0\.3"),
    (lambda: Hyperbolic(0.0, 3.5), r"a Hyperbolic boundary needs offset > 0, amp >= 0 and shift > 0; got offset=0\.0"),
    (lambda: Hyperbolic(0.15, 3.5, 0.0), r"got offset=0\.15, amp=3\.5, shift=0\.0"),
])
def test_bad_boundaries(make, match):
    with pytest.raises(ValueError, match=match):
        make()


# --------------------------------------------------------------------------- intervals
L0, H0 = Constant(1.0), Constant(1.0)


@pytest.mark.parametrize("intervals, match", [
    (((5, 6), (2, 3)), r"`intervals` must be ordered and disjoint; intervals\[1\]=\(2, 3\) starts before "
                       r"the previous one ends at 6\.0"),
    (((2, 5), (4, 6)), r"`intervals` must be ordered and disjoint; intervals\[1\]=\(4, 6\) starts before "
                       r"the previous one ends at 5\.0"),
    (((3, 2),), r"`intervals\[0\]` has t_e < t_s; got \(3, 2\)"),
    (((1, 2), (4, 3)), r"`intervals\[1\]` has t_e < t_s; got \(4, 3\)"),
    (((-1, 2),), r"`intervals\[0\]` needs a finite t_s >= 0; got \(-1, 2\)"),
    (((INF, INF),), r"`intervals\[0\]` needs a finite t_s >= 0"),
    (((1, math.nan),), r"`intervals\[0\]` needs a finite t_s >= 0"),
    (((1, 2, 3),), r"`intervals\[0\]` must be a pair \(t_s, t_e\); got \(1, 2, 3\)"),
    (((0, INF), (5, 6)), r"`intervals` must be ordered and disjoint; intervals\[1\]=\(5, 6\)"),
])
def test_bad_intervals(intervals, match):
    with pytest.raises(ValueError, match=match):
        StateConstraint(L0, H0, intervals)


@pytest.mark.parametrize("kw, match", [
    (dict(sigma=0.0), r"`sigma` must be positive and finite; got sigma=0\.0"),
    (dict(sigma=(0.01, -0.02, 0.01)), r"`sigma` must be positive and finite; got sigma=\(0\.01, -0\.02, 0\.01\)"),
    (dict(q=0), r"`q` must be a positive integer; got q=0"),
    (dict(q=1.5), r"`q` must be a positive integer; got q=1\.5"),
    (dict(q=True), r"`q` must be a positive integer; got q=True"),
])
def test_bad_stretch_parameters(kw, match):
    with pytest.raises(ValueError, match=match):
        StateConstraint(L0, H0, ((2, 3), (5, 6)), **kw)


def test_intervals_need_both_boundaries():
    with pytest.raises(ValueError, match=r"needs both `lower` \(L_i\) and `upper` \(H_i\) boundaries"):
        StateConstraint(None, H0, ((1, 2),))


def test_touching_intervals_and_none_end_accepted():
    c = StateConstraint(L0, H0, ((1, 2), (2, 3), (4, None))).resolved(2)  # q = n = 2
    assert c.intervals == ((1.0, 2.0), (2.0, 3.0), (4.0, INF))
    assert c.ends() == [1.0, 2.0, 3.0, 4.0]
    for t in (1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 100.0):
        assert c.is_active(t)
        assert c.S(t)[0] == 1.0
    for t in (0.5, 3.5):
        assert not c.is_active(t)
        assert 0.0 < c.S(t)[0] < 1.0


# --------------------------------------------------------------------------- Remark 9 presets
def test_full_state_is_one_everywhere():
    c = full_state(L0, H0).resolved(2)  # q = n = 2
    t = np.linspace(0, 100, 1001)
    np.testing.assert_array_equal(c.S_array(t), 1.0)
    assert all(c.S(float(s)) == (1.0, 0.0) for s in t)
    assert c.ends() == [0.0]


def test_deferred_ramps_up_before_t0_and_is_one_after():
    c = deferred(L0, H0, 3.0, sigma=0.01, q=2)
    t = np.linspace(0, 10, 1001)
    S = c.S_array(t)
    assert np.all(np.diff(S[t < 3.0]) >= 0)  # Gamma_1 = -(t - 3)^4/sigma increases to 0
    np.testing.assert_array_equal(S[t >= 3.0], 1.0)
    np.testing.assert_allclose(S[t < 3.0], np.exp(-((t[t < 3.0] - 3.0) ** 4) / 0.01), rtol=1e-12)
    with pytest.raises(ValueError, match=r"`t0` of a deferred constraint must be positive and finite; got t0=0"):
        deferred(L0, H0, 0)
    with pytest.raises(ValueError, match=r"got t0=inf"):
        deferred(L0, H0, INF)


def test_funnel_and_intermittent_presets():
    fun = Hyperbolic(0.15, 3.5, 1.0)
    c0 = funnel(fun, fun).resolved(2)  # q = n = 2
    assert c0.intervals == ((0.0, INF),) and c0.S(0.0) == (1.0, 0.0)
    c2 = funnel(fun, fun, 2.0).resolved(2)
    assert c2.intervals == ((2.0, INF),) and c2.S(0.0)[0] < 1e-60
    c = intermittent(L0, H0, [(8, 18), (32, 42)], 0.01, 2)
    assert c.intervals == ((8.0, 18.0), (32.0, 42.0))
    assert c.is_active(8.0) and c.is_active(18.0) and not c.is_active(25.0) and c.is_active(40.0)
    assert c.ends() == [8.0, 18.0, 32.0, 42.0]


def test_unconstrained_has_no_interval_and_S_zero():
    c = unconstrained(3)
    assert c.intervals == () and not c.active and c.ends() == []
    assert not c.is_active(0.0)
    assert c.S(0.0) == (0.0, 0.0) and c.S(7.0) == (0.0, 0.0)
    assert c.bounds(1.0) == (1.0, 0.0, 1.0, 0.0)


def test_bounds_returns_L_and_H_with_rates():
    lo, hi = Sinusoid(1.0, 0.2, 1.0, 5.0), ExpApproach(1.0, 1.0, 2.0, 0.3)
    c = intermittent(lo, hi, [(8, INF)])
    for t in (0.0, 3.3, 9.0):
        assert c.bounds(t) == (*lo(t), *hi(t))


def test_as_dict_records_intervals_with_none_for_inf():
    c = intermittent(Sinusoid(1.25, -0.1), Sinusoid(1.25, 0.1), [(8, 18), (32, INF)], (0.01, 0.02, 0.03), 2)
    d = c.as_dict()
    assert d["intervals"] == [[8.0, 18.0], [32.0, None]]
    assert d["sigma"] == [0.01, 0.02, 0.03] and d["q"] == 2
    assert d["lower"]["kind"] == "Sinusoid" and d["upper"]["formula"] == "1.25 + 0.1 sin(t)"


def test_stateconstraint_S_matches_stretch_with_per_gap_sigma():
    ivs, sig = ((1.0, 2.0), (3.0, 4.5), (6.0, 7.0)), (0.05, 0.02, 0.04, 0.03)
    c = StateConstraint(L0, H0, ivs, sig, 3)
    t = np.linspace(0, 10, 2001)
    np.testing.assert_allclose([c.S(float(s))[0] for s in t], F.stretch(t, ivs, sig, 3), rtol=1e-12, atol=1e-300)
    # and each gap really uses its own sigma: Gamma at the gap's midpoint is -(half)^{2q}/sigma_j
    assert c.S(2.5)[0] == pytest.approx(math.exp(-(0.5**6) / 0.02), rel=1e-12)
    assert c.S(5.25)[0] == pytest.approx(math.exp(-(0.75**6) / 0.04), rel=1e-12)
    assert c.S(0.5)[0] == pytest.approx(math.exp(-(0.5**6) / 0.05), rel=1e-12)
    assert c.S(7.5)[0] == pytest.approx(math.exp(-(0.5**6) / 0.03), rel=1e-12)
