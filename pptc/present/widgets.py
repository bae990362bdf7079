"""What-ifs as ipywidgets: live controls in Jupyter, precomputed sliders for the static book.

The model is kept apart from the view, so that it can be tested without a browser:

* :class:`Controls` holds every value a reader can change (frozen, validated);
  :func:`controls_of` reads them off a scenario :class:`~pptc.scenarios.Run`, and
  :func:`build_run` maps them back to a validated ``Run`` (a ``ValueError`` naming the control
  otherwise: that sentence is what the widget shows, never a traceback);
* :func:`evaluate` simulates a run and computes its metrics (:class:`Outcome`, with timings);
  :func:`draw` renders a result with :mod:`pptc.plotting` to image bytes (a compact figure: y with
  y_d, every constrained state with its stretched bounds and shaded intervals, u, the whole
  horizon beside a zoom on the first instants, u symmetric-log there so that the initial spike
  and the rest are both readable); :func:`summary` and :func:`metrics_html` say it in words.

The views:

* :func:`whatif` (:class:`WhatIf`): the live widget. Controls for the controller (PPTC, [47],
  [20]), T, eps, g_lower, the stretching sigma, the horizon and, per state, x_i(0), p_i (a
  choice of odd ratios), c_i, the constraint intervals and the boundary scale. A change is
  taken on release (``continuous_update=False``); the status line says "computing" while the
  run is simulated in a background thread; changes made meanwhile are not lost: when the run
  finishes, the latest values are simulated (intermediate ones are skipped). Works for any
  ``Run``, so for a user's own system of any order.
* :func:`precomputed` (:class:`StaticWhatIf`): what-ifs that work in the static HTML without a
  kernel. Every position of every slider is simulated and drawn at build time; a
  ``SelectionSlider`` is linked in the browser (``jslink`` of its ``index``) to a ``Stack`` of
  (label, image) pairs. Classes ``pptc-whatif``, ``pptc-whatif-slider`` and
  ``pptc-whatif-label`` are what the browser check (tools/check_site.py) looks for.

Widget texts are plain text (the static page's MathJax does not read widget labels).
"""
from __future__ import annotations

import collections
import html
import io
import math
import re
import threading
import time
from dataclasses import dataclass, field, replace
from fractions import Fraction

import numpy as np

from ..core.constraints import StateConstraint
from ..core.functions import check_intervals, odd_exponent, real
from ..core.text import fmt
from .legibility import dom_class
from ..sim.metrics import compute_metrics
from ..paper.scenarios import CONTROLLERS, Run, get_run
from ..studies.variants import scale_boundary, variant

__all__ = ["JUPYTER_COMMAND", "MIN_PT", "Controls", "Outcome", "controls_of", "build_run", "evaluate", "render", "draw", "text_image", "summary",
           "metrics_html", "scale_boundary", "parse_intervals", "format_intervals", "vary",
           "value_text", "WhatIf", "whatif", "StaticWhatIf", "precomputed", "CONTROLLER_NAMES", "P_CHOICES",
           "PARAMETERS"]

INF = math.inf
CONTROLLER_NAMES = {"pptc": "PPTC (proposed)", "ref47": "[47]", "ref20": "[20]"}
# odd ratios q1/q2 >= 1 offered for p_i (the base run's own value is added when it is not here)
P_CHOICES = ("1", "9/7", "7/5", "5/3", "3", "5", "7")
LIVE_DPI = 80  # the live widget and the precomputed ones alike: 8.5 in at 80 dpi = 680 px, the book's column
#: the command that opens the book's what-if page in Jupyter (``--allow-root``: it works as root and as a user);
#: the live widget shows it, since in a static page its controls change nothing
JUPYTER_COMMAND = ".venv/bin/jupyter lab --allow-root book/whatifs.ipynb"
STATIC_DPI = 80
FIG_WIDTH = 8.5  # inches
ROW_HEIGHT = 1.55  # inches per row of panels
#: the smallest font (points) of a what-if image: 9 pt at 80 dpi is 10 px, 9 px still where the image is shown
#: at 90 % of its width (the book's column at 1280 px is about 690-720 px; the images are 680 px wide)
MIN_PT = 9.0
REFERENCE_COLOR = "0.68"  # the base run, drawn under every other position of a precomputed what-if
# which controls a controller uses (the others are disabled in the live widget)
_NOT_USED = {
    "pptc": (),
    "ref20": ("eps", "sigma"),  # no kappa, S_i = 1 on [0, inf): eps and sigma play no part
    "ref47": ("eps", "c", "sigma", "intervals", "scale"),  # unconstrained, its own gains
}
_NOTES = {
    "pptc": "",
    "ref20": ("[20] is the paper's degenerate case: the PPTC law without kappa (kbar_i = c_i, so T only "
              "marks where max |e_1| after T is measured) and every constrained state constrained on "
              "[0, inf); eps and sigma play no part."),
    "ref47": ("[47] is unconstrained (its class has no state constraints) and uses its own gains (c = 6 "
              "unless the scenario says otherwise; pptc.baselines.ref47); it needs every p_i = 1. "
              "eps, c_i, sigma, the intervals and the boundary scales play no part."),
}


def _state(i: int) -> str:
    """Name of the constrained signal of state i (0-based): e_1, x_2, ..."""
    return "e_1" if i == 0 else f"x_{i + 1}"


# --------------------------------------------------------------------------- intervals as text
_NUM = r"(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_END = rf"(?:{_NUM}|inf)"
_IV = re.compile(rf"^\s*(-?{_NUM})\s*(?:-|to|\.\.)\s*(-?{_END})\s*$")


def _checked(pairs, state: str, got) -> tuple:
    """``pairs`` as :func:`pptc.core.functions.check_intervals` returns them (the one interval checker); when
    it refuses them, the first interval it refuses is named in the reader's words (``got``: what was typed)."""
    try:
        return check_intervals(pairs, state)
    except ValueError:
        pass
    pairs = list(pairs)
    j = next(j for j in range(1, len(pairs) + 1) if not _accepted(pairs[:j]))  # the first refused interval
    where = f"the constraint intervals of {state}: interval {j}"
    if _accepted(pairs[j - 1:j]):  # fine alone: it breaks the order with the interval before it
        prev = check_intervals(pairs[:j - 1])[-1][1]
        if not math.isfinite(prev):
            raise ValueError(f"{where} follows an interval that never ends; got {got!r}.")
        raise ValueError(f"the constraint intervals of {state} must be ordered and disjoint: interval {j} starts at "
                         f"t = {real(pairs[j - 1][0], 't'):g} s, before interval {j - 1} ends at t = {prev:g} s; "
                         f"got {got!r}.")
    try:
        ts, te = (INF if v is None else real(v, "t") for v in pairs[j - 1])
    except (TypeError, ValueError):
        raise ValueError(f"{where} must be a pair (start, end); got {got!r}.") from None
    if not math.isfinite(ts) or math.isnan(te):
        raise ValueError(f"{where} must start at a finite t >= 0; got {got!r}.")
    if ts < 0:
        raise ValueError(f"{where} starts at t = {ts:g} s < 0; got {got!r}.")
    raise ValueError(f"{where} ends at t = {te:g} s, before it starts at t = {ts:g} s; got {got!r}.")


def _accepted(pairs) -> bool:
    try:
        check_intervals(pairs)
    except ValueError:
        return False
    return True


