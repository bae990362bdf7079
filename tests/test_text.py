"""pptc.core.text: the one number formatter of the book (issue 13). Expected strings are written out by hand."""
import math

import pytest

from pptc.core.text import fmt, fmt_array, fmt_known


@pytest.mark.parametrize("v, out", [
    (0.0959123, "0.0959"), (17.84, "17.8"), (1150.2, "1150"), (17400, "17400"), (99999.9, "1e+05"),
    (1.19e6, "1.19e+06"), (1.2e5, "1.2e+05"), (0.00123, "0.00123"), (0.000999, "9.99e-04"), (4.2e-5, "4.2e-05"),
    (0, "0"), (-3.14159, "-3.14"), (math.inf, "inf"), (-math.inf, "-inf"), (math.nan, "nan"), (True, "True"),
])
def test_fmt(v, out):
    assert fmt(v) == out


def test_fmt_missing_and_digits():
    assert fmt(None) == "none" and fmt(None, none="n/a") == "n/a"
    assert fmt(0.0959123, 2) == "0.096" and fmt(123456, 4) == "1.235e+05"


def test_fmt_known_drops_an_unknown_digit():
    # 0.09605010 sits on the 3-digit rounding edge at rel 1e-5 (0.0960 / 0.0961), so one digit goes
    assert fmt_known(0.09605010) == "0.096"
    assert fmt_known(0.0959123) == "0.0959"
    assert fmt_known(None, none="n/a") == "n/a"


def test_fmt_array():
    assert fmt_array([1, 2.5e-6, -40000.4]) == "[1, 2.5e-06, -40000]"
