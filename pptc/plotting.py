"""Results -> matplotlib Axes: the paper's figures.

Every function takes ``ax=None`` / ``axes=None`` / ``fig=None`` (a new figure is made when
none is given), returns its artists in a dict, and never calls ``plt.show()``. No backend is
chosen here; the command line (:mod:`pptc.__main__`) selects Agg.

* :func:`plot_result`: the three panels of Figs. 3-12, (a) y = x_1 with y_d, (b) the
  constrained state with its stretched bounds -L_i/S_i, H_i/S_i (21), (c) the input u.
* :func:`plot_figure`: every run of a :class:`pptc.scenarios.Figure` overlaid.
* :func:`plot_stretching`: Fig. 1, S_i(t) of (15) for three sigmas.
* :func:`plot_block_diagram`: Fig. 2, drawn from a controller's own structure.
"""
from __future__ import annotations

import math
import textwrap

import numpy as np

__all__ = ["plot_result", "plot_figure", "plot_stretching", "plot_block_diagram", "diagram_structure",
           "status_label", "short_message"]

_MARGIN = 0.08  # fraction of the data span added above and below in panels (a), (b)
_U_CLIP = 12.0  # panel (c) is clipped when peak |u| exceeds its robust range by this many spans
_STATE_CLIP = 5.0  # panel (b): the same, the robust range including the unstretched boundaries


def _plt():
    import matplotlib.pyplot as plt  # imported late: importing pptc.plotting picks no backend

    return plt


# --------------------------------------------------------------------------- small helpers
def short_message(msg: str, width: int = 90) -> str:
    """The first ``width`` characters of a status message, on one line."""
    msg = " ".join(str(msg or "").split())
    return msg if len(msg) <= width else msg[: width - 3].rstrip() + "..."


def status_label(result) -> str:
    """'' for an ok run, else e.g. ' [boundary at t = 18.11 s]' for the legend."""
    if result.status == "ok":
        return ""
    t_end = float(result.t[-1]) if result.t.size else 0.0
    if result.t.size <= 1:
        return f" [{result.status}, not simulated]"
    return f" [{result.status} at t = {t_end:.4g} s]"


def _has_data(result) -> bool:
    """True when the run was integrated (more than the initial sample)."""
    return result.t.size > 1


def _state_series(result, state: int):
    """(signal, lower, upper, name) of the 1-based ``state``: e_1 for 1, x_i otherwise."""
    n = result.n
    if not (isinstance(state, (int, np.integer)) and 1 <= state <= n):
        raise ValueError(f"`state` must be an integer in 1..{n} (1-based); got state={state!r}.")
    i = int(state) - 1
    sig = result.e1 if i == 0 else result.x[i]
    name = r"$e_1$" if i == 0 else rf"$x_{state}$"
    return sig, result.lo[i], result.hi[i], name


def _finite_range(*arrays):
    vals = [np.asarray(a, float)[np.isfinite(a)] for a in arrays]
    vals = [v for v in vals if v.size]
    if not vals:
        return None
    v = np.concatenate(vals)
    return float(v.min()), float(v.max())


def _robust_range(y, always=None, factor=_U_CLIP):
    """(range, clipped) for an axis showing ``y``.

    The base range is the 1-99 % range of the finite samples joined with ``always`` (the
    unstretched constraint boundaries, say). When the full range of ``y`` exceeds the base by
    more than ``factor`` times its span (a spike of a few samples, typically at t = 0), the base
    widened by half its span is returned with ``clipped = True``; otherwise the full range.
    """
    y = np.asarray(y, float)
    fy = y[np.isfinite(y)]
    full = _finite_range(fy)
    if full is None:
        return always, False
    if always is not None:
        full = (min(full[0], always[0]), max(full[1], always[1]))
    if fy.size <= 20:
        return full, False
    lo_r, hi_r = (float(v) for v in np.percentile(fy, [1.0, 99.0]))
    if always is not None:
        lo_r, hi_r = min(lo_r, always[0]), max(hi_r, always[1])
    span = max(hi_r - lo_r, 1e-12)
    if max(lo_r - full[0], full[1] - hi_r) > factor * span:
        return (lo_r - 0.5 * span, hi_r + 0.5 * span), True
    return full, False


