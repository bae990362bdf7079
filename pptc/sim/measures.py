"""Measures of one simulated run that the book's pages, figures and verdicts quote (issue 13: one home each).

Results in, numbers out; nothing here integrates or prints. A ``result`` is a
:class:`pptc.sim.simulate.SimulationResult` (or any object with the same arrays: ``t``, ``x``, ``e1``, ``u``,
``alpha``, ``S``, ``L``, ``H``, ``lo``, ``hi``, ``Hm``).

**One meaning of** ``state``: the 1-based number of the state whose box is measured, as the paper numbers
them: ``state = 1`` is e_1 (the constrained error), ``state = i >= 2`` is x_i; the virtual control checked against
x_i's box is alpha_{i-1} (its row ``i - 2`` of ``result.alpha``). A caller holding the 0-based index ``k`` of
``result.x`` passes ``state = k + 1``.

* :func:`spans`: the time spans of a sampled mask (the one spans function of the library, except the private
  ``pptc.sim.plotting._active_spans``, which is ``spans(t, mask)``).
* :func:`alpha_outside_box`: where alpha_{state-1} (Fig. 5, Remark 6), and the request script-H_state
  alpha_{state-1} it makes on x_state, lie outside x_state's box while x_state stays inside.
* :func:`funnel_entry`: when a state enters the band of its boundaries for good (Fig. 7).
* :func:`error_spread`: how much the errors of several runs differ after T.
* :func:`peak_input_after`: the largest |u| after a time.
* :func:`stop_summary`: which state ended a run at its boundary.
"""
from __future__ import annotations

import numpy as np

__all__ = ["spans", "alpha_outside_box", "funnel_entry", "error_spread", "peak_input_after", "stop_summary",
           "state_name"]

_ON = 1.0 - 1e-12  # S_i at or above this: the constraint of state i acts at that sample


def state_name(state: int) -> str:
    """``"e_1"`` for ``state = 1``, ``"x_i"`` for ``state = i >= 2`` (the 1-based numbering of this module)."""
    return "e_1" if state == 1 else f"x_{state}"


def spans(t, mask, end: str = "last") -> list:
    """[(t_start, t_end)] of the runs of consecutive True samples of ``mask`` at the sample times ``t``.

    A span starts at its first True sample. With ``end = "last"`` it ends at its last True sample (a span of
    one sample has t_start = t_end); with ``end = "back"`` it ends at the first sample after it where ``mask``
    is False again (the last sample when ``mask`` is True to the end), so that the lengths add up to the time
    spent in the mask at the resolution of the samples.
    """
    if end not in ("last", "back"):
        raise ValueError(f"`end` must be 'last' or 'back'; got end={end!r}.")
    t = np.asarray(t, float)
    on = np.asarray(mask, bool)
    if on.shape != t.shape:
        raise ValueError(f"`mask` must have the shape of `t` {t.shape}; got mask of shape {on.shape}.")
    if not on.any():
        return []
    d = np.diff(np.concatenate(([0], on.astype(np.int8), [0])))
    starts, stops = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1  # stops: the last True sample of each run
    if end == "back":
        stops = np.minimum(stops + 1, t.size - 1)
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, stops)]


