"""pptc.paramstudy: variants do what their keys say, the memo and the workers change nothing,
truncation is the first seconds of a run, and each verdict reads its rows correctly.

The verdict functions are tested on small hand-made rows (their logic), and on the real studies
in tests/test_claims.py (the published verdicts).
"""
import math
import warnings

import numpy as np
import pytest

from pptc.studies import paramstudy as ps
from pptc.core.constraints import Constant, Sinusoid
from pptc.sim.metrics import compute_metrics
from pptc.paper.scenarios import RUNS


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


# --------------------------------------------------------------------------- variants
def test_variant_changes_each_named_value_and_nothing_else():
    run = RUNS["fig3-variant"]
    v = ps.variant(run, g_lower=0.3, r=5.0, eps=1e-3, c=2.0, T=1.0, nu=10.0, delta=0.5)
    p = v.params
    assert (p.g_lower, p.r, p.eps, p.c, p.T, p.nu, p.delta) == (0.3, 5.0, 1e-3, 2.0, 1.0, 10.0, 0.5)
    assert v.constraints == run.constraints and v.x0 == run.x0 and v.system is run.system
    assert "g_lower = 0.3" in v.name and v.name.startswith("fig3-variant")


def test_variant_free_scale_sigma_fuzzy_x0():
    run = RUNS["fig8"]
    assert not any(c.active for c in ps.variant(run, free=True).constraints)
    k2 = ps.variant(run, bound_scale=2.0)
    for a, b in zip(run.constraints, k2.constraints):
        assert isinstance(b.lower, Constant) and b.lower.c == pytest.approx(2 * a.lower.c)
    s3 = ps.variant(RUNS["fig3-variant"], bound_scale=3.0).constraints[0].lower
    assert isinstance(s3, Sinusoid) and (s3.offset, s3.amp) == pytest.approx((3 * 1.25, 3 * -0.1))
    assert all(c.sigma == 0.03 for c in ps.variant(run, sigma=0.03).constraints)
    assert len(ps.variant(run, fuzzy_rules=3).params.fuzzy.levels) == 3
    assert ps.variant(run, fuzzy_width=4.0).params.fuzzy.width == 4.0
    assert ps.variant(run, x0=(0.1, 0.2, 0.3)).x0 == (0.1, 0.2, 0.3)


def test_variant_of_a_ref47_run_puts_g_lower_and_c_in_its_baseline():
    run = RUNS["fig4-ref47-g1"]
    v = ps.variant(run, g_lower=0.5, ref47_c=4.0)
    assert dict(v.baseline) == {"c": 4.0, "g_lower": 0.5}
    assert v.params == run.params
    assert v.build().params.g_lower == 0.5 and v.build().params.c == 4.0


def test_variant_refuses_an_unknown_key():
    with pytest.raises(ValueError, match="unknown change 'colour'"):
        ps.variant(RUNS["fig8"], colour=1)


def test_changes_that_give_the_same_run_share_one_simulation():
    run = RUNS["fig3-variant"]
    base = ps._key(ps.variant(run))
    for ch in ({"delta": 1.0}, {"nu": 1.0}, {"m": 2}, {"sigma": 0.01}, {"bound_scale": 1.0}, {"fuzzy_rules": 7},
               {"fuzzy_width": 2.0}, {"r": 50.0, "eps": 1e-4}, {"x0": (5.0, 4.2)}):
        assert ps._key(ps.variant(run, **ch)) == base, ch
    assert ps._key(ps.variant(run, delta=2.0)) != base


def test_workers_reads_its_environment_variable(monkeypatch):
    monkeypatch.setenv(ps.WORKERS_ENV, "3")
    assert ps.workers() == 3
    monkeypatch.setenv(ps.WORKERS_ENV, "0")
    with pytest.raises(ValueError, match="positive integer"):
        ps.workers()


def test_parallel_and_serial_studies_give_the_same_rows(monkeypatch):
    run = RUNS["fig7-upper"]
    values = ((3.0, 2.0), (-1.0, 2.0), (1.0, 2.0))
    out = []
    for n in ("1", "2"):
        ps.clear_cache()
        monkeypatch.setenv(ps.WORKERS_ENV, n)
        out.append([(r["status"], r["max_abs_e1_after_T"], r["abs_u0"], r["energy"]) for r in ps.study(run, "x0", values)])
    ps.clear_cache()
    assert out[0] == out[1]


