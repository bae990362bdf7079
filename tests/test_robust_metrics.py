"""Metrics say what they cover (issue 6): the horizon of a run that did not end ok, whether a run
tracks (tracks, verdict), energy after T, margins per interval and between the samples."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pptc import PPTC, PPTCParams, example1, simulate
from pptc.sim.metrics import METRIC_KEYS, compute_metrics, margin_details, tracking
from pptc.paper.scenarios import RUNS

OLD_KEYS = ("settling_time", "tolerance", "max_abs_e1_after_T", "min_margin", "peak_abs_u", "peak_abs_u_0_01",
            "abs_u0", "energy", "wall_time_s", "rhs_evals", "t_final")


def test_every_old_key_kept_and_the_new_ones_added(ex1_run):
    m = compute_metrics(ex1_run, tol=0.1, T=4.0)
    assert set(OLD_KEYS) <= set(m) and set(m) == set(METRIC_KEYS)
    assert m["status"] == "ok" and m["horizon"] == [0.0, 12.0] and m["complete"] is True
    assert m["tracks"] is (m["max_abs_e1_after_T"] <= 0.1)


def test_verdicts_of_an_ok_run(ex1_run):
    mx = float(np.max(np.abs(ex1_run.e1[ex1_run.t >= 4.0])))
    assert tracking(ex1_run, tol=1.0, T=4.0) == (True, f"ok; tracks: max |e_1| after T = {mx:.3g} <= 1")
    tight = mx / 3
    assert tracking(ex1_run, tol=tight, T=4.0) == (False, f"ok; does NOT track: max |e_1| after T = {mx:.3g} > "
                                                          f"{tight:.3g}")
    assert ex1_run.tracks(tol=1.0) is True and ex1_run.verdict(tol=1.0).startswith("ok; tracks: ")
    assert tracking(ex1_run, tol=1.0, T=20.0) == (None, "ok; tracking not judged: no sample after T = 20 s")


def test_a_truncated_run_says_over_which_horizon(ex2_boundary_run):
    res = ex2_boundary_run
    m = compute_metrics(res)
    t_end = res.t_final
    assert res.status == "boundary" and 0 < t_end < 10
    assert m["horizon"] == [0.0, t_end] and m["complete"] is False and m["tracks"] is None
    assert m["verdict"] == f"boundary at t = {t_end:.3g} s; metrics over [0, {t_end:.3g}] s only"
    assert res.verdict() == m["verdict"] and res.tracks() is None
    assert m["settling_time"] is None


def test_scenario_runs_that_stop_are_marked():
    fig3 = RUNS["fig3"].simulate()  # x_2 reaches its boundary at 17.84 s
    m = compute_metrics(fig3)
    # the stop, located by Radau from the last sample before it: 17.84143747 s at rtol 1e-10 and 1e-6,
    # 17.84143741 at 1.1e-6 and 0.9e-6 (6.1e-8 s from the tight solve); abs 1e-6 is 16 times that (LSODA's own
    # event had landed up to 1e-4 s early, 17.84133 s at rtol 0.9e-6)
    assert m["complete"] is False and m["horizon"] == [0.0, pytest.approx(17.841437, abs=1e-6)]
    assert m["verdict"] == "boundary at t = 17.8 s; metrics over [0, 17.8] s only"
    infeasible = RUNS["fig4"].simulate()
    mi = compute_metrics(infeasible)
    assert mi["complete"] is False and mi["horizon"] == [0.0, 0.0] and mi["tracks"] is None
    assert mi["verdict"].startswith("infeasible: nothing integrated (state 2: the boundary H_2(0) = 0")


def test_energy_after_T(ex1_run):
    m = compute_metrics(ex1_run, T=4.0)
    t, u = ex1_run.t, ex1_run.u
    after = t >= 4.0
    expect = float(np.sum(0.5 * (u[after][1:] ** 2 + u[after][:-1] ** 2) * np.diff(t[after])))
    assert m["energy_after_T"] == pytest.approx(expect, rel=1e-12)
    assert 0 < m["energy_after_T"] < m["energy"]


def test_margins_per_interval_where_and_when(ex1_run):
    """Fig. 3's constraints on [0, 12]: e_1 on [8, 18) (the run reaches it), x_2 on [8, inf)."""
    m = compute_metrics(ex1_run)
    d1, d2 = m["margins"]
    assert d1["state"] == 1 and d1["signal"] == "e_1" and d2["signal"] == "x_2"
    assert [r["interval"] for r in d1["per_interval"]] == [[8.0, 18.0]]  # [32, 42) is after the run
    assert d2["interval"] == [8.0, None]  # None: no end
    for d, xi in ((d1, ex1_run.e1), (d2, ex1_run.x[1])):
        sel = (ex1_run.t >= 8.0)
        up, lo = ex1_run.H[d["state"] - 1][sel] - xi[sel], xi[sel] + ex1_run.L[d["state"] - 1][sel]
        k = int(np.argmin(np.minimum(up, lo)))
        assert d["min"] == pytest.approx(min(up.min(), lo.min()), rel=1e-14)
        assert d["t"] == pytest.approx(ex1_run.t[sel][k]) and d["side"] == ("upper" if up[k] <= lo[k] else "lower")
        assert d["min_refined"] <= d["min"] + 1e-15 and abs(d["t_refined"] - d["t"]) <= 0.01 + 1e-12
    assert m["min_margin"] == [d1["min"], d2["min"]]
    assert m["min_margin_refined"] == [d1["min_refined"], d2["min_refined"]]


