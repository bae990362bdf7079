"""pptc.interop: the closed loop as python-control NonlinearIOSystem objects.

The reference is the library's own simulator :func:`pptc.simulate.simulate`. Both sides are
solved with tight tolerances (rtol 1e-9, atol 1e-11) and DIFFERENT integrators (the library's
LSODA, with its restarts at T; python-control with DOP853 and no restart), so agreement cannot
come from identical step sequences: it shows that both integrate the same vector field.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import control  # pinned in requirements.txt: a missing install fails here, never skips

from pptc.core.constraints import Constant, full_state, unconstrained
from pptc.core.controller import PPTC
from pptc.sim.interop import closed_loop_iosys, controller_iosys, plant_iosys, simulate_iosys
from pptc.paper.scenarios import PAR1, RUNS
from pptc.sim.simulate import simulate
from pptc.core.systems import EXAMPLE1_REFERENCE, example1

RTOL, ATOL = 1e-9, 1e-11  # requested of BOTH solvers
# Accepted difference, relative to each signal's peak |value| over the run (at least 1):
# 100 x RTOL. Each solver keeps its LOCAL error per step near RTOL; over a few hundred to a few
# thousand steps the GLOBAL errors of two different methods may differ by one to two orders of
# magnitude more. Measured: y and u agree to <= 7e-9 of their peaks, every state to <= 2.4e-8
# (Theta_hat_2 of Example 1). A modelling slip (a state order swapped, a wrong Theta_hat(0),
# a lost feedthrough) gives differences of order 1e-2 or larger, far above this.
REL = 100 * RTOL


def _ex2_funnel_run():
    """Fig. 12 (Example 2, n = 3, funnel on e_1) shortened to 4 s: crosses the restart at T = 3
    and ends before y_d's first kink at 2 pi, which the iosys (no restarts) would step over."""
    return dataclasses.replace(RUNS["fig12"], t_final=4.0)


def _ex1_free():
    """Example 1 (n = 2, p = (1, 3)) without constraints and with Example 1's design (PAR1),
    10 s: crosses the restart at T = 4."""
    ctrl = PPTC(example1(), PAR1, [unconstrained(2), unconstrained(2)], EXAMPLE1_REFERENCE)
    return ctrl, (0.5, 0.4), 10.0


def _cases():
    run = _ex2_funnel_run()
    yield "fig12-4s", run.build(), run.x0, run.t_final
    ctrl, x0, tf = _ex1_free()
    yield "ex1-free-10s", ctrl, x0, tf


CASES = list(_cases())


def _peak(a):
    return max(1.0, float(np.max(np.abs(a))))


@pytest.mark.parametrize("label, ctrl, x0, t_final", CASES, ids=[c[0] for c in CASES])
def test_closed_loop_iosys_matches_library_simulate(label, ctrl, x0, t_final):
    res = simulate(ctrl, x0, t_final, rtol=RTOL, atol=ATOL)
    assert res.status == "ok", res.message
    t, y, x = simulate_iosys(ctrl, x0, t_final, method="DOP853", rtol=RTOL, atol=ATOL)
    # same sample grid (both use pptc.simulate.sample_grid)
    np.testing.assert_allclose(t, res.t, rtol=0, atol=1e-12)
    assert y.shape == (2, t.size) and x.shape == (2 * ctrl.n, t.size)
    dy = np.max(np.abs(y[0] - res.x[0]))
    du = np.max(np.abs(y[1] - res.u))
    assert dy <= REL * _peak(res.x[0]), f"{label}: max |y difference| = {dy:.3g}"
    assert du <= REL * _peak(res.u), f"{label}: max |u difference| = {du:.3g} (peak |u| {_peak(res.u):.3g})"
    states = np.vstack([res.x, res.theta])
    for i in range(2 * ctrl.n):
        d = np.max(np.abs(x[i] - states[i]))
        assert d <= REL * _peak(states[i]), f"{label}: state {i}: max difference {d:.3g}"
    # the output function really is x_1 and the law's u on the iosys' own states (no drift)
    u_own = np.array([ctrl.law(float(tk), x[: ctrl.n, k], x[ctrl.n:, k])[0] for k, tk in enumerate(t)])
    np.testing.assert_array_equal(y[1], u_own)
    np.testing.assert_array_equal(y[0], x[0])


def _interconnect(ctrl):
    plant, law = plant_iosys(ctrl.system), controller_iosys(ctrl)
    return control.interconnect([plant, law], inplist=[], outlist=["x[0]", "u"], outputs=["y", "u"],
                                name="pptc_interconnect")


