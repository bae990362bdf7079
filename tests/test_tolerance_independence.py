"""Issue 11: a run's status and stop do not depend on the solver tolerance or the machine.

Measured on the machine the book is built on (numbers in pptc/sim/simulate.py beside the constants):
fig3 (as printed) stopped at 17.84133 s (LSODA's event at rtol 0.9e-6) or 17.841437 s (the segment's Radau
fallback, at rtol 1e-6 on some machines) before every stop was located again by Radau; now it stops at
17.84143741-17.84143747 s from rtol 9e-7 to 1e-10. The three fig6 runs below ended 'boundary' at rtol 1e-6
and 'failed' ("Required step size is less than spacing between numbers", Hm_2 = 0.004-0.009) at 1e-9.
"""
import math

import pytest

from pptc.sim.metrics import compute_metrics
from pptc.paper.scenarios import RUNS
from pptc.sim.simulate import DEFAULT_ATOL, DEFAULT_RTOL, TOL_SCALE_ENV, default_tolerances, simulate


def test_fig3_stops_at_the_same_time_at_any_tolerance():
    # rtol 0.9e-6 is the case where LSODA's event came 1.04e-4 s early (17.841332 s); rtol 1e-8 agrees with
    # Radau, BDF, DOP853 and RK45 at 1e-10 (17.84143747 s). Measured now: 17.84143741 and 17.84143747, 6e-8
    # apart; the old error was 1e-4, so 1e-6 separates the two by 100x either way.
    loose = RUNS["fig3"].simulate(rtol=0.9e-6, atol=0.9e-8)
    tight = RUNS["fig3"].simulate(rtol=1e-8, atol=1e-10)
    assert loose.status == tight.status == "boundary"
    assert abs(loose.t_final - tight.t_final) < 1e-6
    assert loose.message == tight.message == ("state 2 (x_2) reached its stretched boundary at t = 17.8 s "
                                              "(mapping margin Hm_2 = 1e-09).")


@pytest.mark.parametrize("name, t_stop", [("fig6-case2-boxA", 8.49e-6), ("fig6-case1-ref20-boxB", 7.29e-6),
                                          ("fig6-case2-ref20-boxA", 9.36e-6)])
def test_fig6_runs_reach_their_boundary_at_any_tolerance(name, t_stop):
    """x_2 races to its boundary within 10 us: at rtol 1e-6 and 1e-9 the same status, message and stop."""
    runs = [RUNS[name].simulate(rtol=r, atol=r / 100) for r in (1e-6, 1e-9)]
    for res in runs:
        assert res.status == "boundary", res.message
        assert res.message.startswith(f"state 2 (x_2) reached its stretched boundary at t = {t_stop:.3g} s")
        # measured stop times 7.28802e-06..7.28809e-06 (and alike): 1e-5 relative apart; 3 digits are known
        assert res.t_final == pytest.approx(t_stop, rel=6e-3)
    assert runs[0].message == runs[1].message
    # the energy without the stop point, where u diverges: 0.19363792 and 0.19363765 (fig6-case2-boxA),
    # 1.4e-6 relative apart; with the stop point it was 104 and 149
    e = [compute_metrics(r)["energy"] for r in runs]
    assert e[0] == pytest.approx(e[1], rel=1e-4)


def test_the_default_tolerances_follow_the_scale(monkeypatch):
    monkeypatch.delenv(TOL_SCALE_ENV, raising=False)
    assert default_tolerances() == (DEFAULT_RTOL, DEFAULT_ATOL) == (1e-6, 1e-8)
    monkeypatch.setenv(TOL_SCALE_ENV, "1e-3")
    assert default_tolerances() == pytest.approx((1e-9, 1e-11), rel=1e-15)
    for bad in ("0", "-1", "nan", "inf", "abc", "1e6"):
        monkeypatch.setenv(TOL_SCALE_ENV, bad)
        with pytest.raises(ValueError, match=rf"{TOL_SCALE_ENV} must be a positive number .*got "
                                             rf"{TOL_SCALE_ENV}='{bad}'"):
            default_tolerances()


def test_the_scale_reaches_a_run_and_the_sweep_tables(monkeypatch):
    from pptc.studies import sweeps

    monkeypatch.delenv(TOL_SCALE_ENV, raising=False)
    sweeps.source_hash.cache_clear()
    plain = sweeps.source_hash()
    run = RUNS["fig3-variant"]
    base = simulate(run.build(), run.x0, 1.0)
    monkeypatch.setenv(TOL_SCALE_ENV, "1e-3")
    sweeps.source_hash.cache_clear()
    try:
        assert sweeps.source_hash() != plain  # a table made at other tolerances is not resumed
    finally:
        monkeypatch.delenv(TOL_SCALE_ENV)
        sweeps.source_hash.cache_clear()
    monkeypatch.setenv(TOL_SCALE_ENV, "1e-3")
    tight = simulate(run.build(), run.x0, 1.0)
    assert tight.nfev > base.nfev  # the tighter solve did more work: the scale was used
    # and it is the same run: the state at t = 1 agrees to the default solve's accuracy (measured 2e-7)
    assert math.isclose(tight.x[0, -1], base.x[0, -1], rel_tol=1e-5)


@pytest.mark.parametrize("scale", [1.0, 1.2, 1e-3])
def test_a_fault_at_a_trial_state_near_a_boundary_is_the_boundary(scale):
    """fig3-variant with its x_2 box x6 (the parameters page's box ladder) at rtol 1.2e-6 once ended 'failed':
    LSODA tried a state with x_1 = -1405 at 20.272 s, where f_1 returned -inf, while x_2 was reaching its boundary.
    Radau from the last sample before the fault tells the two apart; at every scale the run reaches x_2's boundary."""
    from dataclasses import replace

    from pptc.paper.scenarios import x2_box

    run = RUNS["fig3-variant"]
    c2 = run.constraints[1]
    lo, hi = x2_box(6.0, c2.upper.amp / c2.upper.offset)
    res = replace(run, constraints=(run.constraints[0], replace(c2, lower=lo, upper=hi))).simulate(
        rtol=DEFAULT_RTOL * scale, atol=DEFAULT_ATOL * scale)
    assert res.status == "boundary", res.message
    assert res.message.startswith("state 2 (x_2) reached its stretched boundary at t = 20.3 s")
    # here LSODA meets the fault at scale 1.2 only ('f_1 returned -inf at t = 20.272 s'); where a machine's
    # solver meets it, the recheck is recorded apart from the Radau fallbacks
    for text in res.user_fault_rechecks:
        assert text.startswith("user fault at a trial state") and "returned" in text
    assert not any("user fault" in s for s in res.radau_fallback_segments)
