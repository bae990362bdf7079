"""The paper's claims, per scenario, as assertions on measured numbers.

Each figure's as-printed runs keep their status as evidence; each variant must do what the
paper claims (track within T, keep its constraints). Numbers are recomputed here, never stored.
"""
import math
import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from pptc.paper.feasibility import check_run
from pptc.sim.metrics import compute_metrics
from pptc.paper.scenarios import FIGURES, RUNS, G_LOWER_EX1, G_LOWER_EX2
from pptc.studies.paramstudy import box_ladder, choose_g_lower
from pptc.sim.simulate import STATUSES

PPTC_RUNS = [name for name, r in RUNS.items() if r.controller == "pptc"]


# The claims below compare a metric with the paper's tolerance (5% of max |y_d|) or with 0 (only Fig. 7's
# spread compares runs, with its own measured tolerance): between rtol 1e-10 and 0.9e-6 to 1.1e-6 the metrics
# of the ok runs move by at most 5.2e-7 (max |e_1| after T) and 6.5e-5 (margins; 2e-5 relative), and the
# nearest to its threshold is fig8's max |e_1| after T, 0.04870 against 0.05000 (1.3e-3 below); the smallest
# margin of an ok run is fig10's x_2 margin, 0.0642.
@pytest.fixture(scope="module")
def results():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {name: RUNS[name].simulate() for name in PPTC_RUNS}


def _m(results, name):
    return compute_metrics(results[name])


def test_every_figure_has_its_runs():
    assert [f"fig{k}" for k in range(1, 13)] == list(FIGURES)
    for k in range(3, 13):
        assert FIGURES[f"fig{k}"].runs, f"fig{k} has no run"
    # the funnel figure has its upper run and four initial states; Fig. 6 two cases
    assert len(FIGURES["fig7"].runs) == 5
    assert {r.x0 for r in FIGURES["fig6"].runs} == {(0.5, 0.4), (1.4, 1.2)}
    # every variant names its as-printed twin and lists at least one change
    for r in RUNS.values():
        if not r.as_printed:
            assert r.changes and r.printed_twin in RUNS and RUNS[r.printed_twin].as_printed


def test_statuses_are_from_the_allowed_set(results):
    for name, res in results.items():
        assert res.status in STATUSES
        assert res.message, name


# ----------------------------------------------------------------------------- Fig. 3
def test_fig3_as_printed_reaches_the_x2_boundary_when_yd_dips(results):
    res = results["fig3"]
    assert res.status == "boundary"
    assert "state 2" in res.message
    assert 17.0 < res.t_final < 19.0
    m = _m(results, "fig3")
    # until then the claims hold: tracking within T and the e_1 constraint kept
    assert m["max_abs_e1_after_T"] <= RUNS["fig3"].tolerance
    assert m["min_margin"][0] > 0


def test_fig3_feasibility_explains_the_failure():
    f = check_run(RUNS["fig3"])
    assert not f.ok
    # independent root of x e^{-x/2} + max H_2 = 0, max H_2 = H_2(50) = 1 - 2^{-15} on [8, 50]
    hmax = 1.0 - 2.0 ** (-0.3 * 50.0)
    root = brentq(lambda x: x * math.exp(-0.5 * x) + hmax, -5.0, 0.0)
    assert f.numbers["x1_escape_threshold"] == pytest.approx(root, abs=1e-9)
    assert any("tracking y_d exactly" in s for s in f.issues)
    assert check_run(RUNS["fig3-variant"]).ok


def test_fig3_variant_tracks_within_T_and_keeps_both_constraints(results):
    res = results["fig3-variant"]
    assert res.status == "ok" and res.t[-1] == pytest.approx(50.0)
    m = _m(results, "fig3-variant")
    assert m["max_abs_e1_after_T"] <= RUNS["fig3-variant"].tolerance
    assert all(v > 0 for v in m["min_margin"])


def test_fig3_variant_box_is_the_smallest_that_works():
    rows = box_ladder(RUNS["fig3-variant"], ladder=(6.0, 8.0))
    assert [r["status"] for r in rows] == ["boundary", "ok"]


# ----------------------------------------------------------------------------- Fig. 4
def test_fig4_as_printed_is_infeasible_because_H2_is_zero_at_t0(results):
    res = results["fig4"]
    assert res.status == "infeasible"
    assert "H_2(0) = 0" in res.message


