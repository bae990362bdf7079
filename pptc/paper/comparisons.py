"""The comparison figures (4, 6, 9, 11): a metrics table each, and the paper's claims as verdicts.

Results in, rows and verdicts out; nothing here solves anything. Every run of a comparison
shares the plant, the reference, the initial state and the solver settings of its figure.

The claims (Section IV):

* Fig. 4: the proposed scheme "can achieve the same practical prescribed-time tracking
  performance as in [47], while the initial control input ... is much smaller";
* Fig. 9: "the same control performance as ... [47] with smaller control energy consumption";
* Figs. 6, 11: "[20] requires that the initial states ... be within the constraint boundaries,
  while the proposed method is applicable to any bounded initial states".

How every table of the book prints (this table and those of :mod:`pptc.pages`): :func:`fmt` (three
significant digits), the header words of :data:`HEADERS`, and the marks of :data:`MARK_LEGEND`
(:func:`metric_cell` and its siblings).
"""
from __future__ import annotations

import math

from ..core.text import fmt  # the book's one number formatter; pptc.comparisons.fmt and pptc.pages.fmt re-export it
from ..core.text import verdict_lead as _lead  # the verdict word, one wording for the book
from ..sim.metrics import compute_metrics

__all__ = ["COMPARISON_FIGURES", "TABLE_KEYS", "comparison_table", "table_markdown", "table_legend", "verdicts",
           "verdict_sentence", "matched_verdict", "tradeoff", "matched_accuracy", "TRADEOFF_LADDERS", "fmt",
           "NOT_RUN", "MARK_LEGEND", "HEADERS", "LAW", "margin_header", "metric_cell", "u0_cell", "status_cell",
           "tracks_cell", "horizon_cell", "ref20_note", "REF20_STATED", "REF20_MISSING"]

# g_lower ladders of the accuracy/input trade-off (both controllers scale every alpha_i by
# 1/g_lower); [47] is kept to the values it runs in well under a second
TRADEOFF_LADDERS = {"pptc": (1.0, 0.5, 0.2), "ref47": (1.0, 0.5)}

COMPARISON_FIGURES = ("fig4", "fig6", "fig9", "fig11")
TABLE_KEYS = ("status", "settling_time", "max_abs_e1_after_T", "abs_u0", "peak_abs_u_0_01", "energy", "min_margin")


def comparison_table(figure, results) -> list[dict]:
    """One row per run of ``figure``: controller, as printed or not, status, tracking verdict, metrics.

    Besides the metrics of :data:`TABLE_KEYS` each row says over which horizon they were taken
    (``horizon``, ``complete``: False for a run that stopped before its t_final, whose metrics
    are then about that shorter run only), whether the run has any data (``has_data``: False for
    a run refused at t = 0), and the tracking verdict of :func:`pptc.metrics.compute_metrics`
    (``tracks``, ``verdict``).
    """
    rows = []
    for run in figure.runs:
        res = results[run.name]
        m = compute_metrics(res)
        rows.append({"run": run.name, "label": run.label, "controller": run.controller,
                     "as_printed": run.as_printed, "status": res.status,
                     **{k: m[k] for k in TABLE_KEYS if k != "status"}, "tolerance": m["tolerance"],
                     "has_data": bool(res.t.size > 1), "complete": m.get("complete"), "horizon": m.get("horizon"),
                     "tracks": m.get("tracks"), "verdict": m.get("verdict"), "t_end": float(res.t_final),
                     "free": [not getattr(c, "active", True) for c in run.constraints]})
    return rows


