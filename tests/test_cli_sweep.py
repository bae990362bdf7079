"""`python -m pptc sweep`: flags, validation before any work, the table, resume after Ctrl-C and kill -9.

The sweeps are tiny (Example 1, horizons of 1.5-2 s); the interruption tests start the command
in a subprocess, wait for its first rows and stop it.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from pptc.__main__ import main
from pptc.studies.sweeps import SweepSpec, read_table, run_sweep, source_hash

SMALL = ["fig7-case1", "--x0-box", "-8", "8", "-6", "6", "--samples", "3", "--seed", "7", "--T", "0.5", "1",
         "--after-T", "1", "--no-progress"]
SPEC = SweepSpec("fig7-case1", grid={"T": (0.5, 1.0)}, x0_box=((-8, 8), (-6, 6)), samples=3, seed=7, after_T=1.0)


def test_help_lists_the_flags_and_exit_codes(capsys):
    assert main(["sweep", "--help"]) == 0
    text = capsys.readouterr().out
    for flag in ("--x0-box", "--samples", "--seed", "--x0", "--T", "--c", "--g-lower", "--after-T", "--t-final",
                 "--tolerance", "--workers", "--scheduler", "--chunk-size", "--fresh", "--no-progress", "--debug",
                 "--out"):
        assert flag in text, flag
    assert "resumes" in text and "130 interrupted" in text and "2 a bad argument" in text
    assert "python -m pptc sweep fig7-case1 --x0-box -8 8 -6 6 --samples 1000" in text


@pytest.mark.parametrize("args, match", [
    (["fig7-cas1"], r"unknown run fig7-cas1 \(did you mean 'fig7-case1'"),
    (["fig7-case1", "--x0-box", "-8", "8", "-6", "--samples", "3"], r"`--x0-box` needs a low and a high value per "
                                                                    r"state, 4 numbers .* got 3"),
    (["fig7-case1", "--x0-box", "8", "-8", "-6", "6", "--samples", "3"], r"`--x0-box` pair 1 must be low then high"),
    (["fig7-case1", "--samples", "3"], r"`--samples` 3 needs `--x0-box`"),
    (["fig7-case1", "--x0-box", "-8", "8", "-6", "6"], r"`--x0-box` needs `--samples N`"),
    (["fig7-case1", "--x0-box", "-8", "8", "-6", "6", "--samples", "0"], r"`--samples` must be an integer from 1"),
    (["fig7-case1", "--x0-box", "-8", "8", "-6", "6", "--samples", "2", "--seed", "-1"],
     r"`--seed` must be an integer from 0 .* got --seed=-1"),
    (["fig7-case1", "--T", "abc"], r"`--T` values must be numbers; got --T abc"),
    (["fig7-case1", "--T", "-1"], r"`--T` value -1 is not valid for run fig7-case1: `T` must be positive"),
    (["fig7-case1", "--T", "1", "1"], r"`--T` repeats a value"),
    (["fig7-case1", "--c", "nan"], r"`--c` values must be finite numbers; got --c nan"),
    (["fig7-case1", "--g-lower", "2"], r"`--g-lower` value 2 is not valid .*exceeds the known lower bound"),
    (["fig7-case1", "--x0", "1"], r"`--x0` takes one state as 2 comma-separated numbers"),
    (["fig7-case1", "--after-T", "0"], r"`--after-T` must be positive; got --after-T=0"),
    (["fig7-case1", "--t-final", "3", "--T", "1", "4"], r"`--t-final`: `t_final` must be finite and exceed every T"),
    (["fig7-case1", "--tolerance", "-0.1"], r"`--tolerance` must be positive"),
    (["fig7-case1", "--workers", "0"], r"`--workers` must be an integer from 1 to 64; got --workers=0"),
    (["fig7-case1", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], r"give `--workers` .* or `--scheduler`"),
    (["fig7-case1", "--scheduler", "localhost"], r"`--scheduler` must be a Dask scheduler address such as "
                                                  r"tcp://host:8786; got --scheduler=localhost"),
    (["fig7-case1", "--chunk-size", "x"], r"`--chunk-size` must be an integer"),
])
def test_bad_arguments_exit_2_naming_the_value_and_nothing_is_written(args, match, tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["sweep", *args, "--out", str(out)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert err.startswith("pptc sweep: error:")
    import re

    assert re.search(match, err), err
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("out, match", [
    ("x.parquet", r"`--out` must be a .csv file: Parquet would need pyarrow"),
    ("x.txt", r"`--out` must be a .csv file; got --out="),
    ("", r"`--out` must name the table file"),
])
def test_bad_out_exits_2(out, match, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "fig7-case1", "--out", out]) == 2
    import re

    assert re.search(match, " ".join(capsys.readouterr().err.split()))
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_writes_its_table_and_a_second_run_resumes_it(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", *SMALL, "--workers", "1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "pptc sweep fig7-case1: 6 of 6 points in the table (6 run now" in text
    assert "status: ok 6, boundary 0, infeasible 0, failed 0" in " ".join(text.split())
    assert "settling time, T = 0.5 s: median" in text and "settling time, T = 1 s:" in text
    assert f"pptc source {source_hash()[:12]}" in text and f"spec {SPEC.key[:12]}" in text
    tab = read_table(out)
    assert tab.complete and tab.meta["spec_key"] == SPEC.key  # the command line's spec is the Python one
    assert main(["sweep", *SMALL, "--workers", "1", "--out", str(out)]) == 0
    assert "(0 run now in" in capsys.readouterr().out
    assert read_table(out).rows == tab.rows
    # another sweep on the same table: refused before any work, then replaced with --fresh
    other = [a if a != "7" else "8" for a in SMALL]
    assert main(["sweep", *other, "--workers", "1", "--out", str(out)]) == 2
    assert "is not resumed: it holds another sweep" in " ".join(capsys.readouterr().err.split())
    assert read_table(out).rows == tab.rows
    assert main(["sweep", *other, "--workers", "1", "--out", str(out), "--fresh"]) == 0
    assert read_table(out).meta["spec"]["seed"] == 8


def test_explicit_initial_states(tmp_path, capsys):
    out = tmp_path / "x.csv"
    assert main(["sweep", "fig7-case1", "--x0=-5,3", "--x0", "1,2", "--T", "0.5", "--after-T", "1", "--workers", "1",
                 "--no-progress", "--out", str(out)]) == 0
    rows = read_table(out).rows
    assert [(r["x0_1"], r["x0_2"], r["sample"]) for r in rows] == [(-5.0, 3.0, 0), (1.0, 2.0, 1)]


def test_a_parallel_sweep_on_the_command_line(tmp_path, capsys):
    out = tmp_path / "p.csv"
    assert main(["sweep", *SMALL, "--workers", "2", "--out", str(out)]) == 0
    assert "with 2 workers" in capsys.readouterr().out
    serial = run_sweep(SPEC, workers=1, progress=False)
    keep = lambda rows: [{k: v for k, v in r.items() if k not in ("wall_time_s", "worker")} for r in rows]  # noqa: E731
    assert keep(read_table(out).rows) == keep(serial.rows)


# --------------------------------------------------------------------------- interruptions
LONG = ["fig7-case1", "--x0-box", "-8", "8", "-6", "6", "--samples", "60", "--seed", "3", "--T", "0.5",
        "--after-T", "1.5", "--workers", "1", "--chunk-size", "2", "--no-progress"]


def _start(out):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "pptc", "sweep", *LONG, "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


def _wait_for_rows(out, k, proc, timeout=60.0):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if out.exists():
            try:
                if len(read_table(out)) >= k:
                    return
            except Exception:
                pass
        if proc.poll() is not None:
            raise AssertionError(f"the sweep ended before {k} rows: {proc.communicate()}")
        time.sleep(0.05)
    raise AssertionError("no rows in time")


@pytest.mark.parametrize("how", ["ctrl-c", "kill-9"])
def test_an_interrupted_sweep_resumes_without_redoing_finished_points(tmp_path, how, capsys):
    out = tmp_path / "long.csv"
    proc = _start(out)
    _wait_for_rows(out, 6, proc)
    proc.send_signal(signal.SIGINT if how == "ctrl-c" else signal.SIGKILL)
    stdout, stderr = proc.communicate(timeout=60)
    part = read_table(out)
    if how == "ctrl-c":
        assert proc.returncode == 130, (stdout, stderr)
        msg = " ".join(stderr.split())
        assert "pptc sweep: interrupted (Ctrl-C)" in msg and "every row there is complete" in msg
        assert f"{len(part)} of 60 points are in" in msg and "Run the same command again to resume" in msg
    else:
        assert proc.returncode == -signal.SIGKILL
    assert 6 <= len(part) < 60 and [r["point"] for r in part.rows] == list(range(len(part)))
    assert not list(tmp_path.glob("*.tmp"))
    assert main(["sweep", *LONG, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert f"({60 - len(part)} run now in" in text and f"{len(part)} from the table)" in text
    full = read_table(out)
    assert full.complete and full.rows[:len(part)] == part.rows  # the finished rows were not run again
