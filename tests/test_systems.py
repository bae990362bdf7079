"""pptc.systems: the plant (1), Examples 1 (48) and 2 (49), reference signals."""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from pptc.core.systems import (EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, HighOrderSystem, PiecewiseReference,
                          SumOfSines, example1, example2)


def test_rhs_is_system_1_with_sign_preserving_powers(rng):
    sys4 = HighOrderSystem(
        f=(lambda x: 0.1 * x[0], lambda x: -x[0] * x[1], lambda x: math.sin(x[2]), lambda x: -x[3]),
        g=(lambda x: 1.0, lambda x: 2.0 + x[0] ** 2, lambda x: 0.5, lambda x: 3.0),
        p=(1, 3, "5/3", Fraction(7, 5)),
        name="four",
    )
    assert sys4.n == 4
    assert sys4.p == (Fraction(1), Fraction(3), Fraction(5, 3), Fraction(7, 5))
    for _ in range(50):
        x = rng.uniform(-3, 3, 4)
        u = rng.uniform(-3, 3)
        expect = [
            0.1 * x[0] + x[1],
            -x[0] * x[1] + (2.0 + x[0] ** 2) * x[2] ** 3,
            math.sin(x[2]) + 0.5 * np.cbrt(x[3]) ** 5,  # the real x^{5/3}
            -x[3] + 3.0 * np.sign(u) * abs(u) ** 1.4,
        ]
        np.testing.assert_allclose(sys4.rhs(x, u), expect, rtol=1e-13, atol=1e-15)


def test_example1_rhs(rng):
    s = example1()
    assert s.n == 2 and s.p == (1, 3) and s.g_lower == 1.0
    for _ in range(20):
        x1, x2, u = rng.uniform(-4, 4, 3)
        np.testing.assert_allclose(s.rhs([x1, x2], u),
                                   [x1 * math.exp(-0.5 * x1) + x2, -3 * x1 - 0.5 * x2 + u**3], rtol=1e-13)
    s11 = example1(1, 1)
    assert s11.rhs([1.0, 2.0], -2.0) == pytest.approx([math.exp(-0.5) + 2.0, -3 - 1 - 2.0])


def test_example2_rhs(rng):
    s = example2()
    assert s.n == 3 and s.p == (1, 1, 1)
    E, P, S, Lm, KB, R = 10.0, 1.0, 1.0, 0.05, 0.5, 0.5
    for _ in range(20):
        x1, x2, x3, u = rng.uniform(-3, 3, 4)
        expect = [x2,
                  E / P * math.sin(x1) - S / P * x2 + 0.1 / P * x1 * math.sin(x2) + x3 / P,
                  KB / Lm * x2 - R / Lm * x3 + (1 + x1**2) / Lm * u]
        np.testing.assert_allclose(s.rhs([x1, x2, x3], u), expect, rtol=1e-13, atol=1e-13)
    assert min(s.g_values([0.0, 0.0, 0.0])) >= 1.0  # Assumption 2 with g_lower = 1


@pytest.mark.parametrize("kw, match", [
    (dict(f=(lambda x: 0.0,) * 2, g=(lambda x: 1.0,), p=(1, 1)),
     r"`f`, `g` and `p` must have one entry per state; got 2, 1, 2\."),
    (dict(f=(lambda x: 0.0,) * 2, g=(lambda x: 1.0,) * 2, p=(1,)),
     r"`f`, `g` and `p` must have one entry per state; got 2, 2, 1\."),
    (dict(f=(), g=(), p=()), r"`f`, `g` and `p` must have one entry per state; got 0, 0, 0\."),
    (dict(f=(lambda x: 0.0, 3.0), g=(lambda x: 1.0,) * 2, p=(1, 1)), r"`f\[1\]` must be callable; got 3\.0\."),
    (dict(f=(lambda x: 0.0,) * 2, g=(1.0, lambda x: 1.0), p=(1, 1)), r"`g\[0\]` must be callable; got 1\.0\."),
    (dict(f=(lambda x: 0.0,) * 2, g=(lambda x: 1.0,) * 2, p=(1, 2)),
     r"`p\[1\]` must be a ratio of odd integers \(odd numerator and denominator\); got p\[1\]=2\."),
    (dict(f=(lambda x: 0.0,) * 2, g=(lambda x: 1.0,) * 2, p=("4/3", 1)),
     r"`p\[0\]` must be a ratio of odd integers \(odd numerator and denominator\); got p\[0\]='4/3'\."),
    (dict(f=(lambda x: 0.0,) * 2, g=(lambda x: 1.0,) * 2, p=(1, 0.5)),
     r"`p\[1\]` must be at least 1 \(q1 >= q2 in \(1\)\); got p\[1\]=0\.5\."),
])
def test_bad_systems(kw, match):
    with pytest.raises(ValueError, match=match):
        HighOrderSystem(**kw)


# --------------------------------------------------------------------------- references
@pytest.mark.parametrize("ref", [EXAMPLE1_REFERENCE, SumOfSines((0.5,), (1.0,)), SumOfSines((1, -2, 0.3), (0.1, 2, 7))])
def test_sum_of_sines_derivative(ref):
    t = np.linspace(0, 30, 601)
    y, yd = ref.values(t)
    step = 1e-6
    fd = (ref.values(t + step)[0] - ref.values(t - step)[0]) / (2 * step)
    np.testing.assert_allclose(yd, fd, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(y, sum(a * np.sin(w * t) for a, w in zip(ref.amps, ref.freqs)), rtol=1e-14, atol=1e-15)


def test_example1_reference_is_printed_signal():
    t = np.linspace(0, 50, 11)
    y, _ = EXAMPLE1_REFERENCE.values(t)
    np.testing.assert_allclose(y, np.sin(0.5 * t) + 1.5 * np.sin(0.25 * t), rtol=1e-14, atol=1e-15)


def test_example2_reference_continuous_with_derivative_jumps():
    ref = EXAMPLE2_REFERENCE
    assert ref.breaks == (2 * math.pi, 6 * math.pi)
    for b, (left_rate, right_rate) in zip(ref.breaks, ((1.0, 0.5), (0.5, 1.0))):
        d = 1e-9
        (yl, dl), (yr, dr) = ref(b - d), ref(b + d)
        assert yl == pytest.approx(yr, abs=1e-8)  # sin vanishes at 2 pi and 6 pi
        assert dl == pytest.approx(left_rate, rel=1e-8) and dr == pytest.approx(right_rate, rel=1e-8)
    assert ref(3 * math.pi + 0.5)[0] == pytest.approx(0.5 * math.sin(3 * math.pi + 0.5))
    assert ref(1.0)[0] == pytest.approx(math.sin(1.0)) and ref(20.0)[0] == pytest.approx(math.sin(20.0))


def test_reference_bad_input():
    with pytest.raises(ValueError, match=r"`amps` and `freqs` must be non-empty and of equal length"):
        SumOfSines((1.0,), (1.0, 2.0))
    with pytest.raises(ValueError, match=r"`amps` and `freqs` must be non-empty"):
        SumOfSines((), ())
    with pytest.raises(ValueError, match=r"`pieces` must have one more entry than `breaks`"):
        PiecewiseReference((SumOfSines((1.0,), (1.0,)),), (1.0,))
