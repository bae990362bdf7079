"""The what-if widgets (pptc.widgets), driven without a browser: control values are set from Python
and the test reads back the run that was rebuilt, the status shown, the refusal messages, the
handling of a change made while a run is computing, a user's fourth-order system, and the
precomputed sliders of the static book (classes, links, labels that name their runs)."""
from __future__ import annotations

import html
import math
import threading
from dataclasses import replace

import numpy as np
import pytest

import ipywidgets  # pinned in requirements.txt: a missing install fails here, never skips

import pptc  # noqa: E402
from pptc.present import widgets as W  # noqa: E402
from pptc.core.constraints import Constant, Custom, ExpApproach, Hyperbolic, Sinusoid  # noqa: E402
from pptc.paper.scenarios import RUNS, Run, get_run  # noqa: E402
from pptc.core.text import fmt  # noqa: E402

INF = math.inf
PNG = b"\x89PNG\r\n\x1a\n"


def shown(wi, text):
    """True when the widget's status line shows ``text`` (HTML-escaped, as the page renders it)."""
    return html.escape(text, quote=False) in wi.status.value


def short(name="fig3-variant", t_final=9.0):
    """A scenario run on a short horizon (fast), still crossing T and Example 1's first interval start."""
    return replace(get_run(name), t_final=t_final)


def order4_run(t_final=4.0):
    """A user's fourth-order plant (the README's example before issue 14) in a shrinking funnel, as a user would
    build its scenario."""
    plant = pptc.HighOrderSystem(
        f=(lambda x: 0.1 * math.sin(x[0]), lambda x: -x[1], lambda x: 0.2 * x[0] * x[2], lambda x: -x[3]),
        g=(lambda x: 1.0,) * 4, p=(1, 3, 1, 1), name="my fourth-order plant")
    funnel = pptc.Hyperbolic(0.1, 2.0)
    cons = (pptc.funnel(funnel, funnel, q=4),) + (pptc.unconstrained(q=4),) * 3
    return Run(name="my-plant", figure="user", label="my fourth-order plant in a funnel", system=plant,
               reference=pptc.SumOfSines((0.5,), (1.0,)), constraints=cons,
               params=pptc.PPTCParams(T=3.0, g_lower=0.5), x0=(0.5, 0.0, 0.0, 0.0), t_final=t_final)


# --------------------------------------------------------------------------- intervals as text
def test_parse_intervals_reads_what_format_writes():
    assert W.parse_intervals("8-18, 32-42") == ((8.0, 18.0), (32.0, 42.0))
    assert W.parse_intervals(" 8 to inf ") == ((8.0, INF),)
    assert W.parse_intervals("none") == () == W.parse_intervals("")
    for ivs in (((8.0, 18.0), (32.0, 42.0)), ((0.0, INF),), (), ((1.5, 2.25),)):
        assert W.parse_intervals(W.format_intervals(ivs)) == ivs


@pytest.mark.parametrize("text, match", [
    ("18-8", r"the constraint intervals of x_2: interval 1 ends at t = 8 s, before it starts at t = 18 s; got '18-8'"),
    ("8-18, 12-20", r"ordered and disjoint: interval 2 starts at t = 12 s, before interval 1 ends at t = 18 s"),
    ("8-inf, 20-30", r"interval 2 follows an interval that never ends"),
    ("-1-4", r"interval 1 starts at t = -1 s < 0"),
    ("eight to ten", r"interval 1 'eight to ten' is not of the form start-end"),
])
def test_parse_intervals_refuses_with_the_state_and_the_interval(text, match):
    with pytest.raises(ValueError, match=match):
        W.parse_intervals(text, "x_2")


# --------------------------------------------------------------------------- boundaries
@pytest.mark.parametrize("b", [Constant(0.5), Sinusoid(1.25, -0.1), Sinusoid(1.0, 0.2, 1.0, 5.0),
                               ExpApproach(1.0, 0.9, 2.0, 0.3), Hyperbolic(0.15, 3.5, 1.0),
                               Custom(lambda t: 2.0 + math.cos(t), lambda t: -math.sin(t), "2 + cos t")])
