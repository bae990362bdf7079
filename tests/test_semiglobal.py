"""pptc.semiglobal: the Theorem's hypotheses per run, step 1's demand on x_2 at t = 0, the design search for
fig6-case2-boxA's initial state and its verdict, and the floor of (47) against x0.

The search (42 simulations, about 25 s on one core) runs once per session (module fixture)."""
import math
import warnings

import pytest

from pptc.studies import paramstudy as ps
from pptc.studies import semiglobal as sg
from pptc.paper.scenarios import RUNS


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


@pytest.fixture(scope="module")
def rows():
    return sg.search()


@pytest.fixture(scope="module")
def verdict(rows):
    return sg.verdict(rows)


# --------------------------------------------------------------------------- hypotheses
def test_hypotheses_fig3_breaks_the_standing_assumption():
    h = sg.hypotheses(RUNS["fig3"])
    assert not h["meets"] and [b[0] for b in h["breaks"]] == ["standing"]
    # H_2(0) = 1 - 2^0 = 0 exactly (analytic), at t = 0; x(0) is in B_x (x_2 unconstrained at t = 0)
    assert h["breaks"][0][2] == 0.0 and h["min_bound"] == ("H_2", 0.0, 0.0)


def test_hypotheses_example2_breaks_assumption1():
    h = sg.hypotheses(RUNS["fig8"])
    assert [b[0] for b in h["breaks"]] == ["assumption1"]
    # |0.5 cos(2 pi) - cos(2 pi)| = 0.5 at 2 pi and 6 pi (analytic); the one-sided difference 1e-9 s before the
    # break adds about 1e-9 |d2y_d/dt2| <= 1e-9
    assert [t for t, _ in h["dyd_jumps"]] == pytest.approx([2 * math.pi, 6 * math.pi], abs=1e-12)
    assert [j for _, j in h["dyd_jumps"]] == pytest.approx([0.5, 0.5], abs=1e-8)


def test_hypotheses_box_a_and_fig7_meet_them():
    for n in ("fig6-case2-boxA", "fig6-case1-boxA", "fig7-case1", "fig4-variant"):
        assert sg.hypotheses(RUNS[n])["meets"], n
    # box A: L_2 = 40(1 + 0.2 sin(5 + t)) >= 40 * 0.8 = 32, H_2 = 40(1 - 0.9 * 2^(-0.3t)) >= 4 (analytic)
    mb = sg.hypotheses(RUNS["fig6-case2-boxA"])["min_bound"]
    assert mb[2] >= 2.4 - 1e-12  # the smallest is L_1 = 2.5 - 0.1 sin t >= 2.4


def test_hypotheses_outside_state_and_assumption2_along_the_run():
    h = sg.hypotheses(RUNS["fig11-outside"])
    kinds = [b[0] for b in h["breaks"]]
    assert "x0" in kinds and "e_1(0) = 1.8" in next(b[1] for b in h["breaks"] if b[0] == "x0")
    res = ps._simulate(RUNS["fig6-case1-boxA"])
    h = sg.hypotheses(RUNS["fig6-case1-boxA"], res)
    assert h["meets"] and h["g_min"] == 1.0  # Example 1: g_1 = g_2 = 1 exactly


def test_hypotheses_refuses_bad_input():
    with pytest.raises(ValueError, match="run"):
        sg.hypotheses("fig3")
    with pytest.raises(ValueError, match="controller"):
        sg.hypotheses(RUNS["fig6-case1-ref20"])
    with pytest.raises(ValueError, match="dt"):
        sg.hypotheses(RUNS["fig3"], dt=0.0)


# --------------------------------------------------------------------------- the demand of step 1
def test_start_demand_of_the_own_design_lies_beyond_the_box():
    d = sg.start_demand(RUNS["fig6-case2-boxA"])
    # box A at t = 0: -L_2(0) = -40(1 + 0.2 sin 5), H_2(0) = 40 * 0.1 (analytic)
    assert d["box"] == pytest.approx((-40 * (1 + 0.2 * math.sin(5.0)), 4.0), rel=1e-12)
    assert d["inside"] is False and d["demand"] < 2 * d["box"][0]  # -68.3 against -32.3


def test_start_demand_scales_with_one_over_g_lower_and_ignores_x2():
    base = RUNS["fig6-case2-boxA"]
    d1 = sg.start_demand(ps.variant(base, g_lower=0.1))["demand"]
    d2 = sg.start_demand(ps.variant(base, g_lower=0.2))["demand"]
    # p_1 = 1: Lambda_1 is proportional to 1/g_lower and nothing else in alpha_1 depends on it (rounding only)
    assert d2 == pytest.approx(d1 / 2, rel=1e-12)
    # d = alpha_1 script-H_2: the 1/script-H_2 of G_1 cancels, and Z_1 = [x_1, y_d, dy_d] holds no x_2
    d3 = sg.start_demand(ps.variant(base, x0=(1.4, -20.0)))["demand"]
    assert d3 == pytest.approx(sg.start_demand(base)["demand"], rel=1e-12)


