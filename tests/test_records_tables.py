"""The comparison tables and verdicts as written (pptc.comparisons): marks and sentences.

A metric of a run that stopped before its t_final is never shown like one of a complete run;
"not run" (``-``) and "not defined" (``n/a``) differ, with a legend; every verdict is a sentence
with its numbers that names the runs compared.
"""
import re
import warnings

import pytest

from pptc.comparisons import MARK_LEGEND, comparison_table, table_markdown, verdict_sentence, verdicts
from pptc.scenarios import FIGURES


@pytest.fixture(scope="module")
def fig6():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = {r.name: r.simulate() for r in FIGURES["fig6"].runs}
    return results


@pytest.fixture(scope="module")
def fig4():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = {r.name: r.simulate() for r in FIGURES["fig4"].runs}
    return results


def _row(**kw):
    row = {"run": "r", "controller": "pptc", "status": "ok", "settling_time": 0.5, "max_abs_e1_after_T": 0.01,
           "abs_u0": 12.0, "peak_abs_u_0_01": 12.0, "energy": 79.6, "min_margin": [0.5, None], "has_data": True,
           "complete": True, "horizon": [0.0, 50.0], "tracks": True}
    row.update(kw)
    return row


def _cells(md, run):
    line = next(ln for ln in md.splitlines() if ln.startswith(f"| {run} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_marks_truncated_no_data_and_undefined():
    rows = [_row(run="full"),
            _row(run="cut", status="boundary", complete=False, horizon=[0.0, 8.49e-6], settling_time=None,
                 max_abs_e1_after_T=None, energy=71.0, min_margin=[1.1, 6.5e-7], tracks=None),
            _row(run="never", status="infeasible", has_data=False, complete=False, horizon=[0.0, 0.0],
                 settling_time=None, max_abs_e1_after_T=None, abs_u0=None, peak_abs_u_0_01=None, energy=None,
                 min_margin=[None, None], tracks=None)]
    md = table_markdown(rows)
    full, cut, never = _cells(md, "full"), _cells(md, "cut"), _cells(md, "never")
    assert full[3:6] == ["yes", "[0, 50]", "0.5"] and full[9] == "79.6" and full[10] == "0.5, n/a"
    assert cut[4] == "[0, 8.49e-06] only"
    assert cut[9] == "[71]" and cut[10] == "[1.1], [6.5e-07]"  # truncated: bracketed, never bare
    assert cut[5] == "n/a" and cut[3] == "n/a"  # no settling time, no verdict for a truncated run
    assert set(never[3:10]) == {"-"} and never[10] == "-, -"  # not run
    assert md.rstrip().endswith(MARK_LEGEND)
    # no number of the truncated run stands bare in a metric column
    for c in cut[5:]:
        assert not re.fullmatch(r"[-+0-9.e]+(, [-+0-9.e]+)*", c), c


def test_fig6_table_marks_the_runs_that_stopped(fig6):
    """Fig. 6 has runs stopped at a boundary within 1e-5 s (energy 71 beside complete runs' 79.6)."""
    rows = comparison_table(FIGURES["fig6"], fig6)
    md = table_markdown(rows)
    seen = set()
    for r in rows:
        cells = _cells(md, r["run"])
        res = fig6[r["run"]]
        # the metrics of a stopped run cover its samples up to the last one whose signals are finite
        assert r["horizon"][0] == 0.0 and r["horizon"][1] <= res.t_final and r["status"] == res.status
        assert res.status != "ok" or r["horizon"] == [0.0, res.t_final]
        if res.status == "infeasible":
            assert r["has_data"] is False and r["complete"] is False and cells[4] == "-" and cells[9] == "-"
            seen.add("infeasible")
        elif res.status == "boundary":
            assert r["complete"] is False and r["tracks"] is None and cells[3] == "n/a"
            assert cells[4].endswith(" only")
            for c in cells[5:]:  # every number of the truncated run is bracketed
                for part in c.split(", "):
                    assert part == "n/a" or (part.startswith("[") and part.endswith("]")), (r["run"], c)
            seen.add("boundary")
        else:
            assert r["complete"] is True and r["tracks"] is True and cells[3] == "yes"
            assert cells[4] == f"[0, {res.t_final:.4g}]" and not cells[9].startswith("[")
            seen.add("ok")
    assert seen == {"infeasible", "boundary", "ok"}
    cut = _cells(md, "fig6-case2-boxA")
    assert cut[9] == "[71]"  # the example: no longer a bare 71 beside 79.6


def test_fig4_verdicts_are_sentences_with_numbers_and_runs(fig4):
    vs = verdicts("fig4", fig4)
    assert vs and all(isinstance(v["sentence"], str) for v in vs)
    track = vs[0]
    s = track["sentence"]
    assert s.startswith("Holds: the proposed scheme (run fig4-unconstrained) tracks within ")
    e = track["numbers"]["max_abs_e1_after_T"]
    assert f"{e['proposed']:.3g}" in s and f"{e['ref47']:.3g}" in s and "run fig4-ref47" in s
    u0 = vs[1]["sentence"]
    assert u0.startswith("Does not hold: the proposed scheme's |u(0)| = ") and "times [47]'s" in u0
    assert "(run fig4-unconstrained)" in u0 and "(run fig4-ref47)" in u0
    for v in vs:
        assert "{" not in v["sentence"] and verdict_sentence(v) == v["sentence"]


def test_fig6_verdicts_say_which_run_ended_how(fig6):
    vs = verdicts("fig6", fig6)
    assert vs[0]["sentence"].startswith("Holds: [20] works from case 1, inside the constraints: run "
                                        "fig6-case1-ref20-boxA ends ok")
    assert "run fig6-case2-ref20-boxB ends infeasible" in vs[1]["sentence"]
    s = vs[2]["sentence"]
    assert s.startswith("Holds only with a deferred start of the constraints (Remark 9(3)):")
    assert "with its constraints from t = 1 (run fig6-case2-deferred-boxB ends ok" in s
    assert "not with them from t = 0 (run fig6-case2-boxA ends boundary at t = " in s


def test_a_verdict_without_a_sentence_still_reads_as_one():
    assert verdict_sentence({"claim": "x is small", "holds": False, "against": "r"}) == \
        "Does not hold: x is small (against r)."


def test_written_table_and_json_carry_the_sentences(tmp_path):
    import json

    import matplotlib

    matplotlib.use("Agg")
    from pptc.__main__ import reproduce_figure

    reproduce_figure("fig11", tmp_path)
    md = (tmp_path / "fig11_table.md").read_text()
    rec = json.loads((tmp_path / "fig11.json").read_text())
    assert rec["verdicts"] and all(v["sentence"] for v in rec["verdicts"])
    for v in rec["verdicts"]:
        assert f"- {v['sentence']}" in md
    assert "{" not in md and "}" not in md  # no dict repr
    assert MARK_LEGEND in md
    assert all("tracks" in r and "horizon" in r and "complete" in r for r in rec["comparison_table"])
