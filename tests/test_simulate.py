"""pptc.simulate: input checks, statuses, sampling, recomputed signals and convergence."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from pptc import (EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, PPTC, Constant, ExpApproach, PPTCParams, Sinusoid,
                  check_initial_state, example1, example2, full_state, intermittent, simulate, unconstrained)

from conftest import EX1_X0

ARRAYS = ("t", "x", "theta", "u", "yd", "e1", "z", "alpha", "chi", "S", "lo", "hi", "L", "H", "Hm", "kappa")


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("x0, match", [
    ((1.0,), r"`x0` must have 2 entries \(one per state\); got x0=\[1\.0\]\."),
    ((1.0, 2.0, 3.0), r"`x0` must have 2 entries \(one per state\); got x0=\[1\.0, 2\.0, 3\.0\]\."),
    ((math.nan, 1.0), r"`x0` must be finite; got x0=\[nan, 1\.0\]\."),
    ((0.0, math.inf), r"`x0` must be finite; got x0=\[0\.0, inf\]\."),
    ((-math.inf, 0.0), r"`x0` must be finite; got x0=\[-inf, 0\.0\]\."),
])
def test_simulate_bad_x0(ex1_ctrl, x0, match):
    with pytest.raises(ValueError, match=match):
        simulate(ex1_ctrl, x0, 1.0)


@pytest.mark.parametrize("t_final, match", [
    (0.0, r"`t_final` must be positive and finite; got t_final=0\.0\."),
    (-1.0, r"`t_final` must be positive and finite; got t_final=-1\.0\."),
    (math.inf, r"`t_final` must be positive and finite; got t_final=inf\."),
    (math.nan, r"`t_final` must be positive and finite; got t_final=nan\."),
])
def test_simulate_bad_t_final(ex1_ctrl, t_final, match):
    with pytest.raises(ValueError, match=match):
        simulate(ex1_ctrl, EX1_X0, t_final)


@pytest.mark.parametrize("dt", [0.0, -0.01, 0.02])
def test_simulate_bad_dt(ex1_ctrl, dt):
    with pytest.raises(ValueError, match=re.escape(f"`dt` (output spacing) must lie in (0, 0.01]; got dt={dt!r}.")):
        simulate(ex1_ctrl, EX1_X0, 1.0, dt=dt)


# --------------------------------------------------------------------------- infeasible
def _ex2_full_state():
    cons = tuple(full_state(Constant(b), Constant(b), 0.01, 3) for b in (1.5, 3.0, 20.0))
    return PPTC(example2(), PPTCParams(T=3.0), cons, EXAMPLE2_REFERENCE)


def _ex1_x2_box():
    cons = (unconstrained(2), full_state(Constant(1.25), Constant(1.0), 0.01, 2))
    return PPTC(example1(), PPTCParams(), cons, EXAMPLE1_REFERENCE)


# The library recomputes the signals at an infeasible x0 (chi = +-inf there), which emits numpy
# "invalid value" warnings from pptc/core/controller.py; the status and message are what is tested.
@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("make, x0, pattern", [
    (_ex2_full_state, (1.8, 1.2, 1.1), r"^state 1: .*e_1.* lies above H .* by 0\.3\.$"),
    (_ex2_full_state, (-1.6, 1.2, 1.1), r"^state 1: .*e_1.* lies below -L .* by 0\.1\.$"),
    (_ex2_full_state, (0.0, 1.0, -25.0), r"^state 3: .*x_3\(0\).* lies below -L .* by 5\.$"),
    (_ex1_x2_box, (0.0, 1.5), r"^state 2: .*x_2\(0\).* lies above H .* by 0\.5\.$"),
    (_ex1_x2_box, (0.0, -1.5), r"^state 2: .*x_2\(0\).* lies below -L .* by 0\.25\.$"),
])
def test_infeasible_initial_state(make, x0, pattern):
    ctrl = make()
    res = simulate(ctrl, x0, 5.0)  # no exception
    assert res.status == "infeasible"
    assert not res.success
    assert re.search(pattern, res.message), res.message
    # nothing integrated
    assert res.nfev == 0 and res.t.size == 1 and res.t[0] == 0.0 and res.t_final == 0.0
    np.testing.assert_array_equal(res.x[:, 0], x0)
    assert check_initial_state(ctrl, x0) == ("infeasible", res.message)


def test_infeasible_when_boundary_not_positive_at_start():
    """Example 1's printed H_2 = 1 - 2^(-0.3 t) is 0 at t = 0: no x_2(0) fits if x_2 is constrained then."""
    cons = (unconstrained(2), full_state(Sinusoid(1.0, 0.2, 1.0, 5.0), ExpApproach(1.0, 1.0, 2.0, 0.3), 0.01, 2))
    ctrl = PPTC(example1(), PPTCParams(), cons, EXAMPLE1_REFERENCE)
    res = simulate(ctrl, (0.5, 0.0), 2.0)
    assert res.status == "infeasible" and res.nfev == 0
    assert res.message.startswith("state 2: the boundary H_2(0) = 0 is not positive")


