"""Typed results (issue 13 phase 2): a status is a Status, every result that is not ok carries a Culprit whose
fields say what its message says, the message is rendered from the culprit, and no module of pptc/ parses a
message back (a check over the source that can fail: it is shown failing on a planted case)."""
from __future__ import annotations

import ast
import csv
import io
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from pptc import simulate
from pptc.paper.scenarios import RUNS
from pptc.sim.simulate import CULPRIT_KINDS, Culprit, SimulationResult, Status, failed_result
from test_robust_faults import TARGETS, X0, ctrl

PPTC_DIR = Path(__file__).resolve().parents[1] / "pptc"


# --------------------------------------------------------------------------- Status
def test_a_status_is_a_status_that_prints_as_its_plain_value():
    res = RUNS["fig7-case4"].simulate()  # 0.1 s of work
    assert isinstance(res.status, Status) and res.status is Status.OK
    assert res.status == "ok" and res.status in ("ok",) and res.success
    assert f"{res.status}" == str(res.status) == "ok" and f"[{res.status:>4}]" == "[  ok]" and "%s" % res.status == "ok"
    assert json.dumps({"status": res.status}) == '{"status": "ok"}'
    buf = io.StringIO()
    csv.writer(buf).writerow([res.status, Status.BOUNDARY])
    assert buf.getvalue().strip() == "ok,boundary"
    res.status = "failed"  # however it is set, it is a Status
    assert res.status is Status.FAILED
    with pytest.raises(ValueError):
        res.status = "fine"
    assert [s.value for s in Status] == ["ok", "boundary", "infeasible", "failed"]


def test_a_culprit_refuses_an_unknown_kind():
    with pytest.raises(ValueError, match="`kind` must be one of"):
        Culprit("went_wrong", "f_1", "f_1 went wrong")
    assert Culprit("escape", "x_2", "x_2 left", state=1).state_name == "x_2"
    assert Culprit("reached_boundary", "boundary", "s", state=0).state_name == "e_1"


# --------------------------------------------------------------------------- culprit fields match the message
def _fields_match_message(res):
    """The culprit of a result that is not ok, checked against its message (what the message says first)."""
    c, msg = res.culprit, res.message
    assert isinstance(c, Culprit) and c.kind in CULPRIT_KINDS, (c, msg)
    assert msg.startswith(c.sentence) or msg.startswith(c.sentence.rstrip(".")), (c.sentence, msg)
    s = None if c.state is None else c.state + 1
    if c.kind in ("reached_boundary", "boundary_unfollowed"):
        assert res.status == "boundary" and c.function == "boundary"
        assert msg.startswith(f"state {s} ({c.state_name}) reached its stretched boundary at t = {c.time:.3g} s")
        assert c.time == pytest.approx(res.t_final)
        if c.kind == "reached_boundary":
            assert f"(mapping margin Hm_{s} = {max(c.value, 0.0):.1g})" in msg
        else:
            assert "the solver could not follow it further" in msg and c.value < 1e-2
    elif c.kind == "outside_at_start":
        assert res.status == "infeasible" and c.time == 0.0
        assert msg.startswith(f"state {s}: eta_{s}(0) = ") and msg.endswith(f"by {c.value:.6g}.")
    elif c.kind == "boundary_not_positive":
        assert res.status == "infeasible" and c.function in (f"L_{s}", f"H_{s}")
        assert msg.startswith(f"state {s}: the boundary {c.function}(0) = {c.value:.6g} is not positive")
    elif c.kind == "escape":
        assert msg.startswith(f"{c.function} left every bound") and f"at t = {c.time:.6g} s" in msg
    elif c.kind == "not_positive":
        assert msg.startswith(f"{c.function}(x) = {c.value:.6g} is not positive at t = {c.time:.6g} s")
    elif c.kind in ("raised", "bad_value"):
        assert f"t = {c.time:.6g} s" in msg
        if c.function[:2] in ("f_", "g_"):
            assert msg.startswith(f"{c.function} ") and f"x = [" in msg and c.state == int(c.function[2:]) - 1
        if c.kind == "raised":
            assert f"raised {c.error}" in msg
        elif c.value is not None:  # "returned inf", or the pair "returned (inf, 0.74)" of a checked rate
            assert f"returned {c.value!r}" in msg or (f"returned (" in msg and repr(c.value) in msg), msg
    elif c.kind == "solver_failed":
        assert msg.startswith("solver failed on") and c.function == "solver"
    return c


def test_every_result_of_the_scenarios_that_is_not_ok_has_a_culprit_matching_its_message():
    seen = set()
    for name, run in RUNS.items():
        res = run.simulate()
        if res.status == "ok":
            assert res.culprit is None, name
            continue
        seen.add(_fields_match_message(res).kind)
    # the book's runs end at a boundary (met, or not followed by the solver) or cannot start (both ways)
    assert {"reached_boundary", "boundary_unfollowed", "outside_at_start", "boundary_not_positive"} <= seen


@pytest.mark.parametrize("when", ["t0", "mid"])
@pytest.mark.parametrize("kind", ["inf", "RuntimeError"])
@pytest.mark.parametrize("target", ["f_1", "g_2", "y_d", "L_1 rate", "H_1"])
def test_a_user_fault_has_a_culprit_naming_the_function(target, kind, when):
    make, _ = TARGETS[target]
    res = simulate(make(kind, when), X0, 3.0)
    assert res.status == "failed"
    c = _fields_match_message(res)
    assert c.kind == ("raised" if kind == "RuntimeError" else "bad_value")
    assert c.function == target.split()[0]
    if kind == "inf":  # a returned value says whether it is the rate; a raising pair (value, rate) does not
        assert c.value == math.inf and c.rate == target.endswith("rate")
    if when == "t0":
        assert c.time == 0.0