# --------------------------------------------------------------------------- how every table prints
NOT_RUN = "—"  # the mark of a run refused at t = 0 (nothing integrated)
# the marks of every table: a metric of a truncated run, not run, not defined, not measurable, not constrained
MARK_LEGEND = (
    "Marks: `[v]` a number taken over the part of the run that was integrated only (the run stopped before its "
    "horizon), not comparable with a complete run ($\\lvert u(0)\\rvert$, a value at t = 0, is never bracketed); "
    "`—` not run (the initial state was refused at t = 0, nothing was integrated); `none` the quantity does not "
    "exist for this complete run (it never settles within the tolerance); `n/a` not measurable because the run "
    "stopped first (no sample after T, or a signal not finite); `free` the state is not constrained in this run."
)
# the header words of every table (MyST/GitHub Markdown: the math renders in the book and on GitHub)
HEADERS = {
    "run": "run", "law": "law", "what": "what", "status": "status", "tracks": "tracks",
    "settling_time": "settling time (s)", "max_abs_e1_after_T": r"$\max\lvert e_1\rvert$ after $T$",
    "abs_u0": r"$\lvert u(0)\rvert$", "peak_abs_u": r"peak $\lvert u\rvert$",
    "peak_abs_u_0_01": r"peak $\lvert u\rvert$ on $[0, 0.1]$ s", "energy": r"energy $\int u^2\,dt$",
    "horizon": "horizon (s)",
}
LAW = {"pptc": "proposed", "ref47": "[47]", "ref20": "[20]"}  # the law column: the words of the figures


def margin_header(i: int) -> str:
    """The header of the margin of state ``i`` (0-based): ``margin $e_1$``, ``margin $x_2$``, ..."""
    return f"margin ${'e_1' if i == 0 else f'x_{i + 1}'}$"


def _has_data(row) -> bool:
    return bool(row.get("has_data", True)) and row.get("status") != "infeasible"


def _complete(row) -> bool:
    c = row.get("complete")
    return (row.get("status") == "ok") if c is None else bool(c)


def metric_cell(v, row) -> str:
    """A metric as every table shows it: the not-run mark, ``none`` (a complete run: the quantity does not
    exist), ``n/a`` (the run stopped first), ``[v]`` (a number of a truncated run), or the number."""
    if not _has_data(row):
        return NOT_RUN
    if isinstance(v, str):
        return v
    if v is None:
        return "none" if _complete(row) else "n/a"
    return fmt(v) if _complete(row) else f"[{fmt(v)}]"


def u0_cell(row, v) -> str:
    """|u(0)| is a value at t = 0: complete even for a run that stopped later (never bracketed)."""
    if not _has_data(row):
        return NOT_RUN
    return fmt(v) if v is not None else "n/a"


def status_cell(status: str, t_end: float) -> str:
    """``ok``, ``infeasible (not run)`` or ``boundary at t = 17.8 s``."""
    if status == "infeasible":
        return "infeasible (not run)"
    if status == "ok":
        return "ok"
    return f"{status} at t = {fmt(t_end)} s"


def tracks_cell(row) -> str:
    if not _has_data(row):
        return NOT_RUN
    return {True: "yes", False: "no"}.get(row.get("tracks"), "n/a")


def horizon_cell(row) -> str:
    """``[0, 50]``, ``[0, 8.49e-06] only`` (a truncated run), the not-run mark."""
    if not _has_data(row):
        return NOT_RUN
    h = row.get("horizon")
    if not h:
        return "n/a"
    return f"[{fmt(h[0])}, {fmt(h[1])}]" + ("" if _complete(row) else " only")


def _margin_cells(row, n):
    mm = list(row.get("min_margin") or []) + [None] * n
    free = list(row.get("free") or []) + [False] * n
    return [metric_cell("free" if free[i] else mm[i], row) for i in range(n)]


def table_legend(rows=None) -> str:
    """The line under a table that says what its marks mean (the same for every table of the book)."""
    return MARK_LEGEND


