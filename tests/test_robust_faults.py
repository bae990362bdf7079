"""simulate always returns a status (issue 6, section 1): a fault of the user's f_i, g_i, y_d or a
boundary (value or rate), raised (any type) or returned (NaN, inf), at t = 0 or mid-run, ends the run
with status 'failed' and a message naming the function, the time and the state; no 'ok' result
holds a non-finite number; Assumption 2 is checked along the run."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from pptc import (EXAMPLE1_REFERENCE, PPTC, Constant, Custom, FunctionReference, HighOrderSystem, PPTCParams,
                  SumOfSines, example1, funnel, intermittent, simulate, unconstrained)
from pptc.sim.interop import simulate_iosys
from pptc.sim.simulate import FINITE_SIGNALS, _signals

EX1 = example1()
F1, F2 = EX1.f
G1, G2 = EX1.g
FUN_V = lambda t: 0.15 + 3.5 / (t + 1.0)  # noqa: E731
FUN_R = lambda t: -3.5 / (t + 1.0) ** 2  # noqa: E731
X0 = (0.5, 0.0)


class MyError(Exception):
    pass


def ctrl(f=(F1, F2), g=(G1, G2), ref=EXAMPLE1_REFERENCE, lower=None, upper=None, g_lower=1.0, design=0.1):
    cons = [funnel(lower or Custom(FUN_V, FUN_R), upper or Custom(FUN_V, FUN_R)), unconstrained()]
    return PPTC(HighOrderSystem(f, g, (1, 3), g_lower=g_lower), PPTCParams(T=1.0, g_lower=design), cons, ref)


KINDS = {"RuntimeError": RuntimeError("r"), "KeyError": KeyError("k"), "MyError": MyError("mine"),
         "nan": math.nan, "inf": math.inf}


def _bad(kind):
    v = KINDS[kind]
    if isinstance(v, BaseException):
        def out(*a):
            raise type(v)(*v.args)
        return out
    return lambda *a: v


def state_fault(base, kind, when):
    """Fails everywhere (t0), or where x_1 > 1.5 (mid-run: x_1 follows y_d up to 1.5 near t = 1.7 s)."""
    bad = _bad(kind)
    return lambda x: bad(x) if when == "t0" or x[0] > 1.5 else base(x)


def time_fault(base, kind, when):
    bad = _bad(kind)
    return lambda t: bad(t) if when == "t0" or t > 1.0 else base(t)


TARGETS = {
    "f_1": (lambda k, w: ctrl(f=(state_fault(F1, k, w), F2)), "f_1"),
    "f_2": (lambda k, w: ctrl(f=(F1, state_fault(F2, k, w))), "f_2"),
    "g_1": (lambda k, w: ctrl(g=(state_fault(G1, k, w), G2)), "g_1"),
    "g_2": (lambda k, w: ctrl(g=(G1, state_fault(G2, k, w))), "g_2"),
    "y_d": (lambda k, w: ctrl(ref=FunctionReference(time_fault(lambda t: EXAMPLE1_REFERENCE(t)[0], k, w),
                                                    lambda t: EXAMPLE1_REFERENCE(t)[1])), "the reference y_d"),
    "dy_d/dt": (lambda k, w: ctrl(ref=FunctionReference(lambda t: EXAMPLE1_REFERENCE(t)[0],
                                                        time_fault(lambda t: EXAMPLE1_REFERENCE(t)[1], k, w))),
                "the reference y_d"),
    "L_1": (lambda k, w: ctrl(lower=Custom(time_fault(FUN_V, k, w), FUN_R)), "the lower boundary L_1 of constraint 1"),
    "L_1 rate": (lambda k, w: ctrl(lower=Custom(FUN_V, time_fault(FUN_R, k, w))),
                 "the lower boundary L_1 of constraint 1"),
    "H_1": (lambda k, w: ctrl(upper=Custom(time_fault(FUN_V, k, w), FUN_R)), "the upper boundary H_1 of constraint 1"),
    "H_1 rate": (lambda k, w: ctrl(upper=Custom(FUN_V, time_fault(FUN_R, k, w))),
                 "the upper boundary H_1 of constraint 1"),
}


@pytest.mark.parametrize("when", ["t0", "mid"])
@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("target", list(TARGETS))
def test_every_fault_of_a_user_function_is_a_status_naming_it(target, kind, when):
    make, who = TARGETS[target]
    res = simulate(make(kind, when), X0, 3.0)  # never raises
    assert res.status == "failed", res.message
    assert res.message.startswith(who), res.message
    what = {"nan": "returned nan", "inf": "returned inf"}.get(kind, f"raised {kind}")
    if target in ("L_1 rate", "H_1 rate") and kind in ("nan", "inf"):
        assert "(its rate) " + what in res.message, res.message
    elif target in ("y_d", "dy_d/dt", "L_1", "H_1") or kind not in ("nan", "inf"):
        assert what in res.message or "returned (" in res.message, res.message
    assert re.search(r"t = [\d.e+-]+ s", res.message), res.message
    if when == "t0":
        assert "at t = 0 s" in res.message and res.nfev == 0 and res.t_final == 0.0
    if target in ("f_1", "f_2", "g_1", "g_2"):
        assert "x = [" in res.message  # the state where it failed
        if when == "mid":
            assert res.t_final > 0 and res.t.size > 1  # the samples before the fault are kept
            assert res.t[-1] <= res.t_final
    m = res.metrics()
    assert m["complete"] is False and m["tracks"] is None and m["horizon"] == [0.0, res.t_final]


@pytest.mark.parametrize("which", ["reference", "boundary"])
def test_a_fault_between_the_check_points_is_found_where_the_solver_evaluates(which):
    """Neither the checks before the run (reference at 7 points, boundaries every 1 ms) see a fault on
    (1.0002, 1.0008); the right-hand side does, with max_step small enough to evaluate there."""
    window = lambda t: 1.0002 < t < 1.0008  # noqa: E731

    def value(t):
        if window(t):
            raise MyError("window")
        return FUN_V(t) if which == "boundary" else EXAMPLE1_REFERENCE(t)[0]

    if which == "reference":
        c = ctrl(ref=FunctionReference(value, lambda t: EXAMPLE1_REFERENCE(t)[1]))
    else:
        c = ctrl(upper=Custom(value, FUN_R))
    res = simulate(c, X0, 1.1, max_step=1e-4)
    assert res.status == "failed"
    who = "the reference y_d" if which == "reference" else "the upper boundary H_1 of constraint 1"
    assert res.message.startswith(f"{who} raised MyError: 'window'") or res.message.startswith(f"{who} raised MyError"), \
        res.message
    t = float(re.search(r"at t = ([\d.]+) s", res.message).group(1))
    assert 1.0002 < t < 1.0008 and "x = [" in res.message
    assert res.t_final == pytest.approx(t, rel=1e-5) and res.t[-1] < res.t_final


def test_a_user_function_that_returns_a_non_number_is_named():
    for bad, shown in ((None, "None (a NoneType)"), ("1.0", "'1.0' (a str)"), (1j, "1j (a complex)")):
        res = simulate(ctrl(f=(F1, lambda x, bad=bad: bad)), X0, 1.0)
        assert res.status == "failed" and res.message.startswith(f"f_2 returned {shown}, not a real number"), res.message
    res = simulate(ctrl(ref=lambda t: math.sin(t)), X0, 1.0)
    assert res.status == "failed" and "it must return the pair (y_d, dy_d/dt)" in res.message


def test_signal_recomputation_is_guarded():
    """An overflow or a user exception while the signals are recomputed is a status, never an exception."""
    c = ctrl()
    t = np.array([0.0, 0.1])
    Y = np.array([[0.5, 0.5], [0.0, 0.0], [0.1, 0.1], [0.1, 1e150]])  # Theta_hat_2 = 1e150: phi_2 = Psi^4 overflows
    res, problem = _signals(c, t, Y)
    assert problem is not None and problem[0] == 1 and res.t.size == 1
    assert problem[1].startswith("the law (24)-(26) raised OverflowError")
    # through simulate: a law that overflows only when the signals are recomputed (full=True) from t = 0.5 s on
    class Overflowing(PPTC):
        def law(self, t, x, theta, full=False):
            if full and t >= 0.5:
                raise OverflowError("in the recomputation")
            return super().law(t, x, theta, full)

    c = ctrl()
    res = simulate(Overflowing(c.system, c.params, c.constraints, c.reference), X0, 1.0)
    assert res.status == "failed", res.message
    assert res.message == ("recomputing the signals after the solve failed at t = 0.5 s: the law (24)-(26) raised "
                           "OverflowError: in the recomputation; the samples before t = 0.5 s are kept."), res.message
    assert res.t[-1] < 0.5 and res.t_final == 0.5 and np.all(np.isfinite(res.u))
    assert res.metrics()["horizon"] == [0.0, 0.5] and res.verdict() == "failed at t = 0.5 s; metrics over [0, 0.5] s only"


def _assert_finite_ok(res):
    if res.status != "ok":
        return
    for key in FINITE_SIGNALS:
        assert np.all(np.isfinite(np.asarray(getattr(res, key), float))), key
    for k, v in res.metrics().items():
        assert not (isinstance(v, float) and not math.isfinite(v)), k


def test_no_ok_result_holds_a_non_finite_number(rng):
    """Random design values, initial states and constraints: a status always; an ok result is finite."""
    statuses = set()
    for _ in range(12):
        p = PPTCParams(T=float(rng.uniform(0.5, 3)), c=float(10 ** rng.uniform(-1, 2)), a=float(10 ** rng.uniform(-1, 1)),
                       r=float(10 ** rng.uniform(0, 2)), g_lower=float(10 ** rng.uniform(-1.5, 0)),
                       theta0=float(rng.uniform(0, 1)))
        b = float(rng.uniform(0.3, 3))
        cons = [intermittent(Constant(b), Constant(b), [(float(rng.uniform(0, 2)), math.inf)]), unconstrained()]
        c = PPTC(EX1, p, cons, SumOfSines((float(rng.uniform(0.2, 1)),), (float(rng.uniform(0.2, 2)),)))
        x0 = tuple(float(v) for v in rng.uniform(-2, 2, 2))
        res = simulate(c, x0, 2.0)
        assert res.status in ("ok", "boundary", "infeasible", "failed") and res.message
        statuses.add(res.status)
        _assert_finite_ok(res)
    assert "ok" in statuses


# --------------------------------------------------------------------------- Assumption 2 along the run
def test_a_negative_g_is_named_not_called_a_finite_escape():
    res = simulate(ctrl(g=(lambda x: -1.0, G2), g_lower=None), X0, 3.0)
    assert res.status == "failed"
    assert res.message.startswith("g_1(x) = -1 is not positive at t = 0 s (x = [0.5 0. ]): Assumption 2 needs g_i > 0")


def test_g_zero_is_not_ok():
    res = simulate(ctrl(g=(G1, lambda x: 0.0), g_lower=None), X0, 2.0)
    assert res.status == "failed" and res.message.startswith("g_2(x) = 0 is not positive at t = 0 s")
    assert re.search(r"the run (itself reached t = 2 s|stopped at t = [\d.]+ s)\.$", res.message), res.message


def test_g_that_changes_sign_mid_run_stops_the_run_quickly():
    """Chattering where g_1 changes sign would run until max_nfev: g_i is checked every 20000 evaluations."""
    res = simulate(ctrl(g=(lambda x: -1.0 if x[0] > 0.8 else 1.0, G2), g_lower=None), X0, 3.0)
    assert res.status == "failed" and res.message.startswith("g_1(x) = -1 is not positive at t = "), res.message
    assert res.nfev < 200_000


def test_g_below_the_design_g_lower_is_a_warning():
    res = simulate(ctrl(g=(G1, lambda x: 0.05), g_lower=None, design=0.1), X0, 2.0)
    assert res.status == "ok"
    assert len(res.warnings) == 1 and res.warnings[0].startswith("g_2(x) fell below the design g_lower = 0.1 of (25)")
    assert res.message == "ok; warning: " + res.warnings[0] + "."
    assert "; warning: g_2(x) fell below" in res.verdict()
    assert res.metrics()["warnings"] == res.warnings
    np.testing.assert_array_equal(res.g[1], 0.05)


def test_scenario_g_lower_below_the_true_bound_gives_no_warning():
    """Example 2's design g_lower 0.5 lies below its true bound 1: no warning, message 'ok' as before."""
    from pptc.paper.scenarios import RUNS

    res = RUNS["fig12"].simulate()
    assert res.status == "ok" and res.warnings == [] and res.message == "ok"
    assert np.all(res.g >= 1.0) and RUNS["fig12"].build().g_lower == 0.5


