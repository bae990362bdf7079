"""The README's own-system example runs as printed there and does what it says."""
import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_fourth_order_example_runs_and_keeps_its_funnel(capsys):
    text = README.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    code = next(b for b in blocks if "HighOrderSystem" in b)
    assert len([ln for ln in code.splitlines() if ln.strip()]) <= 14  # "in ten lines", give or take imports
    ns = {}
    exec(compile(code, str(README), "exec"), ns)
    res = ns["res"]
    assert ns["plant"].n == 4
    assert res.status == "ok", res.message
    m = res.metrics()
    assert m["min_margin"][0] > 0  # e_1 stayed inside the funnel
    assert m["min_margin"][1:] == [None, None, None]