def test_fig4_variant(results):
    m = _m(results, "fig4-variant")
    assert results["fig4-variant"].status == "ok"
    assert m["max_abs_e1_after_T"] <= RUNS["fig4-variant"].tolerance
    assert all(v > 0 for v in m["min_margin"])
    rows = box_ladder(RUNS["fig4-variant"], ladder=(1.0, 1.5))
    assert [r["status"] for r in rows] == ["boundary", "ok"]


# ----------------------------------------------------------------------------- Figs. 5-6
@pytest.mark.parametrize("name", ["fig5", "fig6-case1", "fig6-case2"])
def test_full_state_runs_as_printed_are_infeasible(results, name):
    assert results[name].status == "infeasible"
    assert "state 2" in results[name].message


@pytest.mark.parametrize("name", ["fig5-variant", "fig6-case1-boxA", "fig6-case2-deferred-boxB"])
def test_full_state_variants_track_and_keep_constraints(results, name):
    m = _m(results, name)
    assert results[name].status == "ok"
    assert m["max_abs_e1_after_T"] <= RUNS[name].tolerance
    assert all(v > 0 for v in m["min_margin"])


def test_fig6_case2_starts_outside_and_the_deferred_start_handles_it(results):
    from pptc.sim.simulate import check_initial_state

    printed = RUNS["fig6-case2"]
    status, msg = check_initial_state(printed.build(), printed.x0)
    assert status == "infeasible"
    res = results["fig6-case2-deferred-boxB"]
    # from t0 = 1 on both states are inside their (unstretched) bounds
    inside = res.t >= 1.0
    assert np.all(res.x[1][inside] < res.H[1][inside]) and np.all(res.x[1][inside] > -res.L[1][inside])


def test_fig5_variant_box_is_the_smallest_that_works():
    rows = box_ladder(RUNS["fig5-variant"], ladder=(30.0, 40.0), side="lower")
    assert [r["status"] for r in rows] == ["boundary", "ok"]


# ----------------------------------------------------------------------------- Fig. 7
@pytest.mark.parametrize("name", ["fig7-upper", "fig7-case1", "fig7-case2", "fig7-case3", "fig7-case4"])
def test_fig7_funnel_runs_keep_the_funnel(results, name):
    res = results[name]
    m = _m(results, name)
    assert res.status == "ok"
    assert m["min_margin"][0] > 0
    assert m["max_abs_e1_after_T"] <= RUNS[name].tolerance


def test_fig7_error_after_T_does_not_depend_on_the_initial_state(results):
    vals = [_m(results, f"fig7-case{k}")["max_abs_e1_after_T"] for k in range(1, 5)]
    # initial errors range from -7.5 to 7.5, yet the errors after T agree to 1e-5. Measured spread: 5.6e-12 at
    # rtol 1e-10 and 3.1e-11 at 1e-9 (the four agree: 0.0745612335), 6.5e-8, 3.8e-7 and 8.4e-8 at rtol 1e-6,
    # 1.1e-6 and 0.9e-6 (the solver's error); 1e-5 is 26 times the largest (was 1e-4)
    assert max(vals) - min(vals) < 1e-5


# ----------------------------------------------------------------------------- Example 2
@pytest.mark.parametrize("name", ["fig8", "fig9", "fig10", "fig11-inside", "fig11-outside-variant", "fig12"])
def test_example2_runs_track_within_T_and_keep_constraints(results, name):
    res = results[name]
    m = _m(results, name)
    assert res.status == "ok"
    assert m["max_abs_e1_after_T"] <= RUNS[name].tolerance
    assert all(v is None or v > 0 for v in m["min_margin"])


def test_fig11_outside_is_infeasible_by_the_stated_amount(results):
    res = results["fig11-outside"]
    assert res.status == "infeasible"
    assert "by 0.3" in res.message


def test_example2_feasibility_notes_the_kinks_of_yd():
    f = check_run(RUNS["fig8"])
    assert any("jumps" in s for s in f.notes)


# ----------------------------------------------------------------------------- the g_lower rule
def test_g_lower_of_each_example_is_what_the_rule_gives():
    assert choose_g_lower(RUNS["fig3"])[0] == G_LOWER_EX1
    assert choose_g_lower(RUNS["fig8"])[0] == G_LOWER_EX2
