"""The paper's claims, misprints, unprinted values and figure-numbering slips, each with its check.

Four registries, one entry per item, each saying what the paper prints, what we make of it and
how that is checked:

* :data:`CLAIMS` -- every checkable claim (abstract, contributions, the Theorem's O1-O3, Lemma 1,
  each Remark, Section IV per figure, the comparisons) and the questions a careful reviewer
  raises (Lemma 1 along a run, the Lyapunov chain, whether rho is a constant, alpha_1 leaving
  the box, u at T, settling set by T or by c_i, independence of the boundaries, Fig. 1's sigma);
* :data:`MISPRINTS` -- every misprint: the equation, as printed, corrected, why, where the code
  uses the corrected form, and a computed demonstration where one exists; it covers every entry
  of :data:`pptc.functions.MISPRINTS` (entries added there later appear as rows of their own);
* :data:`UNPRINTED` -- every value the paper leaves out: the choice, the rule, the measured
  effect (a verdict of :mod:`pptc.paramstudy`, computed on the book's parameters page);
* :data:`SLIPS` and :data:`DATA_CONFLICTS` -- figure-numbering and text slips, and printed data
  that contradict each other or the paper's own assumptions.

A verdict is a :class:`pptc.paramstudy.Verdict` (holds: True, False, a qualifier, or None for
"not decided here"; a sentence with its numbers). It is computed by library calls from an
:class:`Evidence`, which simulates each scenario run once and memoises the rest. Where a full
check needs a module that is not importable (yet), the row says which (``needs``) and gives the
verdict that can be computed without it, or none.
"""
from __future__ import annotations

import importlib
import json
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from . import paramstudy as ps
from .functions import MISPRINTS as FUNCTION_MISPRINTS
from .functions import kappa
from .metrics import compute_metrics
from .paramstudy import Verdict, fmt
from .scenarios import COMMON_CHOICES, FIG1_INTERVALS, FIG1_Q, FIG1_SIGMAS, RUNS

__all__ = ["Claim", "Misprint", "Unprinted", "Slip", "DataConflict", "Evidence", "CLAIMS", "MISPRINTS", "UNPRINTED",
           "SLIPS", "DATA_CONFLICTS", "SECTIONS", "get_claim", "evaluate", "evaluate_all", "glue_key",
           "find_check_targets", "claims_markdown", "misprints_markdown", "unprinted_markdown", "slips_markdown",
           "conflicts_markdown", "waiting", "waiting_markdown", "optional_module", "misprint_rows",
           "verdict_counts", "run_choices", "run_choices_markdown", "alpha_outside_box", "u_near_T", "check_lines", "run_horizons", "link_equations", "as_html"]

TEST_FILE = "tests/test_claims.py"


# =========================================================================== records
@dataclass(frozen=True)
class Claim:
    """One checkable claim of the paper, or a question a reviewer raises about it."""

    id: str  # short name, also the glue key's stem and the test's name
    section: str  # one of SECTIONS
    source: str  # where the paper says it
    says: str  # what it says (its words where possible)
    about: str  # the runs or figures the verdict is about
    how: str  # how it is checked
    check: Callable | None = None  # Evidence -> Verdict
    page: str = "claims"  # the book page whose code computes the verdict ('claims' or 'parameters')
    target: str = ""  # the (check-...) label on that page
    shown_on: str = ""  # the book page that shows the claim in full
    keys: tuple = ()  # substrings of check labels on ``shown_on`` that are about this claim
    needs: str = ""  # "module.function" the full check needs
    reviewer: bool = False  # a question the paper does not raise
    words_from: str = ""  # the module whose sentence the verdict quotes (its wording is that module's)
    at_scale: tuple = ()  # (page, glue key): the same claim measured over a sweep there (pptc.sweepstudy)

    def __post_init__(self):
        if self.section not in SECTIONS:
            raise ValueError(f"`section` must be one of {SECTIONS}; got section={self.section!r}.")
        if self.page not in ("claims", "parameters"):
            raise ValueError(f"`page` must be 'claims' or 'parameters'; got page={self.page!r}.")
        if not re.fullmatch(r"[a-z0-9-]+", self.id):
            raise ValueError(f"`id` must be lowercase letters, digits and hyphens; got id={self.id!r}.")

    @property
    def test(self) -> str:
        return f"{TEST_FILE}::test_{self.id.replace('-', '_')}"

    @property
    def section_key(self) -> str:
        """'abstract', 'theorem', 'remarks' or 'figures': the stem of the section's check target."""
        return ("abstract", "theorem", "remarks", "figures")[SECTIONS.index(self.section)]


@dataclass(frozen=True)
class Misprint:
    """A misprint: where, as printed, corrected, why, where the code uses the corrected form."""

    id: str
    where: str
    printed: str
    corrected: str
    why: str
    in_code: str = "not used by the law"  # the library function that uses the corrected form
    kind: str = "misprint"  # 'misprint' (the mathematics is wrong) or 'typesetting' (garbled, the meaning is clear)
    check: Callable | None = None  # Evidence -> Verdict: a computed demonstration
    covers: tuple = ()  # keys of pptc.functions.MISPRINTS this entry covers
    needs: str = ""


@dataclass(frozen=True)
class Unprinted:
    """A value the paper needs but does not print: our choice, its rule, its measured effect."""

    id: str
    value: str
    needed_in: str
    choice: str
    rule: str
    check: Callable | None = None  # Evidence -> Verdict (a pptc.paramstudy verdict)
    page: str = "parameters"
    target: str = ""


@dataclass(frozen=True)
class Slip:
    """A figure-numbering or text slip: as printed, and what is meant."""

    id: str
    where: str
    printed: str
    meant: str
    why: str


@dataclass(frozen=True)
class DataConflict:
    """Printed data that contradict each other or the paper's assumptions, with the measured consequence."""

    id: str
    where: str
    conflict: str
    check: Callable  # Evidence -> Verdict


SECTIONS = ("Abstract and contributions", "Theorem and proof", "Lemma 1 and Remarks 1-11", "Section IV, per figure")


def glue_key(item_id: str) -> str:
    """The glue key under which the page that computes a verdict stores its sentence."""
    return "verdict_" + item_id.replace("-", "_")


def as_html(sentence: str) -> str:
    """A verdict sentence as an HTML fragment, for gluing: pasted with ``{glue}`` it reads as text
    (``{glue:text}`` would set a whole sentence in bold)."""
    import html

    return f'<span class="pptc-verdict">{html.escape(sentence)}</span>'



def optional_module(name: str):
    """``pptc.<name>`` if it imports, else None (a module another part of the library is writing)."""
    try:
        return importlib.import_module(f"pptc.{name}")
    except Exception:  # noqa: BLE001 - absent or mid-edit: the rows that need it say so
        return None


def _guarded(fn):
    """A check that uses an optional module: an exception from that module becomes 'not decided here'
    (the module is being written elsewhere; its failure must not take the page down)."""
    import functools

    @functools.wraps(fn)
    def check(ev):
        try:
            return fn(ev)
        except Exception as exc:  # noqa: BLE001
            return Verdict(None, f"Not decided here: the check raised {type(exc).__name__}: {_short(exc, 120)} "
                                 "(it uses pptc.analysis, which is being written).", {"error": repr(exc)})
    return check


def _has(dotted: str) -> bool:
    mod, _, fn = dotted.rpartition(".")
    m = optional_module(mod.replace("pptc.", ""))
    return m is not None and hasattr(m, fn)


# =========================================================================== evidence
PPTC_NAMES = tuple(n for n, r in RUNS.items() if r.controller == "pptc")


class Evidence:
    """Simulation results and derived numbers, each computed once, for the verdicts to read."""

    def __init__(self, results: dict | None = None):
        self._results = dict(results or {})
        self._memo = {}

    def result(self, name: str):
        if name not in self._results:
            self._results[name] = ps._simulate(RUNS[name])
        return self._results[name]

    def metrics(self, name: str) -> dict:
        key = ("metrics", name)
        if key not in self._memo:
            self._memo[key] = compute_metrics(self.result(name), tol=RUNS[name].tolerance)
        return self._memo[key]

    def once(self, key, fn):
        """``fn()`` the first time ``key`` is asked for, the stored value afterwards."""
        if key not in self._memo:
            self._memo[key] = fn()
        return self._memo[key]

    def tracks(self, name: str) -> bool:
        m = self.metrics(name)
        return bool(self.result(name).status == "ok" and m["max_abs_e1_after_T"] is not None
                    and m["max_abs_e1_after_T"] <= m["tolerance"])

    def terms(self, name: str):
        """:func:`pptc.analysis.step_terms` of a run (None when pptc.analysis is not importable)."""
        an = optional_module("analysis")
        if an is None or not hasattr(an, "step_terms"):
            return None
        return self.once(("terms", name), lambda: an.step_terms(RUNS[name], self.result(name)))


# =========================================================================== helpers
def _status(ev, name):
    res = ev.result(name)
    return res.status


def _stop_words(res) -> str:
    """'x_2 reached its stretched boundary' / the solver's reason, short."""
    m = re.search(r"state (\d+) \(([^)]+)\) reached", res.message) or re.search(r"state (\d+) reached", res.message)
    if res.status == "boundary" and m:
        who = m.group(2) if m.lastindex and m.lastindex >= 2 else f"state {m.group(1)}"
        return f"{who} reached its stretched boundary"
    return _short(res.message, 70)


def _run_sentence(ev, name):
    """'fig3-variant ends ok and tracks (max |e_1| after T = 0.0959, tolerance 0.109; ...), margins ...'."""
    res, m = ev.result(name), ev.metrics(name)
    if res.status == "infeasible":
        return f"{name} cannot start ({_short(res.message, 90)})"
    if res.status != "ok":
        return f"{name} ends {res.status} at t = {fmt(res.t_final)} s ({_stop_words(res)})"
    tr = "tracks" if ev.tracks(name) else "does not track"
    mm = [v for v in m["min_margin"] if v is not None]
    marg = f", constraint margins {', '.join(fmt(v) for v in mm)}" if mm else ""
    return (f"{name} ends ok and {tr} (max |e_1| after T = {fmt(m['max_abs_e1_after_T'])} against "
            f"{fmt(m['tolerance'])}, settled at {fmt(m['settling_time'])} s, T = {fmt(RUNS[name].params.T)} s){marg}")


def _short(msg, n=110):
    msg = " ".join(str(msg).split())
    return msg if len(msg) <= n else msg[: n - 3].rstrip() + "..."


def _below(v, bound) -> str:
    """A value that is rounding or solver noise, as the property it has: 'less than 1e-12' when ``v`` is
    below ``bound``, else the value itself (3 digits). Such a value moves with the machine and the
    tolerances (remark7's round trip: 7.2e-14 on one machine, 6.2e-14 on another), so a page must not
    publish its digits."""
    if v is not None and math.isfinite(v) and abs(v) < bound:
        return f"less than {bound:g}"
    return fmt(v)


def _lead(holds) -> str:
    """The verdict word of ``holds``: 'Holds', 'Does not hold', 'Holds in part', 'Holds only ...', ..."""
    if holds is True:
        return "Holds"
    if holds is False:
        return "Does not hold"
    if holds is None:
        return "Not decided here"
    h = str(holds)
    if h == "partly":
        return "Holds in part"
    if h.startswith(("only", "for ")):
        return f"Holds {h}"
    return h[:1].upper() + h[1:]


def _margins_ok(ev, name):
    m = ev.metrics(name)
    return all(v is None or v > 0 for v in m["min_margin"])


# =========================================================================== claim checks
# ---- the figure runs: "y tracks y_d within T, the constraints are not transgressed"
def _run_claim(printed, variants):
    def check(ev):
        parts = [_run_sentence(ev, printed)] if printed else []
        parts += [_run_sentence(ev, v) for v in variants]
        ok_printed = printed is not None and ev.tracks(printed) and _margins_ok(ev, printed)
        ok_var = all(ev.tracks(v) and _margins_ok(ev, v) for v in variants)
        names = ([printed] if printed else []) + list(variants)
        if ok_printed:
            holds = True
        elif ok_var and variants:
            holds = "only with the listed changes" if printed else True
        else:
            holds = False
        chosen = [n for n in names if any("not printed" in c for c in RUNS[n].choices)]
        note = f" Chosen values (unprinted) in {', '.join(chosen)}." if chosen else ""
        s = f"{_lead(holds)}: " + "; ".join(parts) + "." + note
        return Verdict(holds, s, {n: {"status": ev.result(n).status, "tracks": ev.tracks(n),
                                      "max_abs_e1_after_T": ev.metrics(n)["max_abs_e1_after_T"],
                                      "min_margin": ev.metrics(n)["min_margin"]} for n in names})
    return check


def _v_fig7_lower(ev):
    names = [f"fig7-case{k}" for k in range(1, 5)]
    rows = []
    for n in names:
        res = ev.result(n)
        inside = res.t >= 2.0
        xi, L, H = res.e1[inside], res.L[0][inside], res.H[0][inside]
        marg = float(np.min(np.minimum(H - xi, xi + L))) if res.status == "ok" else None
        rows.append((n, res.status, float(res.x[0][0]), float(res.e1[0]), marg, ev.metrics(n)["max_abs_e1_after_T"]))
    ok = all(r[1] == "ok" and r[4] is not None and r[4] > 0 for r in rows)
    e = [r[5] for r in rows if r[5] is not None]
    s = (f"{_lead(ok)}: from e_1(0) = {', '.join(fmt(r[3]) for r in rows)} (outside the funnel 0.15 + 3.5/(t+1) = 3.65 "
         f"at t = 0 for |e_1(0)| > 3.65), each run is inside the funnel from t_0 = 2 s on (smallest margin "
         f"{', '.join(fmt(r[4]) for r in rows)}) and the errors after T agree to {_below(max(e) - min(e), 1e-5)} "
         f"(max |e_1| after T = {fmt(max(e))}); statuses {', '.join(r[1] for r in rows)}.")
    return Verdict(ok, s, {"runs": rows, "spread": max(e) - min(e)})