# --------------------------------------------------------------------------- boundary data
def test_custom_rate_checked_numerically():
    with pytest.raises(ValueError, match=r"`constraints\[0\]`: the rate of the upper boundary H_1 of constraint 1 "
                                         r"\('custom'\) is not the derivative of its value: at t = [\d.]+ s it is 0\.0, "
                                         r"the central difference"):
        simulate(ctrl(upper=Custom(FUN_V, lambda t: 0.0)), X0, 3.0)
    with pytest.raises(ValueError, match=r"`reference`: the derivative dy_d/dt of the reference y_d is not the "
                                         r"derivative of its value"):
        simulate(ctrl(ref=FunctionReference(math.sin, math.sin)), X0, 3.0)
    assert Custom(FUN_V, FUN_R).check(5.0) is None
    assert "is not the derivative" in Custom(FUN_V, lambda t: 1.0).check(5.0)
    assert FunctionReference(math.sin, math.cos).check(5.0) is None


def test_custom_rate_nan_is_noticed():
    res = simulate(ctrl(lower=Custom(FUN_V, lambda t: math.nan if t > 2 else FUN_R(t))), X0, 3.0)
    assert res.status == "failed"
    assert res.message.startswith("the lower boundary L_1 of constraint 1 (its rate) returned nan at t = 2.001 s")


