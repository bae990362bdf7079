"""pptc.sim.measures: the one home of the measures of a run that the pages, figures and verdicts quote (issue 13)."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from pptc.sim import measures


def test_spans_end_at_the_last_sample_or_at_the_sample_back():
    t = np.arange(6.0)
    mask = np.array([True, True, False, False, True, True])
    assert measures.spans(t, mask) == [(0.0, 1.0), (4.0, 5.0)]
    assert measures.spans(t, mask, end="back") == [(0.0, 2.0), (4.0, 5.0)]  # the last one runs to the end
    one = np.array([False, False, True, False, False, False])
    assert measures.spans(t, one) == [(2.0, 2.0)] and measures.spans(t, one, end="back") == [(2.0, 3.0)]
    assert measures.spans(t, np.zeros(6, bool)) == []
    with pytest.raises(ValueError, match="end='first'"):
        measures.spans(t, mask, end="first")
    with pytest.raises(ValueError, match="mask"):
        measures.spans(t, mask[:3])


def test_spans_have_one_home():
    """Plotting draws the constraint intervals with measures.spans itself: no copy of its own to drift."""
    from pptc.sim import measures as m, plotting

    assert plotting.mask_spans is m.spans and not hasattr(plotting, "_active_spans")


def _result(alpha, x2, L, H, S=None, Hm=None):
    n = len(alpha)
    t = np.linspace(0.0, 1.0, n)
    one = np.ones(n)
    r = SimpleNamespace(t=t, alpha=np.vstack([alpha]), x=np.vstack([np.zeros(n), x2]),
                        S=np.vstack([one, one if S is None else S]), L=np.vstack([one, L]), H=np.vstack([one, H]))
    if Hm is not None:
        r.Hm = np.vstack([one, Hm])
    return r


def test_alpha_outside_box_one_dict_for_every_caller():
    n = 5
    r = _result(np.array([-3.0, 0.0, 2.5, 0.0, 0.0]), np.zeros(n), np.full(n, 1.0), np.full(n, 2.0),
                Hm=np.array([0.5, 1.0, 0.1, 1.0, 1.0]))
    d = measures.alpha_outside_box(r, state=2)
    assert d["samples"] == d["samples_out"] == 2 and d["samples_constrained"] == 5
    assert d["sample_spans"] == [(0.0, 0.0), (0.5, 0.5)] and d["spans"] == [(0.0, 0.25), (0.5, 0.75)]
    assert d["time_out"] == pytest.approx(0.5) and d["t_last"] == 0.5
    # farthest beyond its boundary: -3 is 2 beyond -1; largest relative to it: |-3|/1 = 3 against 2.5/2
    assert (d["alpha_extreme"], d["bound_at_extreme"], d["side_at_extreme"]) == (-3.0, -1.0, "lower")
    assert d["largest_excursion"] == pytest.approx(2.0) and d["extreme"] == {"t": 0.0, "alpha": -3.0, "bound": -1.0}
    assert d["x_inside"] is True and d["x_min_margin"] == 1.0
    # the request script-H_2 alpha_1 = -1.5, 0, 0.25, 0, 0: outside only at t = 0
    assert d["request_spans"] == [(0.0, 0.25)] and d["request_min_margin"] == pytest.approx(-0.5)
    # never constrained: no sample counts and x_inside is not decided
    d0 = measures.alpha_outside_box(_result(np.full(n, 9.0), np.zeros(n), np.ones(n), np.ones(n), S=np.zeros(n)))
    assert d0["samples"] == 0 and d0["x_inside"] is None and d0["extreme"] is None and d0["largest_excursion"] == 0.0


def test_alpha_outside_box_is_the_one_the_claims_and_pages_use():
    from pptc.present import pages
    from pptc.verdicts import claims

    assert claims.alpha_outside_box is measures.alpha_outside_box is pages.alpha_outside_box
    for bad in (1, 0, 2.5, True):
        with pytest.raises(ValueError, match="state="):
            measures.alpha_outside_box(_result(np.zeros(3), np.zeros(3), np.ones(3), np.ones(3)), state=bad)


def test_the_figure_caption_quotes_the_measure():
    from pptc.present import figures

    n = 5
    r = _result(np.array([-3.0, 0.0, 2.5, 0.0, 0.0]), np.zeros(n), np.full(n, 1.0), np.full(n, 2.0))
    text = figures._alpha_claim(r, "x2")
    assert "on [0, 0] s and [0.5, 0.5] s" in text and "reaches -3 at t = 0 s, against -L_2 = -1" in text
    assert figures._alpha_claim(_result(np.zeros(n), np.zeros(n), np.ones(n), np.ones(n)), "x2").startswith(
        "Measured: alpha_1 stays inside")
