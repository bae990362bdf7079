"""Probe ``python -m pptc`` with bad, odd and hostile invocations; classify how each ends.

    python tools/probe_cli.py [--jobs N] [--verbose]

Every case runs as a subprocess in a fresh temporary working directory, with a timeout, and is
classified as one of

* ``refused clearly``: exit code 2, a message that names the bad value, no traceback, nothing
  written;
* ``clear status``: a valid (if odd) invocation that did what it says (exit 0, files where they
  belong), or an interrupted one that exited 130 with a summary and left no partial file;
* ``unclear``: a traceback, a message that does not name the value, or an unexpected exit code;
* ``silent``: exit 0 where a refusal was due, or files written where they do not belong (the
  working directory, a ``*.tmp`` left behind);
* ``hang``: still running at the timeout.

Prints one line per case and the count per class; exits 1 if any case is unclear, silent or a
hang. The cases are cheap (no figure that needs a simulation, but for the interrupted runs),
so that the whole probe takes well under a minute on two cores.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLASSES = ("refused clearly", "clear status", "unclear", "silent", "hang")
BAD = ("unclear", "silent", "hang")
TIMEOUT = 60.0


@dataclass
class Case:
    """One invocation. ``expect``: 'refuse' (exit 2 naming ``names``), 'ok' (exit 0 with ``files``
    written, paths relative to the case's working directory), or 'interrupt' (SIGINT once ``after``
    appears on stdout or stderr, or after ``delay`` s; exit 130)."""

    name: str
    argv: list
    expect: str = "refuse"
    names: tuple = ()  # strings the refusal must contain (the bad value, the argument)
    files: tuple = ()  # files an 'ok' case must write
    setup: object = None  # callable(cwd) run before the case
    env: dict = field(default_factory=dict)
    after: str | None = None  # wait for this text on stdout/stderr, then ``delay`` s more, then SIGINT
    delay: float = 0.0
    timeout: float = TIMEOUT


def _file(cwd, name="afile"):
    (Path(cwd) / name).write_text("not a directory\n")


def _old_outputs(cwd):
    d = Path(cwd) / "d"
    d.mkdir()
    (d / "fig1.png").write_bytes(b"old")


def cases() -> list[Case]:
    c = []
    add = c.append
    # ----------------------------------------------------------------- top level
    add(Case("no command", [], names=("usage",)))
    add(Case("unknown command", ["bogus"], names=("'bogus'",)))
    add(Case("unknown option", ["--bogus"], names=("--bogus",)))
    add(Case("--debug alone", ["--debug"], names=("usage",)))
    add(Case("--help", ["--help"], expect="ok"))
    add(Case("subcommand help", ["reproduce", "--help"], expect="ok"))
    # ----------------------------------------------------------------- list and check
    add(Case("list unknown figure", ["list", "figX"], names=("'figX'", "fig12")))
    add(Case("list empty figure name", ["list", ""], names=("''",)))
    add(Case("list upper-case name", ["list", "FIG3"], names=("'FIG3'",)))
    add(Case("list --run with --no-run", ["list", "--run", "--no-run"], names=("--run", "--no-run")))
    add(Case("list unknown option", ["list", "--out", "x"], names=("--out",)))
    add(Case("list one figure", ["list", "fig3"], expect="ok"))
    add(Case("list no-simulation figure", ["list", "fig1", "fig2"], expect="ok"))
    add(Case("check unknown figure", ["check", "fig0"], names=("'fig0'",)))
    add(Case("check one figure", ["check", "fig5"], expect="ok"))
    add(Case("check with --dpi", ["check", "--dpi", "3"], names=("--dpi",)))
    # ----------------------------------------------------------------- reproduce: figures
    add(Case("reproduce unknown figure", ["reproduce", "fig13", "--out", "d"], names=("'fig13'",)))
    add(Case("reproduce one unknown among good", ["reproduce", "fig1", "fig99", "--out", "d"], names=("'fig99'",)))
    add(Case("reproduce name with a space", ["reproduce", "fig 1", "--out", "d"], names=("'fig 1'",)))
    add(Case("reproduce empty figure name", ["reproduce", "", "--out", "d"], names=("''",)))
    add(Case("reproduce a run name", ["reproduce", "fig3-variant", "--out", "d"], names=("'fig3-variant'",)))
    add(Case("reproduce repeated figure", ["reproduce", "fig1", "fig1", "--out", "d", "--no-progress"],
             expect="ok", files=("d/fig1.png", "d/fig1.pdf", "d/fig1.json", "d/fig1.csv")))
    # ----------------------------------------------------------------- reproduce: --out
    add(Case("--out empty", ["reproduce", "fig1", "--out", ""], names=("--out", "''")))
    add(Case("--out blank", ["reproduce", "fig1", "--out", "   "], names=("--out", "'   '")))
    add(Case("--out an existing file", ["reproduce", "fig1", "--out", "afile"], names=("--out", "afile"), setup=_file))
    add(Case("--out below a file", ["reproduce", "fig1", "--out", "afile/sub"], names=("--out", "afile"),
             setup=_file))
    add(Case("--out /dev/null", ["reproduce", "fig1", "--out", "/dev/null"], names=("--out", "/dev/null")))
    add(Case("--out not creatable", ["reproduce", "fig1", "--out", "/proc/pptc-probe/out"],
             names=("--out", "/proc/pptc-probe/out")))
    add(Case("--out missing value", ["reproduce", "fig1", "--out"], names=("--out",)))
    add(Case("--out nested new, with spaces", ["reproduce", "fig2", "--out", "a/my out/c", "--no-progress"],
             expect="ok", files=("a/my out/c/fig2.png", "a/my out/c/fig2.pdf", "a/my out/c/fig2.json")))
    add(Case("--out . (the working directory, asked for)", ["reproduce", "fig1", "--out", ".", "--no-progress",
                                                             "--dpi", "20"],
             expect="ok", files=("fig1.png", "fig1.json", "fig1.csv")))
    # ----------------------------------------------------------------- reproduce: --dpi
    for v in ("0", "-1", "1201", "abc", "1.5", "1e3", "", "nan"):
        add(Case(f"--dpi {v!r}", ["reproduce", "fig1", "--out", "d", "--dpi", v], names=("--dpi",)))
    add(Case("--dpi missing value", ["reproduce", "fig1", "--dpi"], names=("--dpi",)))
    add(Case("--dpi small but valid, over old outputs", ["reproduce", "fig1", "--out", "d", "--dpi", "20",
                                                         "--no-progress"], expect="ok",
             files=("d/fig1.png", "d/fig1.pdf", "d/fig1.json", "d/fig1.csv"), setup=_old_outputs))
    add(Case("bad --dpi before bad figure", ["reproduce", "figX", "--dpi", "0", "--out", "d"], names=("'figX'",)))
    add(Case("PPTC_DEBUG with a bad argument", ["reproduce", "fig1", "--dpi", "0", "--out", "d"],
             names=("--dpi=0",), env={"PPTC_DEBUG": "1"}))
    add(Case("--debug with a bad argument", ["reproduce", "--debug", "fig1", "--out", ""], names=("--out",)))
    # ----------------------------------------------------------------- sensitivity
    add(Case("sensitivity unknown run", ["sensitivity", "--runs", "nosuch", "--out", "d"], names=("'nosuch'",)))
    add(Case("sensitivity typo in run", ["sensitivity", "--runs", "fig3-varaint", "--out", "d"],
             names=("'fig3-varaint'",)))
    add(Case("sensitivity a figure without runs", ["sensitivity", "--runs", "fig1", "--out", "d"], names=("'fig1'",)))
    add(Case("sensitivity good and bad run", ["sensitivity", "--runs", "fig8", "nosuch", "--out", "d"],
             names=("'nosuch'",)))
    add(Case("sensitivity empty run name", ["sensitivity", "--runs", "", "--out", "d"], names=("''",)))
    add(Case("sensitivity --runs missing value", ["sensitivity", "--runs"], names=("--runs",)))
    add(Case("sensitivity --out a file", ["sensitivity", "--runs", "fig8", "--out", "afile"], names=("afile",),
             setup=_file))
    add(Case("sensitivity --out empty", ["sensitivity", "--runs", "fig8", "--out", ""], names=("--out",)))
    add(Case("sensitivity --dpi", ["sensitivity", "--dpi", "100"], names=("--dpi",)))
    # ----------------------------------------------------------------- interrupted
    add(Case("reproduce interrupted after the first figure", ["reproduce", "fig1", "fig3", "fig4", "--out", "d",
                                                              "--no-progress"], expect="interrupt", after="fig1:"))
    add(Case("reproduce interrupted in its first figure", ["reproduce", "fig1", "fig2", "--out", "d"],
             expect="interrupt", after="reproduce:"))
    add(Case("sensitivity interrupted", ["sensitivity", "--runs", "fig8", "--out", "d"], expect="interrupt",
             after="pptc sensitivity:", delay=0.5))
    return c


# --------------------------------------------------------------------------- running and judging
@dataclass
class Outcome:
    case: Case
    cls: str
    why: str
    rc: int | None
    seconds: float


def _complete(path: Path) -> bool:
    """Does the file look whole for its kind (PNG, PDF, JSON, CSV)?"""
    data = path.read_bytes()
    if path.suffix == ".png":
        return data.startswith(b"\x89PNG\r\n\x1a\n") and data.rstrip().endswith(b"IEND\xaeB`\x82")
    if path.suffix == ".pdf":
        return data.startswith(b"%PDF-") and b"%%EOF" in data[-64:]
    if path.suffix == ".json":
        try:
            json.loads(data)
        except ValueError:
            return False
        return True
    if path.suffix == ".csv":
        rows = data.decode().splitlines()
        return len(rows) >= 2 and len({r.count(",") for r in rows}) == 1
    return True


def _tree(cwd: Path) -> set:
    return {str(p.relative_to(cwd)) for p in cwd.rglob("*")}


def _run(case: Case, python: str) -> Outcome:
    with tempfile.TemporaryDirectory(prefix="pptc-probe-") as tmp:
        cwd = Path(tmp)
        if case.setup is not None:
            case.setup(cwd)
        before = _tree(cwd)
        env = {k: v for k, v in os.environ.items() if k != "PPTC_DEBUG"}
        env.update(PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg",
                   COLUMNS="100", **case.env)
        start = time.perf_counter()
        p = subprocess.Popen([python, "-m", "pptc", *case.argv], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        chunks = {"out": [], "err": []}

        def pump(stream, key):
            for line in stream:
                chunks[key].append(line)

        threads = [threading.Thread(target=pump, args=(p.stdout, "out"), daemon=True),
                   threading.Thread(target=pump, args=(p.stderr, "err"), daemon=True)]
        for t in threads:
            t.start()
        if case.expect == "interrupt":
            deadline = time.perf_counter() + case.timeout
            # a Ctrl-C while Python is still importing numpy and scipy (before pptc's own code
            # runs) gets Python's own traceback: wait for a line the command prints once started
            if case.after:
                while (p.poll() is None and time.perf_counter() < deadline
                       and not any(case.after in s for s in chunks["out"] + chunks["err"])):
                    time.sleep(0.02)
            time.sleep(case.delay)
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        try:
            rc = p.wait(timeout=max(1.0, case.timeout - (time.perf_counter() - start)))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            return Outcome(case, "hang", f"still running after {case.timeout:.0f} s", None,
                           time.perf_counter() - start)
        for t in threads:
            t.join(timeout=5)
        seconds = time.perf_counter() - start
        out, err = "".join(chunks["out"]), "".join(chunks["err"])
        new = _tree(cwd) - before
        cls, why = _judge(case, rc, out, err, cwd, new)
        return Outcome(case, cls, why, rc, seconds)


def _judge(case, rc, out, err, cwd: Path, new: set):
    text = re.sub(r"\n\s*", " ", out + "\n" + err)  # the CLI's wrapped lines joined again
    tmp_left = sorted(n for n in new if n.endswith(".tmp"))
    if "Traceback (most recent call last)" in err or "Traceback (most recent call last)" in out:
        return "unclear", "a traceback"
    if tmp_left:
        return "silent", f"temporary files left: {tmp_left}"
    if case.expect == "refuse":
        if rc == 0:
            return "silent", f"exit 0 where a refusal was due; new files: {sorted(new)[:5]}"
        if rc != 2:
            return "unclear", f"exit {rc} instead of 2: {text[:160]}"
        missing = [s for s in case.names if s not in text]
        if missing:
            return "unclear", f"the message does not name {missing}: {text[:160]}"
        if new:
            return "silent", f"refused but wrote {sorted(new)[:5]}"
        return "refused clearly", text[:110]
    if case.expect == "ok":
        if rc != 0:
            return "unclear", f"exit {rc} for a valid invocation: {text[:160]}"
        missing = [f for f in case.files if not (cwd / f).is_file() or (cwd / f).stat().st_size == 0]
        if missing:
            return "silent", f"exit 0 but missing {missing}"
        broken = [f for f in case.files if not _complete(cwd / f)]
        if broken:
            return "silent", f"exit 0 but not complete: {broken}"
        # allowed: the output directories (and their parents) and anything inside them
        out_dirs = {str(Path(f).parent) for f in case.files}
        parents = {str(q) for f in case.files for q in Path(f).parents}
        outside = sorted(n for n in new if n not in parents and str(Path(n).parent) not in out_dirs)
        if outside:
            return "silent", f"wrote where it was not asked to: {outside[:5]}"
        return "clear status", text[:110]
    # interrupt
    if rc == 0:
        return "clear status", "finished before the interrupt arrived"
    if rc != 130:
        return "unclear", f"exit {rc} after SIGINT instead of 130: {text[:160]}"
    if "interrupted" not in text:
        return "unclear", f"exit 130 without saying so: {text[:160]}"
    broken = sorted(n for n in new if (cwd / n).is_file() and not _complete(cwd / n))
    if broken:
        return "silent", f"a partial file at its final name: {broken[:5]}"
    return "clear status", text[:110]


def run_probe(jobs: int = 3, python: str | None = None, selected=None) -> list[Outcome]:
    python = python or sys.executable
    todo = [c for c in cases() if selected is None or c.name in selected]
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        return list(pool.map(lambda c: _run(c, python), todo))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=3, help="cases run at once (default 3)")
    ap.add_argument("--verbose", action="store_true", help="print what each case printed, shortened")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    outcomes = run_probe(args.jobs)
    for o in outcomes:
        line = f"{o.cls:<16} {o.seconds:5.1f} s  rc={o.rc!s:<4} {o.case.name}"
        if args.verbose or o.cls in BAD:
            line += f"\n{'':<22}{o.why}"
        print(line)
    counts = Counter(o.cls for o in outcomes)
    print(f"\n{len(outcomes)} cases in {time.perf_counter() - start:.1f} s: "
          + ", ".join(f"{k} {counts[k]}" for k in CLASSES))
    return 1 if any(counts[k] for k in BAD) else 0


if __name__ == "__main__":
    sys.exit(main())
