"""Run by run: does every cell the book's run tables print stay the same at 1000x tighter tolerances?

Every run of every figure of the paper (pptc.scenarios.FIGURES) is simulated twice: at the default solver
tolerances and at rtol 1e-9, atol 1e-11 (what PPTC_TOL_SCALE=1e-3 gives). Each run's table cells (status,
tracks, settling time, max |e_1| after T, the margins, |u(0)|, peak |u|, energy, horizon: the 3 significant
digits of pptc.comparisons' cells, as the book prints them) are compared, and every cell that differs is
listed with both values.

    .venv/bin/python tools/converged_runs.py [--out converged.md]

Exit status 0 when no cell moves, 1 otherwise. Used for the closing note of issue 11 and by a reader who
wants the table run by run (./run.sh converged checks the pages themselves).
"""
from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.pop("PPTC_TOL_SCALE", None)  # the default solve is the book's; the tight one sets its own tolerances

from pptc.paper.comparisons import horizon_cell, metric_cell, status_cell, tracks_cell, u0_cell  # noqa: E402
from pptc.present.figures import simulate_run  # noqa: E402
from pptc.present.pages import run_row  # noqa: E402
from pptc.paper.scenarios import FIGURES  # noqa: E402
from pptc.sim.simulate import DEFAULT_ATOL, DEFAULT_RTOL  # noqa: E402

TIGHT = 1e-3  # the factor of the tight solve's tolerances


def cells(run, res) -> dict:
    row = run_row(run, res)
    out = {"status": status_cell(row["status"], row["t_end"]), "tracks": tracks_cell(row),
           "settling time": metric_cell(row["settling_time"], row),
           "max |e_1| after T": metric_cell(row["max_abs_e1_after_T"], row),
           "|u(0)|": u0_cell(row, row["abs_u0"]), "peak |u|": metric_cell(row["peak_abs_u"], row),
           "energy": metric_cell(row["energy"], row), "horizon": horizon_cell(row)}
    for i, v in enumerate(row["margins"]):
        out[f"margin {i + 1}"] = metric_cell(v, row)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="also write the table (Markdown) here")
    args = ap.parse_args(argv)
    seen, lines, moved, total = set(), [], 0, 0
    start = time.perf_counter()
    lines.append(f"| run | cells | moved at rtol {DEFAULT_RTOL * TIGHT:g}, atol {DEFAULT_ATOL * TIGHT:g} "
                 "(default -> tight) |")
    lines.append("|---|---|---|")
    for fig in FIGURES.values():
        for run in fig.runs:
            if run.name in seen:
                continue
            seen.add(run.name)
            base = cells(run, simulate_run(run))
            tight = cells(run, simulate_run(run, rtol=DEFAULT_RTOL * TIGHT, atol=DEFAULT_ATOL * TIGHT))
            diff = [f"{k}: {base[k]} -> {tight.get(k)}" for k in base if base[k] != tight.get(k)]
            total += len(base)
            moved += len(diff)
            lines.append(f"| `{run.name}` | {len(base)} | {'; '.join(diff) or 'none'} |")
            print(lines[-1], flush=True)
    summary = (f"{len(seen)} runs, {total} cells, {moved} moved at 1000x tighter tolerances "
               f"({time.perf_counter() - start:.0f} s)")
    print(summary)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write("\n".join(lines + ["", summary, ""]))
    return 0 if moved == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