def alpha_outside_box(result, state: int = 2) -> dict:
    """Where the virtual control alpha_{state-1} of (24), and the physical request it makes, lie outside the box
    (-L, H) of x_state while x_state is constrained (S_state = 1), and whether x_state stays inside.

    alpha_{i-1} is a request on chi_i, which is unconstrained; on x_i it requests x*_i = script-H_i alpha_{i-1}
    (z_i = (x_i - x*_i)/script-H_i, see the backstepping page and :func:`pptc.paper.analysis.barrier_growth`).
    ``state`` >= 2 is the 1-based number of x_state (the module's one meaning of ``state``).

    Returns
    -------
    dict
        alpha against the box, over the constrained samples:
        ``samples`` (= ``samples_out``: how many have alpha outside), ``samples_constrained``,
        ``spans`` ([(t_start, t_end)] of :func:`spans` with ``end="back"``: to the first sample back inside),
        ``sample_spans`` (the same with ``end="last"``: first and last sample outside), ``time_out`` (the total
        length of ``spans``), ``t_last`` (the last sample outside; None if none);
        where alpha is farthest beyond its boundary: ``largest_excursion`` (>= 0; 0 when never outside),
        ``alpha_extreme``, ``t_extreme``, ``bound_at_extreme`` (-L or H there) and ``side_at_extreme``
        ("lower" or "upper"); where it is largest relative to
        that boundary: ``extreme`` ({``t``, ``alpha``, ``bound``}, None when never outside);
        ``x_inside`` (x_state strictly inside at every constrained sample; None when never constrained) and
        ``x_min_margin``;
        where ``result`` has ``Hm``, the request script-H_state alpha_{state-1}: ``request_spans`` (``end="back"``),
        ``request_time_out``, ``request_samples_out``, ``request_last_out`` (the end of its last span) and its
        smallest margin to the box, ``request_min_margin`` (negative: outside) at ``request_min_margin_t``.
    """
    if isinstance(state, (bool, np.bool_)) or int(state) != state or state < 2:
        raise ValueError(f"`state` must be the number of a state x_i with a virtual control before it (2, 3, ...); "
                         f"got state={state!r}.")
    i = int(state) - 1
    t = np.asarray(result.t, float)
    a, x = np.asarray(result.alpha[i - 1], float), np.asarray(result.x[i], float)
    on = np.asarray(result.S[i], float) >= _ON
    L, H = np.asarray(result.L[i], float), np.asarray(result.H[i], float)
    below = on & np.isfinite(a) & (a <= -L)
    above = on & np.isfinite(a) & (a >= H)
    out = below | above
    sp = spans(t, out, end="back")
    d = {"samples": int(out.sum()), "samples_out": int(out.sum()), "samples_constrained": int(on.sum()),
         "spans": sp, "sample_spans": spans(t, out), "time_out": float(sum(b - a_ for a_, b in sp)),
         "t_last": float(t[out][-1]) if out.any() else None}
    d.update(_alpha_extremes(t, a, L, H, out, below))
    xm = np.minimum(H - x, x + L)[on]
    d["x_inside"] = bool(np.all(xm > 0)) if on.any() else None
    d["x_min_margin"] = float(xm.min()) if on.any() else None
    Hm = getattr(result, "Hm", None)
    if Hm is not None:
        d.update(_request_outside(t, np.asarray(Hm[i], float) * a, L, H, on))
    return d


def _alpha_extremes(t, a, L, H, out, below) -> dict:
    """The sample where alpha is farthest beyond its boundary, and the one where it is largest relative to it."""
    if not out.any():
        return {"largest_excursion": 0.0, "alpha_extreme": None, "t_extreme": None, "bound_at_extreme": None,
                "side_at_extreme": None, "extreme": None}
    exc = np.where(below, -L - a, np.where(out, a - H, -np.inf))
    k = int(np.argmax(exc))
    r = int(np.argmax(np.where(out, np.abs(a) / np.where(a < 0, L, H), -np.inf)))
    return {"largest_excursion": float(exc[k]), "alpha_extreme": float(a[k]), "t_extreme": float(t[k]),
            "bound_at_extreme": float(-L[k]) if below[k] else float(H[k]),
            "side_at_extreme": "lower" if below[k] else "upper",
            "extreme": {"t": float(t[r]), "alpha": float(a[r]), "bound": float(-L[r] if a[r] < 0 else H[r])}}


def _request_outside(t, req, L, H, on) -> dict:
    """The request script-H_i alpha_{i-1} against the box (-L, H) over the constrained samples ``on``."""
    marg = np.minimum(H - req, req + L)
    rsp = spans(t, on & np.isfinite(req) & (marg <= 0), end="back")
    k = int(np.argmin(np.where(on, marg, np.inf))) if on.any() else None
    return {"request_spans": rsp, "request_time_out": float(sum(b - a_ for a_, b in rsp)),
            "request_samples_out": int((on & np.isfinite(req) & (marg <= 0)).sum()),
            "request_last_out": rsp[-1][1] if rsp else None,
            "request_min_margin": float(marg[k]) if k is not None else None,
            "request_min_margin_t": float(t[k]) if k is not None else None}