def parse_intervals(text: str, state: str = "e_1") -> tuple:
    """Constraint intervals from text: ``"8-18, 32-42"``, ``"8-inf"``; ``""`` or ``"none"``: no interval.

    Each interval is ``start-end`` (also ``start to end``); ``inf`` is no end. Returns float pairs
    as :class:`~pptc.constraints.StateConstraint` takes them; ValueError naming the state and the
    interval otherwise (an end before its start, a negative start, overlapping intervals, text
    that is not an interval).
    """
    if not isinstance(text, str):
        raise ValueError(f"the constraint intervals of {state} must be text such as '8-18, 32-42'; got {text!r}.")
    s = text.strip().lower()
    if s in ("", "none", "-"):
        return ()
    pairs = []
    for j, part in enumerate(s.split(","), start=1):
        m = _IV.match(part)
        if not m:
            raise ValueError(f"the constraint intervals of {state}: interval {j} {part.strip()!r} is not of the form "
                             f"start-end (e.g. '8-18', or '8-inf' for no end); got {text!r}.")
        pairs.append((float(m.group(1)), INF if m.group(2) == "inf" else float(m.group(2))))
    return _checked(pairs, state, text)


def format_intervals(intervals) -> str:
    """The text :func:`parse_intervals` reads back: ``"8-18, 32-42"``; ``"none"`` without intervals."""
    if not intervals:
        return "none"
    return ", ".join(f"{a:g}-{'inf' if not math.isfinite(b) else f'{b:g}'}" for a, b in intervals)


# --------------------------------------------------------------------------- boundaries
# scale_boundary is pptc.studies.variants.scale_boundary, the one boundary scaler (re-exported here)

# --------------------------------------------------------------------------- the model: values -> Run
def _per_state(name, v, n, convert):
    if isinstance(v, (str, bytes)) or not hasattr(v, "__len__"):
        raise ValueError(f"`{name}` must hold one value per state ({n}); got {name}={v!r}.")
    if len(v) != n:
        raise ValueError(f"`{name}` must hold one value per state ({n}); got {len(v)}: {name}={v!r}.")
    return tuple(convert(x, i) for i, x in enumerate(v))


@dataclass(frozen=True)
class Controls:
    """Every value the what-if widget lets a reader change, for a system of order n.

    Per-state fields hold n entries (state i = 1..n); ``intervals[0]`` and ``scale[0]`` are those of
    e_1 = x_1 - y_d, the others of x_i, as in (2). Checked here: the controller's name, the lengths,
    finite numbers, positive boundary scales and horizon, ordered intervals. The rest (T > 0,
    0 < eps < 1, g_lower within the system's bound, odd exponents, ...) is checked by the library
    when :func:`build_run` builds the run and its controller.
    """

    controller: str  # "pptc", "ref47" or "ref20" (pptc.scenarios.CONTROLLERS)
    T: float  # prescribed time of (6)
    eps: float  # epsilon of (6)
    g_lower: float  # design lower bound of g_i in (25)
    sigma: float  # stretching sigma_j of (15), every gap of every state
    t_final: float  # horizon (s)
    x0: tuple  # x_i(0)
    p: tuple  # exponents p_i of (1), as text ("1", "5/3")
    c: tuple  # c_i of (25)
    intervals: tuple  # constraint intervals of e_1, x_2, ..., x_n: pairs (t_s, t_e)
    scale: tuple  # boundary scale per state: L_i and H_i times this factor

    def __post_init__(self):
        if self.controller not in CONTROLLERS:
            raise ValueError(f"`controller` must be one of {sorted(CONTROLLERS)}; got controller={self.controller!r}.")
        for k in ("T", "eps", "g_lower", "sigma", "t_final"):
            v = real(getattr(self, k), k)
            if not math.isfinite(v):
                raise ValueError(f"`{k}` must be a finite number; got {k}={v!r}.")
            object.__setattr__(self, k, v)
        if not self.t_final > 0:
            raise ValueError(f"the horizon `t_final` must be positive; got t_final={self.t_final!r}.")
        n = len(self.x0) if hasattr(self.x0, "__len__") else 0
        if n < 1:
            raise ValueError(f"`x0` must hold one initial value per state; got x0={self.x0!r}.")

        def num(x, i, name):
            v = real(x, f"{name}_{i + 1}")
            if not math.isfinite(v):
                raise ValueError(f"`{name}_{i + 1}` must be a finite number; got {name}_{i + 1}={x!r}.")
            return v

        def scale(x, i):
            v = num(x, i, "scale")
            if not v > 0:
                raise ValueError(f"the boundary scale of {_state(i)} must be positive (it multiplies L_{i + 1} and "
                                 f"H_{i + 1}); got {v:g}.")
            return v

        def ivs(x, i):
            return parse_intervals(x, _state(i)) if isinstance(x, str) else _checked(x, _state(i), x)

        object.__setattr__(self, "x0", _per_state("x0", self.x0, n, lambda x, i: num(x, i, "x")))
        object.__setattr__(self, "p", _per_state("p", self.p, n, lambda x, i: str(x).strip()))
        object.__setattr__(self, "c", _per_state("c", self.c, n, lambda x, i: num(x, i, "c")))
        object.__setattr__(self, "intervals", _per_state("intervals", self.intervals, n, ivs))
        object.__setattr__(self, "scale", _per_state("scale", self.scale, n, scale))

    @property
    def n(self) -> int:
        return len(self.x0)


def _sigma_of(run: Run) -> float:
    for con in run.constraints:
        if con.active:
            return float(np.ravel(con.sigma)[0])
    return 0.01


def _g_lower_of(run: Run) -> float:
    gl = dict(run.baseline).get("g_lower") if run.controller == "ref47" else None
    gl = gl if gl is not None else run.params.g_lower
    gl = gl if gl is not None else run.system.g_lower
    if gl is None:
        raise ValueError(f"run {run.name!r} gives no g_lower (neither PPTCParams.g_lower nor the system's known bound "
                         "HighOrderSystem.g_lower): set one of them.")
    return float(gl)


def _per(v, n):
    return tuple(float(a) for a in v) if isinstance(v, tuple) else (float(v),) * n


def controls_of(run: Run) -> Controls:
    """The control values of a scenario run (what the widget starts from)."""
    if not isinstance(run, Run):
        raise ValueError(f"`run` must be a pptc.scenarios.Run (or the name of one); got run={run!r}.")
    n = run.system.n
    return Controls(
        controller=run.controller, T=run.params.T, eps=run.params.eps, g_lower=_g_lower_of(run),
        sigma=_sigma_of(run), t_final=run.t_final, x0=tuple(float(v) for v in run.x0),
        p=tuple(str(v) for v in run.system.p), c=_per(run.params.c, n),
        intervals=tuple(con.intervals for con in run.constraints), scale=(1.0,) * n)


def _tup(v):
    return "(" + ", ".join(f"{a:g}" if isinstance(a, float) else str(a) for a in v) + ")"


def _renamed(name: str, p) -> str:
    txt = "p=(" + ", ".join(str(v) for v in p) + ")"
    return re.sub(r"p=\([^)]*\)", txt, name) if re.search(r"p=\([^)]*\)", name) else f"{name}, {txt}"