def table_markdown(rows, legend: bool = True) -> str:
    """The table as Markdown (for the command line and the book), with the legend of its marks.

    The cells read as those of :func:`pptc.pages.metrics_table`: three significant digits, the same
    header words and the same marks (:data:`MARK_LEGEND`). Every metric of a run that did not reach
    its t_final is in brackets and the ``horizon`` column says over which interval it was taken, so
    that a truncated run's numbers are never read as those of a complete run.
    """
    n = max((len(r.get("min_margin") or []) for r in rows), default=0)
    head = ([HEADERS[k] for k in ("run", "law", "status", "tracks", "settling_time", "max_abs_e1_after_T")]
            + [margin_header(i) for i in range(n)]
            + [HEADERS[k] for k in ("abs_u0", "peak_abs_u_0_01", "energy", "horizon")])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["run"], LAW.get(r["controller"], r["controller"]),
                 status_cell(r["status"], r.get("t_end", (r.get("horizon") or [0.0, 0.0])[1])), tracks_cell(r),
                 metric_cell(r["settling_time"], r), metric_cell(r["max_abs_e1_after_T"], r)]
        cells += _margin_cells(r, n)
        cells += [u0_cell(r, r["abs_u0"]), metric_cell(r["peak_abs_u_0_01"], r), metric_cell(r["energy"], r),
                  horizon_cell(r)]
        lines.append("| " + " | ".join(cells) + " |")
    if legend:
        lines += ["", table_legend(rows)]
    return "\n".join(lines)


def _get(results, name, key):
    return compute_metrics(results[name])[key]


def _ratio(a, b):
    return None if a is None or b in (None, 0) else a / b


def _times(r) -> str:
    """A ratio in words' precision: 0.13, 6.6, 41, 610."""
    return "n/a" if r is None else (f"{r:.0f}" if r >= 10 else f"{r:.2g}")


def verdict_sentence(v: dict) -> str:
    """The verdict as a sentence with its numbers (``v["sentence"]``, or one built from its fields)."""
    if v.get("sentence"):
        return v["sentence"]
    against = f" (against {v['against']})" if "against" in v else ""
    return f"{_lead(v.get('holds'))}: {v['claim']}{against}."


def _ends(results, name) -> str:
    """How run ``name`` ended, with its tracking verdict: 'ok and tracks within 0.109 after T,
    max |e_1| = 0.0961', 'boundary at t = 8.49e-06 s', 'infeasible'."""
    res = results[name]
    m = compute_metrics(res)
    tracks, e, tol = m.get("tracks"), m.get("max_abs_e1_after_T"), m.get("tolerance")
    if res.status == "ok" and tracks is True:
        return f"ok and tracks within {fmt(tol, none='n/a')} after T, max |e_1| = {fmt(e, none='n/a')}"
    if res.status == "ok" and tracks is False:
        return f"ok but does not track within {fmt(tol, none='n/a')} after T, max |e_1| = {fmt(e, none='n/a')}"
    if res.status in ("boundary", "failed") and res.t_final > 0:
        return f"{res.status} at t = {fmt(res.t_final, none='n/a')} s"
    return res.status


#: What the paper states of [20], and what a design of [20]'s own would need that it does not state.
REF20_STATED = ("an NMF-based unified scheme for full-state constrained stochastic HONSs (Introduction), fixed-time "
                "(FxTC for HONSs [19], [20]), whose barrier function is (17) when S_i = 1 (Remark 9(1)), with "
                "Assumption 2 and Lemma 4 taken from it, a settling time set by the control parameters and the initial "
                "state required inside the constraints (Section IV)")
REF20_MISSING = ("[20]'s virtual and actual control laws, its fixed-time Lyapunov condition (exponents and constants), "
                 "its adaptive laws, the stochastic terms of its plant and its gains")


def ref20_note(run: str) -> str:
    """Why a verdict on the [20] runs holds by construction and says nothing about [20]'s own design."""
    return (f"By construction: run {run} is the proposed law with kappa = 1 and S_i = 1 (pptc.baselines.ref20; "
            f"it meets V' <= -c V + rho, exponential), not [20]'s fixed-time design, which cannot be built from the "
            f"paper: it gives [20]'s barrier (17) (Remark 9(1)) and Assumption 2, not {REF20_MISSING}")