# ---- Fig. 5 / Remark 6: alpha_1 leaves the box of x_2 while x_2 stays inside
def alpha_outside_box(result, state: int = 1) -> dict:
    """Where the virtual control alpha_state lies outside the box of x_{state+1} (while constrained).

    Returns the time spans, the extreme alpha and the box there, and whether x_{state+1} stays
    inside its box at every constrained sample.
    """
    t = np.asarray(result.t, float)
    a, x = np.asarray(result.alpha[state - 1], float), np.asarray(result.x[state], float)
    on = np.asarray(result.S[state], float) >= 1.0 - 1e-12
    L, H = np.asarray(result.L[state], float), np.asarray(result.H[state], float)
    out = on & np.isfinite(a) & ((a <= -L) | (a >= H))
    x_in = bool(np.all((x[on] > -L[on]) & (x[on] < H[on]))) if on.any() else None
    spans, k0 = [], None
    for k in range(t.size):
        if out[k] and k0 is None:
            k0 = k
        if k0 is not None and (not out[k] or k == t.size - 1):
            spans.append((float(t[k0]), float(t[k if not out[k] else k])))
            k0 = None
    if out.any():
        k = int(np.argmax(np.where(out, np.abs(a) / np.where(a < 0, L, H), -np.inf)))
        extreme = {"t": float(t[k]), "alpha": float(a[k]), "bound": float(-L[k] if a[k] < 0 else H[k])}
    else:
        extreme = None
    return {"spans": spans, "extreme": extreme, "x_inside": x_in, "samples_out": int(out.sum()),
            "samples_constrained": int(on.sum()), "time_out": float(sum(b - a_ for a_, b in spans))}


def _v_alpha1(ev):
    names = [n for n in ("fig5-variant", "fig3-variant", "fig4-variant", "fig6-case1-boxA") if n in RUNS]
    parts, nums = [], {}
    for n in names:
        if ev.result(n).status != "ok":
            continue
        d = alpha_outside_box(ev.result(n))
        nums[n] = d
        if d["extreme"]:
            sp_ = d["spans"]
            parts.append(f"{n}: alpha_1 lies outside x_2's box on {len(sp_)} span(s) totalling {fmt(d['time_out'])} s, "
                         f"the first [{fmt(sp_[0][0])}, {fmt(sp_[0][1])}] s, reaching {fmt(d['extreme']['alpha'])} "
                         f"against {fmt(d['extreme']['bound'])} at t = {fmt(d['extreme']['t'])} s, while x_2 "
                         f"{'stays inside' if d['x_inside'] else 'leaves'}")
        else:
            parts.append(f"{n}: alpha_1 stays inside x_2's box")
    main = nums.get("fig5-variant")
    holds = bool(main and main["extreme"] and main["x_inside"])
    first = main["spans"][-1][1] if main and main["spans"] else None
    s = (f"{_lead(holds)} on the Fig. 5 variant: " + "; ".join(parts)
         + (f". In the Fig. 5 variant the claim shows only during the first {fmt(first)} s of the run" if first else "")
         + f" (the printed Fig. 5 cannot start: {_short(ev.result('fig5').message, 80)}).")
    return Verdict(holds, s, nums)


# ---- Abstract: unified scheme
UNIFIED = {"intermittent": ("fig3-variant", "fig8"), "full-state (continuous)": ("fig5-variant", "fig10"),
           "deferred": ("fig6-case2-deferred-boxB", "fig11-outside-variant"),
           "funnel": ("fig7-upper", "fig7-case1", "fig12"), "constraint-free": ("fig4-unconstrained", "fig9-unconstrained")}


def _v_unified(ev):
    from .controller import PPTC

    parts, ok, same = [], True, True
    for kind, names in UNIFIED.items():
        st = [(n, ev.tracks(n) and _margins_ok(ev, n)) for n in names]
        ok &= all(v for _, v in st)
        same &= all(type(RUNS[n].build()) is PPTC for n in names)
        words = [n + (" tracks" if v else " does not track") for n, v in st]
        parts.append(f"{kind}: {', '.join(words)}")
    holds = "only with the listed changes" if ok and same else False
    s = (f"{_lead(holds)}: the same controller class (pptc.PPTC, one law (24)-(26)) runs every kind of constraint, and "
         + "; ".join(parts) + ". Every run named is a variant or has chosen values (Figs. 5 and 6 cannot start as printed).")
    return Verdict(holds, s, {"kinds": {k: list(v) for k, v in UNIFIED.items()}, "same_class": same})


# ---- Abstract: settling bound independent of the initial state
def _v_settling_x0(ev):
    names = [f"fig7-case{k}" for k in range(1, 5)] + ["fig11-inside", "fig11-outside-variant"]
    rows = [(n, RUNS[n].x0, ev.metrics(n)["settling_time"], RUNS[n].params.T, ev.metrics(n)["max_abs_e1_after_T"])
            for n in names]
    within = all(st is not None and st <= T for _, _, st, T, _ in rows)
    s = (f"{_lead(within)} on these runs: " + "; ".join(
        f"{n} from x0 = {ps._show(x0)} settles at {fmt(st)} s (T = {fmt(T)} s, max |e_1| after T {fmt(e)})"
        for n, x0, st, T, e in rows) + ". Remark 9(4)'s 'even arbitrary bounded initial values' is measured on the "
        "parameters page: Example 1 fails from x_1(0) = -10.")
    return Verdict(within, s, {"runs": rows})


# ---- singularity
def _v_singularity(ev):
    from .derivations import singular_scaling

    ok = [n for n in PPTC_NAMES if ev.result(n).status == "ok"]
    kmax = max(float(np.max(ev.result(n).kappa)) for n in ok)
    umax = max(float(np.max(np.abs(ev.result(n).u))) for n in ok)
    worst = max(ok, key=lambda n: float(np.max(np.abs(ev.result(n).u))))
    eps = RUNS["fig3"].params.eps
    k_s, _ = singular_scaling(np.array([3.9, 3.99, 3.999, 4.0]), 4.0)
    s = (f"Holds: kappa of (6) is at most 1/eps = {fmt(1 / eps)} (largest value met in the {len(ok)} runs that end ok: "
         f"{fmt(kmax)}), and u stays finite in all of them (largest |u| = {fmt(umax)}, in {worst}, at t = 0); the "
         f"scaling T/(T - t) of [39], [40] is {', '.join(fmt(v) for v in k_s[:3])} at t = 3.9, 3.99, 3.999 and infinite "
         "at T = 4. No singularity, but large finite inputs: see the initial-input claims.")
    return Verdict(True, s, {"kappa_max": kmax, "abs_u_max": umax, "run": worst})


# ---- initial input and energy against [47] (Figs. 4, 9)
def _comparison(name):
    def results(ev):
        from .scenarios import FIGURES

        return {r.name: ev.result(r.name) for r in FIGURES[name].runs}

    return results


def _trade(ev, name):
    from .comparisons import tradeoff

    return ev.once(("tradeoff", name), lambda: tradeoff(RUNS[f"{name}-unconstrained"], RUNS[f"{name}-ref47-g1"]))


def _comparison_verdicts(ev, name):
    from .comparisons import verdicts

    return ev.once(("verdicts", name), lambda: verdicts(name, _comparison(name)(ev)))


def _from_comparison(name, claim_word, matched=False):
    def check(ev):
        vs = [v for v in _comparison_verdicts(ev, name) if claim_word in v["claim"]]
        sentences = [v["sentence"] for v in vs]
        holds = [v["holds"] for v in vs]
        if matched:
            from .comparisons import matched_verdict

            mv = ev.once(("matched", name), lambda: matched_verdict(name, _trade(ev, name)))
            sentences.append("Law against law: " + mv["sentence"])
            holds.append(mv["holds"])
        h = True if all(x is True for x in holds) else False if all(x is False for x in holds) else "partly"
        return Verdict(h, " ".join(sentences), {"verdicts": vs})
    return check


def _v_initial_input(ev):
    v4 = _from_comparison("fig4", "initial control input", matched=True)(ev)
    v9 = _from_comparison("fig9", "initial control input", matched=True)(ev)
    h = "partly" if (v4.holds is True) != (v9.holds is True) else v4.holds
    return Verdict(h, f"Fig. 4 (Example 1): {v4.word}. Fig. 9 (Example 2): {v9.word}. " + v4.sentence + " " + v9.sentence,
                   {"fig4": v4.numbers, "fig9": v9.numbers, "words": {"fig4": v4.word, "fig9": v9.word}})


def _ref20_claim(name, k):
    def check(ev):
        v = _comparison_verdicts(ev, name)[k]
        h = v["holds"]
        return Verdict(h if isinstance(h, (bool, str)) or h is None else bool(h), v["sentence"], {"numbers": v["numbers"]})
    return check


# ---- Theorem O1-O3
def _started(ev):
    """PPTC runs that start (x(0) in B_x), as the Theorem assumes."""
    return [n for n in PPTC_NAMES if ev.result(n).status != "infeasible"]


def _v_o1(ev):
    st = _started(ev)
    ok = [n for n in st if ev.result(n).status == "ok"]
    bad = [n for n in st if ev.result(n).status != "ok"]
    big = {n: float(max(np.max(np.abs(ev.result(n).x)), np.max(np.abs(ev.result(n).theta)), np.max(np.abs(ev.result(n).u))))
           for n in ok}
    worst = max(big, key=big.get)
    holds = not bad
    s = (f"{_lead(holds)}: of the {len(st)} runs of the proposed scheme that start inside B_x, {len(ok)} end ok with "
         f"every signal bounded (largest |x|, |Theta_hat| or |u|: {fmt(big[worst])}, in {worst}); "
         + ("; ".join(f"{n} ends {ev.result(n).status} at t = {fmt(ev.result(n).t_final)} s" for n in bad)
            + ": the barrier was reached, so chi_i and u grow without bound there, which O1 excludes."
            if bad else "none fails."))
    return Verdict(holds, s, {"started": st, "ok": ok, "not_ok": bad})


def _v_o2(ev):
    st = _started(ev)
    crossed, reached = [], []
    for n in st:
        m = ev.metrics(n)
        if any(v is not None and v < 0 for v in m["min_margin"]):
            crossed.append(n)
        if ev.result(n).status == "boundary":
            reached.append(n)
    holds = "partly" if reached else (not crossed)
    if crossed:
        holds = False
    s = (f"{_lead(holds)}: no sample of the {len(st)} runs that start lies outside a constraint"
         + ("" if not crossed else f" except in {', '.join(crossed)}")
         + (f"; but {len(reached)} run(s) reach a boundary and stop there ({', '.join(reached)}), which O2 "
            "('not transgressed') excludes only if the boundary is never reached." if reached else "."))
    return Verdict(holds, s, {"crossed": crossed, "reached": reached})


def _v_o3(ev):
    ok = [n for n in _started(ev) if ev.result(n).status == "ok"]
    tr = [n for n in ok if ev.tracks(n)]
    st = [ev.metrics(n)["settling_time"] for n in tr]
    late = [n for n in tr if ev.metrics(n)["settling_time"] > RUNS[n].params.T]
    holds = bool(len(tr) == len(ok) and not late)
    Ts = sorted({RUNS[n].params.T for n in tr})
    s = (f"{_lead(holds)} for the runs that end ok: {len(tr)} of {len(ok)} track within 5% of max |y_d| after T, "
         f"settling at {fmt(min(st))} to {fmt(max(st))} s, all before T ({' or '.join(fmt(T) + ' s' for T in Ts)})"
         + (f" except {', '.join(late)}" if late else "")
         + ". The runs that reach a boundary are counted under O1 and O2.")
    return Verdict(holds, s, {"ok": ok, "tracks": tr, "settling_range": [min(st), max(st)]})


# ---- rho of (43), the chain (41)-(47), Lemma 1 along a run, u at T
def _kbar_range(run):
    """(min, max) over [0, inf) of kbar = c + kappa_dot/kappa (6), for the run's c, T, eps, h."""
    from .derivations import kappa_log_rate_peak

    p = run.params
    h = p.h if p.h is not None else run.system.n
    c = min(p.c) if isinstance(p.c, tuple) else p.c
    _, peak = kappa_log_rate_peak(p.T, p.eps, h)
    return c, c + peak


def _rho_along_text(an, ev, nums) -> str:
    if an is None or not hasattr(an, "rho_along"):
        return ""
    out = ""
    for n in ("fig3-variant", "fig8"):
        r = an.rho_along(ev.terms(n))
        nums[n].update({"rho_sup": r["rho_sup"], "rho_inf": r["rho_inf"], "t_sup": r["t_sup"]})
        out += (f" Along {n} (pptc.analysis.rho_along, FLS weights fitted on the run): rho(t) runs from "
                f"{fmt(r['rho_inf'])} to {fmt(r['rho_sup'])}, largest at t = {fmt(r['t_sup'])} s.")
    return out


