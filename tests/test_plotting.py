"""pptc/plotting.py: handles returned, axes accepted, bounds clipped, Fig. 2 drawn from the controller."""
import math
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from pptc import plotting
from pptc.__main__ import simulate_run
from pptc.constraints import Constant, intermittent, unconstrained
from pptc.controller import PPTC, PPTCParams
from pptc.scenarios import FIG1_SIGMAS, FIGURES, RUNS, Figure, Run
from pptc.systems import EXAMPLE1_REFERENCE, HighOrderSystem


@pytest.fixture(autouse=True)
def _no_show_and_close(monkeypatch):
    def show(*a, **k):
        raise AssertionError("plotting must never call plt.show()")

    monkeypatch.setattr(plt, "show", show)
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def res3():
    return RUNS["fig3"].simulate()


@pytest.fixture(scope="module")
def res8():
    return RUNS["fig8"].simulate()


def test_import_selects_no_backend():
    code = "import sys, pptc.plotting; assert 'matplotlib.pyplot' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_plot_result_returns_handles_and_draws_into_given_axes(res8):
    fig, axes = plt.subplots(3, 1)
    h = plotting.plot_result(res8, axes=axes, state=2, label="mine")
    assert h["figure"] is fig and list(h["axes"]) == list(axes)
    for key in ("y", "yd", "state", "lower", "upper", "u"):
        assert h[key].axes in list(axes), key
    np.testing.assert_array_equal(h["y"].get_ydata(), res8.x[0])
    np.testing.assert_array_equal(h["state"].get_ydata(), res8.x[1])
    np.testing.assert_array_equal(h["u"].get_ydata(), res8.u)
    assert h["y"].get_label().startswith("mine")
    # T marked by a vertical dotted line in every panel
    T = res8.meta["T"]
    assert len(h["T"]) == 3 and all(list(ln.get_xdata()) == [T, T] and ln.get_linestyle() == ":" for ln in h["T"])


def test_plot_result_makes_its_own_panels(res8):
    h = plotting.plot_result(res8, state=3)
    assert len(h["axes"]) == 3 and h["figure"] is h["axes"][0].figure
    np.testing.assert_array_equal(h["state"].get_ydata(), res8.x[2])
    h1 = plotting.plot_result(res8, state=1)
    np.testing.assert_array_equal(h1["state"].get_ydata(), res8.e1)
    np.testing.assert_array_equal(h1["upper"].get_xdata(), res8.t)


def test_bad_state_is_refused(res8):
    with pytest.raises(ValueError, match=r"`state` must be an integer in 1..3"):
        plotting.plot_result(res8, state=4)
    with pytest.raises(ValueError, match="three Axes"):
        plotting.plot_result(res8, axes=plt.subplots(2, 1)[1])


def test_stretched_bounds_drawn_where_finite_and_axis_clipped(res8):
    h = plotting.plot_result(res8, state=2)
    hi = np.asarray(h["upper"].get_ydata(), float)
    free = ~np.isfinite(res8.hi[1])  # S_2 = 0 there: +inf, not drawn
    assert free.any() and np.all(np.isnan(hi[free]))
    on = res8.S[1] >= 1.0
    np.testing.assert_allclose(hi[on], res8.H[1][on])  # the raw boundary where S_2 = 1
    lo_y, hi_y = h["axes"][1].get_ylim()
    assert np.nanmax(res8.hi[1][np.isfinite(res8.hi[1])]) > 1e6 * hi_y  # huge where S_2 is tiny ...
    assert -1e3 < lo_y < hi_y < 1e3  # ... but the axis follows the data and the boundaries
    assert hi_y >= np.max(res8.H[1][on]) and lo_y <= -np.max(res8.L[1][on])


def test_stopped_run_marked_with_x_and_status(res3):
    if res3.status == "ok":  # make one that stopped early, whatever the run does today
        import copy

        res3 = copy.copy(res3)
        k = res3.t.size // 2
        for key in ("t", "u", "yd", "e1", "kappa"):
            setattr(res3, key, getattr(res3, key)[:k])
        for key in ("x", "theta", "z", "alpha", "chi", "S", "lo", "hi", "L", "H", "Hm"):
            setattr(res3, key, getattr(res3, key)[:, :k])
        res3.status = "boundary"
    h = plotting.plot_result(res3, label="run")
    assert f"[{res3.status} at t = " in h["y"].get_label()
    assert h["stop"] and all(m.get_marker() == "x" for m in h["stop"])
    assert h["stop"][0].get_xdata()[0] == res3.t[-1]