def _off_scale_note(ax, t, y, name, color):
    """Add 'name = peak at t = ...' to the one 'off scale' note in the lower left of ax."""
    y = np.asarray(y, float)
    k = int(np.nanargmax(np.abs(np.where(np.isfinite(y), y, 0.0))))
    entry = f"{name} = {y[k]:.4g} at t = {t[k]:.3g} s"
    entries = getattr(ax, "_pptc_offscale", [])
    if entry in entries:
        return getattr(ax, "_pptc_offscale_text", None)
    entries = entries + [entry]
    ax._pptc_offscale = entries
    text = "off scale, largest: " + "\n".join(textwrap.wrap("; ".join(entries), 70, subsequent_indent="    "))
    tx = getattr(ax, "_pptc_offscale_text", None)
    if tx is None:
        tx = ax.text(0.01, 0.03, text, transform=ax.transAxes, fontsize=7, color="0.2", ha="left", va="bottom",
                     bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.6", alpha=0.8))
        ax._pptc_offscale_text = tx
    else:
        tx.set_text(text)
    return tx


def _grow_ylim(ax, rng, margin=_MARGIN):
    """Set ax's y-range to the union of ``rng`` and what earlier calls asked for, plus a margin."""
    if rng is None:
        return
    old = getattr(ax, "_pptc_yrange", None)
    lo, hi = rng if old is None else (min(old[0], rng[0]), max(old[1], rng[1]))
    ax._pptc_yrange = (lo, hi)
    span = hi - lo
    pad = margin * span if span > 0 else max(0.5, 0.1 * abs(hi))
    ax.set_ylim(lo - pad, hi + pad)


def _active_spans(t, S):
    """[(t0, t1), ...] where S = 1 (inside a constraint interval)."""
    on = np.asarray(S) >= 1.0 - 1e-12
    spans, k, N = [], 0, on.size
    while k < N:
        if on[k]:
            j = k
            while j + 1 < N and on[j + 1]:
                j += 1
            spans.append((float(t[k]), float(t[j])))
            k = j + 1
        else:
            k += 1
    return spans


def _bounded(b, cap):
    """Bounds for drawing: non-finite values hidden, huge ones (S_i tiny) held at +-cap, off the view."""
    b = np.array(b, dtype=float)
    b[~np.isfinite(b)] = np.nan
    return np.clip(b, -cap, cap)


# --------------------------------------------------------------------------- one result, three panels
def _new_panels(n_rows=3, figsize=(8.0, 8.0)):
    plt = _plt()
    fig, axes = plt.subplots(n_rows, 1, figsize=figsize, sharex=True)
    return fig, list(axes)


def plot_result(result, axes=None, state: int = 2, label: str | None = None, color=None, *,
                show_yd: bool = True, shade: bool = True, mark_T: bool = True, clip_u: bool = True,
                lw: float = 1.4, legend: bool | None = None):
    """Paper-style panels of one run: (a) y and y_d, (b) a constrained state, (c) u.

    Parameters
    ----------
    result : SimulationResult
    axes : sequence of three Axes, optional
        Drawn into; a new figure with three stacked panels when None.
    state : int
        1-based state of panel (b): 1 shows e_1 with -L_1/S_1, H_1/S_1; i >= 2 shows x_i with
        -L_i/S_i, H_i/S_i (21). The bounds are drawn where finite (they are +-inf where S_i = 0);
        the y-range follows the data and the unstretched boundaries, not the stretched ones.
    label : str, optional
        Legend text (default: the run's name); a run whose status is not 'ok' gets its status
        appended and an 'x' where it stopped.
    color : optional
        Line colour of this run (y, the state, its bounds, u).
    show_yd, shade, mark_T, clip_u : bool
        Draw y_d; shade the intervals where S_i = 1; mark the prescribed time T (meta['T']) by a
        dotted line; clip panel (c) when an initial spike of u would flatten the rest (the
        clipped peak is written in the panel).
    lw : float
        Line width of the run's curves.
    legend : bool, optional
        Draw a legend in each panel (default: only when the axes are made here).

    Returns
    -------
    dict with ``figure``, ``axes`` and the artists ``y``, ``yd``, ``state``, ``lower``, ``upper``,
    ``u``, ``T`` (lines), ``stop`` (markers), ``spans`` and ``u_note``.
    """
    sig, lo, hi, name = _state_series(result, state)
    if legend is None:
        legend = axes is None
    if axes is None:
        fig, axes = _new_panels()
    else:
        axes = list(axes)
        if len(axes) != 3:
            raise ValueError(f"`axes` must hold three Axes (y, state, u); got {len(axes)}.")
        fig = axes[0].figure
    ax_y, ax_s, ax_u = axes
    lab = (label if label is not None else str(result.meta.get("run", result.controller))) + status_label(result)
    t = np.asarray(result.t, float)
    kw = {} if color is None else {"color": color}
    h = {"figure": fig, "axes": axes, "stop": [], "spans": [], "T": [], "u_note": None, "yd": None}

    # (a) y = x_1 and y_d
    (h["y"],) = ax_y.plot(t, result.x[0], lw=lw, label=lab, **kw)
    col = h["y"].get_color()
    kw = {"color": col}
    if show_yd:
        (h["yd"],) = ax_y.plot(t, result.yd, "k--", lw=1.0, label=r"$y_d$")
    _grow_ylim(ax_y, _finite_range(result.x[0], result.yd))
    ax_y.set_ylabel(r"$y = x_1$, $y_d$")

    # (b) the constrained state and its stretched bounds (21)
    i = state - 1
    raw = []
    if np.any(np.isfinite(result.L[i])):
        on = np.asarray(result.S[i]) >= 1.0 - 1e-12
        raw = [-np.asarray(result.L[i])[on], np.asarray(result.H[i])[on]]
    rng, clipped_s = _robust_range(sig, _finite_range(*raw) if raw else None, factor=_STATE_CLIP)
    _grow_ylim(ax_s, rng)
    yr = getattr(ax_s, "_pptc_yrange", None) or (-1.0, 1.0)
    cap = 1e6 * max(1.0, abs(yr[0]), abs(yr[1]))  # far outside any view, finite for the renderer
    (h["state"],) = ax_s.plot(t, sig, lw=lw, label=lab, **kw)
    (h["lower"],) = ax_s.plot(t, _bounded(lo, cap), ls=(0, (4, 2)), lw=1.0, color=col, alpha=0.8,
                              label=rf"$-L_{state}/S_{state}$, $H_{state}/S_{state}$")
    (h["upper"],) = ax_s.plot(t, _bounded(hi, cap), ls=(0, (4, 2)), lw=1.0, color=col, alpha=0.8)
    if shade and t.size > 1:
        for a, b in _active_spans(t, result.S[i]):
            h["spans"].append(ax_s.axvspan(a, max(b, a + 1e-9), color="0.85", alpha=0.5, lw=0, zorder=0))
    ax_s.set_ylabel(name + " and bounds")
    h["state_note"] = _off_scale_note(ax_s, t, sig, name, col) if clipped_s else None

    # (c) u
    u = np.asarray(result.u, float)
    (h["u"],) = ax_u.plot(t, u, lw=lw, label=lab, **kw)
    if clip_u:
        rng_u, clipped_u = _robust_range(u)
    else:
        rng_u, clipped_u = _finite_range(u), False
    if clipped_u:
        h["u_note"] = _off_scale_note(ax_u, t, u, "$u$", col)
    _grow_ylim(ax_u, rng_u)
    ax_u.set_ylabel(r"$u$")
    ax_u.set_xlabel(r"$t$ (s)")

    # where a run stopped
    if result.status != "ok" and t.size:
        k = t.size - 1
        for ax, v in ((ax_y, result.x[0][k]), (ax_s, sig[k]), (ax_u, u[k])):
            if np.isfinite(v):
                (m,) = ax.plot([t[k]], [v], "x", ms=9, mew=2, color=col)
                h["stop"].append(m)

    # the prescribed time T
    T = result.meta.get("T")
    if mark_T and T is not None and not any(getattr(ax, "_pptc_T", None) == T for ax in axes):
        for ax in axes:
            h["T"].append(ax.axvline(T, color="0.3", ls=":", lw=1.2, label=f"T = {T:g} s" if ax is ax_y else None))
            ax._pptc_T = T
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if t.size > 1:
        t1 = max(float(t[-1]), getattr(ax_u, "_pptc_tmax", 0.0))
        ax_u._pptc_tmax = t1
        ax_u.set_xlim(0.0, 1.02 * t1)
    if legend:
        for ax in axes:
            _dedupe_legend(ax)
    return h


# --------------------------------------------------------------------------- a whole figure
def _results_list(figure, results):
    if isinstance(results, dict):
        missing = [r.name for r in figure.runs if r.name not in results]
        if missing:
            raise ValueError(f"`results` lacks the runs {missing} of {figure.name}.")
        return [results[r.name] for r in figure.runs]
    results = list(results)
    if len(results) != len(figure.runs):
        raise ValueError(f"`results` must hold one result per run of {figure.name} ({len(figure.runs)}); "
                         f"got {len(results)}.")
    return results


def run_label(run) -> str:
    """Legend text of a run: its label, plus the controller's name when it is not the proposed one."""
    return run.label if run.controller == "pptc" else f"{run.label} ({run.controller})"


def plot_figure(figure, results=None, fig=None):
    """Every run of ``figure`` (a :class:`pptc.scenarios.Figure`) overlaid on the paper's panels.

    ``results`` maps run names to results (or lists them in the order of ``figure.runs``).
    Runs whose status is 'infeasible' or 'failed' with no integrated data are named, with their
    message shortened, in a note inside panel (b) (their initial sample, if finite, is marked).
    Figures of kind 'stretching' (Fig. 1) and 'diagram' (Fig. 2) are drawn by
    :func:`plot_stretching` and :func:`plot_block_diagram` (with the controller of run 'fig3').

    Returns a dict with ``figure``, ``axes``, ``runs`` (name -> handles of :func:`plot_result`),
    ``notes`` (Text artists) and ``suptitle``.
    """
    plt = _plt()
    if figure.kind == "stretching":
        if fig is None:
            fig = plt.figure(figsize=(8.0, 4.0))
        ax = fig.add_subplot(111) if not fig.axes else fig.axes[0]
        h = plot_stretching(ax=ax)
        h.update(figure=fig, axes=[ax], runs={}, notes=[], suptitle=fig.suptitle(figure.title, fontsize=11))
        return h
    if figure.kind == "diagram":
        from .scenarios import RUNS

        h = plot_block_diagram(RUNS["fig3"].build(), ax=(fig.axes[0] if fig is not None and fig.axes else None))
        fig = h["ax"].figure
        h.update(figure=fig, axes=[h["ax"]], runs={}, notes=[], suptitle=fig.suptitle(figure.title, fontsize=11))
        return h

    res = _results_list(figure, results)
    if fig is None:
        fig = plt.figure(figsize=(9.0, 9.5))
    axes = fig.subplots(3, 1, sharex=True) if not fig.axes else fig.axes[:3]
    axes = list(axes)
    colors = plt.rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    out = {"figure": fig, "axes": axes, "runs": {}, "notes": []}
    notes = []
    first_yd = None
    with_data = [k for k, r in enumerate(res) if _has_data(r)]
    shade_k = max(with_data, key=lambda k: res[k].t[-1]) if with_data else None  # the longest run's intervals
    run_handles = []
    for k, (run, r) in enumerate(zip(figure.runs, res)):
        col = colors[k % len(colors)]
        if not _has_data(r):
            notes.append((col, run, r.status, short_message(r.message, 130)))
        same_yd = first_yd is not None and r.yd.shape == first_yd.shape and np.allclose(r.yd, first_yd, equal_nan=True)
        # earlier runs drawn wider, so that identical stretches of later runs stay visible on top
        h = plot_result(r, axes=axes, state=figure.panel_state, label=run_label(run), color=col,
                        show_yd=_has_data(r) and not same_yd, shade=k == shade_k,
                        lw=max(0.9, 2.2 - 0.45 * k), legend=False)
        if _has_data(r):
            if first_yd is None:
                first_yd = r.yd
        out["runs"][run.name] = h
        run_handles.append(h["y"])
    ax_s = axes[1]
    groups = {}  # runs that were not integrated for the same reason share one note
    for col, run, status, msg in notes:
        groups.setdefault((status, msg), []).append((col, run))
    y = 0.03
    for (status, msg), members in reversed(list(groups.items())):  # stacked upwards from the lower right
        col = members[0][0] if len(members) == 1 else "0.15"
        who = ", ".join(f"{run.name} ({run_label(run)})" for _, run in members)
        text = f"not integrated: {who}: {status}: {msg}"
        wrapped = "\n".join(textwrap.wrap(text, 110, subsequent_indent="    "))
        tx = ax_s.text(0.99, y, wrapped, transform=ax_s.transAxes, fontsize=6.5, va="bottom", ha="right",
                       multialignment="left",
                       color=col, bbox=dict(boxstyle="round,pad=0.25", fc="white", ec=col, alpha=0.85))
        out["notes"].insert(0, tx)
        y += 0.075 * (wrapped.count("\n") + 1) + 0.04
    t_end = max(run.t_final for run in figure.runs) if figure.runs else 1.0
    for ax in axes:  # the planned horizon, so that a run which stopped early is seen to
        ax.set_xlim(-0.01 * t_end, 1.01 * t_end)
    for ax, title in zip(axes, ("(a)", "(b)", "(c)")):
        ax.set_title(title, loc="left", fontsize=9)
        _dedupe_legend(ax, skip=set(h.get_label() for h in run_handles))
    out["suptitle"] = fig.suptitle(figure.title, fontsize=11)
    ncol = 1 if len(run_handles) <= 3 else 2
    out["legend"] = fig.legend(run_handles, [h.get_label() for h in run_handles], loc="lower center",
                               ncol=ncol, fontsize=7.5, frameon=False)
    rows = math.ceil(len(run_handles) / ncol)
    fig.tight_layout(rect=(0.0, 0.012 + 0.022 * rows, 1.0, 0.97))
    if any(run.controller != "pptc" for run in figure.runs):
        out["inset"] = _initial_input_inset(axes[2], figure.runs, res, colors)
    return out


def _initial_input_inset(ax, runs, res, colors, t_max: float = 0.3):
    """|u| on [0, t_max] on a log scale: the comparisons' claims are about the initial input."""
    ins = ax.inset_axes([0.58, 0.52, 0.4, 0.44])
    for k, (run, r) in enumerate(zip(runs, res)):
        if not _has_data(r):
            continue
        keep = (r.t <= t_max) & np.isfinite(r.u)
        u = np.abs(r.u[keep])
        if u.size and np.any(u > 0):
            ins.semilogy(r.t[keep], np.maximum(u, 1e-6), color=colors[k % len(colors)], lw=1.0)
    ins.set_xlim(0.0, t_max)
    ins.set_title(f"|u| on [0, {t_max:g}] s (log)", fontsize=6.5, pad=2)
    ins.tick_params(labelsize=6)
    return ins


def _dedupe_legend(ax, skip=(), **kw):
    hs, ls = ax.get_legend_handles_labels()
    seen, H, L = set(skip), [], []
    for h, l in zip(hs, ls):
        if l and not l.startswith("_") and l not in seen:
            seen.add(l), H.append(h), L.append(l)
    if H:
        from matplotlib.lines import Line2D

        # the bounds are drawn in each run's colour: a neutral sample line in the legend
        H = [Line2D([], [], color="0.35", ls=(0, (4, 2)), lw=1.0) if "/S_" in l else h for h, l in zip(H, L)]
        ax.legend(H, L, fontsize=7, loc=kw.pop("loc", "upper right"), framealpha=0.85, **kw)


# --------------------------------------------------------------------------- Fig. 1
def plot_stretching(ax=None, sigmas=None, intervals=None, q=None, t_range=None, n_samples: int = 4001):
    """Fig. 1: S_i(t) of (15) for each sigma on the intervals, intervals shaded.

    Defaults are the data of Fig. 1 (:data:`pptc.scenarios.FIG1_SIGMAS`, ``FIG1_INTERVALS``,
    ``FIG1_Q``, ``FIG1_T``). Returns a dict with ``ax``, ``lines`` (one per sigma), ``spans``.
    """
    from . import scenarios as sc
    from .functions import stretch

    sigmas = sc.FIG1_SIGMAS if sigmas is None else sigmas
    intervals = sc.FIG1_INTERVALS if intervals is None else intervals
    q = sc.FIG1_Q if q is None else q
    t0, t1 = sc.FIG1_T if t_range is None else t_range
    if ax is None:
        _, ax = _plt().subplots(figsize=(8.0, 3.5))
    t = np.linspace(t0, t1, n_samples)
    spans = [ax.axvspan(a, min(b, t1), color="0.88", lw=0, zorder=0,
                        label="constraint intervals" if j == 0 else None) for j, (a, b) in enumerate(intervals)]
    lines = []
    for s in sigmas:
        (ln,) = ax.plot(t, stretch(t, intervals, s, q), lw=1.5, label=rf"$\sigma^i = {s:g}$")
        lines.append(ln)
    ax.set_xlim(t0, t1)
    ax.set_ylim(-0.05, 1.1)
    ax.set_xlabel(r"$t$ (s)")
    ax.set_ylabel(r"$\mathscr{S}_i(t)$")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return {"ax": ax, "lines": lines, "spans": spans}


# --------------------------------------------------------------------------- Fig. 2
def _fmt_t(v):
    if v is None or not math.isfinite(v):
        return r"\infty"
    if abs(v / math.pi - round(v / math.pi)) < 1e-9 and round(v / math.pi) != 0:
        k = int(round(v / math.pi))
        return r"\pi" if k == 1 else rf"{k}\pi"
    return f"{v:g}"


def _constraint_kind(con) -> str:
    ivs = con.intervals
    if not ivs:
        return "none"
    if len(ivs) == 1 and not math.isfinite(ivs[0][1]):
        return "full-state" if ivs[0][0] == 0 else "deferred"
    return "intermittent"


def diagram_structure(controller) -> dict:
    """What Fig. 2 draws, read from the controller: order, exponents, constraint of each step."""
    n = controller.n
    steps = []
    for i, con in enumerate(controller.constraints):
        steps.append({
            "step": i + 1,
            "state": "e_1" if i == 0 else f"x_{i + 1}",
            "p": str(controller.system.p[i]),
            "constraint": _constraint_kind(con),
            "intervals": [[a, b if math.isfinite(b) else None] for a, b in con.intervals],
            "output": "u = alpha_%d" % n if i == n - 1 else f"alpha_{i + 1}",
        })
    return {
        "n": n,
        "system": controller.system.name,
        "controller": getattr(controller, "name", "pptc"),
        "p": [str(v) for v in controller.system.p],
        "m": getattr(controller, "m", None),
        "T": float(controller.params.T),
        "steps": steps,
        "constrained_states": [s["step"] for s in steps if s["constraint"] != "none"],
        "intermittent_states": [s["step"] for s in steps if s["constraint"] == "intermittent"],
    }


def plot_block_diagram(controller, ax=None):
    """Fig. 2 from the controller's real structure: one column of boxes per backstepping step.

    Reads n, the constraint of each state (which states are constrained, and how) and the
    exponents p_i from ``controller.system.p``. Per step i the column holds the stretching
    S_i (15) with eta_i (16), the NMF chi_i (17)-(19), z_i, the virtual control alpha_i (24) with
    Lambda_i (25), and the fuzzy basis with the adaptive law Theta_hat_i (26); kappa(t) (6)
    feeds kbar_i of every step; y_d enters through e_1; alpha_n = u drives the plant (1), whose
    states x are fed back to every column.

    Returns a dict with ``ax``, ``boxes`` ({(row, step): patch}; step 0 for shared boxes),
    ``texts``, ``arrows``, ``columns`` (step -> list of its boxes) and ``structure``.
    """
    from matplotlib.patches import FancyBboxPatch

    st = diagram_structure(controller)
    n = st["n"]
    dx, w, hb = 2.9, 2.45, 0.9  # column pitch, box width, box height
    x_left = 1.3
    cx = [x_left + 2.2 + dx * i for i in range(n)]
    x_plant = cx[-1] + dx + 0.2
    W = x_plant + 1.6
    rows = {"bus": 9.3, "S": 8.0, "nmf": 6.7, "z": 5.4, "alpha": 4.1, "theta": 2.6, "kappa": 1.2}
    if ax is None:
        _, ax = _plt().subplots(figsize=(max(8.0, 1.25 * W), 7.0))
    ax.set_xlim(0, W)
    ax.set_ylim(0.4, 10.3)
    ax.set_axis_off()
    boxes, texts, arrows, columns = {}, [], [], {i + 1: [] for i in range(n)}
    colors = {"S": "#e8f1fb", "nmf": "#e8f1fb", "z": "#f4f4f4", "alpha": "#fdf0e0", "theta": "#eaf6ea",
              "ref": "#ffffff", "plant": "#f9e6e6", "kappa": "#f3ecf9"}

    def box(key, step, x, y, text, width=w, height=hb, fc="#ffffff", fs=7.5):
        p = FancyBboxPatch((x - width / 2, y - height / 2), width, height, boxstyle="round,pad=0.04,rounding_size=0.12",
                           fc=fc, ec="0.25", lw=1.0, gid=f"step{step}:{key}" if step else f"shared:{key}")
        ax.add_patch(p)
        tx = ax.text(x, y, text, ha="center", va="center", fontsize=fs, gid=p.get_gid())
        boxes[(key, step)] = p
        texts.append(tx)
        if step:
            columns[step].append(p)
        return p

    def arrow(x0, y0, x1, y1, text=None, **kw):
        a = ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                        arrowprops=dict(arrowstyle="-|>", lw=1.0, color=kw.pop("color", "0.2"),
                                        shrinkA=0, shrinkB=0, **kw))
        arrows.append(a)
        if text:
            texts.append(ax.text(0.5 * (x0 + x1) + 0.08, 0.5 * (y0 + y1), text, fontsize=6.5, ha="left",
                                 va="center", color="0.2"))
        return a

    # shared boxes: reference, tracking error, kappa, plant
    box("ref", 0, x_left, rows["nmf"], "reference\n$y_d(t)$, $\\dot y_d(t)$", width=1.9, fc=colors["ref"])
    box("e1", 0, x_left, rows["S"], "tracking error\n$e_1 = x_1 - y_d$", width=1.9, fc=colors["ref"])
    arrow(x_left, rows["nmf"] + hb / 2, x_left, rows["S"] - hb / 2)
    kx0, kx1 = cx[0] - w / 2, cx[-1] + w / 2
    box("kappa", 0, 0.5 * (kx0 + kx1), rows["kappa"],
        f"scaling function (6): $\\kappa(t) = 1/(\\varepsilon + (1 - t/T)^{{{controller.h}}})$ on $[0, T]$, "
        f"$1/\\varepsilon$ after;  $T = {st['T']:g}$ s\n"
        "$\\bar\\kappa_i = c_i + \\dot\\kappa/\\kappa$ feeds every step", width=kx1 - kx0, height=0.85,
        fc=colors["kappa"])
    sysname = textwrap.fill(st["system"], 26)
    p_txt = ", ".join(st["p"])
    box("plant", 0, x_plant, 0.5 * (rows["S"] + rows["alpha"]),
        f"plant (1)\n{sysname}\n$n = {n}$, $p = ({p_txt})$\n"
        "$\\dot x_i = f_i + g_i x_{i+1}^{p_i}$\n$\\dot x_n = f_n + g_n u^{p_n}$",
        width=2.5, height=rows["S"] - rows["alpha"] + hb, fc=colors["plant"], fs=7)

    for i in range(n):
        s = i + 1
        x = cx[i]
        info = st["steps"][i]
        texts.append(ax.text(x, rows["bus"] + 0.65, f"Step {s}", ha="center", va="bottom", fontsize=9,
                             fontweight="bold", gid=f"step{s}:header"))
        kind = info["constraint"]
        if kind == "none":
            ctext = "no constraint: $S_{%d} \\equiv 0$" % s
        else:
            ivs = ", ".join(f"$[{_fmt_t(a)}, {_fmt_t(b)}]$" for a, b in con_iv(info["intervals"]))
            ctext = f"{kind}: {ivs}"
        xi = "e_1" if s == 1 else f"x_{s}"
        box("S", s, x, rows["S"], f"stretching $S_{s}(t)$ (15)\n$\\eta_{s} = {xi} S_{s}$ (16)\n{ctext}",
            fc=colors["S"], fs=7)
        box("nmf", s, x, rows["nmf"],
            f"NMF (17)-(19)\n$\\chi_{s} = {xi} / (\\hbar_{{{s}1}} \\hbar_{{{s}2}})$", fc=colors["nmf"])
        ztxt = "$z_1 = \\chi_1$" if s == 1 else f"$z_{s} = \\chi_{s} - \\alpha_{s - 1}$"
        box("z", s, x, rows["z"], ztxt, fc=colors["z"])
        out = f"$u = \\alpha_{s} = -\\Lambda_{s} z_{s}$ (24)" if s == n else f"$\\alpha_{s} = -\\Lambda_{s} z_{s}$ (24)"
        box("alpha", s, x, rows["alpha"], f"{out}\n$\\Lambda_{s}$ (25), $p_{s} = {info['p']}$", fc=colors["alpha"])
        box("theta", s, x, rows["theta"],
            f"fuzzy basis $\\|\\Pi_{s}(Z_{s})\\|$\nadaptive law $\\hat\\Theta_{s}$ (26)", fc=colors["theta"])
        # the column's own flow
        arrow(x, rows["bus"], x, rows["S"] + hb / 2, text=f"${xi}$" if s > 1 else None)
        arrow(x, rows["S"] - hb / 2, x, rows["nmf"] + hb / 2, text=f"$\\eta_{s}$")
        arrow(x, rows["nmf"] - hb / 2, x, rows["z"] + hb / 2, text=f"$\\chi_{s}$")
        arrow(x, rows["z"] - hb / 2, x, rows["alpha"] + hb / 2, text=f"$z_{s}$")
        arrow(x + 0.55, rows["theta"] + hb / 2, x + 0.55, rows["alpha"] - hb / 2,
              text=f"$\\hat\\Theta_{s}$, $\\bar\\kappa_{s}$")
        arrow(x - 0.55, rows["kappa"] + 0.85 / 2, x - 0.55, rows["theta"] - hb / 2, text=f"$\\bar\\kappa_{s}$")
        if s < n:  # alpha_i enters z_{i+1}
            arrow(x + w / 2, rows["alpha"], cx[i + 1] - w / 2, rows["z"] - 0.15, text=None)
            texts.append(ax.text(0.5 * (x + cx[i + 1]), 0.5 * (rows["alpha"] + rows["z"]) - 0.25, f"$\\alpha_{s}$",
                                 fontsize=7, ha="center", va="top", color="0.2"))
    # e_1 into step 1, u into the plant, states back along the bus
    arrow(x_left + 1.9 / 2, rows["S"], cx[0] - w / 2, rows["S"])
    arrow(cx[-1] + w / 2, rows["alpha"], x_plant - 1.25, rows["alpha"], text="$u$")
    bus_x = [x_left, x_plant]
    plant_top = 0.5 * (rows["S"] + rows["alpha"]) + 0.5 * (rows["S"] - rows["alpha"] + hb)
    arrows.extend(ax.plot([x_plant, x_plant, x_left], [plant_top, rows["bus"], rows["bus"]], color="0.2", lw=1.2))
    arrow(x_left, rows["bus"], x_left, rows["S"] + hb / 2, text="$x_1$")
    xs = ", ".join(f"x_{k + 1}" for k in range(n)) if n <= 3 else f"x_1, \\ldots, x_{n}"
    texts.append(ax.text(0.5 * (bus_x[0] + bus_x[1]), rows["bus"] + 0.12,
                         f"states $x = [{xs}]^T$ fed back", ha="center", va="bottom", fontsize=7.5, color="0.2"))
    # y_d, dy_d/dt (and x) are the fuzzy inputs Z_i of every step
    arrows.extend(ax.plot([x_left, x_left], [rows["nmf"] - hb / 2, rows["theta"]], color="0.5", lw=1.0))
    arrow(x_left, rows["theta"], cx[0] - w / 2, rows["theta"], color="0.5")
    texts.append(ax.text(x_left + 0.08, 0.5 * (rows["nmf"] + rows["theta"]) - 0.4,
                         "$y_d$, $\\dot y_d$\nin $Z_i$", fontsize=6.5, ha="left", va="center", color="0.4"))
    return {"ax": ax, "boxes": boxes, "texts": texts, "arrows": arrows, "columns": columns, "structure": st}


def con_iv(intervals):
    """Interval pairs with None (JSON's infinity) turned back into inf."""
    return [(a, math.inf if b is None else b) for a, b in intervals]