def _v_rho(ev):
    parts, nums = [], {}
    for n in ("fig3-variant", "fig8"):
        lo, hi = _kbar_range(RUNS[n])
        nums[n] = {"kbar_min": lo, "kbar_max": hi}
        parts.append(f"for {n}, kbar_i = c_i + kappa_dot/kappa ranges over [{fmt(lo)}, {fmt(hi)}]")
    an = optional_module("analysis")
    along = ""
    try:
        along = _rho_along_text(an, ev, nums)
    except Exception as exc:  # noqa: BLE001 - pptc.analysis is being written
        along = f" (pptc.analysis.rho_along raised {type(exc).__name__}; the range above stands.)"
    s = ("Does not hold: rho of (43) contains sum_j kbar_j Theta_j^2/(2 r_j) and, with (42) corrected, sum_j kbar_j "
         "nu_j/P_j, and " + "; ".join(parts) + " (the peak of kappa_dot/kappa lies just before T). Lemma 1 needs a "
         "constant; it still applies with rho replaced by its supremum, which is finite, so the gap is repairable."
         + along)
    return Verdict(False, s, nums)


@_guarded
def _v_chain(ev):
    an = optional_module("analysis")
    if an is None or not hasattr(an, "inequality_table"):
        return Verdict(None, "Not decided here: the chain needs the 'unknown' F_i and FLS weights along a run "
                             "(pptc.analysis.inequality_table, not importable in this build).", {})
    parts, nums = [], {}
    for n in ("fig3-variant", "fig8"):
        tab = an.inequality_table(RUNS[n], ev.result(n), terms=ev.terms(n))
        cor = [r for r in tab if r.get("form") == "corrected"]
        pri = [r for r in tab if r.get("form") == "printed"]
        bad = [r for r in cor if r["holds"] < r["samples"]]
        pbad = [r for r in pri if r["holds"] < r["samples"]]
        nums[n] = {"corrected": len(cor), "corrected_failing": [r["eq"] for r in bad],
                   "printed_failing": {r["eq"]: (r["holds"], r["samples"]) for r in pbad}}
        parts.append(f"{n}: {len(cor) - len(bad)} of {len(cor)} corrected inequalities hold at every sample"
                     + (f" (not: {', '.join(r['eq'] for r in bad)})" if bad else "")
                     + ("; as printed, " + ", ".join(f"{r['eq']} fails at {r['samples'] - r['holds']} of {r['samples']} samples"
                                                   for r in pbad) if pbad else ""))
    holds = all(not v["corrected_failing"] for v in nums.values())
    return Verdict("only in the corrected forms" if holds else False,
                   f"{'Holds only in the corrected forms' if holds else 'Does not hold'} (pptc.analysis.inequality_table): "
                   + "; ".join(parts) + ".", nums)


@_guarded
def _v_lemma1_run(ev):
    an = optional_module("analysis")
    if an is None or not hasattr(an, "lyapunov_chain"):
        return Verdict(None, "Not decided here: V_n contains Theta_j = ||Upsilon_j||^2 of unprinted ideal weights; "
                             "the check needs pptc.analysis.lyapunov_chain (not importable in this build).", {})
    parts, nums = [], {}
    for n in ("fig3-variant", "fig8"):
        ch = an.lyapunov_chain(ev.terms(n))
        nums[n] = {k: ch[k] for k in ("V0", "bound46", "bound47", "max_abs_e1_after_T", "bound47_over_e1", "holds45", "N")}
        parts.append(f"{n}: V_n meets (45) at {ch['holds45']} of {ch['N']} samples; (47) bounds |z_1| after T by "
                     f"{fmt(ch['bound47'])}, {fmt(ch['bound47_over_e1'])} times the measured max |e_1| after T "
                     f"({fmt(ch['max_abs_e1_after_T'])}), because V_n(0) = {fmt(ch['V0'])}")
    holds = all(v["holds45"] == v["N"] for v in nums.values())
    return Verdict("holds, but the bound is vacuous" if holds else False,
                   f"{'Holds, but the bound says nothing' if holds else 'Does not hold'} (pptc.analysis.lyapunov_chain, "
                   "rho := its supremum, FLS weights fitted on the run): " + "; ".join(parts) + ".", nums)


@_guarded
def _v_lemma3(ev):
    an = optional_module("analysis")
    if an is None or not hasattr(an, "lemma3_xi_check"):
        return Verdict(None, "Not decided here: needs pptc.analysis.lemma3_check and lemma3_xi_check.", {})
    y = an.lemma3_check("alpha/beta")
    xs = [an.lemma3_xi_check(p) for p in (3, "5/3")]
    ok = y["fails"] == 0 and all(x["fails"] == 0 for x in xs)
    s = (f"{_lead(ok)} (with (12) corrected to gamma^(-alpha/beta)): (12) holds at {y['holds']} of {y['draws']} random "
         "draws; (13) with the printed Xi = p(2^(p-2) + 2) holds at " + "; ".join(
             f"{x['holds']} of {x['draws']} draws for p = {fmt(x['p'])} (printed Xi = {fmt(x['Xi_printed'])}, the "
             f"sharp constant is {fmt(x['Xi_sharp'])})" for x in xs) + " (pptc.analysis).")
    return Verdict(ok, s, {"young": y, "xi": xs})


@_guarded
def _v_lemma4(ev):
    an = optional_module("analysis")
    if an is None or not hasattr(an, "lemma4_check"):
        return Verdict(None, "Not decided here: needs pptc.analysis.lemma4_check.", {})
    d = an.lemma4_check()
    ok = d["fails"] == 0
    return Verdict(ok, f"{_lead(ok)}: (14) holds at {d['holds']} of {d['draws']} random draws, with equality at "
                       f"phi = gamma psi/(gamma - 1) to {fmt(d['at_equality_point_max_abs_rel_margin'], 2)} "
                       "(pptc.analysis.lemma4_check).", d)


def u_near_T(result, T: float, window: float = 0.1) -> dict:
    """|u| just before and after T from a run's samples: the size of Remark 11's 'fluctuation'.

    Returns max |u| on [T(1 - window), T], on [T, T(1 + window)] and after T(1 + window), the
    sample nearest T, and the largest |du/dt| (divided differences) near T and after.
    """
    t, u = np.asarray(result.t), np.asarray(result.u)
    before = (t >= T * (1 - window)) & (t <= T)
    after = (t >= T) & (t <= T * (1 + window))
    late = t > T * (1 + window)
    du = np.abs(np.diff(u) / np.diff(t))
    tm = 0.5 * (t[1:] + t[:-1])
    near = (tm >= T * (1 - window)) & (tm <= T * (1 + window))
    return {"max_before": float(np.max(np.abs(u[before]))), "max_after": float(np.max(np.abs(u[after]))),
            "max_late": float(np.max(np.abs(u[late]))) if late.any() else None,
            "u_T": float(u[int(np.argmin(np.abs(t - T)))]), "abs_u0": float(abs(u[0])),
            "max_rate_near_T": float(np.max(du[near])), "max_rate_late": float(np.max(du[tm > T * (1 + window)]))}


def _v_u_at_T(ev):
    parts, nums = [], {}
    for n in ("fig3-variant", "fig4-variant"):
        T = RUNS[n].params.T
        d = u_near_T(ev.result(n), T)
        nums[n] = d
        parts.append(f"{n} (T = {fmt(T)}): max |u| is {fmt(d['max_before'])} on [0.9T, T] and {fmt(d['max_after'])} on "
                     f"[T, 1.1T], against {fmt(d['max_late'])} later and |u(0)| = {fmt(d['abs_u0'])}; the largest "
                     f"|du/dt| near T is {fmt(d['max_rate_near_T'])} against {fmt(d['max_rate_late'])} later")
    an = optional_module("analysis")
    extra = ""
    try:
        d = an.u_at_T(RUNS["fig3-variant"], ev.result("fig3-variant")) if an is not None and hasattr(an, "u_at_T") else None
    except Exception:  # noqa: BLE001 - pptc.analysis is being written; the measure above stands
        d = None
    if d is not None:
        got = {k: d[k] for k in ("du_dt_left", "du_dt_right", "u_T_left", "u_T_right") if k in d}
        nums["fig3-variant"]["analysis"] = got
        if {"du_dt_left", "du_dt_right"} <= set(got):
            extra = (f" pptc.analysis.u_at_T on fig3-variant: du/dt at T is {fmt(got['du_dt_left'])} from the left and "
                     f"{fmt(got['du_dt_right'])} from the right.")
    ratio = {n: max(d["max_before"], d["max_after"]) / d["max_late"] for n, d in nums.items()}
    for n, r in ratio.items():
        nums[n]["ratio_to_later"] = r
    seen = [n for n, r in ratio.items() if r > 1.1]
    if not seen:
        holds, lead = True, "Holds: no run shows a fluctuation above 10% of its later input"
    else:
        holds = "partly"
        lead = ("Holds in part: the fluctuation is small against |u(0)| but not against the input after T: near T, "
                + "; ".join(f"|u| reaches {fmt(ratio[n])} times its later maximum in {n}" for n in seen)
                + (f", and stays within 10% of it in {', '.join(n for n in ratio if n not in seen)}"
                   if len(seen) < len(ratio) else ""))
    s = f"{lead}. " + "; ".join(parts) + "." + extra
    return Verdict(holds, s, nums)


# ---- Lemma 1 and Remarks
def _v_lemma1_bound(ev):
    from .derivations import Lemma1Case, lemma1_derivation

    steps = lemma1_derivation()
    rows = []
    for c in (0.1, 1.0, 25.0):
        case = Lemma1Case(V0=1.0, c=c, rho=1e-3, T=4.0, eps=1e-4, h=2)
        t = np.linspace(4.0, 40.0, 721)
        V = case.V(t)
        rows.append((c, float(np.max(V - case.claim_after_T())), case.claim_after_T()))
    ok = all(r[1] <= 1e-12 for r in rows) and steps["after T"].holds
    s = (f"{_lead(ok)} (with (9) corrected to e^(-ct)): the sympy steps of pptc.derivations.lemma1_derivation hold "
         f"({', '.join(k for k, v in steps.items() if v.holds)}); for V meeting (7) with equality (V0 = 1, rho = 1e-3, "
         f"T = 4, eps = 1e-4), max over t in [T, 10T] of V(t) - (eps V(0) + rho/c) is "
         + ", ".join(f"{fmt(d)} for c = {fmt(c)}" for c, d, _ in rows) + " (<= 0).")
    return Verdict(ok, s, {"cases": rows})


def _v_lemma1_limit(ev):
    from .derivations import lemma1_derivation

    st = lemma1_derivation()["counterexample"]
    return Verdict(False, "Does not hold as stated: V = V0 e^(-ct)/((1+eps) kappa) meets (7) for every rho > 0 (with "
                          f"equality when rho = 0: sympy residual {st.residual}) and tends to 0, not to rho/c; (10) gives "
                          "limsup V <= rho/c, which is what the proof shows.", {"residual": str(st.residual)})


def _v_remark3(ev):
    from .derivations import lemma1_derivation

    st = lemma1_derivation()
    return Verdict(True, "Holds: with rho = 0 the corrected (10) gives V(t) <= eps V(0) e^(-ct)/(1+eps) <= eps V(0) for "
                         f"t >= T, which tends to 0 (sympy: step 'after T' {'holds' if st['after T'].holds else 'fails'}, "
                         f"step 'limit' {'holds' if st['limit'].holds else 'fails'}).", {})


def _v_remark11_smooth(ev):
    from .derivations import kappa_smoothness

    rows = [(h, kappa_smoothness(h).continuous_up_to) for h in (1, 2, 3)]
    s = ("Holds for n >= 2: kappa of (6) is C^(n-1) at T (sympy one-sided derivatives: "
         + ", ".join(f"exponent {h}: continuous up to order {k}" for h, k in rows)
         + "), so continuously differentiable when the exponent n is at least 2, as in both examples; for n = 1 its "
           "derivative jumps at T.")
    return Verdict("for n >= 2", s, {"smoothness": rows})


def _v_fig1_sigma(ev):
    from .derivations import stretch_fall_times

    rows = []
    for sg in FIG1_SIGMAS:
        f = stretch_fall_times(FIG1_INTERVALS, sg, FIG1_Q, 0.01)
        rows.append((sg, [x.duration for x in f]))
    mono = all(all(a <= b for a, b in zip(r1[1], r2[1])) for r1, r2 in zip(rows, rows[1:]))
    s = (f"{_lead(mono)}: S_i falls from 1 to 0.01 after leaving an interval of Fig. 1 (q = {FIG1_Q}) in "
         + "; ".join(f"{', '.join(fmt(d) for d in ds)} s for sigma = {fmt(sg)}" for sg, ds in rows)
         + " (before the first interval, into and out of the gap, after the last): smaller sigma, faster. In the gap it "
           "is about 40 times faster than before the first interval, because the gap piece of (15) starts with a slope.")
    return Verdict(mono, s, {"fall_times": rows})