def test_the_margin_between_samples_is_found():
    """Fig. 10's x_2 margin has its minimum between two 0.01 s samples (at t = 0.1382 s): the samples
    alone miss it by 2e-5 (3e-4 relative); the Hermite refinement, from the same samples, agrees with a
    run sampled 50 times finer to 1e-7."""
    run = RUNS["fig10"]
    coarse = simulate(run.build(), run.x0, 0.5, rtol=1e-10, atol=1e-12)
    fine = simulate(run.build(), run.x0, 0.5, dt=0.0002, rtol=1e-10, atol=1e-12)
    c, f = margin_details(coarse)[1], margin_details(fine)[1]
    # both solves at rtol 1e-10 (not scaled by PPTC_TOL_SCALE): what is compared is the sampling, known to
    # about 1e-10; measured: c["min"] - f["min"] = 1.92e-5, c["min_refined"] - f["min_refined"] = -1.9e-8,
    # c["t_refined"] - f["t"] = 1.75e-5 s, f["min_refined"] - f["min"] = -2.2e-9
    assert c["side"] == "lower" and c["t"] == pytest.approx(0.14)
    assert c["min"] - f["min"] > 1e-5  # the samples miss the minimum
    assert abs(c["min_refined"] - f["min_refined"]) < 1e-7 and abs(c["t_refined"] - f["t"]) < 2e-4  # 200x closer
    assert abs(f["min_refined"] - f["min"]) < 1e-8


def test_hand_built_results_without_rates_still_have_margins():
    from test_metrics import synthetic

    t = np.linspace(0, 2, 201)
    S = np.vstack([np.ones(201), np.zeros(201)])
    L = np.vstack([np.full(201, 1.0), np.full(201, np.nan)])
    m = compute_metrics(synthetic(t, 0.5 * np.sin(3 * t), S=S, L=L, H=L.copy()))
    assert m["min_margin"][0] == pytest.approx(0.5, abs=1e-3) and m["min_margin_refined"] == [None, None]
    assert m["margins"][0]["interval"] == [0.0, 2.0] and m["margins"][1] is None
    assert m["complete"] is True and m["tracks"] is False  # max |e_1| = 0.5 > 0.05, no T: judged on all of it


def test_metrics_refuse_what_is_not_a_result():
    with pytest.raises(ValueError, match=r"`result` must be a pptc\.SimulationResult .*got result=3\."):
        compute_metrics(3)
    with pytest.raises(ValueError, match=r"`tol` must be positive and finite; got tol=0\.0\."):
        compute_metrics(simulate(PPTC(example1(), PPTCParams(g_lower=0.1), None, RUNS["fig3"].reference),
                                 (0.0, 0.0), 0.2), tol=0.0)


def test_no_metric_of_any_scenario_run_is_non_finite_and_margins_agree():
    for name in ("fig3", "fig4", "fig6-case1-ref20-boxB", "fig8", "fig12"):
        m = compute_metrics(RUNS[name].simulate())
        for k, v in m.items():
            assert not (isinstance(v, float) and not math.isfinite(v)), (name, k)
        for d in m["margins"]:
            for v in (d or {}).values():
                assert not (isinstance(v, float) and not math.isfinite(v)), (name, d)
        # the per-interval details cover exactly the samples min_margin counts; refined <= sampled, and by less
        # than 1% (measured: at most 2.4e-4 of max(1, |min|), fig8's x_3, at rtol 1e-6 and 1e-9 alike)
        assert m["min_margin"] == [d["min"] if d else None for d in m["margins"]], name
        for d in m["margins"]:
            if d:
                assert d["min_refined"] <= d["min"] and d["min_refined"] > d["min"] - 0.01 * max(1.0, abs(d["min"]))
    # a run stopped by its boundary event: the state that reached its boundary has margin 0 there, sampled and
    # refined (its sampled value at the stop point, 2.4e-10 at Hm = 1e-9, is where the solver stopped), on the
    # side it reached; the cubic through the law's push-back at the very end would have dipped to -0.03
    d = compute_metrics(RUNS["fig3"].simulate())["margins"][1]
    assert d["min_refined"] == d["min"] == 0.0 and d["reached"] and d["side"] == "upper"
    assert d["t"] == d["t_refined"] == pytest.approx(17.841437, abs=1e-6)  # Radau-located stop: see test_tolerance_independence
