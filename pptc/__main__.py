"""Command line: list the paper's figures and runs, or reproduce them.

    python -m pptc list [fig3 ...] [--no-run]
    python -m pptc reproduce [fig1 ... fig12 | all] --out DIR
    python -m pptc check [fig3 ...]                 can each run work as printed? (no simulation)
    python -m pptc sensitivity --out DIR            the unprinted values, measured

``reproduce`` writes, per figure, ``DIR/figN.png``, ``DIR/figN.pdf``, ``DIR/figN.json`` and one
CSV per run (see :mod:`pptc.records`), and prints one summary line per figure. Runs that end
with status ``boundary``, ``infeasible`` or ``failed`` are findings, recorded as such: the exit
code is 0 whenever every requested figure was written, 2 for an unknown figure name, 1 when a
figure could not be written.
"""
from __future__ import annotations

import argparse
import sys
import time
import traceback
from collections import Counter
from pathlib import Path

import numpy as np

__all__ = ["main", "build_parser", "simulate_run", "reproduce_figure"]


# --------------------------------------------------------------------------- progress
class _PlainCounter:
    """Stand-in for tqdm: '[k/N] name' lines on stderr."""

    def __init__(self, total, desc="", disable=False):
        self.total, self.n, self.desc, self.disable = total, 0, desc, disable

    def set_postfix_str(self, s):
        self.desc = s

    def update(self, k=1):
        self.n += k
        if not self.disable:
            print(f"[{self.n}/{self.total}] {self.desc}", file=sys.stderr, flush=True)

    def close(self):
        pass


def _emit(bar, text, file=None):
    """Print a line without breaking the progress bar."""
    file = file or sys.stdout
    if bar is not None and hasattr(bar, "write"):
        bar.write(text, file=file)
    else:
        print(text, file=file, flush=True)


def _progress(total, desc, disable=False):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is installed here
        return _PlainCounter(total, desc, disable)
    return tqdm(total=total, desc=desc, unit="run", file=sys.stderr, disable=disable, leave=False)


# --------------------------------------------------------------------------- figures and runs
def _figures():
    from .scenarios import FIGURES

    return FIGURES


def _resolve(names):
    """The requested figure names in paper order, or (None, message) for an unknown one."""
    figs = _figures()
    if not names or "all" in names:
        return list(figs), None
    bad = [n for n in names if n not in figs]
    if bad:
        return None, (f"unknown figure name{'s' if len(bad) > 1 else ''} {', '.join(repr(b) for b in bad)}; "
                      f"choose from {', '.join(figs)} or 'all'.")
    return [n for n in figs if n in set(names)], None


def simulate_run(run, dt: float = 0.01):
    """Simulate ``run``; an exception becomes a result with status 'failed' and its message."""
    try:
        return run.simulate(dt=dt)
    except Exception as exc:  # a crash of one run is a finding about that run, not the end of the reproduction
        from .simulate import SimulationResult

        n = run.system.n
        z = np.full((n, 1), np.nan)
        nan = np.array([np.nan])
        return SimulationResult(
            t=np.array([0.0]), x=np.asarray(run.x0, float)[:, None], theta=z, u=nan, yd=nan, e1=nan, z=z,
            alpha=z, chi=z, S=z, lo=z, hi=z, L=z, H=z, Hm=z, kappa=nan.copy(), status="failed",
            message=f"the simulation raised {type(exc).__name__}: {exc}", controller=run.controller,
            meta={"T": run.params.T, "run": run.name})