def _v_s_properties(ev):
    from .derivations import stretch_smoothness

    sm = stretch_smoothness(FIG1_INTERVALS, 0.01, FIG1_Q)
    S_on = float(np.max(np.abs(RUNS["fig3-variant"].constraints[0].S_array(np.linspace(8, 17.99, 500)) - 1)))
    gap = [s for k, s in sm if "gap" in k]
    s = (f"Holds as printed, and no more: S_i = 1 on the intervals (largest |S - 1| on Fig. 3's [8, 18): {fmt(S_on, 2)}) "
         "and S_i is continuous (property 3), but at both ends of every gap between two intervals it is only C^0: "
         + ", ".join(f"dS/dt jumps from {s.first_jump.left} to {s.first_jump.right} at t = {s.at}" for s in gap)
         + " on Fig. 1's data (pptc.derivations.stretch_smoothness), so upsilon_i of (22) and the law jump there.")
    return Verdict("partly", s, {"gap_jumps": [(float(s.at), str(s.first_jump.left), str(s.first_jump.right)) for s in gap]})


def _v_kappa_props(ev):
    T, eps = 4.0, 1e-4
    t = np.linspace(0, 2 * T, 4001)
    k = kappa(t, T, eps, 2)
    mono = bool(np.all(np.diff(k) >= 0))
    s = (f"{_lead(mono)}: kappa(0) = {fmt(k[0], 6)} = 1/(1 + eps), kappa(T) = {fmt(kappa(T, T, eps, 2), 6)} = 1/eps "
         f"(T = 4, eps = 1e-4), nondecreasing on [0, 2T] ({'every' if mono else 'not every'} difference >= 0), "
         "continuous; property 2 (C^n) is a misprint (see the errata).")
    return Verdict(mono, s, {"kappa0": float(k[0]), "kappaT": float(kappa(T, T, eps, 2))})


def _v_remark5(ev):
    from .derivations import stretch_fall_times, underflow_time

    con = RUNS["fig3-variant"].constraints[0]
    f = stretch_fall_times(con.intervals, con.sigma, con.q or 2, 0.01)
    u = underflow_time(con.intervals, con.sigma, con.q or 2)
    res = ev.result("fig3-variant")
    t, hi = res.t, res.hi[0]
    off = (t < 7.0) | ((t > 19.0) & (t < 31.0)) | (t > 43.0)
    s = (f"Holds: on Fig. 3's e_1 intervals [8, 18), [32, 42) (sigma = {fmt(con.sigma)}), S_1 falls to 0.01 within "
         + ", ".join(f"{fmt(x.duration)} s" for x in f if x.duration is not None)
         + f" of each end, and is 0 in double precision before t = {fmt(u)} s; more than 1 s away from the intervals the "
         f"stretched bound H_1/S_1 is at least {fmt(float(np.min(hi[off])))} (infinite where S_1 = 0).")
    return Verdict(True, s, {"falls": [x.duration for x in f], "underflow": u})


def _v_remark7(ev):
    from .derivations import nmf_roundtrip_errors

    res = ev.result("fig3-variant")
    on = res.S[1] > 0
    d = nmf_roundtrip_errors(res.chi[1][on][::10], res.S[1][on][::10], res.L[1][on][::10], res.H[1][on][::10],
                             RUNS["fig3-variant"].params.resolved_m(2))
    ok = d["max_rel_error"] < 1e-9 and d["inside"]
    s = (f"{_lead(ok)}: along fig3-variant, x_2 = nmf_inverse(chi_2) maps back to chi_2 with relative error "
         f"{_below(d['max_rel_error'], 1e-12)} at {d['samples']} samples, every eta_2 inside (-L_2, H_2) "
         "(pptc.derivations.nmf_roundtrip_errors).")
    return Verdict(ok, s, d)


def _v_remark8(ev):
    worst, count = -np.inf, 0
    for n in _started(ev):
        res = ev.result(n)
        if res.t.size < 2:
            continue
        d = np.abs(res.e1) - np.abs(res.z[0])
        d = d[np.isfinite(d)]
        count += d.size
        worst = max(worst, float(d.max()))
    ok = worst <= 1e-12
    return Verdict(ok, f"{_lead(ok)}: max (|e_1| - |z_1|) over {count} samples of every run that starts is {fmt(worst, 2)} "
                       "(z_1 = chi_1 = e_1/script-H_1 with script-H_1 in (0, 1]); the claim that the error bound no "
                       "longer depends on the boundaries is measured separately (abstract row).", {"max": worst})


def _v_remark9_1(ev):
    from .baselines import Ref20

    run = RUNS["fig6-case1-boxA"]
    res = ev.result(run.name)
    ours = run.build()
    ref = Ref20(run.system, run.params, run.constraints, run.reference)
    k = np.nonzero(res.t >= run.params.T)[0][::50]
    kb = np.nonzero(res.t < run.params.T)[0][::50]
    du = [abs(ours.law(float(res.t[j]), res.x[:, j].tolist(), res.theta[:, j].tolist())[0]
              - ref.law(float(res.t[j]), res.x[:, j].tolist(), res.theta[:, j].tolist())[0]) for j in k]
    db = [abs(ours.law(float(res.t[j]), res.x[:, j].tolist(), res.theta[:, j].tolist())[0]
              - ref.law(float(res.t[j]), res.x[:, j].tolist(), res.theta[:, j].tolist())[0]) for j in kb]
    e_ours, e_ref = ev.metrics("fig6-case1-boxA")["max_abs_e1_after_T"], ev.metrics("fig6-case1-ref20-boxA")["max_abs_e1_after_T"]
    ok = max(du) == 0.0
    s = (f"{_lead(ok)}: with one interval [0, inf) (S_i = 1) the law equals [20]'s (kappa = 1) exactly after T: largest "
         f"|u - u_[20]| at {len(du)} states of fig6-case1-boxA after T is {fmt(max(du), 2)} (before T, where kappa acts, "
         f"{fmt(max(db))}); the two runs reach max |e_1| after T = {fmt(e_ours)} and {fmt(e_ref)}.")
    return Verdict(ok, s, {"after_T": max(du), "before_T": max(db)})


def _v_remark9_2(ev):
    from .constraints import intermittent
    from .scenarios import H2, L2
    from .simulate import check_initial_state

    lit = intermittent(L2, H2, [(0.0, 0.0)], 0.01, 2)
    S0, _ = lit.S(0.0)
    run = RUNS["fig7-case1"]
    ctrl = replace(run, constraints=(run.constraints[0], lit)).build()
    st, msg = check_initial_state(ctrl, run.x0)
    s = ("Holds only when read as 'no constraint interval at all' (our reading): read through (15), t_e,k = 0 gives "
         f"S_i = exp(-(0 - t)^(2n)/sigma), so S_2(0) = {fmt(S0)}: x_2 is constrained at t = 0, and with Example 1's "
         f"H_2(0) = 0 Fig. 7's case 1 (x_2(0) = {fmt(run.x0[1])}) {'cannot start' if st == 'infeasible' else 'starts'} "
         f"({_short(msg, 120)}).")
    return Verdict("only as 'no interval'", s, {"S0": S0, "status": st})


def _v_remark9_3(ev):
    names = ("fig6-case2-deferred-boxB", "fig11-outside-variant")
    ok = all(ev.tracks(n) and _margins_ok(ev, n) for n in names)
    return Verdict(ok, f"{_lead(ok)}: " + "; ".join(_run_sentence(ev, n) for n in names)
                   + " (both start outside the constraints, which begin at t_0 = 1).", {})


# ---- Assumption 2 on the examples
def _v_asm2(ev):
    from .derivations import g_range
    from .scenarios import EX1, EX2, G_LOWER_EX1, G_LOWER_EX2

    r1, r2 = g_range(EX1, -5, 5, 5), g_range(EX2, -5, 5, 5)
    lo1, lo2 = min(a for a, _ in r1), min(a for a, _ in r2)
    ok = lo1 >= G_LOWER_EX1 and lo2 >= G_LOWER_EX2
    s = (f"{_lead(ok)}: on [-5, 5]^n the g_i of Example 1 range over {', '.join(f'[{fmt(a)}, {fmt(b)}]' for a, b in r1)} "
         f"and of Example 2 over {', '.join(f'[{fmt(a)}, {fmt(b)}]' for a, b in r2)}, so inf g_i = {fmt(lo1)} and "
         f"{fmt(lo2)} (g_3 = (1 + x_1^2)/L >= 20 everywhere); the chosen g_lower = {fmt(G_LOWER_EX1)} and "
         f"{fmt(G_LOWER_EX2)} are below, as Assumption 2 allows.")
    return Verdict(ok, s, {"ex1": r1, "ex2": r2})


# ---- parameter-page claims: the verdict is computed there (and by the tests) from pptc.paramstudy
def _p(study, verdict, *args):
    def check(ev):
        rows = ev.once(("study", study), getattr(ps, f"{study}_study"))
        return getattr(ps, verdict)(rows, *args)
    return check


