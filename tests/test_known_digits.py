"""Issue 11: a page prints a simulated number to the digits it is known to, and noise as a property."""
import json
from pathlib import Path

import pytest

from pptc.verdicts.claims import _below
from pptc.studies.paramstudy import fmt, fmt_known
from pptc.present.report import checked_cells, tolerance_nudge

BOOK = Path(__file__).resolve().parents[1] / "book"


@pytest.mark.parametrize("v, digits, expect", [
    (0.09605010, 3, "0.096"),    # fig3-variant x4 at the default tolerances: on the edge of 0.0960 / 0.0961
    (0.09605003, 3, "0.096"),    # ... at 1000x tighter: the same text
    (0.0961234, 3, "0.0961"),    # away from an edge: three digits
    (17.841437, 3, "17.8"),
    (1.0, 3, fmt(1.0)),
])
def test_fmt_known_drops_a_digit_only_on_a_rounding_edge(v, digits, expect):
    assert fmt_known(v, digits) == expect


def test_fmt_known_is_stable_across_the_edge_and_leaves_non_numbers_to_fmt():
    # two values 1e-7 relative apart (two machines) on either side of 0.09605 print alike
    assert fmt_known(0.09605 * (1 - 1e-7)) == fmt_known(0.09605 * (1 + 1e-7))
    assert fmt(0.09605 * (1 - 1e-7)) != fmt(0.09605 * (1 + 1e-7))  # which fmt alone does not do
    for v in (None, float("nan"), float("inf")):
        assert fmt_known(v) == fmt(v)


def test_below_states_noise_as_its_bound():
    assert _below(7.2e-14, 1e-12) == _below(6.2e-14, 1e-12) == "less than 1e-12"  # the two machines
    assert _below(-3e-13, 1e-12) == "less than 1e-12"
    assert _below(2e-12, 1e-12) == fmt(2e-12)  # not noise below the bound: the value itself
    assert _below(None, 1e-12) == "n/a"  # the claims page marks a missing value n/a (pptc.core.text.fmt, none="n/a")


def test_checked_cells_counts_what_nbval_compares():
    got = checked_cells(BOOK)
    by_hand = {}
    for p in sorted(BOOK.glob("*.ipynb")):
        cells = json.loads(p.read_text())["cells"]
        by_hand[p.stem] = sum(1 for c in cells if c["cell_type"] == "code" and "NBVAL_CHECK_OUTPUT" in "".join(c["source"]))
    assert got["per_page"] == by_hand and got["checked"] == sum(by_hand.values()) > 0
    assert got["pages"] == len(by_hand)


def test_a_nudge_of_rtol_by_1e_12_changes_the_samples_not_the_published_numbers():
    nudge = tolerance_nudge("fig3", rel=1e-12)
    assert nudge["status"] == ["boundary", "boundary"]
    assert nudge["identical"] is False  # bit for bit: nothing (measured: 18336 against 62330 evaluations)
    assert nudge["same_3_digits"] is True
    # the stop, located by Radau, agrees far beyond 3 digits (measured 17.84143747 both)
    assert abs(nudge["t_end"][0] - nudge["t_end"][1]) < 1e-6
