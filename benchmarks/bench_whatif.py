"""Benchmark (not a test): how long the live what-if widget takes to redraw after a slider move.

    python benchmarks/bench_whatif.py [--repeat N] [--json PATH]

For the base runs of Example 1 (fig3-variant, 0-50 s) and Example 2 (fig8, 0-25 s), the live
widget of :func:`pptc.widgets.whatif` is built as a reader gets it in Jupyter (background thread,
the live dpi and format) and each control below is moved to a few values, one move at a time:
the wall time from the move (the control's value set, as a slider release does) to the widget
idle again with the new figure and metrics shown. That is the whole per-change path: build the
run, simulate it over its horizon, compute the metrics, draw and encode the image, update the
widgets. Reports, per example, the median and the slowest move, against the target of one
second for Example 1 (issue 8). Timings depend on the machine's load: the load average is printed.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib

matplotlib.use("Agg")

from pptc.present import widgets  # noqa: E402
from pptc.paper.scenarios import RUNS  # noqa: E402

# per example: the base run and the moves (control, value); each move starts from the base values
MOVES = {
    "Example 1": ("fig3-variant", [("T", 2.0), ("T", 8.0), ("eps", 1e-3), ("g_lower", 0.3), ("sigma", 0.1),
                                   ("x0", (0.8, 0.0)), ("c", (10.0, 10.0))]),
    "Example 2": ("fig8", [("T", 1.0), ("T", 6.0), ("eps", 1e-3), ("g_lower", 0.3), ("sigma", 0.1),
                           ("x0", (0.8, 1.2, 1.1)), ("c", (10.0, 10.0, 10.0))]),
}
TARGET_S = {"Example 1": 1.0}


def move_seconds(w, control: str, value, base) -> tuple[float, str]:
    """Wall time of one move of ``control`` to ``value`` until the widget is idle; then back to ``base``."""
    t0 = time.perf_counter()
    w.set_values(**{control: value})
    if not w.wait(300):
        raise RuntimeError(f"the widget did not finish within 300 s after {control} = {value!r}")
    dt = time.perf_counter() - t0
    out = w.outcome
    verdict = out.error if out.error is not None else widgets.summary(out)["verdict"]
    w.set_values(**{control: base})
    w.wait(300)
    return dt, verdict


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="how many times to make every move (default 1)")
    ap.add_argument("--json", type=Path, help="write every number here")
    a = ap.parse_args(argv)
    if a.repeat < 1:
        ap.error(f"--repeat must be at least 1; got {a.repeat}")
    report = {"load_average": os.getloadavg(), "examples": {}}
    print(f"load average {os.getloadavg()[0]:.2f}")
    ok = True
    for ex, (name, moves) in MOVES.items():
        t0 = time.perf_counter()
        w = widgets.whatif(RUNS[name])
        w.wait(300)
        build = time.perf_counter() - t0
        base = w.values()
        times = []
        for _ in range(a.repeat):
            for control, value in moves:
                back = getattr(base, control)
                dt, verdict = move_seconds(w, control, value, back)
                times.append(dt)
                print(f"  {ex}: {control} -> {value}: {dt:.2f} s ({verdict})")
        med, worst = statistics.median(times), max(times)
        target = TARGET_S.get(ex)
        line = f"{ex} ({name}): widget built in {build:.2f} s; per move median {med:.2f} s, slowest {worst:.2f} s"
        if target is not None:
            met = med < target
            ok &= met
            line += f" (target: median under {target:g} s: {'met' if met else 'NOT met'})"
        print(line)
        report["examples"][ex] = {"run": name, "build_s": build, "moves": len(times), "median_s": med,
                                  "max_s": worst, "times_s": times}
    if a.json:
        a.json.write_text(json.dumps(report, indent=1))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