def test_scale_boundary_scales_value_and_rate(b):
    k = 3.0
    s = W.scale_boundary(b, k)
    assert type(s) is type(b)
    for t in (0.0, 0.7, 5.0, 31.0):
        (v, r), (sv, sr) = b(t), s(t)
        assert sv == pytest.approx(k * v, rel=1e-12) and sr == pytest.approx(k * r, rel=1e-12, abs=1e-15)
    assert W.scale_boundary(b, 1.0) is b
    with pytest.raises(ValueError, match="a boundary scale must be positive"):
        W.scale_boundary(b, 0.0)


# --------------------------------------------------------------------------- the model
@pytest.mark.parametrize("name", sorted(RUNS))
def test_every_scenario_maps_to_its_controls_and_back_unchanged(name):
    run = RUNS[name]
    assert W.build_run(run, W.controls_of(run)) is run


def test_build_run_applies_each_control_and_lists_it():
    base = get_run("fig3-variant")
    c = W.controls_of(base)
    new = replace(c, T=1.0, eps=1e-3, g_lower=0.05, c=(10.0, 20.0), sigma=0.02, x0=(1.0, 0.5), t_final=12.0,
                  intervals=(((2.0, 12.0),), ((2.0, INF),)), scale=(1.0, 2.0), p=("1", "5/3"))
    run = W.build_run(base, new)
    assert run is not base and not run.as_printed
    assert (run.params.T, run.params.eps, run.params.g_lower, run.params.c) == (1.0, 1e-3, 0.05, (10.0, 20.0))
    assert run.x0 == (1.0, 0.5) and run.t_final == 12.0
    assert [con.intervals for con in run.constraints] == [((2.0, 12.0),), ((2.0, INF),)]
    assert all(float(np.ravel(con.sigma)[0]) == 0.02 for con in run.constraints)
    assert [str(p) for p in run.system.p] == ["1", "5/3"] and "p=(1, 5/3)" in run.system.name
    L2, H2 = base.constraints[1].lower, base.constraints[1].upper
    for t in (0.5, 9.0):
        assert run.constraints[1].lower(t)[0] == pytest.approx(2 * L2(t)[0])
        assert run.constraints[1].upper(t)[0] == pytest.approx(2 * H2(t)[0])
    assert run.constraints[0].lower is base.constraints[0].lower  # scale 1: the same boundary
    changes = " | ".join(run.changes)
    for text in ("T = 1 (base 4)", "eps = 0.001", "g_lower = 0.05 (base 0.1)", "c_i = (10, 20)", "sigma = 0.02",
                 "x0 = (1, 0.5)", "horizon 12 s", "intervals of e_1: 2-12 (base 8-18, 32-42)",
                 "boundaries of x_2 times 2", "p = (1, 5/3)"):
        assert text in changes, (text, changes)
    assert run.changes[: len(base.changes)] == base.changes  # the base variant's own changes are kept
    # the controls of the new run are the ones asked for: the label of a position names its run
    assert W.controls_of(run) == replace(new, scale=(1.0, 1.0))


@pytest.mark.parametrize("change, match", [
    (dict(T=-1.0), r"`T` must be positive; got T=-1.0"),
    (dict(eps=1.5), r"`eps` must lie in \(0, 1\)"),
    (dict(g_lower=2.0), r"`g_lower` = 2.0 of PPTCParams exceeds the known lower bound"),
    (dict(p=("1", "2")), r"`p_2` must be a ratio of odd integers"),
    (dict(controller="ref47"), r"\[47\] is for strict-feedback systems: every p_i must be 1; got p_2=3"),
    (dict(c=(25.0, 0.0)), r"`c` must be positive"),
])
def test_build_run_refuses_an_invalid_combination_naming_the_control(change, match):
    base = get_run("fig3-variant")
    with pytest.raises(ValueError, match=match):
        W.build_run(base, replace(W.controls_of(base), **change))


@pytest.mark.parametrize("change, match", [
    (dict(scale=(1.0, 0.0)), r"the boundary scale of x_2 must be positive \(it multiplies L_2 and H_2\); got 0"),
    (dict(intervals=("8-18", "20-10")), r"the constraint intervals of x_2: interval 1 ends at t = 10 s"),
    (dict(t_final=0.0), r"the horizon `t_final` must be positive"),
    (dict(x0=(1.0,)), r"`p` must hold one value per state \(1\); got 2"),
    (dict(controller="lqr"), r"`controller` must be one of \['pptc', 'ref20', 'ref47'\]"),
])
def test_controls_refuse_values_that_make_no_scenario(change, match):
    c = W.controls_of(get_run("fig3-variant"))
    with pytest.raises(ValueError, match=match):
        replace(c, **change)