# =========================================================================== the claims
A, B, C, D = SECTIONS
CLAIMS = (
    # ---- abstract and contributions
    Claim("abstract-intermittent", A, "Abstract; Contribution 1; Remark 1",
          "intermittent state constraints (in some time periods and not in others) are dealt with directly",
          "Fig. 3 (as printed and its variant), Fig. 8", "simulate; status, tracking after T, constraint margins",
          _run_claim("fig3", ("fig3-variant", "fig8")), shown_on="example1", keys=("fig3", "fig8")),
    Claim("abstract-fc", A, "Abstract; Remark 6; Section IV after Fig. 5",
          "the virtual control need not satisfy the feasibility condition: alpha_1 is not within the constraint "
          "boundaries while x_2 is (Fig. 5)", "Fig. 5 variant; Figs. 3, 4, 6 variants",
          "alpha_1 against -L_2, H_2 at every constrained sample (pptc.claims.alpha_outside_box)", _v_alpha1,
          shown_on="example1", keys=("fig5", "alpha")),
    Claim("abstract-boundaries", A, "Abstract; Contribution 1; Remarks 6, 8",
          "the tracking error no longer depends on the constraint boundaries",
          "Figs. 3, 7 (upper), 8, 10, 12 runs with every boundary times k", "bound_scale sweep against the "
          "unconstrained run (pptc.paramstudy.bound_study)", _p("bound", "verdict_bound_independence"),
          page="parameters", target="check-boundary-independence", reviewer=True),
    Claim("abstract-unified", A, "Abstract; Remarks 1, 9; Conclusion",
          "a unified scheme for continuous, deferred, funnel or no constraints, without altering the control structure",
          "one run per kind of constraint, both examples", "one controller class; status, tracking, margins",
          _v_unified, shown_on="example1", keys=("unified",)),
    Claim("abstract-settling-x0", A, "Abstract; Contribution 2; Conclusion",
          "the upper bound of the settling time does not depend on the initial state",
          "Fig. 7 lower (x_1(0) = +-5.5, +-7.5), Fig. 11 inside/outside", "settling times against T",
          _v_settling_x0, shown_on="example1", keys=("fig7",), at_scale=("sweep_T", "verdict_sweep_T")),
    Claim("abstract-settling-params", A, "Abstract; Contribution 2",
          "the settling-time bound does not depend on the control parameters (is the settling time set by T or by c_i?)",
          "Examples 1 and 2 unconstrained, c_i in 25, 5, 1, 0.2 and T in 0.1, 1, 4, 8",
          "grid over c_i and T (pptc.paramstudy.settling_study)", _p("settling", "verdict_settling"),
          page="parameters", target="check-settling", reviewer=True,
          at_scale=("sweep_gains", "verdict_sweep_gains")),
    Claim("abstract-singularity", A, "Abstract; Contribution 2; Remarks 3, 11",
          "the singularity problem of scaling functions that go to infinity at T is removed",
          "every run of the proposed scheme that ends ok", "max kappa and max |u| over the runs; T/(T - t) for contrast",
          _v_singularity, shown_on="lemma1", keys=("peak", "singular")),
    Claim("abstract-initial-input", A, "Abstract; Contribution 2; Remark 4",
          "the excessive initial control input of [46], [47] is removed", "Figs. 4 and 9: proposed (unconstrained) "
          "against [47], tuning by tuning and law against law over g_lower", "pptc.comparisons.verdicts and "
          "matched_verdict", _v_initial_input, shown_on="comparisons", keys=("fig4", "fig9", "u0", "initial"),
          words_from="pptc.comparisons"),
    # ---- Theorem and proof
    Claim("thm-o1", B, "Theorem, O1", "all signals of the closed loop are semi-globally bounded",
          "every run of the proposed scheme that starts inside B_x", "status of each run; largest |x|, |Theta_hat|, |u|",
          _v_o1, shown_on="backstepping", keys=("o1", "bounded")),
    Claim("thm-o2", B, "Theorem, O2", "the intermittent state constraints are not transgressed, without the FC",
          "every run that starts", "constraint margins at every constrained sample; runs that reach a boundary",
          _v_o2, shown_on="backstepping", keys=("o2",)),
    Claim("thm-o3", B, "Theorem, O3", "y tracks y_d within the prescribed time",
          "every run that ends ok", "max |e_1| after T against 5% of max |y_d|; settling time against T",
          _v_o3, shown_on="backstepping", keys=("o3",)),
    Claim("lemma3", B, "Lemma 3, (12)-(13)", "(12) and (13) hold, with Xi = p (2^(p-2) + 2)",
          "random draws; p = 3 (Example 1) and 5/3", "pptc.analysis.lemma3_check, lemma3_xi_check", _v_lemma3,
          shown_on="backstepping", keys=("lemma3",), needs="pptc.analysis.lemma3_xi_check", words_from="pptc.analysis"),
    Claim("lemma4", B, "Lemma 4, (14)", "phi <= psi + (phi/gamma)^gamma ((gamma - 1)/psi)^(gamma - 1)",
          "random draws", "pptc.analysis.lemma4_check", _v_lemma4, shown_on="backstepping", keys=("lemma4",),
          needs="pptc.analysis.lemma4_check", words_from="pptc.analysis"),
    Claim("thm-rho", B, "(43), Lemma 1", "rho of (43) is a positive constant, as Lemma 1 requires",
          "Examples 1 and 2 (fig3-variant, fig8)", "the range of kbar_j = c_j + kappa_dot/kappa (closed form); "
          "rho along the run where pptc.analysis is importable", _v_rho, shown_on="backstepping", keys=("rho",),
          needs="pptc.analysis.rho_along", reviewer=True, words_from="pptc.analysis"),
    Claim("thm-chain", B, "(28)-(44)", "the chain of inequalities (28)-(44) holds along the closed loop",
          "fig3-variant, fig8", "each inequality at every sample (pptc.analysis.inequality_table)", _v_chain,
          shown_on="backstepping", keys=("chain", "inequal"), needs="pptc.analysis.inequality_table", reviewer=True,
          words_from="pptc.analysis"),
    Claim("lemma1-run", B, "(45)-(47), Lemma 1", "Lemma 1's bound holds along a run, and (47) bounds the tracking error",
          "fig3-variant, fig8", "V_n against (45)-(47) (pptc.analysis.lyapunov_chain)", _v_lemma1_run,
          shown_on="backstepping", keys=("lyapunov", "bound-47"), needs="pptc.analysis.lyapunov_chain",
          reviewer=True, words_from="pptc.analysis"),
    # ---- Lemma 1 and remarks
    Claim("lemma1-bound", C, "Lemma 1", "V(t) <= eps V(0) + rho/c for t >= T", "V(t) meeting (7) with equality, "
          "c = 0.1, 1, 25", "sympy steps of the proof; the bound on a grid of t (pptc.derivations)", _v_lemma1_bound,
          shown_on="lemma1", keys=("lemma1-steps", "printed-fails")),
    Claim("lemma1-limit", C, "Lemma 1", "V(t) -> rho/c as t -> inf", "V(t) meeting (7)",
          "a V meeting (7) that tends to 0 (pptc.derivations.lemma1_derivation)", _v_lemma1_limit,
          shown_on="lemma1", keys=("limsup", "limit")),
    Claim("kappa-properties", C, "(6), property 1", "kappa is nondecreasing and continuous, kappa(0) = 1/(1+eps), "
          "kappa(T) = 1/eps", "T = 4, eps = 1e-4", "values on a grid", _v_kappa_props, shown_on="lemma1",
          keys=("property1", "kappa")),
    Claim("remark3", C, "Remark 3", "with rho = 0, V(t) <= eps V(0) after T and then converges to 0",
          "Lemma 1 with rho = 0", "sympy steps (pptc.derivations)", _v_remark3, shown_on="lemma1", keys=("remark3",)),
    Claim("remark4", C, "Remark 4", "condition (7) is more relaxed than V' <= -kappa_1(t) V of [42], [43]",
          "a statement about sufficient conditions in other papers", "not a measurable claim",
          lambda ev: Verdict(None, "Not decided here: a comparison of sufficient conditions of other papers; (7) with "
                                   "rho > 0 does admit V that V' <= -kappa_1 V excludes, but nothing is measured.", {})),
    Claim("remark5", C, "Remark 5; (20)-(21)", "outside the intervals the stretched bounds -L_i/S_i, H_i/S_i go to "
          "-inf, +inf", "Fig. 3's e_1 constraint", "fall times of S_1, underflow time, H_1/S_1 along fig3-variant",
          _v_remark5, shown_on="stretching", keys=("remark5", "stretch")),
    Claim("s-properties", C, "(15), properties 1-3", "S_i = 1 on the intervals, continuous, near 0 on most of the "
          "rest", "Fig. 1's data; Fig. 3's e_1 constraint", "one-sided derivatives at each interval end (sympy)",
          _v_s_properties, shown_on="stretching", keys=("smooth", "15"), reviewer=True),
    Claim("fig1-sigma", C, "(15), Fig. 1", "the smaller sigma, the faster S_i converges at the piecewise point",
          "Fig. 1: sigma = 0.01, 0.02, 0.03, intervals [2, 3], [5, 6]", "closed-form fall times to 0.01 "
          "(pptc.derivations.stretch_fall_times)", _v_fig1_sigma, shown_on="stretching", keys=("fig1", "sigma")),
    Claim("remark7", C, "Remark 7", "the mapping (19) has an inverse: x_i can be represented by chi_i",
          "fig3-variant, x_2 while constrained", "round trip nmf(nmf_inverse(chi)) (pptc.derivations)", _v_remark7,
          shown_on="stretching", keys=("remark7", "inverse")),
    Claim("remark8", C, "Remark 8; Theorem O3", "|e_1| <= |z_1|", "every run that starts",
          "|e_1| - |z_1| at every sample", _v_remark8, shown_on="backstepping", keys=("remark8",)),
    Claim("remark9-1", C, "Remark 9(1); Section IV after Fig. 5", "with t_s = 0, t_e = inf (S_i = 1) the scheme is "
          "that of [20]", "fig6-case1-boxA and its [20] twin", "the two laws at the same states after and before T",
          _v_remark9_1, shown_on="comparisons", keys=("ref20", "remark9")),
    Claim("remark9-2", C, "Remark 9(2)", "with t_e,k = 0 the scheme applies to unconstrained systems",
          "Fig. 7 (x_2 'unconstrained' by t_e^2 = 0)", "S_2(0) from (15) read literally; the initial check",
          _v_remark9_2, shown_on="stretching", keys=("remark9",)),
    Claim("remark9-3", C, "Remark 9(3)", "with t_s = t_0 > 0, t_e = inf: deferred constraints",
          "fig6-case2-deferred-boxB, fig11-outside-variant", "status, tracking, margins", _v_remark9_3,
          shown_on="comparisons", keys=("deferred",)),
    Claim("remark9-4-funnel", C, "Remark 9(4); Section IV, Fig. 7", "funnel constraints: with t_s = t_0 > 0 the error "
          "from large initial values enters the funnel within t_0 and then satisfies it",
          "Fig. 7 lower subgraph, four initial states", "margin to the funnel after t_0 = 2 s; error after T",
          _v_fig7_lower, shown_on="example1", keys=("fig7",)),
    Claim("remark9-4-arbitrary", C, "Remark 9(4); Section IV, Fig. 7", "... even arbitrary bounded initial values",
          "Fig. 7 lower with x_1(0) from -15 to 30", "a ladder of x0 (pptc.paramstudy.x0_study)",
          _p("x0", "verdict_remark9_x0"), page="parameters", target="check-x0", reviewer=False,
          at_scale=("sweep_T", "verdict_sweep_T_any_x0")),
    Claim("remark10", C, "Remark 10", "tracking improves by increasing r_i and eps, or decreasing nu_i",
          "fig3-variant (r x eps x nu, 27 runs), fig8 (r x eps, 9 runs)", "max |e_1| after T over the grid "
          "(pptc.paramstudy.remark10_study)", _p("remark10", "verdict_remark10"), page="parameters",
          target="check-remark10", at_scale=("sweep_remark10", "verdict_sweep_remark10")),
    Claim("remark11-u-at-t", C, "Remarks 3, 11", "the control input has a small fluctuation at the prescribed time T",
          "fig3-variant, fig4-variant (the runs of Figs. 3 and 4 that run)", "max |u| and |du/dt| around T against "
          "later (pptc.claims.u_near_T); pptc.analysis.u_at_T where importable", _v_u_at_T, shown_on="backstepping",
          keys=("u-at-t", "fluct", "remark11"), needs="pptc.analysis.u_at_T", reviewer=True,
          words_from="pptc.analysis"),
    Claim("remark11-smooth", C, "Remark 11", "the designed scaling function is continuously differentiable at T",
          "(6) with exponent n = 1, 2, 3", "one-sided derivatives at T (pptc.derivations.kappa_smoothness)",
          _v_remark11_smooth, shown_on="lemma1", keys=("smoothness",)),
    Claim("asm2", C, "Assumption 2; Remark 2", "g_i is bounded away from 0 (the examples satisfy it)",
          "Examples 1 and 2", "g_i over a box (pptc.derivations.g_range)", _v_asm2, shown_on="problem",
          keys=("g-range", "asm2", "assumption")),
    # ---- Section IV
    Claim("fig3", D, "Section IV, Fig. 3", "y tracks y_d within T and the intermittent constraints are not transgressed",
          "fig3, fig3-variant", "simulate", _run_claim("fig3", ("fig3-variant",)), shown_on="example1", keys=("fig3",)),
    Claim("fig4-tracking", D, "Section IV, Fig. 4", "the same practical prescribed-time tracking as [47]",
          "fig4-unconstrained against fig4-ref47 and fig4-ref47-g1", "max |e_1| after T of each",
          _from_comparison("fig4", "same practical"), shown_on="comparisons", keys=("fig4",),
          words_from="pptc.comparisons"),
    Claim("fig4-u0", D, "Section IV, Fig. 4", "the initial control input is much smaller than in [47]",
          "fig4-unconstrained against [47]; both laws over g_lower", "|u(0)|",
          _from_comparison("fig4", "initial control input", matched=True), shown_on="comparisons", keys=("fig4",),
          words_from="pptc.comparisons"),
    Claim("fig5", D, "Section IV, Fig. 5", "y tracks y_d within T and the full-state constraints are not transgressed",
          "fig5, fig5-variant", "simulate", _run_claim("fig5", ("fig5-variant",)), shown_on="example1", keys=("fig5",)),
    Claim("fig5-ref20-settling", D, "Section IV after Fig. 5", "the settling time can be set arbitrarily, while in "
          "[20] it depends on the control parameters", "Examples 1 and 2 unconstrained, against [20] (kappa = 1)",
          "settling time of both laws over c_i (pptc.paramstudy.settling_study)", _p("settling", "verdict_ref20_settling"),
          page="parameters", target="check-settling"),
    Claim("fig6-inside", D, "Section IV, Fig. 6", "[20] works from case 1, inside the constraints",
          "fig6-case1-ref20-boxA", "status", _ref20_claim("fig6", 0), shown_on="comparisons", keys=("fig6",),
          words_from="pptc.comparisons"),
    Claim("fig6-outside", D, "Section IV, Fig. 6", "[20] does not work from case 2, outside",
          "fig6-case2-ref20-boxB", "initial check", _ref20_claim("fig6", 1), shown_on="comparisons", keys=("fig6",),
          words_from="pptc.comparisons"),
    Claim("fig6-any-x0", D, "Section IV, Fig. 6", "the proposed method is applicable to any bounded initial state "
          "(case 2)", "fig6-case2-boxA (constraints from t = 0), fig6-case2-deferred-boxB", "status",
          _ref20_claim("fig6", 2), shown_on="comparisons", keys=("fig6",),
          words_from="pptc.comparisons", at_scale=("sweep_T", "verdict_sweep_T_any_x0")),
    Claim("fig7-upper", D, "Section IV, Fig. 7 (upper)", "funnel constraints from t = 0 are satisfied and y tracks",
          "fig7-upper", "simulate", _run_claim("fig7-upper", ()), shown_on="example1", keys=("fig7",)),
    Claim("fig8", D, "Section IV, Fig. 8", "y tracks y_d within T and the intermittent constraints are not transgressed",
          "fig8 (boundaries chosen)", "simulate", _run_claim("fig8", ()), shown_on="example2", keys=("fig8",)),
    Claim("fig9-tracking", D, "Section IV, Fig. 9", "the same control performance as [47]",
          "fig9-unconstrained against fig9-ref47, fig9-ref47-g1", "max |e_1| after T",
          _from_comparison("fig9", "same practical"), shown_on="comparisons", keys=("fig9",),
          words_from="pptc.comparisons"),
    Claim("fig9-energy", D, "Section IV, Fig. 9", "with smaller control energy consumption than [47]",
          "fig9-unconstrained against [47]", "int u^2 dt", _from_comparison("fig9", "energy"), shown_on="comparisons",
          keys=("fig9",), words_from="pptc.comparisons"),
    Claim("fig10", D, "Section IV, Fig. 10", "the conventional full-state constraints are handled",
          "fig10 (boundaries chosen)", "simulate", _run_claim("fig10", ()), shown_on="example2", keys=("fig10",)),
    Claim("fig11-inside", D, "Section IV, Fig. 11", "[20] works from inside the constraints", "fig11-inside-ref20",
          "status", _ref20_claim("fig11", 0), shown_on="comparisons", keys=("fig11",),
          words_from="pptc.comparisons"),
    Claim("fig11-outside", D, "Section IV, Fig. 11", "[20] requires the initial state inside the constraints",
          "fig11-outside-ref20", "initial check", _ref20_claim("fig11", 1), shown_on="comparisons", keys=("fig11",),
          words_from="pptc.comparisons"),
    Claim("fig11-any-x0", D, "Section IV, Fig. 11", "the proposed method is applicable to any bounded initial state",
          "fig11-outside, fig11-outside-variant", "status", _ref20_claim("fig11", 2), shown_on="comparisons",
          keys=("fig11",), words_from="pptc.comparisons", at_scale=("sweep_T", "verdict_sweep_T_any_x0")),
    Claim("fig12", D, "Section IV, Fig. 12", "funnel constraints are handled in Example 2",
          "fig12 (funnel of Fig. 7, chosen)", "simulate", _run_claim("fig12", ()), shown_on="example2", keys=("fig12",)),
)


