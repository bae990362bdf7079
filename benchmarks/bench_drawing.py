"""Speed benchmark of drawing a figure of the book (a script, not a test: a timed test fails on a loaded machine).

Run from the repository root::

    python benchmarks/bench_drawing.py [--repeat N]

Simulates the runs of Fig. 9 once, then times ``pptc.present.figures.draw("fig9", results)`` with the canvas
drawn, N times, and prints the median and the range (about 1 s on a quiet 2-core machine).
"""
from __future__ import annotations

import argparse
import statistics
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pptc.paper.scenarios import FIGURES  # noqa: E402
from pptc.present import figures  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    results = {run.name: run.simulate() for run in FIGURES["fig9"].runs}
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        d = figures.draw("fig9", results)
        d.figure.canvas.draw()
        times.append(time.perf_counter() - start)
        plt.close(d.figure)
    print(f"draw fig9 (canvas drawn): median {statistics.median(times):.3f} s, "
          f"min {min(times):.3f} s, max {max(times):.3f} s over {args.repeat} runs")


if __name__ == "__main__":
    main()