def test_intervals_for_a_state_without_boundaries_are_refused():
    base = get_run("fig7-upper")  # x_2 has no boundaries there
    c = W.controls_of(base)
    with pytest.raises(ValueError, match=r"x_2 has no boundaries L_2, H_2 in run 'fig7-upper'"):
        W.build_run(base, replace(c, intervals=(c.intervals[0], ((1.0, 2.0),))))


def test_vary_shifts_every_interval_so_that_the_first_starts_at_the_value():
    c = W.controls_of(get_run("fig3-variant"))
    v = W.vary(c, "start", 2.0)
    assert v.intervals == (((2.0, 12.0), (26.0, 36.0)), ((2.0, INF),))
    assert W.vary(c, "c", 5.0).c == (5.0, 5.0) and W.vary(c, "T", 1.0).T == 1.0
    with pytest.raises(ValueError, match="`parameter` must be one of"):
        W.vary(c, "sigma_1", 1.0)
    with pytest.raises(ValueError, match="`start` needs a constrained state"):
        W.vary(W.controls_of(get_run("fig4-ref47")), "start", 1.0)


def test_draw_gives_a_png_for_a_run_and_for_one_that_never_started():
    run = short(t_final=5.0)
    png = W.draw(run.simulate(), dpi=40)
    assert png.startswith(PNG) and len(png) < 60_000
    bad = W.build_run(run, W.vary(W.controls_of(run), "start", 0.0))
    res = bad.simulate()
    assert res.status == "infeasible"
    assert W.draw(res, dpi=40).startswith(PNG)
    webp = W.draw(run.simulate(), dpi=40, fmt="webp")
    assert webp[:4] == b"RIFF" and webp[8:12] == b"WEBP" and len(webp) < len(png)
    with pytest.raises(ValueError, match="`fmt` must be 'png' or 'webp'; got fmt='gif'"):
        W.draw(res, fmt="gif")


def test_summary_names_status_tracking_and_metrics():
    out = W.evaluate(short())
    s = W.summary(out)
    assert s["status"] == "ok" and s["tracks"] in ("tracks", "does not track")
    assert s["max_e1"] == fmt(out.metrics['max_abs_e1_after_T'])  # the book's one formatter
    assert s["u0"] == fmt(out.metrics['abs_u0']) and "e_1" in s["margins"]
    assert "<table" in W.metrics_html(out) and "max |e_1| after T" in W.metrics_html(out)
    stopped = W.evaluate(W.build_run(short(), W.vary(W.controls_of(short()), "start", 0.0)))
    s = W.summary(stopped)
    assert s["status"] == "infeasible" and s["settling"] == "n/a (run stopped)" and s["tracks"] == "not judged"


# --------------------------------------------------------------------------- the live widget
def test_whatif_shows_the_base_run_and_rebuilds_on_each_change():
    wi = W.whatif(short(), background=False)
    assert isinstance(wi, ipywidgets.Widget) and isinstance(wi, W.WhatIf)
    assert "pptc-live-whatif" in wi._dom_classes
    first = wi.outcome
    assert first.ok and first.run.name == "fig3-variant" and wi.image.value == first.image
    assert shown(wi, first.metrics["verdict"])
    wi.controls["T"].value = 2.0
    assert wi.outcome.run.params.T == 2.0 and "T = 2 (base 4)" in wi.outcome.run.changes
    assert shown(wi, wi.outcome.metrics["verdict"]) and wi.image.value == wi.outcome.image
    wi.controls["x0"][0].value = 1.0
    assert wi.outcome.run.x0 == (1.0, 4.2) and wi.outcome.run.params.T == 2.0  # both changes kept
    wi.controls["intervals"][1].value = "0-inf"  # x_2 constrained from t = 0: H_2(0) = 0.8 < x_2(0) = 4.2
    assert wi.outcome.result.status == "infeasible" and "infeasible" in wi.status.value
    assert len(wi.outcomes) == 4 and not wi.computing


