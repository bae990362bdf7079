"""Sensitivity of the unprinted design values: properties the equations imply, measured."""
import warnings

import pytest

from pptc.paper.scenarios import RUNS
from pptc.studies.sensitivity import PLAN, _with, sweep


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def test_nu_does_not_matter_when_every_p_i_is_one():
    """Example 2 has p_i = 1, so sigma_i = 1 whatever nu_i (Lemma 4 with gamma = 1)."""
    rows = sweep(RUNS["fig8"], "nu", (0.1, 10.0))
    assert rows[0]["status"] == rows[1]["status"] == "ok"
    # exact: nu_i enters no expression of the law when p_i = 1, so the two solves are the same arithmetic
    # (equal at rtol 0.9e-6, 1e-6 and 1.1e-6 alike)
    assert rows[0]["energy"] == rows[1]["energy"] and rows[0]["abs_u0"] == rows[1]["abs_u0"]


def test_nu_matters_when_some_p_i_exceeds_one():
    """Example 1 has p_2 = 3: sigma_2 = 1/(4 nu_2) enters Lambda_2, so u(0) falls as nu grows."""
    rows = sweep(RUNS["fig3-variant"], "nu", (0.1, 10.0))
    assert rows[0]["abs_u0"] > rows[1]["abs_u0"]


def test_smaller_g_lower_means_larger_initial_input_and_smaller_error():
    """Lambda_i is proportional to 1/g_lower^(1/p_i): the trade-off the scenarios choose from."""
    rows = sweep(RUNS["fig8"], "g_lower", (1.0, 0.5, 0.2))
    u0 = [r["abs_u0"] for r in rows]
    err = [r["max_abs_e1_after_T"] for r in rows]
    assert u0[0] < u0[1] < u0[2]
    assert err[0] > err[1] > err[2]  # measured 0.1234 > 0.0487 > 0.0190, each to 3e-8 at rtol 0.9e-6 to 1.1e-6


def test_halving_every_boundary_of_example_2_breaks_the_run():
    rows = sweep(RUNS["fig8"], "bound_scale", (0.5, 1.0))
    assert [r["status"] for r in rows] == ["boundary", "ok"]


def test_every_plan_entry_builds_a_valid_run():
    for parameter, values in PLAN.items():
        for v in values:
            run = _with(RUNS["fig8"], parameter, v)
            run.build()  # validated parameters: no ValueError
    with pytest.raises(ValueError, match="`parameter` must be one of"):
        _with(RUNS["fig8"], "colour", 1)