def test_feasible_initial_state_outside_a_ramping_constraint():
    """Before an interval starts only the stretched bound H/S (huge) counts, so a large x0 is fine."""
    cons = (unconstrained(2), intermittent(Constant(1.0), Constant(1.0), [(3.0, 4.0)], 0.01, 2))
    ctrl = PPTC(example1(), PPTCParams(), cons, EXAMPLE1_REFERENCE)
    assert check_initial_state(ctrl, (0.0, 50.0)) == ("ok", "")


# --------------------------------------------------------------------------- boundary
def test_boundary_status_names_state_and_time(ex2_boundary_run, ex2_ctrl):
    res = ex2_boundary_run
    assert res.status == "boundary" and not res.success
    t_hit = res.t[-1]
    assert res.t_final == t_hit
    assert 0.0 < t_hit < 10.0
    assert "state 1" in res.message and "e_1" in res.message
    assert f"t = {t_hit:.3g} s" in res.message, res.message  # the message gives 3 significant digits
    # the run really ended on e_1's stretched bound: Hm_1 is the event's threshold boundary_tol = 1e-9 there
    # (measured 0.999993e-9 to 1.000000e-9 at rtol 1e-10 to 1.1e-6: the event's root, not a solver error),
    # positive before
    assert res.Hm[0, -1] == pytest.approx(1e-9, rel=1e-3)
    assert np.all(res.Hm[0, :-1] > 0)
    S = res.S[0, -1]
    assert 0 < S <= 1
    # L_1 = H_1 = 0.2 and Hm_1 = 1 - (e_1 S_1/0.2)^4 (m = 2): |e_1| S_1 = 0.2 (1 - Hm_1)^(1/4) = 0.2 (1 - 2.5e-10),
    # measured 1 - 2.49998e-10 to 1 - 2.50000e-10 at rtol 1e-10 to 1.1e-6; rel 1e-8 is 40 times that
    assert abs(res.e1[-1]) * S == pytest.approx(0.2, rel=1e-8)
    # sampling up to the hit still every 0.01 s at most
    assert np.all(np.diff(res.t) > 0) and np.diff(res.t).max() <= 0.01 + 1e-12


# --------------------------------------------------------------------------- ok runs
@pytest.mark.parametrize("which", ["ex1_run", "ex2_funnel_run"])
def test_ok_run_sampling_and_finiteness(which, request):
    res = request.getfixturevalue(which)
    t_final = 12.0 if which == "ex1_run" else 5.0
    assert res.status == "ok", res.message
    assert res.success and res.message == "ok"
    assert res.t[0] == 0.0 and res.t[-1] == t_final and res.t_final == t_final
    d = np.diff(res.t)
    assert np.all(d > 0) and d.max() <= 0.01 + 1e-12
    for k in ("t", "x", "theta", "u", "yd", "e1", "z", "alpha", "chi", "S", "Hm", "kappa"):
        a = getattr(res, k)
        assert np.all(np.isfinite(a)), k
        assert a.shape[-1] == res.t.size, k
    assert res.nfev > 0


def test_ok_run_fully_constrained_has_no_nan(ex1_run):
    """Every state of this run has a constraint, so no array may hold a NaN (lo/hi: +-inf only where S = 0)."""
    for k in ARRAYS:
        assert not np.any(np.isnan(getattr(ex1_run, k))), k
    assert np.all(np.isfinite(ex1_run.L)) and np.all(np.isfinite(ex1_run.H))
    free = ex1_run.S == 0
    assert np.all(ex1_run.hi[free] == np.inf) and np.all(ex1_run.lo[free] == -np.inf)
    # elsewhere the stretched bounds H/S and -L/S (which may overflow to inf for a tiny S)
    with np.errstate(over="ignore"):
        np.testing.assert_allclose(ex1_run.hi[~free], ex1_run.H[~free] / ex1_run.S[~free], rtol=1e-15)
        np.testing.assert_allclose(ex1_run.lo[~free], -ex1_run.L[~free] / ex1_run.S[~free], rtol=1e-15)


def test_ok_run_nan_only_where_documented(ex2_funnel_run):
    """L, H are NaN exactly for the states without any constraint (documented); nothing else is."""
    res = ex2_funnel_run
    for k in ARRAYS:
        if k not in ("L", "H"):
            assert not np.any(np.isnan(getattr(res, k))), k
    assert np.all(np.isfinite(res.L[0])) and np.all(np.isnan(res.L[1:]))
    assert np.all(np.isfinite(res.H[0])) and np.all(np.isnan(res.H[1:]))