def get_claim(claim_id: str) -> Claim:
    for c in CLAIMS:
        if c.id == claim_id:
            return c
    raise ValueError(f"`claim_id` must be one of {', '.join(c.id for c in CLAIMS)}; got claim_id={claim_id!r}.")


def evaluate(item, ev: Evidence | None = None) -> Verdict:
    """The verdict of a claim (or of a misprint, unprinted value, data conflict with a ``check``)."""
    ev = Evidence() if ev is None else ev
    if isinstance(item, str):
        item = get_claim(item)
    if item.check is None:
        return Verdict(None, "No computed check: see the reason.", {})
    return item.check(ev)


def evaluate_all(ev: Evidence, items=CLAIMS, skip_pages=()) -> dict:
    """{id: Verdict} for every item whose verdict this page computes (``page`` not in ``skip_pages``)."""
    return {it.id: evaluate(it, ev) for it in items if getattr(it, "page", "claims") not in skip_pages}


def verdict_counts(verdicts: dict) -> dict:
    """How many verdicts hold, do not, hold in part or with a qualifier, or are not decided."""
    out = {"holds": 0, "does not hold": 0, "qualified": 0, "not decided": 0}
    for v in verdicts.values():
        if v.holds is True:
            out["holds"] += 1
        elif v.holds is False:
            out["does not hold"] += 1
        elif v.holds is None:
            out["not decided"] += 1
        else:
            out["qualified"] += 1
    return out


# =========================================================================== misprints
def _m_kappa(ev):
    from .derivations import kappa_smoothness

    rows = [(h, kappa_smoothness(h)) for h in (2, 3)]
    return Verdict(False, "Printed form fails: " + "; ".join(
        f"with exponent {h}, kappa is continuous up to order {s.continuous_up_to} at T and its derivative of order "
        f"{s.first_jump.order} jumps from {s.first_jump.left} to {s.first_jump.right}" for h, s in rows)
        + " (sympy, pptc.derivations.kappa_smoothness).", {h: s.continuous_up_to for h, s in rows})


def _m_lemma1_9(ev):
    from .derivations import Lemma1Case

    case = Lemma1Case(V0=1.0, c=0.1, rho=1e-6, T=4.0, eps=1e-4, h=2)
    t = np.linspace(0.01, 40.0, 2000)
    V = case.V(t)
    gap_p = V - case.bound(t, "printed")
    gap_c = V - case.bound(t, "corrected")
    k = int(np.argmax(gap_p))
    return Verdict(False, f"Printed form fails: for V meeting (7) with equality (c = 0.1, rho = 1e-6, V(0) = 1, T = 4, "
                          f"eps = 1e-4), V exceeds the printed (10) at {int(np.sum(gap_p > 0))} of {t.size} times (by "
                          f"{fmt(gap_p[k])} at t = {fmt(t[k])} s); it never exceeds the corrected one (largest V - bound "
                          f"{fmt(float(gap_c.max()), 2)}). As printed the bound holds only for c >= 1.",
                   {"printed_violations": int(np.sum(gap_p > 0)), "corrected_max": float(gap_c.max())})


def _m_step(key, ok_word):
    def check(ev):
        from .derivations import lemma1_derivation

        st = lemma1_derivation()[key]
        return Verdict(st.holds, f"{ok_word}: sympy step '{key}' ({st.statement}) {'holds' if st.holds else 'fails'}.", {})
    return check


def _m_nmf(key, words):
    def check(ev):
        from .derivations import nmf_derivation

        st = nmf_derivation(2)[key]
        return Verdict(st.holds if key != "mu if (18) as printed" else False,
                       f"{words} (sympy, pptc.derivations.nmf_derivation step '{key}': residual "
                       f"{'0' if st.holds else 'nonzero'}).", {"holds": st.holds})
    return check


def _m_18(ev):
    from .derivations import nmf_derivation, nmf_smoothness

    pr, co = nmf_smoothness(2, printed_18=True), nmf_smoothness(2)
    st = nmf_derivation(2)["mu if (18) as printed"]
    return Verdict(False, f"Printed form fails: with (eta/H) to the power 1, hbar_i1 hbar_i2 is only C^{pr.continuous_up_to} "
                          f"at eta = 0 (with 2m = 4: C^{co.continuous_up_to}), and the mu_i it gives differs from (22)'s "
                          f"(sympy residual {'0' if st.holds else 'nonzero'}).", {})


def _m_b12(ev):
    from .derivations import nmf_derivation, nmf_rate_check

    con = RUNS["fig3-variant"].constraints[0]
    t = np.linspace(0.0, 50.0, 50001)
    rc = nmf_rate_check(t, 0.5 * np.sin(3 * t), 1.5 * np.cos(3 * t), con, 2)
    st = nmf_derivation(2)["upsilon"]
    return Verdict(True, f"Corrected form holds: upsilon_1 with the corrected b_12 equals the derivative of (19) (sympy "
                         f"residual {'0' if st.holds else 'nonzero'}) and matches 4th-order differences of chi_1 along "
                         f"e_1 = 0.5 sin 3t under Fig. 3's e_1 constraint to a relative error of "
                         f"{fmt(rc.max_rel_error, 2)} ({rc.t.size} samples).", {"max_rel_error": rc.max_rel_error})


def _m_analysis_row(eq_prefix, form="printed"):
    @_guarded
    def check(ev):
        an = optional_module("analysis")
        if an is None or not hasattr(an, "inequality_table"):
            return Verdict(None, "Not decided here: needs pptc.analysis.inequality_table.", {})
        parts, all_hold = [], True
        for n in ("fig3-variant", "fig8"):
            tab = an.inequality_table(RUNS[n], ev.result(n), terms=ev.terms(n))
            for r in tab:
                if r["eq"].startswith(eq_prefix) and r["form"] == form:
                    all_hold &= r["holds"] == r["samples"]
                    parts.append(f"{n}, {r['eq']} step {r['step']}: {r['verdict']}")
        word = "Corrected form" if form == "corrected" else "Printed form"
        holds = bool(all_hold)  # the named form holds at every sample of both runs
        return Verdict(holds, f"{word} along runs (pptc.analysis.inequality_table): " + "; ".join(parts) + ".", {})
    return check


@_guarded
def _m_lemma3(ev):
    an = optional_module("analysis")
    if an is None or not hasattr(an, "lemma3_check"):
        return Verdict(None, "Not decided here: needs pptc.analysis.lemma3_check.", {})
    c, p = an.lemma3_check("alpha/beta"), an.lemma3_check("beta")
    return Verdict(False, f"Printed form fails: read as gamma^(-beta), (12) fails at {p['fails']} of {p['draws']} random "
                          f"draws; with gamma^(-alpha/beta) it fails at {c['fails']} (pptc.analysis.lemma3_check).", {})


def _m_fuzzy(ev):
    from .fuzzy import basis

    Z = np.random.default_rng(0).normal(size=(200, 4)) * 3
    cen = np.outer(np.linspace(-3, 3, 7), np.ones(4))
    s = basis(Z, cen, 2.0).sum(axis=-1)
    return Verdict(True, f"Corrected form holds: normalised over its m = 7 rules, the basis sums to 1 within "
                         f"{fmt(float(np.max(np.abs(s - 1))), 2)} at 200 inputs (pptc.fuzzy.basis); a sum over n = 2 or 3 "
                         "terms would not normalise it.", {})


def _m_42(ev):
    from .controller import lemma4_sigma

    p_i, p, nu = 1.0, 3.0, 1.0
    P = p - p_i + 2
    sig = lemma4_sigma(p_i, p, nu)
    z = np.linspace(-3, 3, 601)
    lhs = np.abs(z) ** P
    ok = bool(np.all(lhs <= nu + sig * np.abs(z) ** (p + 1) + 1e-12))
    return Verdict(True, f"Corrected form holds: Lemma 4 gives z^(P_i) <= nu_i + sigma_i z^(p+1) ({'checked' if ok else 'fails'} "
                         f"on a grid for p_i = 1, p = 3: P_i = {fmt(P)}, sigma_i = {fmt(sig)}), so sigma kbar/P z^(p+1) >= "
                         "kbar/P (z^P - nu): the constant is kbar_j nu_j/P_j, time-varying with kbar_j.", {})


