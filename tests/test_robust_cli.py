"""The command line under bad and hostile use: refused before any work, interrupted cleanly.

* a bad argument is refused with exit code 2 and a sentence naming it and its value, before
  anything is simulated or written (nothing is created);
* an unexpected internal error is one line (exit 1); its traceback only with --debug/PPTC_DEBUG;
* Ctrl-C (KeyboardInterrupt, or a real SIGINT) exits 130 with a summary of what was written,
  and leaves no partial file at a final name and no temporary file;
* tools/probe_cli.py, a few dozen bad/odd invocations as subprocesses, finds nothing unclear,
  silent or hanging.
"""
import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pytest

import pptc.__main__ as cli
from pptc.paper import records
from pptc.__main__ import main
from pptc.paper.scenarios import FIGURES, RUNS, Run

ROOT = Path(__file__).resolve().parents[1]


def _env():
    env = {k: v for k, v in os.environ.items() if k != "PPTC_DEBUG"}
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env["MPLBACKEND"] = "Agg"
    return env


@pytest.fixture
def no_simulation(monkeypatch):
    """Any simulation fails the test: refusals must come before any work."""

    def boom(self, **kw):
        raise AssertionError("simulated before the arguments were checked")

    monkeypatch.setattr(Run, "simulate", boom)