def build_run(base: Run, controls: Controls) -> Run:
    """The run that ``controls`` describe, as a variant of ``base`` listing its changes.

    Returns ``base`` itself when nothing changed. The run is validated by building its controller,
    so every error surfaces here as a ValueError that names the control and its value: an exponent
    that is not an odd ratio, a g_lower above the system's bound, [47] with some p_i != 1, a state
    given intervals without boundaries, ...
    """
    if not isinstance(base, Run):
        raise ValueError(f"`base` must be a pptc.scenarios.Run; got base={base!r}.")
    if not isinstance(controls, Controls):
        raise ValueError(f"`controls` must be a pptc.widgets.Controls; got controls={controls!r}.")
    n = base.system.n
    if controls.n != n:
        raise ValueError(f"`controls` are for a system of order {controls.n}; run {base.name!r} has order {n}.")
    ref = controls_of(base)
    if controls == ref:
        return base
    changes = []
    system = base.system
    if controls.p != ref.p:
        ps = tuple(odd_exponent(v, f"p_{i + 1}") for i, v in enumerate(controls.p))
        system = replace(system, p=ps, name=_renamed(system.name, ps))
        changes.append(f"p = {_tup(ps)} (base {_tup(ref.p)})")
    kw = {}
    for k in ("T", "eps"):
        if getattr(controls, k) != getattr(ref, k):
            kw[k] = getattr(controls, k)
            changes.append(f"{k} = {getattr(controls, k):g} (base {getattr(ref, k):g})")
    baseline = dict(base.baseline)
    if controls.g_lower != ref.g_lower:
        kw["g_lower"] = controls.g_lower
        if "g_lower" in baseline:  # [47]'s own value, when the scenario set one
            baseline["g_lower"] = controls.g_lower
        changes.append(f"g_lower = {controls.g_lower:g} (base {ref.g_lower:g})")
    if controls.c != ref.c:
        kw["c"] = controls.c if len(set(controls.c)) > 1 else controls.c[0]
        changes.append(f"c_i = {_tup(controls.c)} (base {_tup(ref.c)})")
    # the one variant builder: T, eps, c_i (PPTCParams validates them), x0, the horizon and the controller;
    # g_lower goes to PPTCParams (and to [47]'s own value when the scenario set one), as the widget shows it
    g_lower = kw.pop("g_lower", None)
    var = variant(base, **kw, x0=controls.x0, t_final=controls.t_final, controller=controls.controller)
    params = var.params if g_lower is None else replace(var.params, g_lower=g_lower)
    constraints = list(base.constraints)
    sigma_changed = controls.sigma != ref.sigma
    if sigma_changed:
        changes.append(f"sigma = {controls.sigma:g} (base {ref.sigma:g})")
    for i, con in enumerate(base.constraints):
        ivs, k = controls.intervals[i], controls.scale[i]
        if ivs == ref.intervals[i] and k == 1.0 and not sigma_changed:
            continue
        if ivs and (con.lower is None or con.upper is None):
            raise ValueError(f"{_state(i)} has no boundaries L_{i + 1}, H_{i + 1} in run {base.name!r}, so it cannot "
                             f"be given constraint intervals; got {format_intervals(ivs)!r}.")
        sigma = con.sigma if (ivs == ref.intervals[i] and not sigma_changed) else controls.sigma
        constraints[i] = StateConstraint(scale_boundary(con.lower, k), scale_boundary(con.upper, k), ivs, sigma, con.q)
        if ivs != ref.intervals[i]:
            was = format_intervals(ref.intervals[i])
            changes.append(f"intervals of {_state(i)}: {format_intervals(ivs)} (base {was})")
        if k != 1.0:
            changes.append(f"boundaries of {_state(i)} times {k:g}")
    if controls.x0 != ref.x0:
        changes.append(f"x0 = {_tup(controls.x0)} (base {_tup(ref.x0)})")
    if controls.t_final != ref.t_final:
        changes.append(f"horizon {controls.t_final:g} s (base {ref.t_final:g} s)")
    if controls.controller != ref.controller:
        changes.append(f"controller {CONTROLLER_NAMES[controls.controller]} (base {CONTROLLER_NAMES[ref.controller]})")
    run = replace(var, name=f"{base.name} what-if", label=f"what-if on {base.name}: " + "; ".join(changes),
                  system=system, params=params, constraints=tuple(constraints), as_printed=False,
                  changes=tuple(base.changes) + tuple(changes), baseline=tuple(baseline.items()),
                  printed_twin=base.printed_twin or (base.name if base.as_printed else None))
    run.build()  # the controller validates the rest (g_lower bound, exponents for [47], ...)
    return run


# --------------------------------------------------------------------------- simulate, measure, draw
@dataclass
class Outcome:
    """What one what-if produced: the run, its result and metrics, or the reason it was refused.

    ``error`` is None for a run that was simulated (whatever its status); otherwise the sentence
    that says why the controls make no valid scenario (``run``, ``result`` and ``metrics`` None).
    ``seconds`` holds the wall times of ``"simulate"`` (with the metrics) and, once drawn
    (:func:`render`), ``"draw"``; ``cpu`` the same as CPU time of the thread that did the work.
    """

    controls: Controls | None
    run: Run | None = None
    result: object = None
    metrics: dict | None = None
    error: str | None = None
    image: bytes | None = None  # the drawn figure, in ``image_format``
    image_format: str = "png"
    min_text_px: float | None = None  # the em size of the image's smallest text, in its own pixels
    seconds: dict = field(default_factory=dict)
    cpu: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.error is None


def evaluate(run: Run, controls: Controls | None = None) -> Outcome:
    """Simulate ``run`` on its own horizon and compute its metrics (no drawing).

    A ValueError raised while simulating (a boundary that is not positive where it is active, a
    reference whose derivative is wrong, ...) becomes the outcome's ``error``: such a run is not a
    valid scenario. Faults of user functions are statuses of the result (see :func:`pptc.simulate`).
    """
    t0, c0 = time.perf_counter(), time.thread_time()
    try:
        res = run.simulate()
    except ValueError as exc:
        return Outcome(controls, run=run, error=str(exc), seconds={"simulate": time.perf_counter() - t0},
                       cpu={"simulate": time.thread_time() - c0})
    met = compute_metrics(res)
    return Outcome(controls, run=run, result=res, metrics=met, seconds={"simulate": time.perf_counter() - t0},
                   cpu={"simulate": time.thread_time() - c0})


def render(outcome: Outcome, **kw) -> Outcome:
    """Draw the outcome's result (:func:`draw`, keywords passed on) into ``outcome.image``, timed; returns it."""
    if outcome.error is None and outcome.result is not None:
        t0, c0 = time.perf_counter(), time.thread_time()
        outcome.image, outcome.min_text_px = _draw(outcome.result, **kw)
        outcome.image_format = kw.get("fmt", "png")
        outcome.seconds["draw"] = time.perf_counter() - t0
        outcome.cpu["draw"] = time.thread_time() - c0
    return outcome


def draw(result, *, dpi: int = LIVE_DPI, width: float = FIG_WIDTH, row_height: float = ROW_HEIGHT,
         colors: int | None = 16, fmt: str = "png", reference=None, min_pt: float = MIN_PT) -> bytes:
    """A compact image of one result (PNG, or lossless WebP), drawn by :func:`pptc.plotting.plot_runs`.

    Rows: y with y_d, every constrained state with its stretched bounds -L_i/S_i, H_i/S_i of (21)
    (dashed) and its constraint intervals (shaded), u; the whole horizon on the left, a zoom on
    the first instants on the right (:func:`pptc.plotting.choose_zoom`; u symmetric-log there, so
    that the initial spike and the rest are both readable); T dotted. No legend (the widget's text
    explains the styles). ``reference``: another result (the base run of a what-if), drawn first in
    light grey, so that the image shows what the change did. Every text is at least ``min_pt`` points
    (9 pt: 10 px at 80 dpi). A run that did not integrate at all gives a line of text that says so
    (:func:`text_image`). Drawn on a bare matplotlib Figure with fixed margins (no pyplot state, no
    layout engine: a constrained layout would double the drawing time), so that it may run in a
    background thread. ``colors``: the image is reduced to that many colours (a quarter of the
    bytes of a full-colour PNG; None keeps full colour). ``fmt``: ``"png"`` or ``"webp"`` (lossless,
    about a quarter lighter than the PNG of the same colours; every current browser shows it).
    The em size of its smallest text, in the image's pixels, is what :func:`render` records
    (``Outcome.min_text_px``).
    """
    return _draw(result, dpi=dpi, width=width, row_height=row_height, colors=colors, fmt=fmt, reference=reference,
                 min_pt=min_pt)[0]