@pytest.mark.parametrize("which, ctrl_name", [("ex1_run", "ex1_ctrl"), ("ex2_funnel_run", "ex2_funnel_ctrl")])
def test_signals_recomputed_by_the_law(which, ctrl_name, request):
    res, ctrl = request.getfixturevalue(which), request.getfixturevalue(ctrl_name)
    # the simulator recomputes the signals with the vectorised law (PPTC.law_many): the scalar law's values
    # to rounding (tests/test_law_many.py compares the two on every scenario run)
    for k in range(0, res.t.size, 37):
        s = ctrl.law(float(res.t[k]), res.x[:, k], res.theta[:, k], full=True)
        np.testing.assert_allclose(res.u[k], s["u"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(res.z[:, k], s["z"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(res.chi[:, k], s["chi"], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(res.e1, res.x[0] - res.yd)
    np.testing.assert_allclose(res.yd, ctrl.reference.values(res.t)[0], rtol=0, atol=0)
    np.testing.assert_allclose(res.theta[:, 0], ctrl.theta0)


@pytest.mark.parametrize("which", ["ex1_run", "ex2_funnel_run"])
def test_ok_run_respects_constraints(which, request):
    """Objective O_2: -L_i < xi_i < H_i on every constraint interval (and xi_i within -L/S, H/S always)."""
    res = request.getfixturevalue(which)
    for i in range(res.n):
        xi = res.e1 if i == 0 else res.x[i]
        assert np.all(res.lo[i] < xi) and np.all(xi < res.hi[i])
        inside = res.S[i] == 1.0
        if inside.any():
            assert np.all(-res.L[i][inside] < xi[inside]) and np.all(xi[inside] < res.H[i][inside])


# --------------------------------------------------------------------------- convergence
def test_default_tolerances_converged(ex2_funnel_run, ex2_funnel_run_tight_radau, ex2_funnel_run_tight_lsoda):
    """Default LSODA (rtol 1e-6, atol 1e-8) against Radau at rtol 1e-10, atol 1e-12.

    Tolerances: the two tight solutions (different methods) must agree to 1e-8 of each signal's
    scale (they are 1e4 times tighter than the default run); the default run must agree with them to
    1e-4 of each signal's scale (1 + max |signal|): the closed loop is contracting (c = 25), so the
    global error stays a modest multiple (here at most 100) of the local tolerance 1e-6.
    Measured (largest over the signals): Radau against LSODA at rtol 1e-10, 6.1e-10 (16 times below 1e-8);
    the default run against Radau, 6.5e-6 at rtol 1e-6, 1.8e-6 at 1.1e-6, 7.6e-7 at 0.9e-6, 4.9e-9 at
    1e-9 (15 times below 1e-4); y alone 1.1e-7, 3.5e-7, 1.9e-7, 2.4e-10 (29 times below 1e-5).
    """
    a, b, c = ex2_funnel_run, ex2_funnel_run_tight_radau, ex2_funnel_run_tight_lsoda
    assert a.status == b.status == c.status == "ok"
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.t, c.t)

    def stack(r):
        return np.vstack([r.x, r.theta, r.u])

    ref = stack(b)
    scale = 1.0 + np.abs(ref).max(axis=1)
    tight = np.abs(stack(c) - ref).max(axis=1) / scale
    assert tight.max() < 1e-8, tight
    default = np.abs(stack(a) - ref).max(axis=1) / scale
    assert default.max() < 1e-4, default
    # the output y = x_1 itself
    assert np.abs(a.x[0] - b.x[0]).max() < 1e-5 * (1 + np.abs(b.x[0]).max())


def test_a_segment_ends_at_a_breakpoint_off_the_sample_grid():
    """Example 2 restarts at 2 pi and 6 pi, which are not on the 0.01 s grid: each segment must
    end there (the next starts from its state at t = b), not at the last grid sample before it."""
    from pptc.paper.scenarios import RUNS
    from pptc.sim.simulate import simulate

    run = RUNS["fig8"]
    ctrl = run.build()
    res = simulate(ctrl, run.x0, 7.0)
    k = int(np.argmin(np.abs(res.t - 2 * np.pi)))
    assert abs(res.t[k] - 2 * np.pi) < 1e-12  # the breakpoint is a sample
    # the state there is the solution at 2 pi: the same as integrating straight to 2 pi. Tolerance: the two
    # solves differ by the solver's error, which is what another machine moves: measured |difference| at most
    # (8.3e-9, 3.0e-7, 2.8e-6) in (x_1, x_2, x_3) at rtol 0.9e-6 to 1.1e-6 (each within 2.4e-6 of a solve at
    # rtol 1e-10; 4e-10 apart at rtol 1e-9). The bug this guards (the segment ending at the grid sample 6.28,
    # 3.2 ms before 2 pi) moves the state by x(2 pi) - x(6.28) = (3.3e-3, 3.7e-4, 3.9e-2) (rtol 1e-10).
    # atol 3e-5: 10 times the largest solver difference, 12 times below the smallest shift of the bug
    direct = simulate(ctrl, run.x0, 2 * np.pi)
    np.testing.assert_allclose(res.x[:, k], direct.x[:, -1], rtol=0, atol=3e-5)
    # ... and the test has teeth: the state 3.2 ms early lies far outside that tolerance
    early = simulate(ctrl, run.x0, 6.28)
    assert np.max(np.abs(early.x[:, -1] - direct.x[:, -1])) > 10 * 3e-5