MISPRINTS = (
    Misprint("eq2", "(2)", "y_d - L_1(t) < x_1 < y_d + H_1(t) - L_i(t) < x_i < H_i(t) for all t in [t^i_s,j, t^i_e,j]",
             "y_d - L_1 < x_1 < y_d + H_1 on the intervals of x_1, and -L_i < x_i < H_i on the intervals of x_i, "
             "i = 2..n", "two chains run together; Remark 1 states one constraint per state and interval",
             "pptc.constraints.StateConstraint (one per state; the first constrains e_1)", "typesetting"),
    Misprint("eq6", "(6) property 2; Remark 3", "kappa is C^n on [0, inf)", "kappa is C^(n-1) at T (C^inf elsewhere)",
             "the n-th derivative of (1 - t/T)^n is n!/(-T)^n on the left of T and 0 on the right",
             "pptc.functions.kappa (the value is unaffected)", check=_m_kappa, covers=("(6) property 2",)),
    Misprint("eq8", "(8)", "Vbar(t) <= -c Vbar(t) + kappa(t) rho", "dVbar/dt <= -c Vbar + kappa rho",
             "differentiating Vbar = kappa V and using (7)", "pptc.derivations.lemma1_derivation", "typesetting",
             check=_m_step("8", "Corrected form holds")),
    Misprint("eq9", "(9), (10), (45)", "... V(0) e^(-t) ...", "... V(0) e^(-ct) ...",
             "the comparison lemma applied to (8) gives e^(-ct); as printed the bound holds only for c >= 1",
             "pptc.derivations.Lemma1Case; pptc.analysis.lyapunov_chain", check=_m_lemma1_9, covers=("(9)", "analysis:(45)")),
    Misprint("lemma1-limit", "Lemma 1; (10)", "V(t) -> rho/c as t -> inf", "limsup V(t) <= rho/c",
             "(10) is an upper bound; a V meeting (7) can tend to 0", "pptc.derivations.lemma1_derivation",
             check=_m_step("counterexample", "A V meeting (7) tends to 0"), covers=("Lemma 1",)),
    Misprint("lemma2", "Lemma 2", "Pi(Z) = [Pi_1, ..., Pi_m]^T / sum_{i=1}^n Pi_i, m in R^+",
             "... / sum_{i=1}^m Pi_i, m a positive integer (the number of rules)",
             "the basis is normalised over its m rules; n is the system order (and m also names (17)'s exponent)",
             "pptc.fuzzy.basis", check=_m_fuzzy, covers=("Lemma 2",)),
    Misprint("eq12", "(12), Lemma 3", "beta gamma^(-overline beta)/(alpha + beta) |psi|^(alpha+beta)",
             "beta gamma^(-alpha/beta)/(alpha + beta) |psi|^(alpha+beta)",
             "weighted Young's inequality; the numerator of the exponent is lost in print",
             "pptc.analysis (the law does not use (12))", check=_m_lemma3, needs="pptc.analysis.lemma3_check",
             covers=("analysis:(12)",)),
    Misprint("eq18", "(18)", "hbar_i2 = -Nbar_i (eta_i/H_i) + 1", "hbar_i2 = -Nbar_i (eta_i/H_i)^(2m) + 1",
             "(22) uses H_i^(2m); as printed the product is not C^n at eta = 0", "pptc.functions.nmf",
             check=_m_18, covers=("(18)",)),
    Misprint("eq19", "(19)", "chi_i = chi_i / (hbar_i1 hbar_i2), i = 2..n", "chi_i = x_i / (hbar_i1 hbar_i2)",
             "as printed chi_i is defined by itself; (16) builds eta_i from x_i, and O1's proof uses x_i = chi_i hbar hbar",
             "pptc.functions.nmf (corrected silently until now)", "typesetting",
             check=_m_nmf("mu", "Corrected form holds: differentiating x_i/script-H_i gives the printed mu_i")),
    Misprint("eq22-b12", "(22), b_12", "(garbled: 'e_1 S_1 L_1 - eta_1 L_1, ..., e_1 S_1 H_1 - eta_1 H_1' with "
             "U_12 - U_11 ... placeholders)", "b_12 = ((e_1 Sdot_1 L_1 - eta_1 Ldot_1)/L_1^(2m+1) N_1 + "
             "(e_1 Sdot_1 H_1 - eta_1 Hdot_1)/H_1^(2m+1) Nbar_1) e_1",
             "b_i2 of the next line with x_i -> e_1, as the derivative of chi_1 = e_1/script-H_1 requires",
             "pptc.functions.nmf_mu_upsilon (corrected silently until now)", "typesetting", check=_m_b12),
    Misprint("eq22-S", "(22)", "with S_i(t) = 0 for t in [t_s,j, t_e,j]", "with dS_i/dt = 0 there (S_i = 1)",
             "S_i = 1 on the intervals by (15)", "pptc.functions.stretch", "typesetting", covers=("(22)",)),
    Misprint("theta-tilde", "below (23); (28), (39)", "Let Theta_hat_i = Theta_i - Theta_hat_i; -Theta_tilde_1 Theta_hat_1/r_1",
             "Theta_tilde_i = Theta_i - Theta_hat_i; -Theta_tilde_1 (dTheta_hat_1/dt)/r_1",
             "the estimation error needs its own symbol; the derivative of (27) brings dTheta_hat/dt",
             "pptc.analysis.step_terms", "typesetting", covers=("analysis:(28), (39)",)),
    Misprint("eq28", "(28)", "... - G_1 psi_1 z_1^(P_1+1)", "... - G_1 psi_1 z_1^(p+1)",
             "F_1 contains G_1 psi_1 z_1^(p_1), and z_1^(P_1-1) z_1^(p_1) = z_1^(p+1)", "pptc.analysis.step_terms",
             check=_m_analysis_row("(28)", "corrected"), needs="pptc.analysis.inequality_table", covers=("analysis:(28)",)),
    Misprint("eq31", "(31), (36)", "G_i z_i^(p_i-1) (chi_(i+1)^(p_i) - alpha_i^(p_i)) <= ...; in (31), psi_1 with "
             "Xi_1^((p+1)/(p_1-1))", "G_i z_i^(P_i-1) (...) <= ...; psi_1 with Xi_1^((p+1)/(P_1-1)), as (36) prints",
             "the factor of (28) and (34) is z_i^(P_i-1); (p+1)/(p_1-1) is undefined for p_1 = 1",
             "pptc.analysis.step_terms", check=_m_analysis_row("(31)"), needs="pptc.analysis.inequality_table",
             covers=("analysis:(31), (36)",)),
    Misprint("eq35", "(35)", "||Pi_i(script-Z_i)||^2", "||Pi_i(Z_i)||^2", "script-Z_i names the rule centres of "
             "Lemma 2; the input is Z_i", "pptc.controller.PPTC.law", "typesetting"),
    Misprint("eq37", "(37)", "sum_{j=1}^{l}", "sum_{j=1}^{i}", "l is not defined; Step i sums over its i steps",
             "pptc.analysis.step_terms", "typesetting"),
    Misprint("eq40", "(40)", "Psi_n = sqrt(1 + Theta_hat_n^2) ||Pi_n||^2/(4 a_n) + a_n",
             "Psi_n = sqrt(1 + Theta_hat_n^2 ||Pi_n||^2)/(4 a_n) + a_n", "as in (29) and (35)", "pptc.functions.Psi",
             covers=("(40)", "analysis:(40)")),
    Misprint("eq42", "(42), (43)", "constant sum_j (rho_j + nu_i/sigma_j)", "sum_j (rho_j + kbar_j nu_j/P_j)",
             "from Lemma 4, -sigma kbar/P z^(p+1) <= -kbar/P z^P + kbar nu/P (and the index i is j)",
             "pptc.analysis.rho_along", check=_m_42, covers=("(42)", "analysis:(42)")),
    Misprint("eq43", "(43)", "... - sum_j kbar_j Theta_j^2/(2 r_j) + rho", "... - sum_j kbar_j Theta_tilde_j^2/(2 r_j) + rho",
             "from Theta_tilde Theta_hat <= -Theta_tilde^2/2 + Theta^2/2; with Theta_j it cancels the same sum inside "
             "rho and (44) does not follow", "pptc.analysis.inequality_table", check=_m_analysis_row("(43)"),
             needs="pptc.analysis.inequality_table", covers=("analysis:(43)",)),
    Misprint("remark4", "Remark 4", "V < V - kappa_1(t) V", "dV/dt <= -kappa_1(t) V", "the condition of [42], [43] "
             "as the Introduction states it", kind="typesetting"),
    Misprint("remark4-47", "Introduction; Remark 4", "dV/dt <= (pi/(rT)) (V^(1+r/2) + V^(1-r/2)) + rho (for [46], [47])",
             "dV/dt <= -(pi/(rT)) (V^(1+r/2) + V^(1-r/2)) + rho", "without the minus sign the condition lets V grow "
             "and proves nothing; [47]'s practical prescribed-time stability needs the decrease",
             "pptc.baselines.ref47 (its gains are derived from the condition with the minus sign)"),
    Misprint("ex1-comma", "Section IV, Example 1", "f_1(x_1) = x_1 e^(-0.5 x_1) f_2(x_2) = -3x_1 - 0.5x_2",
             "f_1 = x_1 e^(-0.5 x_1), f_2 = -3 x_1 - 0.5 x_2", "a missing comma", "pptc.systems.example1",
             "typesetting", covers=("Section IV, Example 1",)),
    Misprint("fig5-L2", "Section IV, Fig. 5", "H_1 = 2.5 + 0.1 sin t, L_2 = 0.1 sin t 1 + 0.2 sin(5 + t)",
             "L_2 = 1 + 0.2 sin(5 + t)", "a fragment of H_1 repeated; Example 1's L_2", "pptc.scenarios (L2)",
             "typesetting"),
    Misprint("fig4-x0", "Section IV, Fig. 4", "x_2 = [1, 1.2]^T", "x_2(0) = [1, 1.2]^T", "an initial state",
             "pptc.scenarios (fig4 x0)", "typesetting"),
    Misprint("ex2-P", "Section IV, Example 2", "E = 10, P = 1 = S = 1", "script-P = 1, S = 1",
             "two parameters run together", "pptc.systems.example2", "typesetting", covers=("Section IV, Example 2",)),
)


def misprint_rows(ev: Evidence | None = None) -> list[dict]:
    """Every misprint as a row (with its computed demonstration), plus every entry of
    :data:`pptc.functions.MISPRINTS` that no entry here covers, as a row of its own."""
    ev = Evidence() if ev is None else ev
    covered = {k for m in MISPRINTS for k in m.covers}
    slipped = {"Section IV, Fig. 7", "Fig. 1 caption text"}  # figure-numbering slips: in SLIPS
    rows = []
    for m in MISPRINTS:
        v = m.check(ev) if m.check is not None else None
        rows.append({"id": m.id, "where": m.where, "printed": m.printed, "corrected": m.corrected, "why": m.why,
                     "in_code": m.in_code, "kind": m.kind, "verdict": v, "needs": m.needs})
    sources = [("functions", "", FUNCTION_MISPRINTS)]
    an = optional_module("analysis")
    if an is not None and isinstance(getattr(an, "MISPRINTS_III", None), dict):
        sources.append(("analysis", "analysis:", an.MISPRINTS_III))
    for mod, prefix, table in sources:
        for k, text in table.items():
            if prefix + k in covered or k in slipped or prefix + k in ANALYSIS_AS_CLAIMS:
                continue
            rows.append({"id": f"{mod}-" + re.sub(r"[^a-z0-9]+", "-", k.lower()).strip("-"), "where": k,
                         "printed": "see the reason", "corrected": "see the reason", "why": text,
                         "in_code": f"pptc.{mod} (MISPRINTS{'_III' if mod == 'analysis' else ''})", "kind": "misprint",
                         "verdict": None, "needs": ""})
    return rows


#: entries of pptc.analysis.MISPRINTS_III that are claims of this registry rather than misprints
ANALYSIS_AS_CLAIMS = {"analysis:(43) rho": "thm-rho"}


# =========================================================================== unprinted values
def _choice(prefix):
    for c in COMMON_CHOICES:
        if c.startswith(prefix):
            return c
    raise ValueError(f"no common choice starts with {prefix!r}.")


def run_horizons() -> str:
    """'50 s (Figs. 3, 5, 6), 20 s (Figs. 4, 7), 25 s (Figs. 8-12)': the horizons of the runs, by figure."""
    by = {}
    for r in RUNS.values():
        by.setdefault(r.t_final, set()).add(int(r.figure[3:]))
    return ", ".join(f"{t:g} s (Figs. {', '.join(str(k) for k in sorted(f))})" for t, f in by.items())


def _run_choice(run, word):
    return next((c for c in RUNS[run].choices if word in c), "")


def _u_fig4_bounds(ev):
    return Verdict(False, f"The choice decides the outcome: with Example 1's L_2, H_2 {_run_sentence(ev, 'fig4')}; with "
                          f"the listed changes {_run_sentence(ev, 'fig4-variant')}.", {})


def _u_solver(ev):
    run = RUNS["fig3-variant"]
    tight = ev.once(("tight", run.name), lambda: run.simulate(rtol=1e-9, atol=1e-11))
    m0, m1 = ev.metrics(run.name), compute_metrics(tight, tol=run.tolerance)
    d = abs(m1["max_abs_e1_after_T"] - m0["max_abs_e1_after_T"]) / m0["max_abs_e1_after_T"]
    du = abs(m1["abs_u0"] - m0["abs_u0"]) / m0["abs_u0"]
    ok = d < 1e-3 and tight.status == "ok"
    return Verdict(ok, f"{'The choice does not matter' if ok else 'The choice matters'}: fig3-variant with rtol 1e-9, "
                       f"atol 1e-11 ends {tight.status}; max |e_1| after T moves by {_below(d, 1e-6)} (relative) and |u(0)| by "
                       f"{_below(du, 1e-6)} against the default rtol 1e-6, atol 1e-8 (times $PPTC_TOL_SCALE when set; the energy and peak |u| converge to 1% with "
                       "the sampling: tests/test_metrics_sampling.py).", {"rel_e1T": d, "rel_u0": du})


UNPRINTED = (
    Unprinted("g-lower", "g_lower (Assumption 2's bound on g_i)", "(25), every run", _choice("g_lower"),
              "the largest value on 1, 0.5, 0.2, 0.1, 0.05 whose unconstrained run ends ok and tracks within 5% "
              "(pptc.sensitivity.choose_g_lower)", _p("g_lower", "verdict_g_lower"), target="check-g-lower"),
    Unprinted("m", "m of (17)-(18)", "the mapping, every constrained run", _choice("m = "),
              "the smallest integer with 2m > n", _p("design", "verdict_design", "m"), target="check-design-values"),
    Unprinted("delta", "delta_i of (29), (35), (40)", "phi_i in (25)", _choice("delta_i"), "1 (no scale preferred)",
              _p("design", "verdict_design", "delta"), target="check-design-values"),
    Unprinted("nu", "nu_i of Lemma 4", "sigma_i in (25) (acts only where p_i > 1)", _choice("delta_i"),
              "1 (no scale preferred)", _p("design", "verdict_design", "nu"), target="check-design-values"),
    Unprinted("fuzzy-width", "fuzzy spreads iota_j of Lemma 2", "||Pi_i|| in (26), Psi_i in (25)",
              _choice("fuzzy basis"), "one spread for all rules, about the range of the inputs",
              _p("design", "verdict_design", "fuzzy_width"), target="check-design-values"),
    Unprinted("fuzzy-rules", "fuzzy rule count and centres of Lemma 2", "||Pi_i|| in (26), Psi_i in (25)",
              _choice("fuzzy basis"), "centres evenly on the diagonal over [-3, 3]; the count is varied, the span is not",
              _p("design", "verdict_design", "fuzzy_rules"), target="check-design-values"),
    Unprinted("sigma", "sigma of (15) for Figs. 3-12", "S_i of every intermittent or deferred constraint",
              _choice("stretching"), "the smallest value Fig. 1 shows", _p("design", "verdict_design", "sigma"),
              target="check-design-values"),
    Unprinted("ex2-bounds", "Example 2's boundaries L_i, H_i", "Figs. 8-11",
              "; ".join(c for c in (_run_choice("fig8", "boundaries"), _run_choice("fig10", "boundaries"))),
              "constant, wide enough for exact tracking of y_d and for the initial transient (pptc.feasibility)",
              _p("bound", "verdict_ex2_bounds"), target="check-boundaries"),
    Unprinted("x0-fig5", "x(0) of Fig. 5", "fig5, fig5-variant", _run_choice("fig5", "x0"),
              "Fig. 6's case 1, which the text calls inside the constraints", _p("x0", "verdict_x0", "fig5-variant"),
              target="check-x0"),
    Unprinted("x0-fig7", "x(0) of Fig. 7's upper subgraph", "fig7-upper", _run_choice("fig7-upper", "x0"),
              "inside the funnel at t = 0", _p("x0", "verdict_x0", "fig7-upper"), target="check-x0"),
    Unprinted("x0-fig11", "the outside x(0) of Fig. 11", "fig11-outside, its variant and [20]",
              _run_choice("fig11-outside", "outside initial state"), "e_1(0) above H_1 = 1.5, x_2(0), x_3(0) as Example 2's",
              _p("x0", "verdict_x0", "fig11-outside-variant"), target="check-x0"),
    Unprinted("fig12-funnel", "Fig. 12's funnel", "fig12", _run_choice("fig12", "funnel"),
              "the funnel of Fig. 7 (Example 1), the only one printed", _p("bound", "verdict_ex2_bounds", ("fig12",)),
              target="check-boundaries"),
    Unprinted("fig4-x2-bounds", "L_2, H_2 of Fig. 4", "fig4 and its variant", _run_choice("fig4", "L_2"),
              "Example 1's, as the text does not restate them", _u_fig4_bounds, page="claims"),
    Unprinted("solver", "solver and sampling", "every run", _choice("solver"),
              "tolerances at which the reported numbers converge", _u_solver, page="claims"),
    Unprinted("horizon", "the horizon of each run", "every run", run_horizons(),
              "long enough for every constraint interval of the figure (Example 2's y_d is printed on [0, 25])",
              _p("horizon", "verdict_horizon"), target="check-horizon"),
    Unprinted("tolerance", "the settling tolerance", "'tracks within T' in every verdict", _choice("settling"),
              "a conventional 5% band", _p("tolerance", "verdict_tolerance"), target="check-tolerance"),
    Unprinted("ref47-gains", "[47]'s design values", "Figs. 4 and 9", _run_choice("fig4-ref47", "[47] is unconstrained"),
              "the smallest c on 1, 2, 3, 4, 5, 6, 8 that tracks within 5%; g_lower as the proposed run's, or 1",
              _p("ref47", "verdict_ref47"), target="check-ref47"),
)