def funnel_entry(result, state: int = 1) -> dict:
    """When e_1 (``state`` = 1) or x_state enters the band (-L, H) of its boundaries for good, and how far inside it
    stays.

    The band is the raw boundary pair (-L_i(t), H_i(t)) at every sample, also before the constraint
    starts (for a deferred funnel: does the state enter the funnel before it is imposed?).
    Returns ``entry_time`` (the first sample time from which the state is strictly inside at every
    later sample; None if it ends outside), ``t_constraint`` (the first sample with S_i = 1),
    ``margin_constrained`` (the smallest margin over the samples with S_i = 1, negative: violated)
    and ``initial`` (the state at t = 0) with ``initial_inside``.
    """
    i = state - 1
    t = np.asarray(result.t, float)
    xi = np.asarray(result.e1 if i == 0 else result.x[i], float)
    L, H = np.asarray(result.L[i], float), np.asarray(result.H[i], float)
    m = np.minimum(H - xi, xi + L)
    inside = np.isfinite(m) & (m > 0)
    bad = np.flatnonzero(~inside)
    if bad.size == 0:
        entry = float(t[0])
    elif bad[-1] + 1 < t.size:
        entry = float(t[bad[-1] + 1])
    else:
        entry = None
    on = np.asarray(result.S[i], float) >= _ON
    return {"entry_time": entry, "t_constraint": float(t[on][0]) if on.any() else None,
            "margin_constrained": float(np.min(m[on])) if on.any() else None,
            "initial": float(xi[0]), "initial_inside": bool(inside[0])}


def error_spread(results, names, T: float) -> float:
    """max over t >= T of (max_k e_1^k(t) - min_k e_1^k(t)) across the runs ``names`` of ``results``.

    The other runs are interpolated linearly onto the sample times of the first one.
    """
    first = results[names[0]]
    t = np.asarray(first.t, float)
    keep = t >= T - 1e-12
    tt = t[keep]
    E = np.vstack([np.interp(tt, np.asarray(results[n].t, float), np.asarray(results[n].e1, float)) for n in names])
    return float(np.max(E.max(axis=0) - E.min(axis=0)))


def peak_input_after(result, t0: float) -> dict:
    """The largest |u| on [t0, end]: ``t``, ``abs_u`` and ``u`` there (None when no sample after t0)."""
    t = np.asarray(result.t, float)
    u = np.asarray(result.u, float)
    sel = (t >= t0 - 1e-12) & np.isfinite(u)
    if not sel.any():
        return {"t": None, "abs_u": None, "u": None}
    k = np.flatnonzero(sel)[int(np.argmax(np.abs(u[sel])))]
    return {"t": float(t[k]), "abs_u": float(abs(u[k])), "u": float(u[k])}


def stop_summary(result) -> dict:
    """Which state ended a run, where: ``status``, ``t_stop``, ``state`` (1-based: the smallest script-H_i at
    the last sample, 0 on a boundary), ``signal`` ("e_1" or "x_i"), ``side`` ("upper"/"lower"), ``value``
    (the state there) and ``bound`` (its stretched boundary there)."""
    k = -1
    Hm = np.asarray(result.Hm, float)[:, k]
    Hm = np.where(np.isfinite(Hm), Hm, np.inf)
    i = int(np.argmin(Hm))
    xi = float((result.e1 if i == 0 else result.x[i])[k])
    side = "upper" if xi > 0 else "lower"
    bound = float((result.hi if side == "upper" else result.lo)[i][k])
    return {"status": result.status, "t_stop": float(result.t_final), "state": i + 1, "signal": state_name(i + 1),
            "side": side, "value": xi, "bound": bound, "script_H": float(Hm[i])}