def _draw(result, *, dpi: int = LIVE_DPI, width: float = FIG_WIDTH, row_height: float = ROW_HEIGHT,
          colors: int | None = 16, fmt: str = "png", reference=None, min_pt: float = MIN_PT):
    """:func:`draw`, returning ``(image bytes, em size of the smallest text in the image's pixels)``."""
    from matplotlib.figure import Figure

    from ..sim.plotting import choose_zoom, plot_runs, row_keys, short_message

    t = np.asarray(result.t)
    if t.size < 2:
        return _text_image(f"{result.status}: nothing to draw ({short_message(result.message, 300)})", dpi=dpi,
                           width=width, colors=colors, fmt=fmt, min_pt=min_pt)
    runs = [result]
    if reference is not None and reference is not result and np.asarray(reference.t).size >= 2:
        runs = [reference, result]
    keys = set().union(*(row_keys(r) for r in runs))
    rows = [k for k in row_keys(runs[0]) + row_keys(runs[-1]) if k in keys]
    rows = list(dict.fromkeys(["y"] + [k for k in rows if k not in ("y", "u")] + ["u"]))
    zoom = choose_zoom(runs, rows, None, result.T)
    h = row_height * len(rows) + 0.55
    fig = Figure(figsize=(width, h))
    axs = fig.subplots(len(rows), 2 if zoom else 1, sharex="col", squeeze=False,
                       gridspec_kw=dict(width_ratios=[2.2, 1.0] if zoom else [1.0], left=0.09, right=0.985,
                                        top=1.0 - 0.3 / h, bottom=0.45 / h, wspace=0.22, hspace=0.42))
    cols = [REFERENCE_COLOR, "C0"] if len(runs) == 2 else None
    out = plot_runs(runs, rows=rows, zoom=zoom, colors=cols, axes=axs, legend=False, T=result.T)
    if out["notes"].get(("y", "whole")):  # the note and the column title would overlap: the note says more
        out["axes"][("y", "whole")].set_title("", loc="left")
    _at_least(fig, min_pt)
    return _encode(fig, dpi, colors, fmt)


def _at_least(fig, min_pt: float):
    """Every text of ``fig`` at least ``min_pt`` points (what the plotting functions draw smaller is raised)."""
    from matplotlib.text import Text

    for txt in fig.findobj(Text):
        if txt.get_fontsize() < min_pt:
            txt.set_fontsize(min_pt)


def text_image(text: str, *, dpi: int = LIVE_DPI, width: float = FIG_WIDTH, colors: int | None = 16,
               fmt: str = "png", min_pt: float = MIN_PT) -> bytes:
    """An image of one short text, wrapped (what a position shows when there is no run to draw)."""
    return _text_image(text, dpi=dpi, width=width, colors=colors, fmt=fmt, min_pt=min_pt)[0]


def _text_image(text, *, dpi, width, colors, fmt, min_pt):
    import textwrap

    from matplotlib.figure import Figure

    size = max(9.0, min_pt)
    lines = textwrap.wrap(text, width=int(width * 72 / (0.55 * size))) or [""]
    fig = Figure(figsize=(width, 0.3 + 0.2 * size / 8 * len(lines)))
    fig.text(0.01, 0.5, "\n".join(lines), fontsize=size, va="center", color="0.25")
    return _encode(fig, dpi, colors, fmt)