def test_whatif_refuses_invalid_combinations_in_the_widget_not_with_a_traceback():
    wi = W.whatif(short(), background=False)
    shown = wi.image.value
    wi.controls["intervals"][0].value = "18-8, 32-42"
    assert wi.outcome.error is not None and wi.outcome.run is None
    assert "Not a valid scenario" in wi.status.value
    assert "interval 1 ends at t = 8 s, before it starts at t = 18 s" in wi.status.value
    assert wi.image.value == shown  # the last valid run stays on view, and the status says so
    wi.controls["intervals"][0].value = "8-18, 32-42"
    assert wi.outcome.ok and wi.outcome.run is not None
    wi.controls["scale"][1].value = 0.0
    assert "the boundary scale of x_2 must be positive" in wi.status.value and wi.outcome.error
    wi.controls["scale"][1].value = 2.0
    assert wi.outcome.ok and "boundaries of x_2 times 2" in wi.outcome.run.changes
    wi.controls["controller"].value = "ref47"  # p_2 = 3: not for [47]
    assert "every p_i must be 1" in wi.status.value


def test_controller_choice_disables_the_controls_it_does_not_use():
    wi = W.whatif(short(t_final=5.0), background=False)
    assert not wi.controls["c"][0].disabled and wi.notes.value == ""
    wi.controls["p"][1].value = "1"
    wi.controls["controller"].value = "ref47"
    assert wi.outcome.ok and wi.outcome.run.controller == "ref47"
    assert all(x.disabled for x in wi.controls["c"] + wi.controls["intervals"] + wi.controls["scale"])
    assert wi.controls["eps"].disabled and not wi.controls["T"].disabled and "[47] is unconstrained" in wi.notes.value
    wi.controls["controller"].value = "ref20"
    assert wi.controls["sigma"].disabled and not wi.controls["c"][0].disabled and "[20]" in wi.notes.value


def test_a_change_during_a_computation_is_processed_with_the_latest_values(monkeypatch):
    wi = W.whatif(short(t_final=5.0), background=True)
    started, release = threading.Event(), threading.Event()
    seen = []
    real = W.evaluate

    def slow(run, controls=None):
        seen.append(run.params.T)
        started.set()
        assert release.wait(30)
        return real(run, controls)

    monkeypatch.setattr(W, "evaluate", slow)
    wi.controls["T"].value = 1.0  # starts a computation in the background
    assert started.wait(30) and wi.computing
    assert "computing" in wi.status.value
    wi.controls["T"].value = 2.0  # both arrive while T = 1 is computing
    wi.controls["T"].value = 3.0
    assert "a newer change is queued" in wi.status.value
    release.set()
    assert wi.wait(60) and not wi.computing
    assert seen == [1.0, 3.0]  # the intermediate value is skipped, the latest is not lost
    assert wi.outcome.run.params.T == 3.0 and shown(wi, wi.outcome.metrics["verdict"])
    assert [o.run.params.T for o in wi.outcomes] == [4.0, 1.0, 3.0]


def test_set_values_changes_several_controls_with_one_computation():
    wi = W.whatif(short(t_final=5.0), background=False)
    wi.set_values(T=2.0, x0=(1.0, 0.5), intervals=("8-18", ((8.0, INF),)))
    assert len(wi.outcomes) == 2
    assert wi.outcome.run.params.T == 2.0 and wi.outcome.run.x0 == (1.0, 0.5)
    assert wi.outcome.run.constraints[0].intervals == ((8.0, 18.0),)
    with pytest.raises(ValueError, match="`K` is not a control"):
        wi.set_values(K=1.0)


def test_whatif_takes_a_run_name_and_refuses_anything_else():
    with pytest.raises(ValueError, match="`name` must be one of"):
        W.whatif("fig99")
    with pytest.raises(ValueError, match="`run` must be a pptc.scenarios.Run or the name of one"):
        W.whatif(3.0)


def test_a_users_fourth_order_system_works_in_the_same_widget():
    wi = W.whatif(order4_run(), background=False)
    assert wi.outcome.ok and wi.outcome.result.n == 4 and wi.outcome.result.status == "ok"
    for k in ("x0", "p", "c", "intervals", "scale"):
        assert len(wi.controls[k]) == 4
    assert wi.controls["intervals"][0].value == "0-inf" and wi.controls["intervals"][3].value == "none"
    wi.controls["x0"][3].value = 0.2
    wi.controls["p"][1].value = "5/3"
    run = wi.outcome.run
    assert run.x0 == (0.5, 0.0, 0.0, 0.2) and [str(p) for p in run.system.p] == ["1", "5/3", "1", "1"]
    assert wi.outcome.ok and shown(wi, wi.outcome.metrics["verdict"])
    wi.controls["intervals"][2].value = "1-2"  # x_3 has no boundaries in this scenario
    assert "x_3 has no boundaries" in wi.status.value


