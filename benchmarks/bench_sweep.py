"""Throughput benchmark of pptc.sweeps (a script, not a test).

Run from the repository root::

    python benchmarks/bench_sweep.py [--samples 1000] [--workers 1 2] [--json out.json]

Runs the same sweep -- ``--samples`` initial states of Example 1 drawn in the box
[-8, 8] x [-6, 6] from seed 1, the funnel of Fig. 7 from t = 2 (run fig7-case1), the printed
T = 4 s, each run to T + 10 s -- once per worker count, each into a fresh table in a temporary
folder (so nothing is resumed), and reports per worker count: the wall time, runs per second,
the speed-up over the first count and the parallel efficiency (speed-up / workers), with the
targets of issue 8 (1,000 runs in under 120 s with 2 workers; at least 1.8x from 1 to 2
workers). One worker runs in the calling process; more are joblib (loky) processes, whose
start (about a second, importing scipy and pptc) is included in the wall time, as a user sees
it; the time of the first chunk is printed so that it can be told apart.

The load average before each measurement is printed: the machine is shared, and another
process's load shows directly in the wall times (the summed CPU time of the runs is printed too).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

from pptc.studies.sweeps import SweepSpec, run_sweep, source_hash

BASE = "fig7-case1"
BOX = ((-8.0, 8.0), (-6.0, 6.0))
TARGETS = {"wall_1000_runs_2_workers_s": 120.0, "speedup_1_to_2": 1.8}


def spec(samples: int, after_T: float, seed: int) -> SweepSpec:
    return SweepSpec(BASE, grid={"T": (4.0,)}, x0_box=BOX, samples=samples, seed=seed, after_T=after_T,
                     label="bench-sweep")


def measure(sp: SweepSpec, workers: int, folder: Path) -> dict:
    load = os.getloadavg()
    out = folder / f"w{workers}.csv"
    first = []
    t0 = time.perf_counter()
    c0 = time.process_time()
    tab = run_sweep(sp, out, workers=workers, progress=False, fresh=True,
                    on_chunk=lambda rows: first.append(time.perf_counter() - t0) if not first else None)
    wall = time.perf_counter() - t0
    cpu_main = time.process_time() - c0
    runs = len(tab)
    walls = [r["wall_time_s"] for r in tab.rows]
    return {"workers": workers, "runs": runs, "wall_s": wall, "runs_per_s": runs / wall,
            "first_chunk_s": first[0] if first else None, "sum_run_wall_s": sum(walls),
            "median_run_wall_s": statistics.median(walls), "main_process_cpu_s": cpu_main,
            "statuses": tab.status_counts(), "load_before": list(load), "load_after": list(os.getloadavg())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=1000, help="initial states (runs) per measurement (default 1000)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts to measure (default 1 2)")
    ap.add_argument("--after-T", type=float, default=10.0, help="horizon after T, s (default 10)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", metavar="PATH", help="write every number to PATH")
    args = ap.parse_args(argv)
    sp = spec(args.samples, args.after_T, args.seed)
    print(f"bench_sweep: {sp.n_points} runs of {BASE} (Example 1, funnel from t = 2), x0 uniform in "
          f"[-8, 8] x [-6, 6] from seed {args.seed}, T = 4 s, horizon T + {args.after_T:g} s; {os.cpu_count()} CPUs; "
          f"pptc source {source_hash()[:12]}", flush=True)
    results = []
    with tempfile.TemporaryDirectory(prefix="pptc-bench-sweep-") as tmp:
        for w in args.workers:
            r = measure(sp, w, Path(tmp))
            results.append(r)
            base = results[0]
            r["speedup"] = r["runs_per_s"] / base["runs_per_s"] * (1 if base["workers"] == 1 else base["workers"])
            r["efficiency"] = r["speedup"] / w
            print(f"  {w} worker{'s' if w > 1 else ' '}: {r['runs']} runs in {r['wall_s']:.1f} s = "
                  f"{r['runs_per_s']:.2f} runs/s (first chunk after {r['first_chunk_s']:.2f} s; median run "
                  f"{r['median_run_wall_s'] * 1e3:.0f} ms, runs summed {r['sum_run_wall_s']:.1f} s); speed-up "
                  f"{r['speedup']:.2f}x, efficiency {100 * r['efficiency']:.0f}%; statuses {r['statuses']}; load "
                  f"average before {r['load_before'][0]:.2f} (1 min), {r['load_before'][1]:.2f} (5 min)", flush=True)
    two = next((r for r in results if r["workers"] == 2), None)
    one = next((r for r in results if r["workers"] == 1), None)
    if two is not None:
        t1000 = two["wall_s"] * 1000 / two["runs"]
        print(f"  target: 1,000 runs with 2 workers in under {TARGETS['wall_1000_runs_2_workers_s']:.0f} s: "
              f"{t1000:.1f} s {'(met)' if t1000 < TARGETS['wall_1000_runs_2_workers_s'] else '(NOT met)'}")
        if one is not None:
            s = two["runs_per_s"] / one["runs_per_s"]
            print(f"  target: at least {TARGETS['speedup_1_to_2']}x from 1 to 2 workers: {s:.2f}x "
                  f"{'(met)' if s >= TARGETS['speedup_1_to_2'] else '(NOT met)'}")
    if args.json:
        doc = {"base": BASE, "box": BOX, "seed": args.seed, "after_T": args.after_T, "samples": args.samples,
               "results": results, "targets": TARGETS, "python": platform.python_version(), "cpus": os.cpu_count(),
               "source_hash": source_hash()}
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