def test_a_row_is_the_run_metrics_and_tracks_means_within_the_tolerance():
    run = RUNS["fig7-upper"]
    row, res = ps.simulate_variant(run, keep=True)
    m = compute_metrics(res, tol=run.tolerance)
    assert row["max_abs_e1_after_T"] == m["max_abs_e1_after_T"] and row["abs_u0"] == m["abs_u0"]
    assert row["tracks"] is (res.status == "ok" and m["max_abs_e1_after_T"] <= run.tolerance)
    assert row["settling"] == m["settling_time"]
    # the residual level is the max over the second half after T, and |e_1| stays within 1.2 times it
    T = run.params.T
    half = res.t >= T + 0.5 * (res.t[-1] - T)
    assert row["residual"] == pytest.approx(float(np.max(np.abs(res.e1[half]))))
    k = np.searchsorted(res.t, row["settling_residual"])
    assert np.all(np.abs(res.e1[k:]) <= ps.RESIDUAL_BAND * row["residual"])


def test_truncate_is_the_first_seconds_of_the_run():
    run = RUNS["fig3"]
    _, res = ps.simulate_variant(run, keep=True)
    assert res.status == "boundary" and res.t_final < 18.0
    cut = ps.truncate(res, 15.0)
    assert cut.status == "ok" and cut.t[-1] <= 15.0 and cut.u.shape == cut.t.shape and cut.x.shape[1] == cut.t.size
    after = (res.t >= run.params.T) & (res.t <= 15.0)
    m = compute_metrics(cut, tol=run.tolerance)
    assert m["max_abs_e1_after_T"] == pytest.approx(float(np.max(np.abs(res.e1[after]))))
    assert ps.truncate(res, 40.0).status == "boundary"  # cut after the run stopped: its own status


# --------------------------------------------------------------------------- verdict objects and numbers
def test_verdict_validates_its_fields():
    with pytest.raises(ValueError, match="`sentence` must be a non-empty string"):
        ps.Verdict(True, "")
    with pytest.raises(ValueError, match="`holds` must be"):
        ps.Verdict(1.5, "x")
    assert ps.Verdict("partly", "x").word == "partly" and ps.Verdict(False, "x").word == "does not hold"


@pytest.mark.parametrize("v, text", [(0.09594, "0.0959"), (1154.4, "1150"), (1.95e5, "1.95e+05"), (1e-5, "1e-05"),
                                     (None, "none"), (0.0, "0"), (-0.00037, "-3.7e-04")])
def test_fmt(v, text):
    """ps.fmt is the book's one formatter (pptc.core.text.fmt): an exponent below 1e-3, None as 'none'."""
    assert ps.fmt(v) == text


def test_fmt_and_fmt_known_are_the_book_formatter_and_n_a_is_asked_for():
    from pptc.core import text

    assert ps.fmt is text.fmt and ps.fmt_known is text.fmt_known
    assert ps.fmt(None, none="n/a") == "n/a" == ps.fmt_known(None, none="n/a")
    # the tables of the parameter studies keep 'n/a' for a quantity not defined for that run
    md = ps.rows_markdown([{"e": None, "es": [None, 0.5]}], [("e", "e"), ("es", "es")])
    assert md.splitlines()[-1] == "| n/a | n/a, 0.5 |"


# --------------------------------------------------------------------------- verdict logic on hand-made rows
def _row(run, status="ok", e=0.1, u0=1.0, tol=0.2, **kw):
    return {"run": run, "status": status, "max_abs_e1_after_T": e, "abs_u0": u0, "tolerance": tol,
            "tracks": status == "ok" and e is not None and e <= tol, "min_margin": [1.0], "t_final": 10.0,
            "message": status, **kw}


def test_verdict_remark10_reads_the_direction_of_each_parameter():
    rows = []
    for r_ in (5.0, 50.0, 500.0):
        for eps in (1e-5, 1e-4, 1e-2):
            for nu in (0.1, 1.0, 10.0):
                # error falls with r, does not move with eps, rises as nu falls
                e = 0.1 * (50.0 / r_) ** 0.1 * (1.0 / nu) ** 0.05
                rows.append(_row("a", e=e, value_r=r_, value_eps=eps, value_nu=nu))
    v = ps.verdict_remark10(rows)
    assert v.holds == "partly"  # r helps, eps and nu do not
    assert v.numbers["r"]["a"]["e1T"][0] > v.numbers["r"]["a"]["e1T"][-1]
    assert "increasing r_i" in v.sentence and "decreasing nu_i" in v.sentence


