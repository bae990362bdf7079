"""The comparisons of Figs. 4, 6, 9 and 11, measured: each claim asserts what the numbers show.

Claims (Section IV):
* Figs. 4, 9: the proposed scheme tracks like [47] with a "much smaller" initial control input
  and (Fig. 9) "smaller control energy";
* Figs. 6, 11: [20] works only from an initial state inside the constraints; the proposed
  scheme from any bounded initial state.
"""
import math
import warnings

import numpy as np
import pytest

from pptc.core.baselines import Ref20, build
from pptc.core.controller import PPTC
from pptc.sim.metrics import compute_metrics
from pptc.paper.scenarios import FIGURES, RUNS


@pytest.fixture(scope="module")
def results():
    names = [r.name for f in ("fig4", "fig6", "fig9", "fig11") for r in FIGURES[f].runs]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {n: RUNS[n].simulate() for n in names}


def _m(results, name):
    return compute_metrics(results[name])


# ----------------------------------------------------------------------------- [20] as built
def test_ref20_is_the_pptc_law_without_kappa_and_without_stretching():
    run = RUNS["fig11-inside"]
    ref = build("ref20", run)
    assert isinstance(ref, Ref20) and ref.name == "ref20"
    assert ref.kappa_terms(0.3) == (1.0, 0.0)
    # after T the PPTC's kappa is constant, so both laws must agree exactly there
    pptc = PPTC(run.system, run.params, run.constraints, run.reference)
    rng = np.random.default_rng(3)
    for _ in range(20):
        t = run.params.T + rng.uniform(0.1, 20.0)
        x = [rng.uniform(-0.5, 0.5) + run.reference(t)[0], rng.uniform(-1, 1), rng.uniform(-5, 5)]
        th = rng.uniform(0, 2, 3).tolist()
        u1, d1 = pptc.law(t, x, th)
        u2, d2 = ref.law(t, x, th)
        assert u1 == pytest.approx(u2, rel=1e-13) and np.allclose(d1, d2, rtol=1e-13)
    # before T they differ (kbar_i = c_i + kappa_dot/kappa > c_i)
    t = 0.5 * run.params.T
    x = [run.reference(t)[0] + 0.3, 0.2, 0.1]
    assert pptc.law(t, x, [0.1] * 3)[0] != pytest.approx(ref.law(t, x, [0.1] * 3)[0], rel=1e-6)


def test_ref20_constrains_every_constrained_state_from_t0():
    run = RUNS["fig6-case2-deferred-boxB"]  # deferred constraints in the run
    ref = Ref20(run.system, run.params, run.constraints, run.reference)
    for con in ref.constraints:
        assert con.intervals == ((0.0, math.inf),)
        assert con.S(0.0) == (1.0, 0.0)


# ----------------------------------------------------------------------------- Fig. 6 against [20]
def test_fig6_as_printed_both_schemes_are_infeasible(results):
    for name in ("fig6-case1", "fig6-case2", "fig6-case1-ref20", "fig6-case2-ref20"):
        assert results[name].status == "infeasible" and "H_2(0) = 0" in results[name].message


def test_fig6_case1_in_box_A_both_schemes_work_alike(results):
    a, b = _m(results, "fig6-case1-boxA"), _m(results, "fig6-case1-ref20-boxA")
    assert results["fig6-case1-boxA"].status == "ok" and results["fig6-case1-ref20-boxA"].status == "ok"
    assert all(v > 0 for v in a["min_margin"]) and all(v > 0 for v in b["min_margin"])
    # after T the two laws coincide; their errors after T agree: 0.0960578270 both, 3e-12 relative apart at
    # rtol 1e-10, 6.4e-7 at 1e-6 (1.9e-7, 3.5e-7 at 1.1e-6, 0.9e-6: each solver's error); rel 1e-5 is 16 times
    # that (was 0.05)
    assert a["max_abs_e1_after_T"] == pytest.approx(b["max_abs_e1_after_T"], rel=1e-5)


def test_fig6_case2_with_constraints_from_t0_neither_scheme_holds_x2(results):
    """Box A contains case 2's x(0), yet both full-state runs reach x_2's bound within 1e-4 s."""
    for name in ("fig6-case2-boxA", "fig6-case2-ref20-boxA"):
        res = results[name]
        assert res.status == "boundary" and "state 2" in res.message
        assert res.t_final < 1e-4


def test_fig6_case2_outside_box_B_only_the_deferred_proposed_scheme_runs(results):
    assert results["fig6-case2-ref20-boxB"].status == "infeasible"
    assert "by 0.4" in results["fig6-case2-ref20-boxB"].message
    res = results["fig6-case2-deferred-boxB"]
    m = _m(results, "fig6-case2-deferred-boxB")
    assert res.status == "ok" and all(v > 0 for v in m["min_margin"])


def test_fig6_case1_in_box_B_ref20_cannot_hold_the_initial_transient(results):
    res = results["fig6-case1-ref20-boxB"]
    assert res.status == "boundary" and res.t_final < 1e-3