def test_plot_figure_overlays_runs_and_notes_runs_without_data(res3):
    dead = simulate_run(_raising_run())
    fig_def = Figure("figX", "Fig. X: test", (RUNS["fig3"], RUNS["fig4-ref47"]))
    h = plotting.plot_figure(fig_def, {"fig3": res3, "fig4-ref47": dead})
    assert set(h["runs"]) == {"fig3", "fig4-ref47"}
    assert h["suptitle"].get_text() == "Fig. X: test"
    c0 = h["runs"]["fig3"]["y"].get_color()
    c1 = h["runs"]["fig4-ref47"]["y"].get_color()
    assert c0 != c1
    labels = [t.get_text() for t in h["legend"].get_texts()]
    assert labels[0].startswith(RUNS["fig3"].label) and "(ref47)" in labels[1] and "[failed" in labels[1]
    assert len(h["notes"]) == 1 and "fig4-ref47" in h["notes"][0].get_text()
    assert "failed" in h["notes"][0].get_text() and h["notes"][0].axes is h["axes"][1]
    fig2 = plt.figure()
    h2 = plotting.plot_figure(fig_def, [res3, dead], fig=fig2)
    assert h2["figure"] is fig2 and len(fig2.axes) == 3


def _raising_run():
    class Dead(Run):
        def simulate(self, **kw):
            raise RuntimeError("comparison controller missing")

    r = RUNS["fig4-ref47"]
    return Dead(**{f: getattr(r, f) for f in r.__dataclass_fields__})


def test_plot_figure_refuses_missing_results(res3):
    with pytest.raises(ValueError, match="lacks the runs"):
        plotting.plot_figure(FIGURES["fig3"], {"fig3": res3})


def test_plot_stretching_into_given_axes():
    fig, ax = plt.subplots()
    h = plotting.plot_stretching(ax=ax)
    assert h["ax"] is ax and len(h["lines"]) == len(FIG1_SIGMAS) and len(h["spans"]) == 2
    t, S = h["lines"][0].get_data()
    assert np.all(S[(t > 2.0) & (t < 3.0)] == 1.0) and S[0] < 1e-6
    assert plotting.plot_stretching()["ax"].figure is not fig


def _boxes_per_step(h):
    patches = [p for p in h["ax"].patches if (p.get_gid() or "").startswith("step")]
    steps = {}
    for p in patches:
        s = int(p.get_gid().split(":")[0][4:])
        steps[s] = steps.get(s, 0) + 1
    return steps


@pytest.mark.parametrize("run_name, n", [("fig3", 2), ("fig8", 3)])
def test_block_diagram_has_one_column_per_step(run_name, n):
    ctrl = RUNS[run_name].build()
    fig, ax = plt.subplots()
    h = plotting.plot_block_diagram(ctrl, ax=ax)
    assert h["ax"] is ax
    steps = _boxes_per_step(h)
    assert sorted(steps) == list(range(1, n + 1)) and len(set(steps.values())) == 1
    headers = [t for t in ax.texts if (t.get_gid() or "").endswith(":header")]
    assert [t.get_text() for t in headers] == [f"Step {i}" for i in range(1, n + 1)]
    text = " ".join(t.get_text() for t in ax.texts)
    for eq in ("(6)", "(15)", "(16)", "(17)-(19)", "(24)", "(25)", "(26)", "plant (1)"):
        assert eq in text, eq
    assert ctrl.system.name.split()[0] in text
    for i, p in enumerate(ctrl.system.p, start=1):
        assert f"$p_{i} = {p}$" in text
    assert f"u = \\alpha_{n}" in text
    assert h["structure"]["n"] == n and len(h["columns"]) == n


def test_block_diagram_reads_the_constraints_and_order():
    sys4 = HighOrderSystem(f=(lambda x: 0.0,) * 4, g=(lambda x: 1.0,) * 4, p=(1, 3, 1, "5/3"), name="plant four")
    cons = [intermittent(Constant(1.0), Constant(1.0), [(1, 2), (3, math.inf)], 0.01, 4), unconstrained(4),
            unconstrained(4), intermittent(Constant(2.0), Constant(2.0), [(0, math.inf)], 0.01, 4)]
    ctrl = PPTC(sys4, PPTCParams(m=3), cons, EXAMPLE1_REFERENCE)
    h = plotting.plot_block_diagram(ctrl)
    assert sorted(_boxes_per_step(h)) == [1, 2, 3, 4]
    st = h["structure"]
    assert st["constrained_states"] == [1, 4] and st["intermittent_states"] == [1]
    assert [s["constraint"] for s in st["steps"]] == ["intermittent", "none", "none", "full-state"]
    text = " ".join(t.get_text() for t in h["ax"].texts)
    assert "plant four" in text and "$p_4 = 5/3$" in text and "S_{2} \\equiv 0" in text