# --------------------------------------------------------------------------- precomputed what-ifs
def test_precomputed_sliders_link_to_stacks_of_labelled_runs():
    base = short(t_final=6.0)
    grid = {"T": (1.0, 2.0), "start": (0.0, 2.0)}
    st = W.precomputed(base, grid, dpi=30)
    assert st.runs == 5  # (1, 2, 4) for T and (0, 2, 8) for the start: the base run is simulated once
    boxes = st.widget.children
    assert len(boxes) == 2 and all("pptc-whatif" in b._dom_classes for b in boxes)
    for p, want in (("T", ["1 s", "2 s", "4 s"]), ("start", ["0 s", "2 s", "8 s"])):
        slider, stack, link = st.sliders[p], st.stacks[p], st.links[p]
        assert "pptc-whatif-slider" in slider._dom_classes
        assert [lab for lab, _ in slider.options] == want
        assert (link.source, link.target) == ((slider, "index"), (stack, "selected_index"))
        # it opens at the first position that is not the base and ran to its end: T = 1 s; for the start,
        # 2 s (0 s is infeasible)
        assert slider.index == stack.selected_index == want.index("2 s" if p == "start" else "1 s")
        for k, (txt, controls, out) in enumerate(st.positions[p]):
            label, *img = stack.children[k].children
            assert "pptc-whatif-label" in label._dom_classes
            assert txt == want[k] and txt in label.value
            if out.run is not None:  # the label names the run that was simulated
                assert f"T = {W.value_text('T', out.run.params.T)}" in label.value
                first = min(ivs[0][0] for ivs in (c.intervals for c in out.run.constraints) if ivs)
                assert f"constraints from {W.value_text('start', first)}" in label.value
            assert out.metrics["status"] in label.value
    # the base position is one widget shared by both sliders
    assert st.stacks["T"].children[2] is st.stacks["start"].children[2]
    assert st.image_bytes > 0 and st.seconds > 0
    # a start at t = 0 constrains e_1(0) = 5 > H_1(0): infeasible, and the label says so
    assert st.positions["start"][0][2].metrics["status"] == "infeasible"
    assert "infeasible" in st.stacks["start"].children[0].children[0].value


def test_precomputed_refuses_unknown_parameters_and_duplicate_readouts():
    with pytest.raises(ValueError, match="`grid` keys must be among"):
        W.precomputed(short(), {"K": (1, 2)})
    with pytest.raises(ValueError, match="must differ in their readouts"):
        W.precomputed(short(), {"T": (1.0, 1.0001)})


def test_precomputed_positions_as_rows_and_text():
    st = W.precomputed(short(t_final=6.0), {"start": (0.0, 2.0)}, dpi=30)
    rows = st.rows()
    assert [(r["parameter"], r["value"], r["status"]) for r in rows] == [
        ("start", "0 s", "infeasible"), ("start", "2 s", "ok"), ("start", "8 s", "ok")]
    assert st.position("start", "2 s") is rows[1]["outcome"]
    with pytest.raises(ValueError, match=r"slider 'start' has no position '3 s'"):
        st.position("start", "3 s")
    text = st.text().splitlines()
    assert len(text) == 5 and text[1] == "constraints from:" and text[2].split()[:4] == ["0", "s", "infeasible", "-"]
    assert fmt(rows[1]['abs_u0']) in text[3] and max(len(t) for t in text) <= 78
    assert len(st.change_seconds()) == 2 and all(s > 0 for s in st.change_seconds())  # the infeasible one is not drawn


def test_a_refused_position_says_why_in_its_label_and_image():
    st = W.precomputed(short(t_final=6.0), {"g_lower": (2.0,)}, dpi=30)
    refused = st.position("g_lower", "2")
    assert refused.error and "exceeds the known lower bound" in refused.error and refused.run is None
    assert refused.image.startswith(b"RIFF") and refused.image[8:12] == b"WEBP"  # an image too: moving the
    # slider always changes the one shown
    label = st.stacks["g_lower"].children[1].children[0].value
    assert "g_lower = 2" in label and "not a valid scenario" in label
    assert [r["status"] for r in st.rows()] == ["ok", "refused"]