def test_a_negative_g_and_an_escape_have_their_culprits():
    from test_robust_faults import F1, G1, G2

    res = simulate(ctrl(g=(lambda x: -1.0, G2)), X0, 1.0)
    c = _fields_match_message(res)
    assert (c.kind, c.function, c.state, c.value, c.time) == ("not_positive", "g_1", 0, -1.0, 0.0)
    # g_2 = 1e-9 (and a design g_lower to match): the law's u is huge and x_2 escapes at once, unconstrained
    from pptc import EXAMPLE1_REFERENCE, PPTC, HighOrderSystem, PPTCParams, unconstrained

    c = PPTC(HighOrderSystem((F1, lambda x: 10 * x[1] ** 3), (G1, lambda x: 1e-9), (1, 3)),
             PPTCParams(T=1.0, g_lower=1e-9), [unconstrained(), unconstrained()], EXAMPLE1_REFERENCE)
    res = simulate(c, (0.5, 1.0), 1.0)
    c = _fields_match_message(res)
    assert res.status == "failed" and (c.kind, c.function, c.state, c.value) == ("escape", "x_2", 1, 1e6)


def test_failed_result_is_the_one_builder_of_a_result_that_ends_at_t0():
    res = failed_result([0.5, 0.0], "the simulation raised ZeroDivisionError: x", T=2, run="mine")
    assert res.status is Status.FAILED and res.culprit.kind == "raised" and res.culprit.function == "simulation"
    assert res.T == 2.0 and res.run == "mine" and res.t_final == 0.0 and np.isnan(res.u[0])
    c = ctrl()
    res = failed_result(X0, "why", controller=c, status="infeasible",
                        culprit=Culprit("outside_at_start", "boundary", "why", state=0, time=0.0, value=1.0))
    assert res.status == "infeasible" and res.T == 1.0 and res.intervals == [[[0.0, None]], []]
    assert np.isfinite(res.u[0])  # the signals at x0 are recomputed by the law


def test_the_run_fields_are_typed_and_written_once():
    res = RUNS["fig7-case4"].simulate()
    run = RUNS["fig7-case4"]
    assert res.T == float(run.params.T) and res.t_requested == float(run.t_final) and res.run == "fig7-case4"
    assert res.tolerance == run.tolerance and isinstance(res.intervals, list)
    assert not hasattr(SimulationResult, "meta") and not hasattr(res, "meta")


# --------------------------------------------------------------------------- no message is parsed back
# the calls that read something out of a text (re.sub, which rewrites a message for display, as
# pptc.present.figures._short drops its "(mapping margin ...)" clause for a caption, reads no fact from it)
_PARSERS = {"search", "match", "fullmatch", "findall", "finditer", "split"}


def _message_parsing(tree):
    """(line, what) of every place that reads facts out of a result's message: a call of re.* (or of a compiled
    pattern's method) on an expression naming ``message``, a ``... in x.message`` test, x.message.startswith /
    endswith / split / find / index."""
    def names_message(node):
        return any((isinstance(n, ast.Attribute) and n.attr == "message") or (isinstance(n, ast.Name) and n.id in
                   ("message", "msg")) or (isinstance(n, ast.Subscript) and isinstance(n.slice, ast.Constant) and
                                            n.slice.value == "message") for n in ast.walk(node))

    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            f = node.func
            if f.attr in _PARSERS and isinstance(f.value, ast.Name) and f.value.id == "re":
                if any(names_message(a) for a in node.args[1:]):
                    out.append((node.lineno, f"re.{f.attr} on a message"))
            elif f.attr in _PARSERS - {"split"} and not (isinstance(f.value, ast.Name) and f.value.id == "re"):
                if any(names_message(a) for a in node.args) and isinstance(f.value, (ast.Name, ast.Attribute)) \
                        and not names_message(f.value):
                    out.append((node.lineno, f"a pattern's .{f.attr} on a message"))
            if f.attr in ("startswith", "endswith", "find", "index") and isinstance(f.value, ast.Attribute) \
                    and f.value.attr == "message":
                out.append((node.lineno, f".message.{f.attr}"))
        if isinstance(node, ast.Compare) and any(isinstance(op, (ast.In, ast.NotIn)) for op in node.ops):
            if any(isinstance(c, ast.Attribute) and c.attr == "message" for c in node.comparators):
                out.append((node.lineno, "... in x.message"))
    return out


def _scan(root: Path):
    bad = []
    for p in sorted(root.rglob("*.py")):
        for line, what in _message_parsing(ast.parse(p.read_text(), str(p))):
            bad.append(f"{p.relative_to(root.parent)}:{line}: {what}")
    return bad


def test_no_module_of_pptc_parses_a_message():
    assert _scan(PPTC_DIR) == []


@pytest.mark.parametrize("planted", [
    "import re\ndef f(res):\n    return re.search(r'state (\\d+)', res.message)\n",
    "import re\nRX = re.compile('x')\ndef f(row):\n    return RX.search(row['message'])\n",
    "def f(res):\n    return 'reached' in res.message\n",
    "def f(res):\n    return res.message.startswith('solver failed')\n",
])
def test_the_check_fails_on_a_planted_parse(tmp_path, planted):
    copy = tmp_path / "pptc"
    shutil.copytree(PPTC_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert _scan(copy) == []
    (copy / "sim" / "planted.py").write_text(planted)
    found = _scan(copy)
    assert len(found) == 1 and found[0].startswith("pptc/sim/planted.py:"), found
