"""tools/probe_api.py: hundreds of bad and hostile inputs through the public API, none silent,
none hanging, none unclear (issue 6). The fast subset keeps every third fault-injection run."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBE = ROOT / "tools" / "probe_api.py"


def test_probe_finds_nothing_silent_hanging_or_unclear():
    # the probe limits every case itself (30 s alarm, worker killed 15 s later); the outer limit only
    # guards the test run against the probe's own machinery
    out = subprocess.run([sys.executable, str(PROBE), "--fast"], capture_output=True, text=True, timeout=600)
    last = out.stdout.strip().splitlines()[-1]
    m = re.match(r"(\d+) cases in [\d.]+ s: (.*)$", last)
    assert m, out.stdout[-2000:] + out.stderr[-2000:]
    counts = {k: int(v) for v, k in ((p.split()[-1], " ".join(p.split()[:-1])) for p in m.group(2).split(", "))}
    total = int(m.group(1))
    assert total >= 300, last
    bad = {k: counts[k] for k in ("unclear", "silent", "hang", "wrongly refused")}
    assert bad == {"unclear": 0, "silent": 0, "hang": 0, "wrongly refused": 0}, out.stdout[-6000:]
    assert counts["refused clearly"] + counts["clear status"] + counts["accepted"] == total
    assert counts["clear status"] >= 100 and counts["refused clearly"] >= 300 and counts["accepted"] >= 20
    assert out.returncode == 0, out.stdout[-3000:]


def test_probe_classifies_what_it_is_given():
    """The classifier itself: a silent acceptance, an unclear exception and a refusal without the
    value are caught (a probe that cannot fail proves nothing)."""
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import probe_api as P
    finally:
        sys.path.pop(0)

    def raise_type():
        raise TypeError("unsupported operand")

    def refuse_badly():
        raise ValueError("something is wrong")

    assert P.classify(P.Case("returns a number", "t", lambda: 1.0, "refuse", ("`T`",), "-1"))[0] == "silent"
    assert P.classify(P.Case("raw TypeError", "t", raise_type, "refuse", ("`T`",), "-1"))[0] == "unclear"
    assert P.classify(P.Case("no name", "t", refuse_badly, "refuse", ("`T`",), "-1"))[0] == "unclear"
    assert P.classify(P.Case("refused", "t", lambda: P.PPTCParams(T=-1.0), "refuse", ("`T`",), "-1.0"))[0] == \
        "refused clearly"
    assert P.classify(P.Case("accept", "t", lambda: P.PPTCParams(T=-1.0), "accept"))[0] == "wrongly refused"
    ok = P.classify(P.Case("ok run where a status was due", "t", lambda: P.run(t_final=0.2), "status", ("f_1",)))
    assert ok[0] == "silent"