def test_every_table_cell_of_the_live_what_if_is_named():
    """issue 15: the per-state cells of the live widget, which have no visible label of their own, are named by
    their tooltip (book/_static_src/pptc-a11y.js makes it their aria-label)."""
    wi = W.whatif(short(), background=False)
    n = len(wi.controls["x0"])
    assert [c.tooltip for c in wi.controls["x0"]] == [f"x_{i}(0)" for i in range(1, n + 1)]
    for name in ("p", "c", "intervals", "scale"):
        tips = [c.tooltip for c in wi.controls[name]]
        assert len(set(tips)) == n and all(f"_{i + 1}" in t for i, t in enumerate(tips)), (name, tips)


# --------------------------------------------------------------------------- issue 14: no dead controls, legible
def test_the_live_widget_says_it_needs_jupyter_and_gives_the_command():
    wi = W.whatif(short(), background=False)
    assert "pptc-needs-jupyter" in wi._dom_classes
    assert wi.children[0] is wi.needs and W.JUPYTER_COMMAND in html.unescape(wi.needs.value)
    assert "jupyter lab --allow-root book/whatifs.ipynb" in W.JUPYTER_COMMAND
    own = W.whatif(short(), background=False, command="jupyter lab --allow-root mine.ipynb")
    assert "jupyter lab --allow-root mine.ipynb" in own.needs.value
    with pytest.raises(ValueError, match="`command` must be the command that opens the page in Jupyter"):
        W.whatif(short(), command="python mine.py")
    # the image shown carries the size of its smallest text (the legibility record), updated with each run
    from pptc.present.legibility import dom_class

    assert wi.outcome.min_text_px == pytest.approx(W.MIN_PT * W.LIVE_DPI / 72)
    assert dom_class(wi.outcome.min_text_px) in wi.image._dom_classes
    wi.controls["T"].value = 2.0
    assert [c for c in wi.image._dom_classes if c.startswith("pptc-min-text-px-")] == [dom_class(wi.outcome.min_text_px)]


def test_draw_raises_every_text_to_the_minimum_size():
    from pptc.present.legibility import min_text_px
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.subplots()
    ax.set_title("small", fontsize=5)
    W._at_least(fig, 9.0)
    assert min_text_px(fig, dpi=80) == pytest.approx(10.0)
    png, px = W._draw(short(t_final=5.0).simulate(), dpi=80)
    assert px == pytest.approx(10.0) and png.startswith(PNG)


def test_precomputed_images_one_size_drawn_over_the_base_and_recorded(monkeypatch):
    import io

    from PIL import Image

    from pptc.present.legibility import dom_class
    from pptc.sim import plotting

    drawn = []
    real = plotting.plot_runs

    def spy(results, *a, **kw):
        drawn.append((len(results), kw.get("colors")))
        return real(results, *a, **kw)

    monkeypatch.setattr(plotting, "plot_runs", spy)
    st = W.precomputed(short(t_final=6.0), {"T": (1.0,), "start": (0.0, 2.0)}, dpi=30)
    # the base alone once, then every other drawn position over the base in grey
    assert drawn[0] == (1, None) and drawn[1:] == [(2, [W.REFERENCE_COLOR, "C0"])] * 2
    sizes = {Image.open(io.BytesIO(o.image)).size for o in st.outcomes}
    assert sizes == {st.image_size}  # the infeasible position's text image is padded to the figures' size
    assert st.min_text_px == pytest.approx(W.MIN_PT * 30 / 72)
    labels = set()
    for p, stack in st.stacks.items():
        for box in stack.children:
            label, img = box.children
            assert dom_class(st.min_text_px) in img._dom_classes
            labels.add(id(label.layout))
            assert label.layout.height == "6.3em"
    assert len(labels) == 1  # one fixed-height layout for every label
    assert "(grey: the base run)" in st.stacks["T"].children[0].children[0].value
    assert "(the base run)" in st.stacks["T"].children[1].children[0].value
    assert "grey" not in st.stacks["start"].children[0].children[0].value  # infeasible: nothing drawn