@pytest.mark.parametrize("label, ctrl, x0, t_final", CASES, ids=[c[0] for c in CASES])
def test_interconnect_equals_closed_loop(label, ctrl, x0, t_final):
    cl, ic = closed_loop_iosys(ctrl), _interconnect(ctrl)
    n = ctrl.n
    assert (cl.ninputs, cl.nstates, cl.noutputs) == (0, 2 * n, 2)
    assert (ic.ninputs, ic.nstates, ic.noutputs) == (0, 2 * n, 2)
    # interconnect orders states as its system list: plant (x) first, then controller (Theta_hat)
    assert list(cl.state_labels) == [f"x[{i}]" for i in range(n)] + [f"theta_hat[{i}]" for i in range(n)]
    assert list(ic.state_labels) == [f"pptc_plant_{s}" for s in cl.state_labels[:n]] + \
        [f"pptc_controller_{s}" for s in cl.state_labels[n:]]
    assert list(ic.output_labels) == list(cl.output_labels) == ["y", "u"]
    # Right-hand side and outputs along a library trajectory: the two systems call the same
    # library functions on the same floats (the connection matrix only multiplies by 1 and 0,
    # exact for finite values), so they agree to the last bit.
    res = simulate(ctrl, x0, t_final)
    assert res.status == "ok", res.message
    for k in range(0, res.t.size, max(1, res.t.size // 40)):
        tk, zk = float(res.t[k]), np.concatenate([res.x[:, k], res.theta[:, k]])
        np.testing.assert_array_equal(ic.dynamics(tk, zk, []), cl.dynamics(tk, zk, []))
        np.testing.assert_array_equal(ic.output(tk, zk, []), cl.output(tk, zk, []))
    # and the simulated responses agree (same method, same tolerances, same vector field)
    tt = np.linspace(0.0, 1.0, 101)
    z0 = np.concatenate([np.asarray(x0, float), ctrl.theta0])
    kw = dict(timepts=tt, initial_state=z0, return_states=True, solve_ivp_method="LSODA",
              solve_ivp_kwargs={"rtol": 1e-9, "atol": 1e-11})
    r_cl = control.input_output_response(cl, **kw)
    r_ic = control.input_output_response(ic, **kw)
    np.testing.assert_array_equal(r_ic.states, r_cl.states)
    np.testing.assert_array_equal(r_ic.outputs, r_cl.outputs)


def test_plant_iosys_is_the_system_rhs():
    sys = example1()
    p = plant_iosys(sys)
    assert (p.ninputs, p.nstates, p.noutputs) == (1, 2, 2)
    x, u = np.array([0.3, -0.7]), 1.7
    np.testing.assert_array_equal(p.dynamics(0.0, x, [u]), sys.rhs(x, u))
    np.testing.assert_array_equal(p.output(0.0, x, [u]), x)


@pytest.mark.parametrize("method", ["RK45", "LSODA"])
def test_simulate_iosys_raises_when_a_run_leaves_its_constraints(method):
    # Example 1 with |x_2| < 0.5 from t = 0: tracking y_d needs x_2 of several units, so the
    # run reaches x_2's boundary (the library stops there with status 'boundary'). The iosys
    # has no boundary event and must fail loudly instead of returning garbage: RK45 by a
    # step-size failure, LSODA (which can step past the barrier and report success) through
    # simulate_iosys' check of every sample against the bounds.
    cons = [unconstrained(2), full_state(Constant(0.5), Constant(0.5), q=2)]
    ctrl = PPTC(example1(), PAR1, cons, EXAMPLE1_REFERENCE)
    res = simulate(ctrl, (0.0, 0.0), 5.0)
    assert res.status == "boundary", res.message
    with pytest.raises(RuntimeError, match="no boundary event"):
        simulate_iosys(ctrl, (0.0, 0.0), res.t_final + 1.0, method=method)


@pytest.mark.parametrize("kwargs, match", [
    (dict(x0=(1.0,), t_final=1.0), r"`x0` must have 2 entries"),
    (dict(x0=(1.0, math.nan), t_final=1.0), r"`x0` must be finite"),
    (dict(x0=(1.0, 1.0), t_final=-1.0), r"`t_final` must be positive"),
    (dict(x0=(1.0, 1.0), t_final=1.0, dt=0.0), r"`dt` must be positive"),
    (dict(x0=(1.0, 1.0), t_final=1.0, t_eval=[0.0, 1.0]), r"`t_eval` cannot be passed"),
])
def test_simulate_iosys_argument_errors(kwargs, match):
    ctrl, _, _ = _ex1_free()
    with pytest.raises(ValueError, match=match):
        simulate_iosys(ctrl, **kwargs)


def test_type_errors_name_the_argument():
    with pytest.raises(TypeError, match="`controller` must be a pptc.controller.PPTC"):
        closed_loop_iosys(object())
    with pytest.raises(TypeError, match="`system` must be a pptc.systems.HighOrderSystem"):
        plant_iosys(object())
    ctrl, _, _ = _ex1_free()
    with pytest.raises(TypeError, match="`name` must be a string"):
        controller_iosys(ctrl, name=3)
