"""Speed benchmark of the PPTC simulator (a script, not a test).

Run from the repository root::

    python benchmarks/bench_speed.py [--repeat N] [--json out.json] [--skip-reproduce]

Measures, for one Example 1 run (0-50 s, intermittent constraints) and one Example 2 run
(0-25 s), each picked as the first candidate below whose status is 'ok':

* the median wall time of the library's ``pptc.simulate.simulate`` (default solver settings),
  against the targets (Example 1 <= 0.25 s, Example 2 <= 0.5 s);
* the median wall time of the same closed loop as a ``control.NonlinearIOSystem``
  (``pptc.interop.simulate_iosys``, i.e. ``control.input_output_response``, same method and
  tolerances, no restarts), and the ratio of the two;
* the accuracy of the default run against a tight solve (rtol 1e-10, atol 1e-12): max |y diff|
  on the common samples (target 1e-5);
* the cost of one right-hand-side call (controller.law + system.rhs) in microseconds, and the
  number of right-hand-side evaluations of the default run;
* the total wall time of ``python -m pptc reproduce all`` if that command exists (target 60 s).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from pptc.sim.interop import simulate_iosys
from pptc.paper.scenarios import RUNS
from pptc.sim.simulate import simulate

# The first run of each list whose library status is 'ok' is benchmarked. The first entry is
# the run the targets were set for; the others are fall-backs of the same example and horizon.
EX1_CANDIDATES = ("fig3-variant", "fig5-variant", "fig6-case1-variant")  # Example 1, 0-50 s
EX2_CANDIDATES = ("fig8", "fig10", "fig12", "fig11-outside-variant")  # Example 2, 0-25 s
TARGETS = {"ex1_run_s": 0.25, "ex2_run_s": 0.5, "accuracy_max_dy": 1e-5, "reproduce_all_s": 60.0}
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
REPRODUCE_TIMEOUT_S = 1800


_CPU = {}  # median CPU time of the last _median_time call, by label


def _median_time(fn, repeat, label=None):
    """Median wall time of fn() over `repeat` calls (and, under `label`, the median CPU time)."""
    times, cpu, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    if label:
        _CPU[label] = statistics.median(cpu)
    return statistics.median(times), out


def _pick(candidates):
    """(name, first result) of the first candidate whose status is 'ok', else of the first."""
    tried = []
    for name in candidates:
        if name not in RUNS:
            tried.append(f"{name}: not in RUNS")
            continue
        run = RUNS[name]
        res = simulate(run.build(), run.x0, run.t_final)
        tried.append(f"{name}: {res.status}")
        if res.status == "ok":
            return name, tried
    return candidates[0], tried


def _rhs_cost_us(ctrl, res, n_calls=20000):
    """Microseconds per controller.law + system.rhs call, over states of the run."""
    n = ctrl.n
    idx = np.linspace(0, res.t.size - 1, min(200, res.t.size)).astype(int)
    pts = [(float(res.t[k]), res.x[:, k].copy(), res.theta[:, k].copy()) for k in idx]
    law, rhs = ctrl.law, ctrl.system.rhs
    reps = max(1, n_calls // len(pts))
    t0 = time.perf_counter()
    for _ in range(reps):
        for t, x, th in pts:
            u, dth = law(t, x, th)
            rhs(x, u)
    dt = time.perf_counter() - t0
    return 1e6 * dt / (reps * len(pts)), n


def bench_run(name, repeat):
    run = RUNS[name]
    ctrl = run.build()
    wall, res = _median_time(lambda: simulate(ctrl, run.x0, run.t_final), repeat, "lib")
    out = {"run": name, "status": res.status, "message": res.message, "t_final": run.t_final,
           "t_reached": float(res.t_final), "lib_median_s": wall, "lib_median_cpu_s": _CPU["lib"],
           "nfev": int(res.nfev),
           "lib_us_per_nfev": 1e6 * wall / max(1, res.nfev)}
    # the same closed loop as a control.NonlinearIOSystem (no restarts, no event)
    horizon = run.t_final if res.status == "ok" else max(0.01, float(res.t_final) - 0.1)
    out["iosys_horizon"] = horizon
    calls = [0]
    law = ctrl.law

    def counting_law(*a, **k):
        calls[0] += 1
        return law(*a, **k)

    ctrl_count = run.build()
    ctrl_count.law = counting_law  # instance attribute: closed_loop_iosys picks it up

    def iosys_once():
        calls[0] = 0
        try:
            simulate_iosys(ctrl_count, run.x0, horizon)
            return "ok"
        except RuntimeError as exc:
            return f"failed: {exc}"

    iwall, istatus = _median_time(iosys_once, repeat)
    out.update({"iosys_median_s": iwall, "iosys_status": istatus, "iosys_law_calls": calls[0]})
    if horizon != run.t_final:
        lib_h, _ = _median_time(lambda: simulate(ctrl, run.x0, horizon), repeat)
        out["lib_median_s_on_iosys_horizon"] = lib_h
        out["ratio_iosys_over_lib"] = iwall / lib_h
    else:
        out["ratio_iosys_over_lib"] = iwall / wall
    # accuracy: default settings against a tight solve, on the common samples
    tight = simulate(ctrl, run.x0, run.t_final, **TIGHT)
    m = min(res.t.size, tight.t.size)
    assert np.allclose(res.t[:m], tight.t[:m], atol=1e-9)
    out.update({"tight_status": tight.status, "tight_nfev": int(tight.nfev),
                "accuracy_max_dy": float(np.max(np.abs(res.x[0, :m] - tight.x[0, :m]))),
                "accuracy_max_du": float(np.max(np.abs(res.u[:m] - tight.u[:m]))),
                "accuracy_t_common": float(res.t[m - 1])})
    out["rhs_us"], _ = _rhs_cost_us(ctrl, res)
    return out


def bench_reproduce():
    """Total wall time of `python -m pptc reproduce all`, or None with the reason."""
    try:
        probe = subprocess.run([sys.executable, "-m", "pptc", "--help"], capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return None, "`python -m pptc --help` did not answer within 120 s"
    if probe.returncode != 0 or "reproduce" not in (probe.stdout + probe.stderr):
        return None, "`python -m pptc reproduce` does not exist (yet): skipped"
    sub = subprocess.run([sys.executable, "-m", "pptc", "reproduce", "--help"], capture_output=True, text=True,
                         timeout=120).stdout
    with tempfile.TemporaryDirectory() as tmp:  # run elsewhere: outputs stay out of the repo
        cmd = [sys.executable, "-m", "pptc", "reproduce", "all"]
        cmd += ["--out", os.path.join(tmp, "out")] if "--out" in sub else []
        cmd += ["--no-progress"] if "--no-progress" in sub else []
        t0 = time.perf_counter()
        try:
            p = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, timeout=REPRODUCE_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            return None, f"`python -m pptc reproduce all` exceeded {REPRODUCE_TIMEOUT_S} s"
        wall = time.perf_counter() - t0
    if p.returncode != 0:
        return wall, f"exit code {p.returncode}: {(p.stderr or p.stdout).strip().splitlines()[-1:]}"
    return wall, "ok"


def _fmt(v, unit=""):
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    if abs(v) >= 1e-3 and abs(v) < 1e5:
        return f"{v:.4g}{unit}"
    return f"{v:.3g}{unit}"


def _check(v, target):
    if v is None or target is None:
        return ""
    return "PASS" if v <= target else "MISS"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed repetitions per measurement (median); default 3")
    ap.add_argument("--json", default=None, help="write the numbers as JSON to this path")
    ap.add_argument("--skip-reproduce", action="store_true", help="do not time `python -m pptc reproduce all`")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error(f"--repeat must be a positive integer; got --repeat={args.repeat}.")

    report = {"python": platform.python_version(), "machine": platform.machine(), "repeat": args.repeat,
              "targets": TARGETS}
    rows = []
    for key, cands in (("ex1", EX1_CANDIDATES), ("ex2", EX2_CANDIDATES)):
        name, tried = _pick(cands)
        note = "" if name == cands[0] else f" (fall-back: {cands[0]} not ok)"
        print(f"[{key}] candidates: {'; '.join(tried)} -> benchmarking {name}{note}", flush=True)
        r = bench_run(name, args.repeat)
        r["candidates"] = tried
        report[key] = r
        tgt = TARGETS[f"{key}_run_s"]
        lab = f"{key.upper()} {name} [{r['status']}]"
        rows += [
            (f"{lab}: simulate() median wall", _fmt(r["lib_median_s"], " s"), f"<= {tgt} s",
             _check(r["lib_median_s"], tgt)),
            (f"{lab}: simulate() median CPU time", _fmt(r["lib_median_cpu_s"], " s"), "", "(less load-sensitive)"),
            (f"{lab}: RHS evaluations (nfev)", str(r["nfev"]), "", ""),
            (f"{lab}: wall / nfev", _fmt(r["lib_us_per_nfev"], " us"), "", ""),
            (f"{lab}: one law+rhs call", _fmt(r["rhs_us"], " us"), "", ""),
            (f"{lab}: iosys (control) median wall, 0-{r['iosys_horizon']:g} s", _fmt(r["iosys_median_s"], " s"),
             "", r["iosys_status"][:40]),
            (f"{lab}: ratio iosys / simulate()", _fmt(r["ratio_iosys_over_lib"]), "", ""),
            (f"{lab}: max |y - y_tight| (rtol 1e-10)", _fmt(r["accuracy_max_dy"]), f"<= {TARGETS['accuracy_max_dy']:g}",
             _check(r["accuracy_max_dy"], TARGETS["accuracy_max_dy"])),
        ]
        if r["status"] != "ok":
            rows.append((f"{lab}: NOTE", f"stopped at t = {r['t_reached']:.4g} s of {r['t_final']:g} s", "", ""))

    if args.skip_reproduce:
        wall, note = None, "skipped (--skip-reproduce)"
    else:
        print("[reproduce] timing `python -m pptc reproduce all` ...", flush=True)
        wall, note = bench_reproduce()
    report["reproduce_all"] = {"wall_s": wall, "note": note}
    rows.append(("python -m pptc reproduce all", _fmt(wall, " s") if wall is not None else note,
                 f"<= {TARGETS['reproduce_all_s']:g} s", _check(wall, TARGETS["reproduce_all_s"]) if note == "ok" else ""))

    w0 = max(len(r[0]) for r in rows)
    w1 = max(12, max(len(r[1]) for r in rows))
    print()
    print(f"{'measurement':<{w0}}  {'value':>{w1}}  {'target':<12}  check")
    print("-" * (w0 + w1 + 25))
    for a, b, c, d in rows:
        print(f"{a:<{w0}}  {b:>{w1}}  {c:<12}  {d}")
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as fh:
            json.dump(report, fh, indent=2, default=lambda o: None if isinstance(o, float) and math.isnan(o) else str(o))
        print(f"\nwrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