def _save(fig, out: Path, name: str, dpi: int):
    import matplotlib.pyplot as plt

    paths = [out / f"{name}.png", out / f"{name}.pdf"]
    fig.savefig(paths[0], dpi=dpi)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def reproduce_figure(name: str, out: Path, bar=None, dpi: int = 150) -> dict:
    """Write DIR/name.{png,pdf,json} and the run CSVs; returns a summary dict."""
    from . import records
    from .metrics import compute_metrics
    from .plotting import plot_block_diagram, plot_figure
    from .scenarios import RUNS

    figure = _figures()[name]
    start = time.perf_counter()
    files = []
    statuses = []
    if figure.kind == "stretching":
        records.write_fig1_csv(out / "fig1.csv")
        files.append(out / "fig1.csv")
        h = plot_figure(figure)
        rec = records.fig1_record(figure, "fig1.csv")
    elif figure.kind == "diagram":
        controller = RUNS["fig3"].build()
        h = plot_block_diagram(controller)
        h["ax"].figure.suptitle(figure.title, fontsize=11)
        h["figure"] = h["ax"].figure
        rec = records.fig2_record(figure, controller, "fig3")
    else:
        results, run_recs = {}, []
        for run in figure.runs:
            if bar is not None:
                bar.set_postfix_str(run.name)
            res = simulate_run(run)
            results[run.name] = res
            csv_file = records.csv_name(run, figure.name)
            rows = records.write_csv(out / csv_file, res)
            files.append(out / csv_file)
            run_recs.append(records.run_record(run, res, compute_metrics(res), figure=figure.name, csv_rows=rows))
            statuses.append(res.status)
            if bar is not None:
                bar.update(1)
        h = plot_figure(figure, results)
        rec = records.figure_record(figure, run_recs)
        from .comparisons import COMPARISON_FIGURES, comparison_table, table_markdown, verdicts

        if name in COMPARISON_FIGURES:  # the metrics table and the claims, measured
            rows = comparison_table(figure, results)
            rec["comparison_table"] = rows
            rec["verdicts"] = verdicts(name, results)
            if name in ("fig4", "fig9"):  # the two laws at matched accuracy, over g_lower
                from .comparisons import matched_verdict, tradeoff

                rec["verdicts"].append(matched_verdict(name, tradeoff(RUNS[f"{name}-unconstrained"],
                                                                      RUNS[f"{name}-ref47-g1"])))
            table = out / f"{name}_table.md"
            lines = [table_markdown(rows), ""]
            for v in rec["verdicts"]:
                lines.append(f"- {v['claim']}" + (f" (against {v['against']})" if "against" in v else "")
                             + f": **{v['holds']}**; {v['numbers']}")
            table.write_text("\n".join(lines) + "\n")
            files.append(table)
    if figure.kind != "simulation" and bar is not None:
        bar.update(1)
    files = _save(h["figure"], out, name, dpi) + files
    wall = time.perf_counter() - start
    rec["wall_time_s"] = wall
    records.write_json(out / f"{name}.json", rec)
    files.insert(2, out / f"{name}.json")
    return {"figure": name, "kind": figure.kind, "statuses": statuses, "wall_time_s": wall, "files": files}


def _summary_line(s: dict) -> str:
    if s["kind"] != "simulation":
        what = {"stretching": "Fig. 1 stretching curves", "diagram": "block diagram"}.get(s["kind"], s["kind"])
    else:
        c = Counter(s["statuses"])
        what = f"{len(s['statuses'])} runs (" + ", ".join(f"{k} {c[k]}" for k in ("ok", "boundary", "infeasible",
                                                                                  "failed") if c[k]) + ")"
    csvs = sum(1 for f in s["files"] if f.suffix == ".csv")
    return f"{s['figure']:>5}: {what} in {s['wall_time_s']:.1f} s -> {s['figure']}.png/.pdf/.json, {csvs} CSV"