def test_c1_limit_is_where_the_demand_meets_the_box():
    base = RUNS["fig6-case2-boxA"]
    lim = sg.c1_limit(base, 0.1)
    assert 9.0 < lim < 11.0  # measured 10.2 (a law evaluation at t = 0: no solver)
    lo = sg.start_demand(ps.variant(base, c=(lim, 25.0), g_lower=0.1))
    hi = sg.start_demand(ps.variant(base, c=(lim * (1 + 1e-5), 25.0), g_lower=0.1))
    assert lo["inside"] and not hi["inside"]  # bisection to 1e-6 relative
    with pytest.raises(ValueError, match="g_lower"):
        sg.c1_limit(base, 0.0)
    with pytest.raises(ValueError, match="lo"):
        sg.c1_limit(base, 0.1, lo=2.0, hi=1.0)


# --------------------------------------------------------------------------- the search
def test_search_rows(rows):
    n = len(sg.C1_GRID) * len(sg.G_GRID) + len(sg.AROUND) + len(sg.LIMIT_SIDES)
    assert len(rows) == n and {r["stage"] for r in rows} == {1, 2, 3}
    assert len({r["label"] for r in rows}) == n  # each design labelled by its values, none twice
    for r in rows:
        ok = r["status"] == "ok"
        assert (r["max_abs_e1_after_T"] is not None) == ok and (r["max_abs_x"] is not None) == ok
        assert all(v is None or math.isfinite(v) for v in (r["demand"], r["max_abs_e1_after_T"], r["growth"]))


def test_search_findings(rows):
    own = next(r for r in rows if r["c1"] == 25.0 and r["g_lower"] == 0.1 and r["stage"] == 1)
    # the printed design with g_lower 0.1: x_2 at its lower boundary within microseconds (8.5e-6 s measured at
    # rtol 1e-6 and 1e-9 alike)
    assert own["status"] == "boundary" and own["t_final"] < 1e-4 and own["stop"] == "x_2 at its lower boundary"
    ok = [r for r in rows if r["status"] == "ok"]
    assert ok and all(r["bounded"] for r in ok)  # growth over one period of y_d measured 1.0000 (max 1.05 allowed)
    assert not any(r["tracks"] for r in rows)
    b = sg.best(rows)
    # measured 0.2292 (rtol 1e-6), 0.2292 at 1e-9 and at 1.2x: the closest design is far from the tolerance 0.109
    assert 0.2 < b["max_abs_e1_after_T"] < 0.26 and b["max_abs_e1_after_T"] > 2 * b["tolerance"]
    # the demand at t = 0 separates the ends: every ok design asks for an x_2 inside the box, every design that
    # ends at a boundary later asks for less than every ok one (|d| up to 15.9 against 19.6 and more)
    late = [r for r in rows if r["status"] == "boundary" and r["t_final"] >= 0.01]
    assert all(r["inside"] for r in ok)
    assert max(abs(r["demand"]) for r in late) < min(abs(r["demand"]) for r in ok)
    assert all(r["stop"] == "x_2 at its upper boundary" and 15 < r["t_final"] < 25 for r in late)
    # c_1 just either side of the limit of the demand at the best design's g_lower
    s3 = sorted((r for r in rows if r["stage"] == 3), key=lambda r: r["c1"])
    assert s3[0]["status"] == "ok" and s3[1]["status"] == "boundary" and s3[1]["t_final"] < 0.01


def test_verdict(verdict):
    assert verdict.holds == "only with design values chosen for the initial state"
    nums = verdict.numbers
    assert nums["designs"] == 42 and nums["tracks"] == 0 and nums["bounded"] == nums["ok"] > 0
    assert "none of the 42 designs tracks" in verdict.sentence and "shrink, not grow" in verdict.sentence
    with pytest.raises(ValueError, match="rows"):
        sg.verdict([])


def test_rows_markdown(rows):
    md = sg.rows_markdown(rows)
    assert md.count("\n") == len(rows) + 1 and "nan" not in md


def test_design_row_refuses_bad_input():
    with pytest.raises(ValueError, match="extra"):
        sg.design_row(RUNS["fig6-case2-boxA"], 10.0, 0.1, extra=("r", 5.0))
    with pytest.raises(ValueError, match="unknown change"):
        sg.design_row(RUNS["fig6-case2-boxA"], 10.0, 0.1, extra=(("gain", 5.0),))
    with pytest.raises(ValueError, match="g_lower"):
        sg.design_row(RUNS["fig6-case2-boxA"], 10.0, -0.1)


# --------------------------------------------------------------------------- (47) against x0
def test_bound47_floor_grows_with_x0():
    run = RUNS["fig7-case1"]
    r = sg.bound47_x0(run, [(5.5, 5.2), (7.5, 5.2), (0.0, 0.0)])
    b = [x["bound47_floor"] for x in r]
    assert b[0] < b[1] and b[2] < b[0]  # measured 2.36, 2.75 and 0.752
    # x0 = (0, 0) with y_d(0) = 0: z_1(0) = 0, z_2(0) = x_2 - alpha_1 = 0, so V_n(0) floor = 0 and the floor is
    # (P_1 rho/c)^(1/P_1) = (4 * 2/25)^(1/4) exactly (delta_i = 1 for both steps, c = 25)
    assert r[2]["V0_floor"] == 0.0 and b[2] == pytest.approx((4 * 2 / 25) ** 0.25, rel=1e-12)
    # the funnel is deferred to t = 2: z_1(0) = e_1(0) exactly (S_1(0) underflows to 0)
    assert r[1]["z0"][0] == 7.5
    with pytest.raises(ValueError, match="x0s"):
        sg.bound47_x0(run, [(1.0,)])