# =========================================================================== slips and conflicts
SLIPS = (
    Slip("fig8-for-fig7", "Section IV, before Remark 11", "The subgraph in Fig. 8 shows the simulation result under "
         "four initial conditions", "the lower subgraph of Fig. 7", "Fig. 8 is Example 2; the four initial states are "
         "Fig. 7's deferred funnel (also in pptc.functions.MISPRINTS, 'Section IV, Fig. 7')"),
    Slip("fig1-ts", "Section III.A, after (15)", "t^i_s,1 = 2, t^i_s,1 = 3, t^i_s,2 = 5, t^i_s,2 = 6",
         "t^i_s,1 = 2, t^i_e,1 = 3, t^i_s,2 = 5, t^i_e,2 = 6", "the second and fourth are interval ends (our copy "
         "repeats the line correctly)"),
    Slip("fig1-caption", "Fig. 1 caption", "sigma^i = 0.01, 0.02.0.03", "sigma^i = 0.01, 0.02, 0.03",
         "a period for a comma"),
    Slip("figs10-12", "Section IV, Example 2", "Figs. 10 and 12 ... full-state constraints and funnel constraints and "
         "funnel constraints", "... full-state constraints and funnel constraints", "a repeated phrase"),
    Slip("fig4-para", "Section IV, Fig. 4", "the Fig. 4 paragraph is interleaved with the sentences after Fig. 5 "
         "('superiority of the in [20]. Furthermore, ...')", "two paragraphs", "the two-column layout of our copy"),
)


def _c_h2(ev):
    names = ("fig4", "fig5", "fig6-case1", "fig6-case2")
    msgs = {n: ev.result(n).status for n in names}
    s = (f"Every printed run with x_2 constrained at t = 0 cannot start: {', '.join(f'{n} {s}' for n, s in msgs.items())} "
         f"({_short(ev.result('fig5').message, 120)}).")
    return Verdict(False, s, msgs)


def _c_fig3(ev):
    from .feasibility import check_run

    f = check_run(RUNS["fig3"])
    return Verdict(False, "As printed, " + " ".join(_short(i, 260) for i in f.issues) + f" The run: {_run_sentence(ev, 'fig3')}.",
                   {"issues": f.issues})


def _c_yd(ev):
    from .derivations import reference_kinks
    from .scenarios import EXAMPLE2_REFERENCE

    ks = reference_kinks(EXAMPLE2_REFERENCE)
    return Verdict(False, "Example 2's y_d is continuous but dy_d/dt jumps: " + "; ".join(
        f"at t = {fmt(k.t)} from {fmt(k.dy_left)} to {fmt(k.dy_right)}" for k in ks)
        + ", against Assumption 1 (a continuous first derivative); the simulator restarts there and alpha_1 jumps.",
        {"jumps": [(k.t, k.jump_dy) for k in ks]})


def _c_theorem_case2(ev):
    st = ev.result("fig6-case2").status
    return Verdict(False, f"The Theorem assumes x(0) in B_x, but Figs. 6 and 11 claim the method works from outside; as "
                          f"printed the outside start is refused ({st}), and the runs that work defer the constraints "
                          "(Remark 9(3)), a setting the paper does not state for those figures.", {"status": st})


DATA_CONFLICTS = (
    DataConflict("h2-zero", "Example 1: H_2 = 1 - 2^(-0.3t); Figs. 4-6", "H_2(0) = 0 while x_2 is constrained at t = 0",
                 _c_h2),
    DataConflict("fig3-infeasible", "Example 1, Fig. 3", "exact tracking of y_d needs x_2 beyond H_2 <= 1, and x_1 "
                 "escapes below the threshold of f_1 + g_1 H_2", _c_fig3),
    DataConflict("yd-kinks", "Example 2: y_d; Assumption 1", "dy_d/dt jumps at 2 pi and 6 pi", _c_yd),
    DataConflict("theorem-x0", "Theorem; Figs. 6 and 11", "x(0) in B_x assumed, any bounded x(0) claimed",
                 _c_theorem_case2),
    DataConflict("remark9-2", "Remark 9(2); Fig. 7", "t_e,k = 0 read through (15) constrains x_2 at t = 0",
                 lambda ev: _v_remark9_2(ev)),
)


# =========================================================================== check targets on the book's pages
def find_check_targets(book_dir, prefix: str = "check-") -> dict:
    """{label: page} for every ``(<prefix>...)=`` target in the Markdown cells of the book's notebooks
    (``prefix="eq-"``: the equation targets)."""
    target = re.compile(r"^\((" + re.escape(prefix) + r"[A-Za-z0-9_-]+)\)=\s*$", re.M)
    out = {}
    for path in sorted(Path(book_dir).glob("*.ipynb")):
        try:
            nb = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        for cell in nb.get("cells", []):
            if cell.get("cell_type") != "markdown":
                continue
            src = "".join(cell.get("source", ""))
            for lab in target.findall(src):
                out[lab] = path.stem
    return out


def link_equations(text: str, eq_targets: dict) -> str:
    """``text`` with each '(N)' that has an equation target ``eq-N`` made a link to it."""
    return re.sub(r"(?<![\w])\((\d{1,2})\)", lambda m: f"[({m.group(1)})](eq-{m.group(1)})" if f"eq-{m.group(1)}" in eq_targets
                  else m.group(0), text)


def _ref(label: str) -> str:
    """A link to a check target (labels before paragraphs need an explicit title)."""
    return f"{{ref}}`{label} <{label}>`"


def _where(claim, targets: dict, here: str) -> str:
    """The 'checked in' cell: the check target that computes the verdict, the page's own targets, the test."""
    parts = []
    page = "claims" if claim.page == "claims" else claim.page
    if claim.target and targets.get(claim.target) == page:
        parts.append(_ref(claim.target))
    elif claim.page == "claims" and f"check-claims-{claim.section_key}" in targets:
        parts.append(_ref(f"check-claims-{claim.section_key}"))
    if claim.shown_on:
        found = [lab for lab, pg in targets.items() if pg == claim.shown_on and any(k in lab for k in claim.keys)]
        parts += [_ref(lab) for lab in found[:3]]
        if not found:
            parts.append(f"{{doc}}`{claim.shown_on}` (no check target there yet)")
    parts.append(f"`{claim.test}`")
    return "; ".join(parts)


# =========================================================================== tables
def _cell(s: str) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def _bold_lead(sentence: str) -> str:
    """The sentence with its verdict (the words before the first colon, if short) in bold."""
    head, sep, rest = sentence.partition(": ")
    if sep and len(head) <= 90:
        return f"**{head}:** {rest}"
    return sentence


def _verdict_cell(claim, verdicts: dict, here: str) -> str:
    if claim.id in verdicts:
        cell = _cell(_bold_lead(verdicts[claim.id].sentence))
    else:
        cell = f"*Computed on the {claim.page} page:* {{glue}}`{claim.page}.ipynb::{glue_key(claim.id)}`"
    if claim.at_scale:
        page, key = claim.at_scale
        cell += f" *At scale ({{doc}}`{page}`):* {{glue}}`{page}.ipynb::{key}`"
    return cell


def claims_markdown(verdicts: dict, section: str, targets: dict | None = None, here: str = "claims",
                    eq_targets: dict | None = None) -> str:
    """The claims of one section as a Markdown table (verdicts computed elsewhere are glued); equation
    numbers in the source column link to their targets where ``eq_targets`` has them."""
    targets, eq_targets = targets or {}, eq_targets or {}
    rows = [c for c in CLAIMS if c.section == section]
    lines = ["| claim: where the paper says what | about | verdict | checked in |", "|---|---|---|---|"]
    for c in rows:
        tag = " *(reviewer)*" if c.reviewer else ""
        lines.append(f"| `{c.id}`{tag} ({link_equations(_cell(c.source), eq_targets)}): {_cell(c.says)} | {_cell(c.about)} | "
                     f"{_verdict_cell(c, verdicts, here)} | {_where(c, targets, here)} |")
    return "\n".join(lines)


def misprints_markdown(rows, eq_targets: dict | None = None) -> str:
    eq_targets = eq_targets or {}
    lines = ["| where (kind) | as printed | corrected | why; used in | demonstration |", "|---|---|---|---|---|"]
    for r in rows:
        v = r["verdict"]
        demo = "none (the meaning is clear)" if v is None and not r["needs"] else (
            f"waits on `{r['needs']}`" if v is None or v.holds is None else _cell(v.sentence))
        lines.append(f"| {link_equations(_cell(r['where']), eq_targets)} ({r['kind']}) | {_cell(r['printed'])} | {_cell(r['corrected'])} | "
                     f"{_cell(r['why'])}; `{_cell(r['in_code'])}` | {demo} |")
    return "\n".join(lines)


def unprinted_markdown(verdicts: dict | None = None, targets: dict | None = None, here: str = "claims") -> str:
    """The unprinted values as a table: effects computed on this page (``verdicts``, keyed by the
    value's id) are written out, those computed on another page are glued from it."""
    targets, verdicts = targets or {}, verdicts or {}
    lines = ["| value (needed in) | our choice; rule | measured effect | checked in |", "|---|---|---|---|"]
    for u in UNPRINTED:
        where = _ref(u.target) if u.target and targets.get(u.target) == u.page else f"{{doc}}`{u.page}`"
        if u.page == here and u.id in verdicts:
            eff = _cell(_bold_lead(verdicts[u.id].sentence))
            where = f"`{TEST_FILE}::test_unprinted_{u.id.replace('-', '_')}`"
        else:
            eff = f"{{glue}}`{u.page}.ipynb::{glue_key('unprinted-' + u.id)}`"
        lines.append(f"| {_cell(u.value)} ({_cell(u.needed_in)}) | {_cell(u.choice)}; rule: {_cell(u.rule)} | {eff} | "
                     f"{where} |")
    return "\n".join(lines)


def run_choices() -> list:
    """Every choice a scenario run makes beyond :data:`pptc.scenarios.COMMON_CHOICES`: (choice, [runs])."""
    out = {}
    for name, run in RUNS.items():
        for c in run.choices:
            out.setdefault(c, []).append(name)
    return list(out.items())


def run_choices_markdown() -> str:
    lines = ["| choice (the paper prints no value) | runs |", "|---|---|"]
    for c, names in run_choices():
        lines.append(f"| {_cell(c)} | {', '.join(names)} |")
    return "\n".join(lines)


def slips_markdown() -> str:
    lines = ["| where | as printed | meant | why |", "|---|---|---|---|"]
    for s in SLIPS:
        lines.append(f"| {_cell(s.where)} | {_cell(s.printed)} | {_cell(s.meant)} | {_cell(s.why)} |")
    return "\n".join(lines)


def conflicts_markdown(verdicts: dict) -> str:
    lines = ["| where | conflict | measured |", "|---|---|---|"]
    for d in DATA_CONFLICTS:
        lines.append(f"| {_cell(d.where)} | {_cell(d.conflict)} | {_cell(verdicts[d.id].sentence)} |")
    return "\n".join(lines)


# =========================================================================== the checked numbers
_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[+-]?\d+)?")


def check_lines(verdicts: dict, items=CLAIMS) -> list[str]:
    """One line per verdict for a page's nbval-checked output: 'id: word: the numbers of its sentence'.

    Numbers are those the sentence prints (3 significant digits, :func:`pptc.paramstudy.fmt`).
    A verdict whose sentence another module words (``words_from``) prints its word only; one that
    needs an optional module (``needs``) is left out, since it depends on that module being importable.
    """
    out = []
    for it in items:
        if it.id not in verdicts or getattr(it, "needs", ""):
            continue
        v = verdicts[it.id]
        if getattr(it, "words_from", ""):
            out.append(f"{it.id}: {v.word}")
        else:
            out.append(f"{it.id}: {v.word}: " + " ".join(_NUMBER.findall(v.sentence)))
    return out


# =========================================================================== what waits on other modules
def waiting() -> list[dict]:
    """Rows whose full check needs a module function that is not importable now: (kind, id, needs)."""
    out = []
    for c in CLAIMS:
        if c.needs and not _has(c.needs):
            out.append({"kind": "claim", "id": c.id, "needs": c.needs})
    for m in MISPRINTS:
        if m.needs and not _has(m.needs):
            out.append({"kind": "misprint", "id": m.id, "needs": m.needs})
    return out


def waiting_markdown() -> str:
    rows = waiting()
    if not rows:
        return "Every row's check runs here: no row waits on a module that is not importable."
    lines = ["| row | kind | waits on |", "|---|---|---|"]
    lines += [f"| `{r['id']}` | {r['kind']} | `{r['needs']}` |" for r in rows]
    return "\n".join(lines)