def _ref20_verdicts(results, inside, outside, full, deferred, inside_what, outside_what):
    """The three claims of Figs. 6 and 11 from the statuses of four runs.

    The first two hold by construction (``holds = 'by construction'`` when the run ends as the claim says):
    the [20] runs are the PPTC law with kappa = 1 (:mod:`pptc.baselines.ref20`), and the simulator refuses
    every initial state outside an active constraint, for every controller, because the mapping (17)-(19)
    is not defined there (chi is infinite at eta on or beyond a bound).
    """
    st = {k: results[k].status for k in (inside, outside, full, deferred)}
    holds = (True if st[full] == "ok" and st[deferred] == "ok" else
             "only with a deferred start of the constraints (Remark 9(3))" if st[deferred] == "ok" else False)
    c1 = f"[20] works from {inside_what}, inside the constraints"
    c2 = f"[20] does not work from {outside_what}, outside the constraints"
    c3 = f"the proposed scheme works from {outside_what} as well"
    h1 = "by construction" if st[inside] == "ok" else False
    h2 = "by construction" if st[outside] == "infeasible" else False
    later = f"run {deferred} ends {_ends(results, deferred)}"
    t0 = f"run {full} ends {_ends(results, full)}"
    if holds is True:
        s3 = f"Holds: {c3}, with its constraints from t = 0 ({t0}) and from t = 1 ({later})."
    elif holds is False:
        s3 = (f"Does not hold: the proposed scheme does not work from {outside_what}, with its constraints from "
              f"t = 0 ({t0}) nor from t = 1 ({later}).")
    else:
        s3 = (f"{_lead(holds)}: the proposed scheme works from {outside_what} with its constraints from t = 1 "
              f"({later}), not with them from t = 0 ({t0}).")
    return [
        {"claim": c1, "numbers": {inside: st[inside]}, "holds": h1,
         "sentence": f"{_lead(h1)}: {c1}: run {inside} ends {_ends(results, inside)}. {ref20_note(inside)}: "
                     "that it tracks from inside is a property of the proposed law with kappa = 1."},
        {"claim": c2, "numbers": {outside: st[outside]}, "holds": h2,
         "sentence": f"{_lead(h2)}: {c2}: run {outside} ends {_ends(results, outside)}"
                     + (" (its initial state is refused at t = 0)" if h2 else "")
                     + f". {ref20_note(outside)}; the refusal is the simulator's initial check, the same for every "
                       "controller: the mapping (17)-(19) is not defined outside the box (chi is infinite on or beyond a "
                       "bound), so no scheme with the barrier (17) and S_i = 1 at t = 0 can start there."},
        {"claim": c3,
         "numbers": {f"{full} (constraints from t = 0)": st[full], f"{deferred} (constraints from t = 1)": st[deferred]},
         "holds": holds, "sentence": s3},
    ]


def matched_verdict(name: str, trade: dict, proposed: str | None = None, ref: str | None = None) -> dict:
    """The initial-input claim at matched tracking accuracy (from :func:`tradeoff`).

    ``proposed`` and ``ref`` name the two runs the trade-off varied (default: ``<name>-unconstrained``
    and ``<name>-ref47-g1``, as ``python -m pptc reproduce`` does); the sentence names them.
    """
    proposed = proposed or f"{name}-unconstrained"
    ref = ref or f"{name}-ref47-g1"
    m = matched_accuracy(trade)
    ratios = [r["ratio_proposed_over_ref47"] for r in m]
    holds = None if not ratios else (True if all(v < 1 for v in ratios) else False if all(v > 1 for v in ratios)
                                     else "mixed")
    claim = "the proposed initial control input is smaller than [47]'s at the same tracking accuracy"
    runs = f"runs {proposed} and {ref}, g_lower varied"
    if m:
        pts = "; ".join(
            f"at the max |e_1| after T that [47] reaches with g_lower = {fmt(r['ref47_g_lower'], none='n/a')} "
            f"({fmt(r['max_abs_e1_after_T'], none='n/a')}), the proposed scheme's |u(0)| is "
            f"{fmt(r['pptc_abs_u0_interpolated'], none='n/a')} "
            f"(interpolated over g_lower), {_times(r['ratio_proposed_over_ref47'])} times [47]'s "
            f"{fmt(r['ref47_abs_u0'], none='n/a')}" for r in m)
        sentence = f"{_lead(holds)}: {pts} ({runs})."
    else:
        sentence = (f"{_lead(holds)}: {claim}: no [47] point that ends ok has a max |e_1| after T inside the range "
                    f"of the proposed scheme's points ({runs}), and nothing is extrapolated.")
    return {"claim": claim, "against": f"{name}: both laws over g_lower", "numbers": {"matched": m, "tradeoff": trade},
            "holds": holds, "sentence": sentence}