def test_boundary_negative_between_the_output_samples_is_refused():
    dip = Custom(lambda t: -1.0 if abs(t - 1.505) < 0.002 else 4.0, lambda t: 0.0)  # between 1.50 and 1.51
    with pytest.raises(ValueError, match=r"`constraints\[0\]`: the boundary L_1\(t\) must be positive where its "
                                         r"constraint is active; got L_1\(1\.50\d\) = -1\.0"):
        simulate(ctrl(lower=dip), X0, 3.0)
    short = Custom(lambda t: -1.0 if abs(t - 1.5005) < 0.0002 else 4.0, lambda t: 0.0)  # between 1 ms check points
    with pytest.raises(ValueError, match=r"got L_1\(1\.50\d+\) = -1\.0 inside \[0, inf\] \(found where the solver "
                                         r"evaluated, between the output samples\)\."):
        simulate(ctrl(lower=short), X0, 1.6, max_step=1e-4)


# --------------------------------------------------------------------------- interop: no hang
def test_simulate_iosys_raises_quickly_on_nan():
    c = ctrl(f=(F1, lambda x: math.nan if x[0] > 0.8 else F2(x)))
    with pytest.raises(RuntimeError, match=r"simulate_iosys: f_2 returned nan at t = [\d.]+ s, x = \["):
        simulate_iosys(c, X0, 5.0, max_nfev=20_000)


def test_simulate_iosys_raises_quickly_at_a_boundary():
    from pptc.paper.scenarios import RUNS

    run = RUNS["fig3"]  # x_2 reaches its boundary at t = 17.84 s (status 'boundary' in simulate)
    with pytest.raises(RuntimeError, match=r"simulate_iosys: (state 2 \(x_2\) reached its stretched boundary near "
                                           r"t = 17\.8\d* s|more than max_nfev = 40000)"):
        simulate_iosys(run.build(), run.x0, run.t_final, max_nfev=40_000)
    with pytest.raises(RuntimeError, match=r"simulate_iosys: more than max_nfev = 100 right-hand-side evaluations"):
        simulate_iosys(ctrl(), X0, 5.0, max_nfev=100)