# --------------------------------------------------------------------------- refusals
@pytest.mark.parametrize("argv, named", [
    (["reproduce", "fig3", "--dpi", "0"], "--dpi=0"),
    (["reproduce", "fig3", "--dpi", "-5"], "--dpi=-5"),
    (["reproduce", "fig3", "--dpi", "100000"], "--dpi=100000"),
    (["reproduce", "fig3", "--dpi", "1.5"], "--dpi=1.5"),
    (["reproduce", "fig3", "--dpi", "many"], "--dpi=many"),
    (["reproduce", "fig3", "fig13"], "'fig13'"),
    (["reproduce", "fig3-variant"], "'fig3-variant'"),
    (["sensitivity", "--runs", "nosuch"], "'nosuch'"),
    (["sensitivity", "--runs", "fig8", "fig3-varaint"], "'fig3-varaint'"),
    (["list", "fig0"], "'fig0'"),
    (["check", "FIG3"], "'FIG3'"),
])
def test_bad_values_are_refused_before_any_work(argv, named, tmp_path, capsys, no_simulation):
    out = tmp_path / "out"
    if argv[0] in ("reproduce", "sensitivity"):
        argv = argv + ["--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    flat = " ".join(err.split())
    assert named in flat and "error:" in flat and "Traceback" not in err
    assert not out.exists()


def test_dpi_message_is_a_sentence_naming_the_flag(capsys, tmp_path):
    assert main(["reproduce", "fig1", "--dpi", "0", "--out", str(tmp_path / "o")]) == 2
    assert "`--dpi` must be a positive integer up to 1200; got --dpi=0." in " ".join(capsys.readouterr().err.split())


def test_empty_out_is_refused_and_nothing_lands_in_the_working_directory(tmp_path, monkeypatch, capsys,
                                                                         no_simulation):
    monkeypatch.chdir(tmp_path)
    for cmd in (["reproduce", "fig1"], ["sensitivity", "--runs", "fig8"]):
        assert main(cmd + ["--out", ""]) == 2
        assert "got --out=''" in " ".join(capsys.readouterr().err.split())
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("kind", ["file", "below a file", "device", "not creatable"])
def test_bad_out_is_refused_naming_it(kind, tmp_path, capsys, no_simulation):
    f = tmp_path / "afile"
    f.write_text("x")
    out = {"file": f, "below a file": f / "sub", "device": Path(os.devnull),
           "not creatable": Path("/proc/pptc-test/out")}[kind]
    if kind == "not creatable" and not Path("/proc/self").exists():
        pytest.skip("needs Linux /proc")
    assert main(["reproduce", "fig3", "--out", str(out)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "`--out`" in err and str(out) in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_argparse_errors_return_2_not_raise(capsys):
    assert main(["reproduce", "--dpi"]) == 2
    assert "--dpi" in capsys.readouterr().err
    assert main(["list", "--run", "--no-run"]) == 2
    assert main(["--help"]) == 0


# --------------------------------------------------------------------------- internal errors
def test_internal_error_is_one_line_and_the_traceback_only_with_debug(monkeypatch, capsys):
    def broken(run):
        raise TypeError("an internal fault")

    monkeypatch.setattr(cli, "_feasibility_text", broken)
    monkeypatch.delenv("PPTC_DEBUG", raising=False)
    assert main(["list", "fig3"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "internal error: TypeError: an internal fault" in err and "--debug" in err
    assert main(["--debug", "list", "fig3"]) == 1
    assert "Traceback (most recent call last)" in capsys.readouterr().err
    assert main(["list", "--debug", "fig3"]) == 1
    assert "Traceback (most recent call last)" in capsys.readouterr().err
    monkeypatch.setenv("PPTC_DEBUG", "1")
    assert main(["list", "fig3"]) == 1
    assert "Traceback (most recent call last)" in capsys.readouterr().err


def test_a_figure_that_fails_is_one_line_and_the_others_are_written(monkeypatch, tmp_path, capsys):
    def broken(*a, **kw):
        raise RuntimeError("cannot draw today")

    monkeypatch.setattr("pptc.sim.plotting.plot_block_diagram", broken)
    monkeypatch.delenv("PPTC_DEBUG", raising=False)
    assert main(["reproduce", "fig1", "fig2", "--out", str(tmp_path), "--no-progress"]) == 1
    cap = capsys.readouterr()
    assert "fig2: could not be written: RuntimeError: cannot draw today" in " ".join(cap.err.split())
    assert "Traceback" not in cap.err
    assert (tmp_path / "fig1.json").is_file() and not (tmp_path / "fig2.json").exists()


# --------------------------------------------------------------------------- interrupts
def _no_tmp(d: Path):
    return [p.name for p in d.rglob(f"*{records.TMP_SUFFIX}")]


def test_interrupted_csv_leaves_no_partial_file(monkeypatch, tmp_path, capsys):
    """The issue's case: Ctrl-C while a CSV is being written after 100 rows."""
    real_writer = csv.writer

    class Interrupting:
        def __init__(self, fh):
            self.w, self.rows = real_writer(fh), 0

        def writerow(self, row):
            self.rows += 1
            if self.rows > 100:
                raise KeyboardInterrupt
            self.w.writerow(row)

    monkeypatch.setattr(records.csv, "writer", Interrupting)
    assert main(["reproduce", "fig8", "--out", str(tmp_path), "--no-progress"]) == 130
    err = capsys.readouterr().err
    assert "Traceback" not in err and "interrupted" in err and "fig8" in err
    assert not (tmp_path / "fig8__fig8.csv").exists()  # not at its final name with 100 rows
    assert not (tmp_path / "fig8.json").exists()
    assert _no_tmp(tmp_path) == []


def test_interrupt_between_figures_reports_what_is_complete(monkeypatch, tmp_path, capsys):
    real = cli.reproduce_figure

    def second_interrupted(name, out, **kw):
        if name == "fig2":
            raise KeyboardInterrupt
        return real(name, out, **kw)

    monkeypatch.setattr(cli, "reproduce_figure", second_interrupted)
    assert main(["reproduce", "fig1", "fig2", "fig3", "--out", str(tmp_path), "--no-progress"]) == 130
    err = " ".join(capsys.readouterr().err.split())
    assert "complete (every file of the figure written): fig1" in err
    assert "not complete: fig2" in err and "not started: fig3" in err
    assert (tmp_path / "fig1.json").is_file() and _no_tmp(tmp_path) == []


def test_a_ctrl_c_lost_in_a_callback_still_stops_the_run(monkeypatch, tmp_path, capsys):
    """Python reports a KeyboardInterrupt raised in a weakref callback as 'ignored' and goes on;
    the SIGINT handler's flag makes the command stop at its next check all the same."""
    real = cli.reproduce_figure

    def swallowed(name, out, **kw):
        s = real(name, out, **kw)
        cli._interrupted = True  # what _on_sigint leaves behind when its exception is lost
        return s

    monkeypatch.setattr(cli, "reproduce_figure", swallowed)
    handler, hook = signal.getsignal(signal.SIGINT), sys.unraisablehook
    assert main(["reproduce", "fig1", "fig2", "--out", str(tmp_path), "--no-progress"]) == 130
    err = " ".join(capsys.readouterr().err.split())
    assert "complete (every file of the figure written): fig1" in err and "not started: fig2" in err
    assert signal.getsignal(signal.SIGINT) is handler and sys.unraisablehook is hook  # restored
    assert cli._interrupted is False  # and the flag cleared, for library callers of reproduce_figure


def _complete(path: Path) -> bool:
    data = path.read_bytes()
    return {".png": lambda: data.rstrip().endswith(b"IEND\xaeB`\x82"),
            ".pdf": lambda: b"%%EOF" in data[-64:],
            ".json": lambda: bool(json.loads(data)),
            ".csv": lambda: len({r.count(",") for r in data.decode().splitlines()}) == 1}.get(path.suffix, lambda: True)()


def test_sigint_during_reproduce_exits_130_and_every_file_is_whole(tmp_path):
    """A real Ctrl-C, sent once the first figure is reported, lands in the simulations of fig3."""
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "pptc", "reproduce", "fig1", "fig3", "fig8", "--out", str(out),
                          "--no-progress"], cwd=tmp_path, env=_env(), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(p.stdout), daemon=True)
    reader.start()
    deadline = time.time() + 60
    while time.time() < deadline and p.poll() is None and not any("fig1:" in ln for ln in lines):
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    err = p.stderr.read()
    rc = p.wait(timeout=60)
    reader.join(timeout=5)
    if rc == 0:
        pytest.skip("the reproduction finished before the signal arrived")
    assert rc == 130, err
    assert "Traceback" not in err and "interrupted" in err
    assert _no_tmp(out) == []
    assert (out / "fig1.json").is_file()
    for f in out.iterdir():
        assert _complete(f), f
    # a CSV of fig3 at its final name holds the whole run
    for run in FIGURES["fig3"].runs:
        f = out / f"fig3__{run.name}.csv"
        if f.exists():
            with open(f) as fh:
                assert sum(1 for _ in fh) - 1 == run.simulate().t.size


# --------------------------------------------------------------------------- the probe
def test_probe_finds_nothing_unclear_silent_or_hanging():
    p = subprocess.run([sys.executable, str(ROOT / "tools" / "probe_cli.py"), "--jobs", "3"], cwd=ROOT, env=_env(),
                       capture_output=True, text=True, timeout=300)
    summary = p.stdout.strip().splitlines()[-1]
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
    assert "unclear 0, silent 0, hang 0" in summary
    n = int(summary.split()[0])
    assert n >= 40, summary