def _tracking_sentence(results, ours, ref, e_ours, e_ref, tol, holds):
    parts = []
    for who, run, e in (("the proposed scheme", ours, e_ours), ("[47]", ref, e_ref)):
        st = results[run].status
        if st != "ok":
            parts.append(f"{who} (run {run}) ends {st}")
        elif e is None or e > tol:
            parts.append(f"{who} (run {run}) does not track within {fmt(tol, none='n/a')} after T "
                         f"(max |e_1| = {fmt(e, none='n/a')})")
        else:
            parts.append(f"{who} (run {run}) tracks within {fmt(tol, none='n/a')} after T "
                         f"(max |e_1| = {fmt(e, none='n/a')})")
    if holds:
        return (f"Holds: the proposed scheme (run {ours}) tracks within {fmt(tol, none='n/a')} after T "
                f"(max |e_1| = {fmt(e_ours, none='n/a')}), "
                f"as does [47] (run {ref}, {fmt(e_ref, none='n/a')}).")
    return f"Does not hold: {parts[0]}, and {parts[1]}."


def _compare_sentence(results, ours, ref, what, v_ours, v_ref, ratio, holds):
    """'Holds: the proposed scheme's |u(0)| = a (run X) is r times [47]'s b (run Y).'"""
    bad = [r for r in (ours, ref) if results[r].status != "ok"]
    if bad:
        return (f"Not shown: {' and '.join(f'run {r} ends {results[r].status}' for r in bad)}, so the {what} of the "
                f"proposed scheme (run {ours}) and of [47] (run {ref}) are not compared.")
    return (f"{_lead(holds)}: the proposed scheme's {what} = {fmt(v_ours, none='n/a')} (run {ours}) is "
            f"{_times(ratio)} times "
            f"[47]'s {fmt(v_ref, none='n/a')} (run {ref}).")


