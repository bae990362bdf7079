"""The comparison figures (4, 6, 9, 11): a metrics table each, and the paper's claims as verdicts.

Results in, rows and verdicts out; nothing here solves anything. Every run of a comparison
shares the plant, the reference, the initial state and the solver settings of its figure.

The claims (Section IV):

* Fig. 4: the proposed scheme "can achieve the same practical prescribed-time tracking
  performance as in [47], while the initial control input ... is much smaller";
* Fig. 9: "the same control performance as ... [47] with smaller control energy consumption";
* Figs. 6, 11: "[20] requires that the initial states ... be within the constraint boundaries,
  while the proposed method is applicable to any bounded initial states".
"""
from __future__ import annotations

import math

from .metrics import compute_metrics

__all__ = ["COMPARISON_FIGURES", "TABLE_KEYS", "comparison_table", "table_markdown", "verdicts", "tradeoff",
           "matched_accuracy", "TRADEOFF_LADDERS"]

# g_lower ladders of the accuracy/input trade-off (both controllers scale every alpha_i by
# 1/g_lower); [47] is kept to the values it runs in well under a second
TRADEOFF_LADDERS = {"pptc": (1.0, 0.5, 0.2), "ref47": (1.0, 0.5)}

COMPARISON_FIGURES = ("fig4", "fig6", "fig9", "fig11")
TABLE_KEYS = ("status", "settling_time", "max_abs_e1_after_T", "abs_u0", "peak_abs_u_0_01", "energy", "min_margin")


def comparison_table(figure, results) -> list[dict]:
    """One row per run of ``figure``: controller, as printed or not, status and the metrics."""
    rows = []
    for run in figure.runs:
        res = results[run.name]
        m = compute_metrics(res)
        rows.append({"run": run.name, "label": run.label, "controller": run.controller,
                     "as_printed": run.as_printed, "status": res.status,
                     **{k: m[k] for k in TABLE_KEYS if k != "status"}, "tolerance": m["tolerance"]})
    return rows


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, list):
        return ", ".join(_fmt(x) for x in v)
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def table_markdown(rows) -> str:
    """The table as Markdown (for the command line and the book)."""
    head = ["run", "controller", "status", "settling time (s)", "max abs e1 after T", "abs u(0)",
            "peak abs u on [0, 0.1]", "energy (int u^2)", "min margin per state"]
    keys = ["run", "controller", "status", "settling_time", "max_abs_e1_after_T", "abs_u0", "peak_abs_u_0_01",
            "energy", "min_margin"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r[k]) for k in keys) + " |")
    return "\n".join(lines)


def _get(results, name, key):
    return compute_metrics(results[name])[key]


def _ratio(a, b):
    return None if a is None or b in (None, 0) else a / b


def _ref20_verdicts(results, inside, outside, full, deferred, inside_what, outside_what):
    """The three claims of Figs. 6 and 11 from the statuses of four runs."""
    st = {k: results[k].status for k in (inside, outside, full, deferred)}
    holds = (True if st[full] == "ok" and st[deferred] == "ok" else
             "only with a deferred start of the constraints (Remark 9(3))" if st[deferred] == "ok" else False)
    return [
        {"claim": f"[20] works from {inside_what}, inside the constraints", "numbers": {inside: st[inside]},
         "holds": st[inside] == "ok"},
        {"claim": f"[20] does not work from {outside_what}, outside the constraints", "numbers": {outside: st[outside]},
         "holds": st[outside] == "infeasible"},
        {"claim": f"the proposed scheme works from {outside_what} as well",
         "numbers": {f"{full} (constraints from t = 0)": st[full], f"{deferred} (constraints from t = 1)": st[deferred]},
         "holds": holds},
    ]


def matched_verdict(name: str, trade: dict) -> dict:
    """The initial-input claim at matched tracking accuracy (from :func:`tradeoff`)."""
    m = matched_accuracy(trade)
    ratios = [r["ratio_proposed_over_ref47"] for r in m]
    holds = None if not ratios else (True if all(v < 1 for v in ratios) else False if all(v > 1 for v in ratios)
                                     else "mixed")
    return {"claim": "the proposed initial control input is smaller than [47]'s at the same tracking accuracy",
            "against": f"{name}: both laws over g_lower", "numbers": {"matched": m, "tradeoff": trade},
            "holds": holds}


def verdicts(name: str, results) -> list[dict]:
    """Each claim of comparison figure ``name`` with the numbers that decide it.

    ``holds`` is True, False, or a string when the claim holds only in a stated setting.
    """
    out = []
    if name in ("fig4", "fig9"):
        ours = f"{name}-unconstrained"
        tol = compute_metrics(results[ours])["tolerance"]
        for ref in (f"{name}-ref47", f"{name}-ref47-g1"):
            e_ours, e_ref = _get(results, ours, "max_abs_e1_after_T"), _get(results, ref, "max_abs_e1_after_T")
            both = results[ours].status == "ok" and results[ref].status == "ok"
            out.append({"claim": "same practical prescribed-time tracking as [47]", "against": ref,
                        "numbers": {"max_abs_e1_after_T": {"proposed": e_ours, "ref47": e_ref}, "tolerance": tol},
                        "holds": bool(both and e_ours <= tol and e_ref <= tol)})
            u_ours, u_ref = _get(results, ours, "abs_u0"), _get(results, ref, "abs_u0")
            out.append({"claim": "the proposed initial control input is much smaller than [47]'s", "against": ref,
                        "numbers": {"abs_u0": {"proposed": u_ours, "ref47": u_ref},
                                    "ratio_proposed_over_ref47": _ratio(u_ours, u_ref)},
                        "holds": bool(both and u_ours < u_ref)})
            en_ours, en_ref = _get(results, ours, "energy"), _get(results, ref, "energy")
            out.append({"claim": "the proposed scheme uses less control energy than [47]", "against": ref,
                        "numbers": {"energy": {"proposed": en_ours, "ref47": en_ref},
                                    "ratio_proposed_over_ref47": _ratio(en_ours, en_ref)},
                        "holds": bool(both and en_ours < en_ref)})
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
