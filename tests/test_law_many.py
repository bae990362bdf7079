"""The vectorised recomputation of a run's signals (PPTC.law_many and the pieces it uses) against the scalar law.

simulate() recomputes every signal after the solve with ``PPTC.law_many`` (all samples at once)
instead of calling ``law(..., full=True)`` per sample; these tests pin that the two agree to
~1e-12 on every scenario run, piece by piece (S_i, boundaries, references, the fuzzy basis), and
that the simulator falls back to the scalar law wherever the vectorised one cannot be trusted.
"""
from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

from pptc import PPTC, Constant, Custom, ExpApproach, FunctionReference, Hyperbolic, PiecewiseReference, Sinusoid
from pptc import SumOfSines, intermittent, simulate
from pptc.core.fuzzy import FuzzyBasis
from pptc.paper.scenarios import RUNS

sim = importlib.import_module("pptc.sim.simulate")
RTOL = 1e-12
KEYS_1 = ("u", "yd", "yd_dot", "kappa")
KEYS_N = ("z", "alpha", "Lambda", "chi", "eta", "Hm", "mu", "S", "dtheta")


def _close(a, b):
    return a == b or (a != a and b != b) or abs(a - b) <= RTOL * max(1.0, abs(a))


@pytest.mark.parametrize("name", [n for n, r in RUNS.items() if r.controller in ("pptc", "ref20")])
def test_law_many_equals_the_scalar_law_on_every_scenario_run(name):
    run = RUNS[name]
    ctrl = run.build()
    res = simulate(ctrl, run.x0, min(run.t_final, 20.0))
    t, X, TH = res.t, res.x, res.theta
    many = ctrl.law_many(t, X, TH)
    for k in range(0, t.size, max(1, t.size // 150)):
        s = ctrl.law(float(t[k]), X[:, k].tolist(), TH[:, k].tolist(), full=True)
        for key in KEYS_1:
            assert _close(s[key], many[key][k]), (name, key, k, s[key], many[key][k])
        for key in KEYS_N:
            for i in range(ctrl.n):
                assert _close(s[key][i], many[key][i, k]), (name, key, i, k, s[key][i], many[key][i, k])
        for i, con in enumerate(ctrl.constraints):
            if s["bounds"][i] is not None:  # where S_i > 0 the scalar law reports the bounds it used
                assert all(_close(a, b[k]) for a, b in zip(s["bounds"][i], many["bounds"][i])), (name, i, k)


def test_the_pieces_agree_with_their_scalar_versions(rng):
    t = np.concatenate([rng.uniform(0, 60, 300), [0.0, 2.0, 3.0, 5.0, 6.0, 8.0, 18.0, 32.0, 42.0]])
    for b in (Constant(2.0), Sinusoid(1.0, 0.2, 1.0, 5.0), ExpApproach(1.0, 0.9, 2.0, 0.3), Hyperbolic(0.15, 3.5, 1.0)):
        v, r = b.values(t)
        ref = np.array([b(float(s)) for s in t])
        np.testing.assert_allclose(v, ref[:, 0], rtol=1e-14, atol=0)
        np.testing.assert_allclose(r, ref[:, 1], rtol=1e-14, atol=1e-300)
    for con in (intermittent(Constant(1.0), Constant(1.0), [(2, 3), (5, 6)], 0.01, 2),
                intermittent(Constant(1.0), Constant(1.0), [(8, 18), (32, 42)], (0.01, 0.02, 0.03), 3),
                intermittent(Constant(1.0), Constant(1.0), [(1, math.inf)], 0.01, 2)):
        np.testing.assert_allclose(con.S_many(t), [con.S(float(s))[0] for s in t], rtol=1e-14, atol=0)
        # the same underflow to exactly 0 far from the intervals, so the law takes the same branch
        np.testing.assert_array_equal(con.S_many(t) == 0.0, [con.S(float(s))[0] == 0.0 for s in t])
    refs = (SumOfSines((1.0, 1.5), (0.5, 0.25)), SumOfSines((0.3,), (2.0,), offset=0.5, phases=(0.4,)),
            PiecewiseReference((SumOfSines((1.0,), (1.0,)), SumOfSines((0.5,), (1.0,)), SumOfSines((1.0,), (1.0,))),
                               (2 * math.pi, 6 * math.pi)),
            FunctionReference(math.sin, math.cos, "sin"))
    for ref in refs:
        y, yd = ref.values(t)
        want = np.array([ref(float(s)) for s in t])
        np.testing.assert_allclose(y, want[:, 0], rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(yd, want[:, 1], rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("basis", [FuzzyBasis(), FuzzyBasis(width=(1.0, 2.0, 3.0, 2.0, 1.0, 0.5, 4.0)),
                                   FuzzyBasis(levels=(-1.0, 0.5, 4.0), width=0.7)])
def test_the_fuzzy_norm_from_sums_and_vectorised(basis, rng):
    Z = rng.normal(0, 3, (200, 4))
    scalar = np.array([basis.norm2(list(z)) for z in Z])
    sums = np.array([basis.norm2_sums(float(z.sum()), float((z * z).sum()), 4) for z in Z])
    many = basis.norm2_many(Z.sum(axis=1), (Z * Z).sum(axis=1), 4)
    np.testing.assert_allclose(sums, scalar, rtol=1e-13)
    np.testing.assert_allclose(many, scalar, rtol=1e-13)
    from pptc.core.fuzzy import basis_norm2

    ref = basis_norm2(Z, basis.centres(4), basis.widths)  # the reference version of Lemma 2
    np.testing.assert_allclose(many, ref, rtol=1e-12)


def test_the_simulator_gives_the_same_result_either_way(monkeypatch):
    """Every array of a result recomputed with law_many equals the sample-by-sample recomputation to ~1e-12
    (statuses, messages and solver counts identical)."""
    for name in ("fig3-variant", "fig7-case1", "fig8", "fig12", "fig3"):
        run = RUNS[name]
        a = run.simulate()
        monkeypatch.setattr(sim._Rows, "_add_many", lambda self, t, Y: False)
        b = run.simulate()
        monkeypatch.undo()
        assert (a.status, a.message, a.nfev, a.t_final) == (b.status, b.message, b.nfev, b.t_final), name
        for key in ("x", "theta", "u", "yd", "e1", "z", "alpha", "chi", "S", "lo", "hi", "L", "H", "Hm", "kappa",
                    "g", "xdot", "yd_dot", "Ldot", "Hdot"):
            x, y = getattr(a, key), getattr(b, key)
            np.testing.assert_array_equal(np.isfinite(x), np.isfinite(y))
            fin = np.isfinite(y)
            np.testing.assert_allclose(x[fin], y[fin], rtol=1e-10, atol=1e-10, err_msg=f"{name} {key}")


def test_a_non_finite_vectorised_value_falls_back_to_the_scalar_law():
    """Where law_many gives inf (an overflow the scalar law reports as a raised OverflowError), the rows are
    recomputed sample by sample, so the message names the law as before."""
    run = RUNS["fig7-case1"]
    c = run.build()
    t = np.array([0.0, 0.1])
    Y = np.array([[0.5, 0.5], [0.0, 0.0], [0.1, 0.1], [0.1, 1e150]])
    many = c.law_many(t, Y[:2], Y[2:])
    assert not np.isfinite(many["u"][1])
    res, problem = sim._signals(c, t, Y)
    assert problem is not None and problem[0] == 1 and problem[1].startswith("the law (24)-(26) raised OverflowError")


def test_a_subclass_with_its_own_law_is_recomputed_with_that_law():
    run = RUNS["fig7-case1"]
    base = run.build()

    class Shifted(PPTC):
        def law(self, t, x, theta, full=False):
            out = super().law(t, x, theta, full)
            if full:
                out = dict(out, u=out["u"] + 1.0)
            return out

    c = Shifted(base.system, base.params, base.constraints, base.reference)
    res = simulate(c, run.x0, 1.0)
    s = c.law(float(res.t[5]), res.x[:, 5].tolist(), res.theta[:, 5].tolist(), full=True)
    assert res.u[5] == s["u"]  # the subclass's law, not the vectorised PPTC law


def test_user_boundaries_and_references_go_through_their_scalar_calls():
    run = RUNS["fig7-case1"]
    base = run.build()
    h = Custom(lambda t: 0.15 + 3.5 / (t + 1.0), lambda t: -3.5 / (t + 1.0) ** 2, label="funnel")
    ref = FunctionReference(lambda t: math.sin(0.5 * t) + 1.5 * math.sin(0.25 * t),
                            lambda t: 0.5 * math.cos(0.5 * t) + 0.375 * math.cos(0.25 * t), "Example 1's y_d")
    cons = (intermittent(h, h, [(2.0, math.inf)], 0.01), base.constraints[1])
    c = PPTC(base.system, base.params, cons, ref)
    a = simulate(c, run.x0, 4.0)
    b = simulate(base, run.x0, 4.0)
    assert a.status == b.status == "ok"
    # measured: identical (difference 0.0, the same nfev) at rtol 1e-9, 0.9e-6, 1e-6 and 1.1e-6: the user's
    # functions compute the built-in ones' floating-point expressions, so the solver sees the same numbers and
    # takes the same steps; 1e-9 allows for a last-bit difference between the two, far below any solver error
    np.testing.assert_allclose(a.u, b.u, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a.L, b.L, rtol=1e-12, equal_nan=True)