def test_verdict_bound_independence_compares_with_the_unconstrained_run():
    rows = [_row("a", e=0.12, value=0.9), _row("a", e=0.101, value=2.0), _row("a", e=0.1, value=math.inf),
            _row("a", status="boundary", e=0.05, value=0.5)]
    for r in rows:
        r["abs_z1_0"] = 1.0
    v = ps.verdict_bound_independence(rows)
    assert v.holds == "only for wide boundaries"
    assert v.numbers["a"]["rel_change"][0.9] == pytest.approx(0.2)
    assert v.numbers["a"]["stopped"] == [(0.5, "boundary")]
    flat = [_row("b", e=0.1, value=k) for k in (0.9, 2.0, math.inf)]
    for r in flat:
        r["abs_z1_0"] = 1.0
    assert ps.verdict_bound_independence(flat).holds is True


def test_verdict_design_separates_input_from_error_effects():
    rows = [{**_row("a", e=0.1, u0=u), "parameter": "delta", "value": v} for v, u in ((0.1, 5.0), (1.0, 1.0), (10.0, 0.9))]
    v = ps.verdict_design(rows, "delta")
    assert v.holds is True and v.numbers["a"]["rel_u0"][0] == pytest.approx(4.0)
    rows[0]["status"], rows[0]["tracks"] = "boundary", False
    assert ps.verdict_design(rows, "delta").holds is False


def test_verdict_settling_splits_time_from_accuracy():
    rows = []
    for c, resid in ((25.0, 0.05), (1.0, 1.0)):
        for T in (0.1, 4.0):
            rows.append({**_row("fig3", e=resid, tol=0.1), "example": "Example 1", "controller": "pptc", "value_c": c,
                         "value_T": T, "residual": resid, "settling_residual": 0.05 if T > 1 else 0.02,
                         "abs_u0": 10.0 / T})
    v = ps.verdict_settling(rows)
    assert v.holds == "for the time, not for the accuracy"
    assert v.numbers["Example 1"]["tracking_c"] == [25.0]


def test_verdict_horizon_finds_the_horizon_that_changes_a_verdict():
    rows = [{"run": "a", "value": h, "status": "ok" if h < 18 else "boundary", "tracks": h < 18} for h in (10, 15, 20)]
    v = ps.verdict_horizon(rows)
    assert v.holds == "partly" and "with a horizon of 15 s but not with 20 s" in v.sentence


# --------------------------------------------------------------------------- the sensitivity plan
# (moved from tests/test_sensitivity.py with pptc.sensitivity: every assertion kept)
def test_nu_does_not_matter_when_every_p_i_is_one():
    """Example 2 has p_i = 1, so sigma_i = 1 whatever nu_i (Lemma 4 with gamma = 1)."""
    rows = ps.sweep(RUNS["fig8"], "nu", (0.1, 10.0))
    assert rows[0]["status"] == rows[1]["status"] == "ok"
    # exact: nu_i enters no expression of the law when p_i = 1, so the two solves are the same arithmetic
    # (equal at rtol 0.9e-6, 1e-6 and 1.1e-6 alike)
    assert rows[0]["energy"] == rows[1]["energy"] and rows[0]["abs_u0"] == rows[1]["abs_u0"]


def test_nu_matters_when_some_p_i_exceeds_one():
    """Example 1 has p_2 = 3: sigma_2 = 1/(4 nu_2) enters Lambda_2, so u(0) falls as nu grows."""
    rows = ps.sweep(RUNS["fig3-variant"], "nu", (0.1, 10.0))
    assert rows[0]["abs_u0"] > rows[1]["abs_u0"]


def test_smaller_g_lower_means_larger_initial_input_and_smaller_error():
    """Lambda_i is proportional to 1/g_lower^(1/p_i): the trade-off the scenarios choose from."""
    rows = ps.sweep(RUNS["fig8"], "g_lower", (1.0, 0.5, 0.2))
    u0 = [r["abs_u0"] for r in rows]
    err = [r["max_abs_e1_after_T"] for r in rows]
    assert u0[0] < u0[1] < u0[2]
    assert err[0] > err[1] > err[2]  # measured 0.1234 > 0.0487 > 0.0190, each to 3e-8 at rtol 0.9e-6 to 1.1e-6


def test_halving_every_boundary_of_example_2_breaks_the_run():
    rows = ps.sweep(RUNS["fig8"], "bound_scale", (0.5, 1.0))
    assert [r["status"] for r in rows] == ["boundary", "ok"]


def test_every_plan_entry_builds_a_valid_run():
    for parameter, values in ps.PLAN.items():
        for v in values:
            run = ps.plan_variant(RUNS["fig8"], parameter, v)
            run.build()  # validated parameters: no ValueError
    with pytest.raises(ValueError, match="`parameter` must be one of"):
        ps.plan_variant(RUNS["fig8"], "colour", 1)
