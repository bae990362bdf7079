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
    # what the README says it prints, and the two g_lower values it says fail. 3 significant digits of numbers
    # known far better: max |e_1| after T = 0.01328141 at rtol 1e-9 and 1e-10, 0.01328150-0.01328157 at 0.9e-6 to
    # 1.1e-6 (the printed 0.0133 holds from 0.01325 to 0.01335); with g_lower = 0.5, 0.1580597 (1.5e-7 apart at
    # these tolerances); with 0.05 the run fails at t = 3.0593e-6 s at each of them
    verdict = res.metrics(tol=0.025)["verdict"]
    assert verdict == "ok; tracks: max |e_1| after T = 0.0133 <= 0.025", verdict
    assert "0.0133" in text and "0.158" in text
    from dataclasses import replace

    ctrl = ns["ctrl"]
    for g_lower, expect in ((0.5, "ok; does NOT track: max |e_1| after T = 0.158"), (0.05, "failed at t = ")):
        other = ns["pptc"].PPTC(ctrl.system, replace(ctrl.params, g_lower=g_lower), ctrl.constraints, ctrl.reference)
        r = ns["pptc"].simulate(other, x0=[0.5, 0.0, 0.0, 0.0], t_final=10.0)
        v = r.metrics(tol=0.025)["verdict"]
        assert v.startswith(expect), (g_lower, v)
        if g_lower == 0.05:
            assert r.t_final < 1e-4  # "within microseconds"