# ----------------------------------------------------------------------------- Fig. 11 against [20]
def test_fig11_ref20_inside_works_outside_is_infeasible_proposed_deferred_works(results):
    assert results["fig11-inside-ref20"].status == "ok"
    assert results["fig11-outside-ref20"].status == "infeasible"
    assert results["fig11-outside"].status == "infeasible"  # the proposed scheme with constraints from t = 0
    m = _m(results, "fig11-outside-variant")
    assert results["fig11-outside-variant"].status == "ok" and all(v > 0 for v in m["min_margin"])


# ----------------------------------------------------------------------------- the verdicts
def _verdict(results, fig, claim_start, against=None):
    from pptc.paper.comparisons import verdicts

    vs = [v for v in verdicts(fig, results) if v["claim"].startswith(claim_start)
          and (against is None or v.get("against") == against)]
    assert len(vs) == 1, (fig, claim_start, against)
    return vs[0]


@pytest.mark.parametrize("ref", ["fig4-ref47", "fig4-ref47-g1"])
def test_fig4_verdicts_tracking_alike_but_the_proposed_initial_input_is_larger(results, ref):
    """Example 1 (p = 1, 1): both track within 5% of max |y_d|, but the proposed u(0) is the larger."""
    assert _verdict(results, "fig4", "same practical", ref)["holds"] is True
    v = _verdict(results, "fig4", "the proposed initial", ref)
    assert v["holds"] is False
    assert v["numbers"]["ratio_proposed_over_ref47"] > 10  # measured 12.9 and 60.7 (u(0): no solver in it)
    assert _verdict(results, "fig4", "the proposed scheme uses less", ref)["holds"] is False


@pytest.mark.parametrize("ref", ["fig9-ref47", "fig9-ref47-g1"])
def test_fig9_verdicts_the_proposed_scheme_uses_less_input_and_energy(results, ref):
    """Example 2: the claims hold, by a factor of about 8 in u(0) and 9-13 in energy."""
    assert _verdict(results, "fig9", "same practical", ref)["holds"] is True
    v = _verdict(results, "fig9", "the proposed initial", ref)
    assert v["holds"] is True and v["numbers"]["ratio_proposed_over_ref47"] < 0.2
    e = _verdict(results, "fig9", "the proposed scheme uses less", ref)
    # measured 0.078 (c = 3) and 0.116 (g_lower = 1, c = 6) with the initial transient resolved; the energies
    # move by at most 1.1e-6 relative between rtol 1e-10 and 0.9e-6 to 1.1e-6
    assert e["holds"] is True and e["numbers"]["ratio_proposed_over_ref47"] < 0.2


def test_fig6_and_fig11_verdicts(results):
    for fig in ("fig6", "fig11"):
        # by construction: the [20] runs are the PPTC law with kappa = 1, refused outside by the initial check
        assert _verdict(results, fig, "[20] works")["holds"] == "by construction"
        assert _verdict(results, fig, "[20] does not work")["holds"] == "by construction"
        assert _verdict(results, fig, "[20] works")["sentence"].startswith("Holds by construction")
        assert "initial check" in _verdict(results, fig, "[20] does not work")["sentence"]
        assert _verdict(results, fig, "the proposed scheme works")["holds"] == (
            "only with a deferred start of the constraints (Remark 9(3))")


def test_comparison_runs_share_plant_reference_initial_state_and_solver():
    for fig, pairs in (("fig4", [("fig4-unconstrained", "fig4-ref47"), ("fig4-unconstrained", "fig4-ref47-g1")]),
                       ("fig9", [("fig9-unconstrained", "fig9-ref47"), ("fig9-unconstrained", "fig9-ref47-g1")]),
                       ("fig11", [("fig11-inside", "fig11-inside-ref20"), ("fig11-outside", "fig11-outside-ref20")])):
        for a, b in pairs:
            ra, rb = RUNS[a], RUNS[b]
            assert ra.system is rb.system and ra.reference == rb.reference
            assert ra.x0 == rb.x0 and ra.t_final == rb.t_final and ra.params.T == rb.params.T


@pytest.mark.parametrize("fig, expected, bound", [("fig4", False, 3.0), ("fig9", True, 0.8)])
def test_initial_input_at_matched_tracking_accuracy(fig, expected, bound):
    """Both laws over g_lower: at the error [47] reaches with g_lower = 1, the proposed |u(0)| is
    6.6 times [47]'s on Example 1 and half of it on Example 2 (measured)."""
    from pptc.paper.comparisons import matched_verdict, tradeoff

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = matched_verdict(fig, tradeoff(RUNS[f"{fig}-unconstrained"], RUNS[f"{fig}-ref47-g1"]))
    assert v["holds"] is expected
    ratios = [m["ratio_proposed_over_ref47"] for m in v["numbers"]["matched"]]
    assert ratios, "no [47] point inside the proposed scheme's range of errors"
    assert all((r > bound) if not expected else (r < bound) for r in ratios)
