"""A user's own system is right by default (issue 6, section 3): the exponent of (15) is 2n for the
system a constraint is used with, the fuzzy width is named for every convention, and the common
reference shapes need no subclass."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pptc import (EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, PPTC, Constant, FunctionReference, FuzzyBasis,
                  HighOrderSystem, Hyperbolic, PPTCParams, StateConstraint, SumOfSines, basis, basis_norm2,
                  deferred, example1, full_state, funnel, intermittent, simulate, unconstrained)
from pptc.core import functions as F
from pptc.core.baselines import Ref20, Ref47, Ref47Params


def _plant(n):
    return HighOrderSystem(f=(lambda x: 0.0,) * n, g=(lambda x: 1.0,) * n, p=(1,) * n, name=f"order {n}", g_lower=1.0)


@pytest.mark.parametrize("preset", [
    lambda: intermittent(Constant(1.0), Constant(1.0), [(1, 2)]),
    lambda: full_state(Constant(1.0), Constant(1.0)),
    lambda: deferred(Constant(1.0), Constant(1.0), 1.0),
    lambda: funnel(Hyperbolic(0.5, 2.0), Hyperbolic(0.5, 2.0), 1.0),
    lambda: unconstrained(),
    lambda: StateConstraint(Constant(1.0), Constant(1.0), ((1.0, 2.0),)),
])
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_the_exponent_of_15_is_2n_for_the_system_it_is_used_with(preset, n):
    con = preset()
    assert con.q is None
    ctrl = PPTC(_plant(n), PPTCParams(T=2.0), [con] + [unconstrained()] * (n - 1), SumOfSines((0.5,), (1.0,)))
    assert ctrl.constraints[0].q == n
    if con.intervals:
        t = np.linspace(0.0, 4.0, 401)
        S = np.array([ctrl.constraints[0].S(float(s))[0] for s in t])
        np.testing.assert_allclose(S, F.stretch(t, con.intervals, con.sigma, n), rtol=1e-12, atol=1e-300)
        if con.intervals[0][0] > 0:  # before the first interval: Gamma = -(t - t_s)^{2n}/sigma
            t0 = con.intervals[0][0] - 0.5
            assert ctrl.constraints[0].S(t0)[0] == pytest.approx(math.exp(-(0.5 ** (2 * n)) / 0.01), rel=1e-12)


def test_an_explicit_q_is_kept_and_the_comparison_controllers_resolve_too():
    con = intermittent(Constant(1.0), Constant(1.0), [(1, 2)], 0.01, 2)
    ctrl = PPTC(_plant(4), PPTCParams(T=2.0), [con] + [unconstrained()] * 3, SumOfSines((0.5,), (1.0,)))
    assert ctrl.constraints[0].q == 2
    r20 = Ref20(_plant(3), PPTCParams(T=2.0), [full_state(Constant(1.0), Constant(1.0))] + [unconstrained()] * 2,
                SumOfSines((0.5,), (1.0,)))
    assert r20.constraints[0].q == 3
    assert all(c.q == 3 for c in Ref47(_plant(3), Ref47Params(T=2.0), SumOfSines((0.5,), (1.0,))).constraints)


def test_the_papers_scenarios_pass_q_explicitly():
    """The reproduction does not depend on the default: every constrained state of every run has q = n."""
    from pptc.paper.scenarios import RUNS

    for run in RUNS.values():
        for con in run.constraints:
            assert con.q == run.system.n or not con.intervals, run.name


def test_an_order_4_plant_runs_with_exponent_8():
    fun = Hyperbolic(0.1, 2.0)
    plant = HighOrderSystem(f=(lambda x: 0.1 * math.sin(x[0]), lambda x: -x[1], lambda x: 0.2 * x[0] * x[2],
                               lambda x: -x[3]), g=(lambda x: 1.0,) * 4, p=(1, 3, 1, 1), name="mine")
    ctrl = PPTC(plant, PPTCParams(T=3.0, g_lower=0.5), [funnel(fun, fun, 0.5)] + [unconstrained()] * 3,
                SumOfSines((0.5,), (1.0,)))
    assert ctrl.constraints[0].q == 4 and ctrl.constraints[0]._e == 8
    res = simulate(ctrl, [0.5, 0.0, 0.0, 0.0], 2.0)
    assert res.status == "ok", res.message
    np.testing.assert_allclose(res.S[0], F.stretch(res.t, [(0.5, math.inf)], 0.01, 4), rtol=1e-12, atol=1e-300)


# --------------------------------------------------------------------------- fuzzy basis conventions
def test_fuzzy_width_conventions(rng):
    Z = rng.normal(size=(50, 3))
    lv = np.array([-1.0, 0.0, 2.0])
    c = np.repeat(lv[:, None], 3, axis=1)
    d2 = ((Z[:, None, :] - c) ** 2).sum(axis=-1)

    def mine(den):  # a user's basis exp(-|Z - c|^2 / den), normalised
        e = np.exp(-d2 / den)
        return e / e.sum(axis=-1, keepdims=True)

    for fb, den in ((FuzzyBasis(tuple(lv), 2.0), 4.0), (FuzzyBasis.from_denominator(4.0, levels=tuple(lv)), 4.0),
                    (FuzzyBasis.from_std(1.5, levels=tuple(lv)), 2 * 1.5**2)):
        np.testing.assert_allclose(basis(Z, c, fb.widths), mine(den), rtol=1e-12)
        np.testing.assert_allclose([fb.norm2(list(z)) for z in Z], (mine(den) ** 2).sum(axis=-1), rtol=1e-12)
    assert FuzzyBasis.from_denominator(4.0).width == 2.0 and FuzzyBasis().width == 2.0


def test_per_rule_widths_use_the_general_norm(rng):
    w = (0.5, 1.0, 2.0, 3.0, 1.5, 1.0, 4.0)
    fb = FuzzyBasis(width=w)
    assert fb.width == w and fb.as_dict()["width"] == list(w)
    for d in (1, 3, 5):
        Z = rng.normal(scale=2.0, size=(40, d))
        ref = basis_norm2(Z, fb.centres(d), np.asarray(w))
        np.testing.assert_allclose([fb.norm2(list(z)) for z in Z], ref, rtol=1e-11)
    # one width for all: the closed-form path, unchanged (bit for bit against the formula it has always used)
    one = FuzzyBasis()
    assert one._iw2 == 1.0 / (2.0 * 2.0) and one.as_dict() == {"rules": 7, "centre_levels": list(one.levels),
                                                               "width": 2.0}


# --------------------------------------------------------------------------- references
def test_sum_of_sines_with_offset_and_phases():
    ref = SumOfSines((0.3, 0.2), (1.0, 2.0), offset=0.5, phases=(0.0, math.pi / 2))
    t = np.linspace(0, 10, 101)
    y, yd = ref.values(t)
    np.testing.assert_allclose(y, 0.5 + 0.3 * np.sin(t) + 0.2 * np.cos(2 * t), rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(yd, 0.3 * np.cos(t) - 0.4 * np.sin(2 * t), rtol=1e-13, atol=1e-14)
    assert ref.check(10.0) is None
    assert SumOfSines((), (), offset=2.0)(3.0) == (2.0, 0.0)
    assert ref.describe() == "0.5 + 0.3 sin(1t) + 0.2 sin(2t + 1.5708)"


def test_example_references_unchanged():
    t = np.linspace(0, 50, 5001)
    np.testing.assert_array_equal(EXAMPLE1_REFERENCE.values(t)[0],
                                  [math.sin(0.5 * s) + 1.5 * math.sin(0.25 * s) for s in t])
    assert EXAMPLE1_REFERENCE.offset == 0.0 and EXAMPLE1_REFERENCE.phases is None
    assert EXAMPLE1_REFERENCE.describe() == "1 sin(0.5t) + 1.5 sin(0.25t)"
    assert EXAMPLE2_REFERENCE(1.0) == (math.sin(1.0), math.cos(1.0))


def test_function_reference_from_two_callables_runs():
    ref = FunctionReference(lambda t: 0.5 + 0.3 * math.sin(t), lambda t: 0.3 * math.cos(t), "0.5 + 0.3 sin t")
    res = simulate(PPTC(example1(), PPTCParams(T=1.0, g_lower=0.1), None, ref), (0.5, 0.0), 2.0)
    assert res.status == "ok" and res.verdict().startswith("ok; tracks")
    np.testing.assert_allclose(res.yd, 0.5 + 0.3 * np.sin(res.t), rtol=1e-14)
    np.testing.assert_allclose(res.yd_dot, 0.3 * np.cos(res.t), rtol=1e-14, atol=1e-15)