# --------------------------------------------------------------------------- commands
def cmd_reproduce(args) -> int:
    names, err = _resolve(args.figures)
    if err:
        print(f"pptc reproduce: {err}", file=sys.stderr)
        return 2
    import matplotlib

    matplotlib.use("Agg", force=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    figs = _figures()
    total = sum(len(figs[n].runs) if figs[n].kind == "simulation" else 1 for n in names)
    bar = _progress(total, "reproduce", disable=args.no_progress)
    start = time.perf_counter()
    summaries, errors = [], []
    try:
        for name in names:
            try:
                s = reproduce_figure(name, out, bar=bar, dpi=args.dpi)
            except Exception as exc:  # report, go on with the other figures, exit non-zero
                errors.append(name)
                _emit(bar, f"{name}: could not be written: {type(exc).__name__}: {exc}", sys.stderr)
                traceback.print_exc(file=sys.stderr)
                continue
            summaries.append(s)
            _emit(bar, _summary_line(s))
    finally:
        bar.close()
    c = Counter(st for s in summaries for st in s["statuses"])
    runs = sum(c.values())
    print(f"reproduced {len(summaries)} of {len(names)} figures ({runs} runs: "
          + ", ".join(f"{k} {c[k]}" for k in ("ok", "boundary", "infeasible", "failed")) +
          f") in {time.perf_counter() - start:.1f} s into {out}/", flush=True)
    if errors:
        print(f"pptc reproduce: could not write {', '.join(errors)} (see the messages above).", file=sys.stderr)
        return 1
    return 0


def cmd_list(args) -> int:
    names, err = _resolve(args.figures)
    if err:
        print(f"pptc list: {err}", file=sys.stderr)
        return 2
    figs = _figures()
    total = sum(len(figs[n].runs) for n in names)
    bar = None if args.no_run else _progress(total, "simulate", disable=args.no_progress)
    try:
        for name in names:
            f = figs[name]
            extra = {"stretching": "  [stretching function (15); no simulation]",
                     "diagram": "  [block diagram of the controller of run fig3; no simulation]"}.get(f.kind, "")
            lines = [f"{name}: {f.title}{extra}"]
            for run in f.runs:
                kind = "as printed" if run.as_printed else "variant"
                if args.no_run:
                    status = "(not run)"
                else:
                    bar.set_postfix_str(run.name)
                    res = simulate_run(run)
                    bar.update(1)
                    status = res.status
                    if res.status != "ok":
                        status += ": " + " ".join(str(res.message).split())[:110]
                lines.append(f"    {run.name:<24} {run.controller:<6} {kind:<10} {status}")
            _emit(bar, "\n".join(lines))
    finally:
        if bar is not None:
            bar.close()
    return 0


def cmd_check(args) -> int:
    """Feasibility of every run's data against its own constraints (pptc.feasibility)."""
    from .feasibility import check_run

    names, err = _resolve(args.figures)
    if err:
        print(f"pptc check: {err}", file=sys.stderr)
        return 2
    figs = _figures()
    for name in names:
        for run in figs[name].runs:
            f = check_run(run)
            print(f"{run.name:<24} {'can run' if f.ok else 'CANNOT run as given'}")
            for s in f.issues:
                print(f"    issue: {s}")
            for s in f.notes:
                print(f"    note:  {s}")
    return 0


def cmd_sensitivity(args) -> int:
    """The plan of pptc.sensitivity on Example 1 and Example 2, as JSON and a Markdown table."""
    import json

    from .records import sanitize  # strict JSON (null for non-finite)
    from .scenarios import RUNS
    from .sensitivity import PLAN, choose_g_lower, run_sensitivity

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [RUNS[n] for n in args.runs]
    start = time.perf_counter()
    rows = run_sensitivity(runs, PLAN)
    rules = {r.name: choose_g_lower(r) for r in runs}
    doc = {"plan": {k: list(v) for k, v in PLAN.items()}, "rows": rows,
           "g_lower_rule": {k: {"chosen": v, "rows": rr} for k, (v, rr) in rules.items()}}
    (out / "sensitivity.json").write_text(json.dumps(sanitize(doc), indent=1, allow_nan=False))
    lines = ["| run | parameter | value | status | max abs e1 after T | abs u(0) | energy | min margin |",
             "|---|---|---|---|---|---|---|---|"]
    fmt = (lambda v: "-" if v is None else f"{v:.4g}")
    for r in rows:
        mm = ", ".join("-" if v is None else f"{v:.3g}" for v in r["min_margin"])
        lines.append(f"| {r['run']} | {r['parameter']} | {r['value']} | {r['status']} | "
                     f"{fmt(r['max_abs_e1_after_T'])} | {fmt(r['abs_u0'])} | {fmt(r['energy'])} | {mm} |")
    (out / "sensitivity.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"{len(rows)} runs in {time.perf_counter() - start:.1f} s; written {out}/sensitivity.json and .md")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pptc", description="Practical prescribed-time control: the paper's figures.")
    sub = p.add_subparsers(dest="cmd")
    pl = sub.add_parser("list", help="list every figure, its runs and their status (simulates them)")
    pl.add_argument("figures", nargs="*", help="figure names (default: all)")
    pl.add_argument("--no-run", action="store_true", help="list without simulating")
    pl.add_argument("--no-progress", action="store_true", help="no progress bar")
    pl.set_defaults(func=cmd_list)
    pr = sub.add_parser("reproduce", help="write DIR/figN.{png,pdf,json} and the CSV of every run")
    pr.add_argument("figures", nargs="*", default=["all"], help="fig1 ... fig12 or all (default: all)")
    pr.add_argument("--out", default="out", help="output directory (default: ./out)")
    pr.add_argument("--dpi", type=int, default=150, help="resolution of the PNGs (default: 150)")
    pr.add_argument("--no-progress", action="store_true", help="no progress bar")
    pr.set_defaults(func=cmd_reproduce)
    pc = sub.add_parser("check", help="can each run work as printed? feasibility with numbers, no simulation")
    pc.add_argument("figures", nargs="*", help="figure names (default: all)")
    pc.set_defaults(func=cmd_check)
    ps = sub.add_parser("sensitivity", help="measure how much each unprinted design value matters")
    ps.add_argument("--out", default="out", help="output directory (default: ./out)")
    ps.add_argument("--runs", nargs="+", default=["fig3-variant", "fig8"], help="base runs (default: fig3-variant fig8)")
    ps.set_defaults(func=cmd_sensitivity)
    return p


def main(argv=None) -> int:
    """Entry point of ``python -m pptc`` and of the ``pptc`` script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.cmd is None:
        parser.print_help(sys.stderr)
        return 2
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