def verdicts(name: str, results) -> list[dict]:
    """Each claim of comparison figure ``name`` with the numbers that decide it.

    ``holds`` is True, False, or a string when the claim holds only in a stated setting;
    ``sentence`` says it in words with the numbers and names the runs compared.
    """
    out = []
    if name in ("fig4", "fig9"):
        ours = f"{name}-unconstrained"
        tol = compute_metrics(results[ours])["tolerance"]
        for ref in (f"{name}-ref47", f"{name}-ref47-g1"):
            e_ours, e_ref = _get(results, ours, "max_abs_e1_after_T"), _get(results, ref, "max_abs_e1_after_T")
            both = results[ours].status == "ok" and results[ref].status == "ok"
            holds = bool(both and e_ours <= tol and e_ref <= tol)
            out.append({"claim": "same practical prescribed-time tracking as [47]", "against": ref,
                        "numbers": {"max_abs_e1_after_T": {"proposed": e_ours, "ref47": e_ref}, "tolerance": tol},
                        "holds": holds,
                        "sentence": _tracking_sentence(results, ours, ref, e_ours, e_ref, tol, holds)})
            u_ours, u_ref = _get(results, ours, "abs_u0"), _get(results, ref, "abs_u0")
            holds = bool(both and u_ours < u_ref)
            out.append({"claim": "the proposed initial control input is much smaller than [47]'s", "against": ref,
                        "numbers": {"abs_u0": {"proposed": u_ours, "ref47": u_ref},
                                    "ratio_proposed_over_ref47": _ratio(u_ours, u_ref)},
                        "holds": holds, "sentence": _compare_sentence(results, ours, ref, "|u(0)|", u_ours, u_ref,
                                                                      _ratio(u_ours, u_ref), holds)})
            en_ours, en_ref = _get(results, ours, "energy"), _get(results, ref, "energy")
            holds = bool(both and en_ours < en_ref)
            out.append({"claim": "the proposed scheme uses less control energy than [47]", "against": ref,
                        "numbers": {"energy": {"proposed": en_ours, "ref47": en_ref},
                                    "ratio_proposed_over_ref47": _ratio(en_ours, en_ref)},
                        "holds": holds,
                        "sentence": _compare_sentence(results, ours, ref, "control energy (int u^2 dt)", en_ours,
                                                      en_ref, _ratio(en_ours, en_ref), holds)})
    elif name == "fig6":
        out += _ref20_verdicts(results, inside="fig6-case1-ref20-boxA", outside="fig6-case2-ref20-boxB",
                               full="fig6-case2-boxA", deferred="fig6-case2-deferred-boxB",
                               inside_what="case 1", outside_what="case 2")
    elif name == "fig11":
        out += _ref20_verdicts(results, inside="fig11-inside-ref20", outside="fig11-outside-ref20",
                               full="fig11-outside", deferred="fig11-outside-variant",
                               inside_what="the inside initial state", outside_what="the outside initial state")
    else:
        raise ValueError(f"`name` must be one of {COMPARISON_FIGURES}; got name={name!r}.")
    return out


def _with_g_lower(run, g):
    from dataclasses import replace

    if run.controller == "ref47":
        return replace(run, baseline=tuple((k, v) for k, v in run.baseline if k != "g_lower") + (("g_lower", g),))
    return replace(run, params=replace(run.params, g_lower=g))


def tradeoff(pptc_run, ref_run, ladders=None) -> dict:
    """Tracking accuracy against initial input for both controllers over a g_lower ladder.

    A single pair of runs compares two tunings; this compares the two *laws*: each point is
    (max |e_1| after T, |u(0)|, energy) for one g_lower. Returns {"pptc": rows, "ref47": rows}.
    """
    ladders = TRADEOFF_LADDERS if ladders is None else ladders
    out = {}
    for key, run in (("pptc", pptc_run), ("ref47", ref_run)):
        rows = []
        for g in ladders[key]:
            res = _with_g_lower(run, g).simulate()
            m = compute_metrics(res)
            rows.append({"g_lower": g, "status": res.status, "max_abs_e1_after_T": m["max_abs_e1_after_T"],
                         "abs_u0": m["abs_u0"], "energy": m["energy"]})
        out[key] = rows
    return out


def matched_accuracy(trade: dict) -> list[dict]:
    """For each ok [47] point, the proposed scheme's |u(0)| at the same max |e_1| after T.

    Interpolated linearly in log-log between the two proposed points that bracket that error;
    points outside the proposed scheme's range are left out (no extrapolation).
    """
    pts = sorted((r["max_abs_e1_after_T"], r["abs_u0"]) for r in trade["pptc"]
                 if r["status"] == "ok" and r["max_abs_e1_after_T"] and r["abs_u0"])
    out = []
    for r in trade["ref47"]:
        if r["status"] != "ok" or not r["max_abs_e1_after_T"]:
            continue
        e = r["max_abs_e1_after_T"]
        for (e0, u0), (e1, u1) in zip(pts[:-1], pts[1:]):
            if e0 <= e <= e1:
                w = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0)) if e1 > e0 else 0.0
                u = math.exp(math.log(u0) + w * (math.log(u1) - math.log(u0)))
                out.append({"max_abs_e1_after_T": e, "ref47_g_lower": r["g_lower"], "ref47_abs_u0": r["abs_u0"],
                            "pptc_abs_u0_interpolated": u, "ratio_proposed_over_ref47": u / r["abs_u0"]})
                break
    return out