def _encode(fig, dpi, colors, fmt):
    """``(bytes, min text px)`` of ``fig`` at ``dpi``: PNG or lossless WebP, reduced to ``colors`` colours."""
    from .legibility import render

    if fmt not in ("png", "webp"):
        raise ValueError(f"`fmt` must be 'png' or 'webp'; got fmt={fmt!r}.")
    png, px = render(fig, dpi)  # one rendering: the PNG and the size of its smallest drawn text
    if colors is None and fmt == "png":
        return png, px
    from PIL import Image

    img = Image.open(io.BytesIO(png)).convert("RGB")
    if colors is not None:
        img = img.quantize(colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    return _save(img, fmt), px


def _save(img, fmt) -> bytes:
    out = io.BytesIO()
    if fmt == "png":
        img.save(out, format="PNG", optimize=True)
    else:  # lossless; method 4 is as small as 6 here for a twentieth of the time
        img.convert("RGB").save(out, format="WEBP", lossless=True, method=4, quality=50)
    return out.getvalue()


def _padded(data: bytes, fmt: str, size) -> bytes:
    """The image ``data`` on a white canvas of ``size`` (width, height) px, top left: every image of one
    precomputed what-if the same size, so that moving its slider does not move the page."""
    from PIL import Image

    img = Image.open(io.BytesIO(data))
    if img.size == tuple(size):
        return data
    canvas = Image.new("RGB", tuple(size), "white")
    canvas.paste(img.convert("RGB"), (0, 0))
    return _save(canvas, fmt)


def _margin_text(m: dict, n: int) -> str:
    parts = []
    mm = m.get("min_margin_refined") or [None] * n
    ms = m.get("min_margin") or [None] * n
    for i in range(n):
        v = mm[i] if mm[i] is not None else ms[i]
        if v is not None:
            parts.append(f"{_state(i)} {fmt(v)}")
    return ", ".join(parts) if parts else "none (no state constrained on the run)"


def summary(outcome: Outcome) -> dict:
    """The run's status and numbers as short plain-text strings (what the labels and the table show).

    Keys: ``status``, ``tracks`` ("tracks", "does not track", "not judged"), ``verdict`` (the line of
    :func:`pptc.metrics.tracking`), ``settling`` (s, or "never"/"n/a"), ``max_e1`` (max |e_1| after T),
    ``margins`` (smallest margin per constrained state, between the samples), ``u0`` (|u(0)|),
    ``energy`` (integral of u^2 over the part that was run), ``horizon``, ``message``.
    """
    if outcome.error is not None:
        return {"status": "refused", "message": outcome.error}
    m, res = outcome.metrics, outcome.result
    tr = m["tracks"]
    st = m["settling_time"]
    out = {
        "status": m["status"],
        "tracks": "tracks" if tr else ("does not track" if tr is False else "not judged"),
        "verdict": m["verdict"],
        "settling": f"{fmt(st)} s" if st is not None else ("never" if m["status"] == "ok" else "n/a (run stopped)"),
        "max_e1": fmt(m["max_abs_e1_after_T"], none="n/a"),
        "margins": _margin_text(m, res.n),
        "u0": fmt(m["abs_u0"], none="n/a"),
        "energy": fmt(m["energy"], none="n/a"),
        "horizon": f"[0, {fmt(m['horizon'][1])}] s" + ("" if m["complete"] else " (stopped early)"),
        "message": res.message,
    }
    return out


_TABLE_ROWS = (("status", "status"), ("tracks", "tracks within 5% of max |y_d| after T"),
               ("settling", "settling time (to 5% of max |y_d|)"), ("max_e1", "max |e_1| after T"),
               ("margins", "smallest margin to a boundary, per constrained state"), ("u0", "|u(0)|"),
               ("energy", "energy: integral of u^2 dt"), ("horizon", "horizon run"))


def metrics_html(outcome: Outcome) -> str:
    """A small HTML table of the outcome's status and metrics (plain text, no math)."""
    s = summary(outcome)
    if outcome.error is not None:
        return ""
    rows = "".join(f"<tr><td style='padding:0 12px 0 0'>{html.escape(lab)}</td><td>{html.escape(s[k])}</td></tr>"
                   for k, lab in _TABLE_ROWS)
    msg = "" if s["status"] == "ok" else (f"<tr><td style='padding:0 12px 0 0'>why it stopped</td>"
                                          f"<td>{html.escape(s['message'][:400])}</td></tr>")
    return f"<table style='font-size:90%'>{rows}{msg}</table>"


# --------------------------------------------------------------------------- the live widget
_LEGEND = ("Solid: the run. Black dashed: y_d. Dashed: the stretched bounds -L_i/S_i and H_i/S_i of (21); "
           "grey shading: the constraint intervals (S_i = 1). Dotted vertical: T. Left: the whole horizon "
           "(with what the first instants reach off its scale named above a panel); right: a zoom on the first "
           "instants, u symmetric-log.")


def _log_slider(w, value, lo, hi, description, tip, style, layout):
    lo, hi = min(lo, value / 10.0), max(hi, value * 10.0)
    return w.FloatLogSlider(value=value, base=10, min=math.log10(lo), max=math.log10(hi), step=0.05,
                            description=description, tooltip=tip, continuous_update=False, readout_format=".3g",
                            style=style, layout=layout)


class WhatIf:
    """Marker base; the widget class is made on first use so that importing pptc.widgets needs no ipywidgets."""


def _control_widgets(w, run: Run, ref: Controls, sl_style, sl_layout) -> dict:
    """The control widgets by name, set to ``ref`` (per-state controls are lists, one widget per state)."""
    sw = {"description_width": "70px"}
    c = {}
    c["controller"] = w.ToggleButtons(options=[(CONTROLLER_NAMES[k], k) for k in CONTROLLERS],
                                      value=ref.controller, description="controller", style=sw)
    c["T"] = w.FloatSlider(value=ref.T, min=0.25, max=max(20.0, ref.T), step=0.25, description="T (s)",
                           continuous_update=False, readout_format=".3g", style=sl_style, layout=sl_layout)
    c["eps"] = _log_slider(w, ref.eps, 1e-6, 0.5, "eps", "epsilon of (6), 0 < eps < 1", sl_style, sl_layout)
    c["g_lower"] = _log_slider(w, ref.g_lower, 1e-3, run.system.g_lower or 1.0, "g_lower",
                               "design lower bound of g_i in (25)", sl_style, sl_layout)
    c["sigma"] = _log_slider(w, ref.sigma, 1e-3, 1.0, "sigma", "stretching sigma of (15), every gap",
                             sl_style, sl_layout)
    c["t_final"] = w.BoundedFloatText(value=ref.t_final, min=0.01, max=1e4, description="horizon (s)",
                                      continuous_update=False, style=sw, layout=w.Layout(width="200px"))
    cell = w.Layout(width="95%")
    # each cell of the per-state table is named by its column and state (a tooltip: the title a screen reader
    # reads, as the cells have no visible label of their own)
    c["x0"] = [w.FloatText(value=v, continuous_update=False, layout=cell, tooltip=f"x_{i + 1}(0)")
               for i, v in enumerate(ref.x0)]
    opts = sorted(set(P_CHOICES) | set(ref.p), key=lambda s: Fraction(s) if _is_ratio(s) else 1e9)
    c["p"] = [w.Dropdown(options=opts, value=v, layout=cell, tooltip=f"p_{i + 1}") for i, v in enumerate(ref.p)]
    c["c"] = [w.FloatText(value=v, continuous_update=False, layout=cell, tooltip=f"c_{i + 1}")
              for i, v in enumerate(ref.c)]
    c["intervals"] = [w.Text(value=format_intervals(v), continuous_update=False, layout=cell,
                             placeholder="e.g. 8-18, 32-42 or none", tooltip=f"constraint intervals of x_{i + 1} (s)")
                      for i, v in enumerate(ref.intervals)]
    c["scale"] = [w.FloatText(value=1.0, continuous_update=False, layout=cell, tooltip=f"boundary scale of x_{i + 1}")
                  for i in range(ref.n)]
    return c


def _state_table(w, c: dict, n: int, plain, html_style):
    """The per-state controls as a grid: one row per state, one column per control."""
    head = ["state", "x_i(0)", "p_i", "c_i", "constraint intervals (s)", "boundary scale"]
    grid = [w.HTML(f"<b>{h}</b>", layout=plain, style=html_style) for h in head]
    for i in range(n):
        grid.append(w.HTML(f"{i + 1}: {_state(i)}" if i == 0 else f"{i + 1}: x_{i + 1}", layout=plain,
                           style=html_style))
        grid += [c["x0"][i], c["p"][i], c["c"][i], c["intervals"][i], c["scale"][i]]
    return w.GridBox(grid, layout=w.Layout(grid_template_columns="70px 90px 80px 80px 1fr 110px",
                                           grid_gap="2px 6px", width="100%"))


def _status_html(state: str, outcome, queued: bool = False) -> str:
    """The status line: computing (and whether a newer change waits), refused (why), or the run's verdict."""
    if state == "computing":
        more = " (a newer change is queued: it is simulated next)" if queued else ""
        return (f"<div style='padding:2px 6px;background:#fff3cd;border-left:4px solid #e0a800'>"
                f"computing ...{more}</div>")
    if outcome is None or outcome.error is not None:
        msg = outcome.error if outcome is not None else "no run"
        return ("<div style='padding:2px 6px;background:#f8d7da;border-left:4px solid #c82333'>"
                f"<b>Not a valid scenario</b>: {html.escape(msg)} The figure below still shows the last "
                "valid run.</div>")
    s = summary(outcome)
    secs = sum(outcome.seconds.values())
    return ("<div style='padding:2px 6px;background:#e7f3e7;border-left:4px solid #2e7d32'>"
            f"<b>{html.escape(s['verdict'])}</b> (simulated and drawn in {secs:.2f} s)</div>")


class _LiveWhatIf:
    """The behaviour of the live what-if widget (see :func:`whatif`): its layout, reading and setting the
    controls, and computing in a background thread. Mixed into an ``ipywidgets.VBox`` by :func:`_whatif_class`
    on first use, so that importing pptc.widgets needs no ipywidgets."""

    _w = None  # the ipywidgets module, set on the class that :func:`_whatif_class` makes
    _quiet = False  # True while set_values sets several controls (one recomputation at the end)

    def __init__(self, run: Run, *, dpi: int = LIVE_DPI, background: bool = True, fmt: str = "webp",
                 command: str = JUPYTER_COMMAND):
        w = self._w
        self.base = run
        self.dpi = dpi
        self.background = background
        self.outcome = None  # the last outcome shown (a refusal included)
        self.outcomes = collections.deque(maxlen=50)  # the outcomes computed, in order (the last 50)
        self._lock = threading.Lock()
        self._busy = False
        self._pending = False
        self._idle = threading.Event()
        self._idle.set()
        self._thread = None
        ref = controls_of(run)
        self.initial = ref
        # shared Layouts and styles: in a saved page each widget's own would weigh about 1 KB
        plain, sl_layout = w.Layout(), w.Layout(width="330px")
        sl_style = w.SliderStyle(description_width="70px")
        from ipywidgets.widgets.widget_string import HTMLStyle

        html_style = HTMLStyle()  # one style for every HTML of the widget
        self.controls = c = _control_widgets(w, run, ref, sl_style, sl_layout)
        table = _state_table(w, c, ref.n, plain, html_style)
        self.status = w.HTML(layout=plain, style=html_style)
        self.status.add_class("pptc-live-status")
        self.notes = w.HTML(layout=plain, style=html_style)
        self.image = w.Image(format=fmt, layout=w.Layout(max_width="100%", align_self="flex-start"))
        self.fmt = fmt
        self.table = w.HTML(layout=plain, style=html_style)
        legend = w.HTML(f"<span style='font-size:85%;color:#555'>{html.escape(_LEGEND)}</span>", layout=plain,
                        style=html_style)
        title = w.HTML(f"<b>What if ...</b> (base run: {html.escape(run.name)}, {html.escape(run.label)}; "
                       f"{html.escape(run.system.name)})", layout=plain, style=html_style)
        row = w.Layout(flex_flow="row wrap")
        top = w.VBox([c["controller"], w.HBox([c["T"], c["eps"]], layout=row),
                      w.HBox([c["g_lower"], c["sigma"]], layout=row), c["t_final"]], layout=plain)
        self.needs = w.HTML(_needs_jupyter_html(command), layout=plain, style=html_style)
        self.needs.add_class("pptc-needs-jupyter-note")
        super().__init__([self.needs, title, top, table, self.status, self.notes, self.image, self.table, legend])
        self.add_class("pptc-live-whatif")
        # a static page shows these controls but runs no Python: the class and the note say so (the book's
        # browser check accepts a slider outside a precomputed what-if only inside this class, with the command)
        self.add_class("pptc-needs-jupyter")
        for ctl in self._all_controls():
            ctl.observe(self._changed, names="value")
        self._apply_controller(ref.controller)
        self._compute_and_show()  # the base run, before the widget is returned

    # ---- reading and setting the controls
    def _all_controls(self):
        c = self.controls
        out = [c[k] for k in ("controller", "T", "eps", "g_lower", "sigma", "t_final")]
        for k in ("x0", "p", "c", "intervals", "scale"):
            out += c[k]
        return out

    def values(self) -> Controls:
        """The current control values as :class:`Controls` (ValueError: no valid scenario)."""
        c = self.controls
        return Controls(controller=c["controller"].value, T=c["T"].value, eps=c["eps"].value,
                        g_lower=c["g_lower"].value, sigma=c["sigma"].value, t_final=c["t_final"].value,
                        x0=tuple(x.value for x in c["x0"]), p=tuple(x.value for x in c["p"]),
                        c=tuple(x.value for x in c["c"]),
                        # the text of an untouched interval field stands for the base run's exact intervals
                        intervals=tuple(self.initial.intervals[i] if x.value == format_intervals(
                            self.initial.intervals[i]) else x.value for i, x in enumerate(c["intervals"])),
                        scale=tuple(x.value for x in c["scale"]))

    def set_values(self, **values):
        """Set several controls at once (one recomputation), e.g. ``set_values(T=2.0, x0=(1, 0))``."""
        c = self.controls
        items = list(values.items())
        for k, v in items:
            if k not in c:
                raise ValueError(f"`{k}` is not a control; the controls are {sorted(c)}.")
        self._quiet = True
        try:
            for k, v in items:
                if isinstance(c[k], list):
                    v = [format_intervals(x) if k == "intervals" and not isinstance(x, str) else x for x in v]
                    if len(v) != len(c[k]):
                        raise ValueError(f"`{k}` needs {len(c[k])} values; got {v!r}.")
                    for ctl, x in zip(c[k], v):
                        ctl.value = x
                else:
                    c[k].value = v
        finally:
            self._quiet = False
        self._changed(None)

    def _apply_controller(self, name):
        unused = _NOT_USED[name]
        for k in ("eps", "sigma", "c", "intervals", "scale"):
            for ctl in (self.controls[k] if isinstance(self.controls[k], list) else [self.controls[k]]):
                ctl.disabled = k in unused
        self.notes.value = (f"<span style='font-size:90%;color:#555'>{html.escape(_NOTES[name])}</span>"
                            if _NOTES[name] else "")

    # ---- computing: one run at a time; a change made meanwhile is computed next (intermediate ones skipped)
    def _changed(self, change):
        if self._quiet:
            return
        if change is not None and change["owner"] is self.controls["controller"]:
            self._apply_controller(change["new"])
        with self._lock:
            if self._busy:
                self._pending = True
                self.status.value = _status_html("computing", self.outcome, queued=True)
                return
            self._busy = True
            self._idle.clear()
        self.status.value = _status_html("computing", self.outcome)
        if self.background:
            self._thread = threading.Thread(target=self._work, daemon=True, name="pptc-whatif")
            self._thread.start()
        else:
            self._work()

    def _work(self):
        while True:
            with self._lock:
                self._pending = False
            try:
                self._compute_and_show()
            except Exception as exc:  # noqa: BLE001 - shown in the widget, never lost in a thread
                self.outcome = Outcome(None, error=f"internal error: {type(exc).__name__}: {exc}")
                self.outcomes.append(self.outcome)
                self.status.value = _status_html("refused", self.outcome)
            with self._lock:
                if not self._pending:
                    self._busy = False
                    self._idle.set()
                    return
            self.status.value = _status_html("computing", self.outcome)

    def _compute_and_show(self):
        try:
            controls = self.values()
            run = build_run(self.base, controls)
        except ValueError as exc:
            out = Outcome(None, error=str(exc))
        else:
            out = render(evaluate(run, controls), dpi=self.dpi, fmt=self.fmt)
        self.outcomes.append(out)
        self.outcome = out
        if out.error is None:
            self.image.value = out.image
            _record_text_size(self.image, out.min_text_px)
            self.table.value = metrics_html(out)
        self.status.value = _status_html("done", out)

    # ---- for scripts and tests
    def wait(self, timeout: float = 120.0) -> bool:
        """Block until no run is computing; True unless ``timeout`` (s) passed first."""
        return self._idle.wait(timeout)

    @property
    def computing(self) -> bool:
        return not self._idle.is_set()


def _record_text_size(image, px):
    """The Image widget's legibility class (:func:`pptc.present.legibility.dom_class`) set to ``px``, the one it
    had removed: it describes the image shown."""
    from .legibility import DOM_PREFIX

    for c in [c for c in image._dom_classes if c.startswith(DOM_PREFIX)]:
        image.remove_class(c)
    image.add_class(dom_class(px))


def _needs_jupyter_html(command: str) -> str:
    """The live widget's first line: its controls need a running kernel, and the command that gives one."""
    return ("<div style='padding:3px 6px;background:#eef3fb;border-left:4px solid #3465a4'><b>Needs Jupyter.</b> "
            "These controls re-simulate with a running Python kernel; in a static page (the HTML book) they "
            "change nothing. Open the page live with <code>" + html.escape(command) + "</code> (from the "
            "project's folder).</div>")


def _whatif_class():
    """The live widget's class: :class:`_LiveWhatIf` on an ``ipywidgets.VBox`` (ipywidgets imported here)."""
    import ipywidgets as w

    class _WhatIf(_LiveWhatIf, w.VBox, WhatIf):
        __doc__ = _LiveWhatIf.__doc__
        _w = w

    return _WhatIf


def _is_ratio(s: str) -> bool:
    try:
        Fraction(s)
        return True
    except (ValueError, ZeroDivisionError):
        return False


_WHATIF_CLASS = None


def whatif(run, *, dpi: int = LIVE_DPI, background: bool = True, fmt: str = "webp", command: str = JUPYTER_COMMAND):
    """The live what-if widget of a scenario: a ``Run``, or the name of one (``"fig3-variant"``).

    Works for any run, so for a user's own system of any order: build a
    :class:`pptc.scenarios.Run` with the system, reference, constraints, parameters, x0 and horizon,
    and pass it. Returns an ``ipywidgets.VBox`` (also a :class:`WhatIf`) whose attributes are
    ``controls`` (the control widgets by name; per-state ones are lists), ``status``, ``image``,
    ``table``, ``outcome`` (the last :class:`Outcome`), ``outcomes`` (the last 50, in order), ``values()``,
    ``set_values(**values)`` and ``wait()``. The base run is simulated before it returns.
    ``background=False`` computes in the caller's thread (changes are then never concurrent).
    ``dpi`` and ``fmt`` ("webp" or "png") are those of the figure (:func:`draw`). The widget carries the class
    ``pptc-needs-jupyter`` and begins with a note (``needs``) that its controls need a running kernel, naming
    ``command``, the command that opens the page in Jupyter (default :data:`JUPYTER_COMMAND`).
    """
    global _WHATIF_CLASS
    if isinstance(run, str):
        run = get_run(run)
    if not isinstance(run, Run):
        raise ValueError(f"`run` must be a pptc.scenarios.Run or the name of one; got run={run!r}.")
    if _WHATIF_CLASS is None:
        _WHATIF_CLASS = _whatif_class()
    if fmt not in ("png", "webp"):
        raise ValueError(f"`fmt` must be 'png' or 'webp'; got fmt={fmt!r}.")
    if not isinstance(command, str) or "jupyter lab" not in command:
        raise ValueError(f"`command` must be the command that opens the page in Jupyter (with 'jupyter lab'); "
                         f"got command={command!r}.")
    return _WHATIF_CLASS(run, dpi=dpi, background=background, fmt=fmt, command=command)


# --------------------------------------------------------------------------- precomputed what-ifs
PARAMETERS = {
    "T": "T",
    "x0": "initial state x0",
    "start": "constraints from",
    "g_lower": "g_lower",
    "eps": "eps",
    "sigma": "sigma",
    "c": "c_i",
}


def _first_start(controls: Controls):
    starts = [ivs[0][0] for ivs in controls.intervals if ivs]
    return min(starts) if starts else None


def vary(controls: Controls, parameter: str, value) -> Controls:
    """``controls`` with one parameter changed.

    ``"T"``, ``"eps"``, ``"g_lower"``, ``"sigma"``: that number; ``"c"``: every c_i; ``"x0"``: the
    initial state (n numbers); ``"start"``: every constraint interval shifted by the same amount, so
    that the earliest one starts at ``value`` (the intervals keep their lengths; a run constrained
    from t = 0 is a full-state run at the start).
    """
    if parameter in ("T", "eps", "g_lower", "sigma"):
        return replace(controls, **{parameter: value})
    if parameter == "c":
        return replace(controls, c=(float(value),) * controls.n)
    if parameter == "x0":
        return replace(controls, x0=tuple(value))
    if parameter == "start":
        first = _first_start(controls)
        if first is None:
            raise ValueError("`start` needs a constrained state; this scenario has no constraint interval.")
        d = real(value, "start") - first
        return replace(controls, intervals=tuple(tuple((a + d, b + d) for a, b in ivs) for ivs in controls.intervals))
    raise ValueError(f"`parameter` must be one of {sorted(PARAMETERS)}; got parameter={parameter!r}.")


def value_text(parameter: str, value) -> str:
    """The slider's readout for one value: ``"4 s"``, ``"(5, 4.2)"``, ``"8 s"``, ``"0.1"``."""
    if parameter in ("T", "start"):
        return f"{fmt(float(value))} s"
    if parameter == "x0":
        return "(" + ", ".join(fmt(float(v)) for v in value) + ")"
    return fmt(float(value))


def _values_text(controls: Controls, parameters) -> str:
    parts = []
    for p in parameters:
        if p == "T":
            parts.append(f"T = {value_text('T', controls.T)}")
        elif p == "x0":
            parts.append(f"x0 = {value_text('x0', controls.x0)}")
        elif p == "start":
            first = _first_start(controls)
            parts.append("no constraint" if first is None else f"constraints from {value_text('start', first)}")
        elif p == "c":
            parts.append(f"c_i = {value_text('c', controls.c[0])}" if len(set(controls.c)) == 1
                         else f"c_i = {_tup(controls.c)}")
        else:
            parts.append(f"{p} = {value_text(p, getattr(controls, p))}")
    return ", ".join(parts)


def _label_html(controls: Controls, parameters, outcome: Outcome, base: str = "") -> str:
    """The label above a position's figure; ``base``: "base" (this is the base run), "grey" (the figure draws
    the base run in grey beneath this one) or "" (neither is said)."""
    vals = html.escape(_values_text(controls, parameters)) + {
        "base": " (the base run)", "grey": " <span style='color:#595959'>(grey: the base run)</span>", "": ""}[base]
    if outcome.error is not None:
        return f"<b>{vals}</b><br>not a valid scenario: {html.escape(outcome.error)}"
    s = summary(outcome)
    head = f"{s['status']}, {s['tracks']}" if s["status"] == "ok" else s["verdict"]
    m = outcome.metrics or {}
    if m.get("within_limits") is False:  # tracking alone is not a design a control engineer accepts
        head += "; " + m["warnings"][-1]
    nums = (f"settling time {s['settling']}; max |e_1| after T {s['max_e1']}; smallest margin {s['margins']}; "
            f"|u(0)| {s['u0']}; energy {s['energy']}")
    return f"<b>{vals}</b><br>{html.escape(head)}<br><span style='font-size:90%'>{html.escape(nums)}</span>"


@dataclass
class StaticWhatIf:
    """Precomputed what-ifs of one base run (see :func:`precomputed`).

    ``widget``: the ipywidgets box (one ``pptc-whatif`` per parameter); ``positions``: per
    parameter, a list of ``(value text, Controls, Outcome)``; ``runs``: the number of runs
    simulated (the base once); ``seconds``: the wall time of simulating and drawing them;
    ``image_bytes``: the total size of the distinct images (what the page carries, before base64);
    ``sliders``, ``stacks`` and ``links``: per parameter, its slider, its Stack and their jslink.
    """

    base: Run
    widget: object
    positions: dict
    runs: int
    seconds: float
    image_bytes: int
    sliders: dict = field(default_factory=dict)
    stacks: dict = field(default_factory=dict)
    links: dict = field(default_factory=dict)
    outcomes: list = field(default_factory=list)  # one per distinct run, in the order simulated
    min_text_px: float | None = None  # the smallest text of all its images, in their pixels (the widgets' record)
    image_size: tuple | None = None  # (width, height) px of every image

    def change_seconds(self) -> list:
        """Wall time (s) of each distinct run that was drawn: build, simulate, metrics and draw, what
        one change of the live widget costs."""
        return [sum(o.seconds.values()) for o in self.outcomes if self._drawn(o)]

    @staticmethod
    def _drawn(o) -> bool:
        return o.result is not None and o.result.t.size > 1 and "draw" in o.seconds

    def simulate_seconds(self) -> list:
        """Wall time (s) of simulating (with the metrics) each distinct run that was drawn."""
        return [o.seconds["simulate"] for o in self.outcomes if self._drawn(o)]

    def rows(self) -> list:
        """One dict per slider position: ``parameter``, ``value`` (the readout), ``status``, ``tracks``
        (True/False/None), ``settling_time``, ``max_abs_e1_after_T``, ``abs_u0``, ``energy``, ``t_end``
        (None where not defined), ``error`` (the refusal, if any) and ``outcome``."""
        out = []
        for p, positions in self.positions.items():
            for txt, _, o in positions:
                m = o.metrics or {}
                out.append({"parameter": p, "value": txt, "status": m.get("status", "refused"),
                            "tracks": m.get("tracks"), "settling_time": m.get("settling_time"),
                            "max_abs_e1_after_T": m.get("max_abs_e1_after_T"), "abs_u0": m.get("abs_u0"),
                            "energy": m.get("energy"), "t_end": m.get("t_final"), "error": o.error, "outcome": o})
        return out

    def text(self) -> str:
        """Every position as a fixed-width table under one heading per slider (78 characters wide),
        numbers at 3 significant digits; "-": not defined for that run (it stopped, or never started)."""
        def g(v):
            return fmt(v, none="-")

        tr = {True: "yes", False: "no", None: "-"}
        lines = [f"  {'value':18s} {'status':10s} {'tracks':6s} {'settle':>7s} {'max|e1|':>7s} {'|u(0)|':>8s} "
                 f"{'energy':>8s} {'t_end':>5s}"]
        last = None
        for r in self.rows():
            if r["parameter"] != last:
                last = r["parameter"]
                lines.append(f"{PARAMETERS[last]}:")
            st = "never" if r["status"] == "ok" and r["settling_time"] is None else g(r["settling_time"])
            lines.append(f"  {r['value']:18s} {r['status']:10s} {tr[r['tracks']]:6s} {st:>7s} "
                         f"{g(r['max_abs_e1_after_T']):>7s} {g(r['abs_u0']):>8s} {g(r['energy']):>8s} "
                         f"{g(r['t_end']):>5s}")
        return "\n".join(lines)

    def position(self, parameter: str, value: str) -> Outcome:
        """The outcome shown at the position whose readout is ``value`` (e.g. ``"1 s"``) of a slider."""
        for txt, _, o in self.positions[parameter]:
            if txt == value:
                return o
        raise ValueError(f"slider {parameter!r} has no position {value!r}; its positions are "
                         f"{[t for t, _, _ in self.positions[parameter]]}.")


def _grid_key(c: Controls):
    return (c.controller, c.T, c.eps, c.g_lower, c.sigma, c.t_final, c.x0, c.p, c.c, c.intervals, c.scale)


def precomputed(base, grid: dict, *, dpi: int = STATIC_DPI, width: float = FIG_WIDTH, row_height: float = ROW_HEIGHT,
                columns: int = 1, fmt: str = "webp") -> StaticWhatIf:
    """What-ifs of ``base`` that need no kernel: one slider per parameter, every position precomputed.

    ``grid`` maps a parameter of :data:`PARAMETERS` to the values its slider offers, one at a time
    around the base run (the other parameters keep the base values), e.g.
    ``{"T": (1, 2, 4, 8), "g_lower": (0.05, 0.1, 0.5)}``. The base value is added where missing.
    Each slider is a ``SelectionSlider`` (class ``pptc-whatif-slider``) whose readouts are
    :func:`value_text`; its ``index`` is linked in the browser (``jslink``) to a ``Stack`` of
    positions, each a box of an HTML label (class ``pptc-whatif-label``: every varied parameter's
    value, the status, whether the run tracks, its metrics) and the figure. A run that is refused
    shows why in its label. Identical runs (the base position of every slider) are simulated and
    drawn once and share one widget. Images: ``dpi``, ``width`` and ``row_height`` of :func:`draw`,
    lossless WebP by default (``fmt="png"`` for PNG), shown at their native size.

    What the page shows as it loads, and that it keeps still (issue 14): every position but the base draws
    the base run in light grey beneath its own (:func:`draw`'s ``reference``), and each slider opens at its
    first position that is not the base and ran to its end (:func:`_opening`), so that each what-if shows
    at once what its parameter does. Every image is padded to one size (the largest) and every label has
    one height, so that moving a slider never changes the widget's height. Every Image widget carries
    :func:`pptc.present.legibility.dom_class` of the smallest text over all the images (``min_text_px``).
    """
    import ipywidgets as w

    if isinstance(base, str):
        base = get_run(base)
    ref = controls_of(base)
    params = list(grid)
    for p in params:
        if p not in PARAMETERS:
            raise ValueError(f"`grid` keys must be among {sorted(PARAMETERS)}; got {p!r}.")
    cache = {}
    t0 = time.perf_counter()
    positions, boxes, sliders, stacks, links = {}, [], {}, {}, {}
    # one Layout and one style shared by all the positions: each widget's own would weigh about 1 KB in the page
    img_layout = w.Layout(max_width="100%", align_self="flex-start")  # native size, never stretched
    from ipywidgets.widgets.widget_string import HTMLStyle

    # the label keeps one height whatever it says (four lines; a longer refusal scrolls inside it)
    box_layout, label_style = w.Layout(), HTMLStyle()
    label_layout = w.Layout(height="6.3em", overflow="auto")
    sl_layout, sl_style = w.Layout(width="420px"), w.SliderStyle(description_width="120px")
    frame = w.Layout(border="1px solid #ddd", padding="4px", margin="2px")
    base_key = _grid_key(ref)
    draw_kw = dict(dpi=dpi, width=width, row_height=row_height, fmt=fmt)

    def outcome(controls):
        key = _grid_key(controls)
        if key not in cache:
            try:
                run = build_run(base, controls)
            except ValueError as exc:
                out = Outcome(controls, error=str(exc))
            else:
                ref_result = None if key == base_key else cache[base_key].result
                out = render(evaluate(run, controls), reference=ref_result, **draw_kw)
            if out.image is None:  # refused: every position shows an image, so that moving the slider changes it
                out.image, out.min_text_px = _text_image(f"not a valid scenario: {out.error}", dpi=dpi, width=width,
                                                         colors=16, fmt=fmt, min_pt=MIN_PT)
                out.image_format = fmt
            cache[key] = out
        return cache[key]

    outcome(ref)  # the base run first: every other position draws it in grey beneath its own run
    base_value = {"T": ref.T, "x0": ref.x0, "start": _first_start(ref), "g_lower": ref.g_lower, "eps": ref.eps,
                  "sigma": ref.sigma, "c": ref.c[0]}
    plan = {}
    for p in params:
        vals = list(grid[p])
        bv = base_value[p]
        if bv is None:
            raise ValueError(f"`grid` asks for {p!r}, which run {base.name!r} does not have.")
        if not any(value_text(p, v) == value_text(p, bv) for v in vals):
            vals.append(bv)
        if p != "x0":
            vals = sorted(vals, key=float)
        texts = [value_text(p, v) for v in vals]
        if len(set(texts)) != len(texts):
            raise ValueError(f"the values of {p!r} must differ in their readouts; got {texts!r}.")
        rows = []
        for v, txt in zip(vals, texts):
            ctl = vary(ref, p, v)
            rows.append((txt, ctl, outcome(ctl)))
        positions[p] = rows
        plan[p] = (texts, texts.index(value_text(p, bv)))
    seconds = time.perf_counter() - t0
    # every image of the what-ifs one size (the largest), and one record of its smallest text: the smallest of all
    size = tuple(max(_image_size(o.image)[k] for o in cache.values()) for k in (0, 1))
    pxs = [o.min_text_px for o in cache.values() if o.min_text_px is not None]
    text_class = dom_class(min(pxs) if pxs else None)
    views = {}
    for key, out in cache.items():
        out.image = _padded(out.image, fmt, size)
        drawn = out.result is not None and np.asarray(out.result.t).size >= 2
        lab = w.HTML(_label_html(controls_of(out.run) if out.run is not None else out.controls, params, out,
                                 base="base" if key == base_key else "grey" if drawn else ""),
                     layout=label_layout, style=label_style)
        lab.add_class("pptc-whatif-label")
        # an ipywidgets Image has no alt, and a tooltip breaks its view in the HTML manager 1.0.15 (ImageView reads
        # a description it does not have): book/_static_src/pptc-a11y.js gives the image its label's text as alt
        img = w.Image(value=out.image, format=fmt, layout=img_layout)
        img.add_class(text_class)
        views[key] = w.VBox([lab, img], layout=box_layout)
    for p in params:
        texts, k_base = plan[p]
        kids = [views[_grid_key(ctl)] for _, ctl, _ in positions[p]]
        k0 = _opening(positions[p], k_base)
        stack = w.Stack(kids, selected_index=k0)
        slider = w.SelectionSlider(options=[(txt, k) for k, txt in enumerate(texts)], value=k0,
                                   description=PARAMETERS[p], continuous_update=True, style=sl_style,
                                   layout=sl_layout)
        slider.add_class("pptc-whatif-slider")
        links[p] = w.jslink((slider, "index"), (stack, "selected_index"))
        sliders[p], stacks[p] = slider, stack
        box = w.VBox([slider, stack], layout=frame)
        box.add_class("pptc-whatif")
        boxes.append(box)
    outer = w.GridBox(boxes, layout=w.Layout(grid_template_columns=" ".join(["1fr"] * columns), width="100%"))
    nbytes = sum(len(o.image) for o in cache.values() if o.image)
    return StaticWhatIf(base, outer, positions, len(cache), seconds, nbytes, sliders, stacks, links,
                        list(cache.values()), min(pxs) if pxs else None, size)


def _image_size(data: bytes):
    from PIL import Image

    return Image.open(io.BytesIO(data)).size


def _opening(rows, k_base: int) -> int:
    """The position a slider opens at: the first that is not the base run and ran to its end (ok), else the
    first that is not the base run; the base itself only when it is the slider's only position. So that the
    page, as it loads, shows what each parameter does (that run in colour over the base run in grey)."""
    others = [k for k in range(len(rows)) if k != k_base]
    ok = [k for k in others if rows[k][2].metrics and rows[k][2].metrics.get("status") == "ok"]
    return (ok or others or [k_base])[0]
