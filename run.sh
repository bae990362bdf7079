#!/usr/bin/env bash
# pptc-book: one script, one job per first argument.
#   ./run.sh                 set everything up, reproduce every figure of the paper into out/, build the
#                            book into _build/html, and beside it the PDF edition (pptc-book.pdf) and the
#                            reproduction bundle (pptc-book-reproduction.zip)
#   ./run.sh reproduce       the same
#   ./run.sh test [ARGS]     set everything up, then everything CI checks: the unit tests (ARGS go
#                            to pytest), the stored notebook outputs, nbval over every notebook, the
#                            book build (-W), the PDF and the bundle, the browser check of the built book
#                            (light and dark, with an accessibility check) and the tests that read the PDF
#                            and the bundle, with the perturbed checks beside them (each simulating test at
#                            PPTC_TOL_SCALE=1.1 or 1.2, nbval at 1.1)
#   ./run.sh perturbed       every simulating test at both factors, and nbval at 1.1
#   ./run.sh converged       nbval over every notebook at 1000x tighter solver tolerances
#   ./run.sh lab             set up, then open the book's notebooks in JupyterLab (as root too)
#
# Every stage, the set-up's included, announces itself and says how long it took; the end prints the
# total. Progress bars are left to terminals: a log that is not one gets the stage lines only.
#
# Besides Python, the book needs npm (to vendor MathJax and the widget JavaScript from the npm
# registry: the built book loads nothing from a CDN) and Debian's chromium (it prints the PDF edition, and runs
# the browser check); the tests need the shell linter shellcheck and poppler-utils (pdftotext, pdfinfo) too.
# They are installed with apt-get when missing (as root, or with sudo). See tools/book.sh.
#
# Set-up: a local virtual environment .venv with the pinned requirements.txt and the library
# installed editable, made with $PYTHON (default python3; Python >= 3.11 is needed, as numpy 2.4
# needs it). A set-up that succeeded writes .venv/.pptc-setup with a fingerprint of
# requirements.txt, pyproject.toml and the interpreter; the next run reuses .venv only while that
# marker is there and current. Without it (a set-up that failed or was interrupted, or an older
# .venv) the install is run again into .venv, and if that fails too .venv is rebuilt from scratch.
# Installs are quiet; on failure the end of pip's log is shown and the whole log kept.
#
# Jobs are functions below and one `case` line each: add a stage by adding both.
set -euo pipefail
cd "$(dirname "$0")"

PY=${PYTHON:-python3}
MIN_PY=(3 11)
VENV=.venv
MARKER=$VENV/.pptc-setup
PIP=(-m pip install --quiet --disable-pip-version-check --progress-bar off)  # its log is a file: no bar

say() { echo "run.sh: $*" >&2; }
die() { say "$*"; exit 1; }

# The total, on success and on failure alike (a stage that dies says why before this line).
RUN_START=$SECONDS
total() {
  local rc=$? job=${JOB:-}
  [ -n "$job" ] || return 0
  if [ "$rc" = 0 ]; then say "'$job' finished in $((SECONDS - RUN_START)) s in total"
  else say "'$job' stopped (exit code $rc) after $((SECONDS - RUN_START)) s in total"
  fi
}
trap total EXIT

usage() {
  cat <<EOF
usage: ./run.sh [reproduce | test [PYTEST ARGS] | perturbed | converged | lab [JUPYTER ARGS]]
  reproduce   set up, write every figure of the paper into out/, build the book, its PDF and the
              reproduction bundle (the default)
  test        set up, then the unit tests, nbval, the book build, the PDF and the bundle, the browser
              check, the tests of the PDF and the bundle, and the perturbed stage (what CI runs)
  perturbed   only the perturbed stage: the simulating unit tests at PPTC_TOL_SCALE=${PERTURB_SCALES[*]}, nbval at ${PERTURB_SCALES[0]}
  converged   every page's checked numbers at 1000x tighter solver tolerances (PPTC_TOL_SCALE=1e-3)
  lab         set up, then JupyterLab on book/ (with --allow-root when run as root, which Jupyter demands)
Python >= ${MIN_PY[0]}.${MIN_PY[1]} is needed; set PYTHON=/path/to/python3.x to choose the interpreter.
EOF
}

# --------------------------------------------------------------------------- set-up
# The version of interpreter $1 as "X.Y.Z", or nothing when it does not run.
py_version() { "$1" -c 'import sys; print("%d.%d.%d" % sys.version_info[:3])' 2>/dev/null || true; }

version_ok() {  # $1 = "X.Y.Z"
  local major minor
  IFS=. read -r major minor _ <<<"$1"
  [ -n "$major" ] && [ -n "$minor" ] || return 1
  [ "$major" -gt "${MIN_PY[0]}" ] || { [ "$major" -eq "${MIN_PY[0]}" ] && [ "$minor" -ge "${MIN_PY[1]}" ]; }
}

check_python() {
  command -v "$PY" >/dev/null 2>&1 ||
    die "no Python interpreter '$PY' found. Python >= ${MIN_PY[0]}.${MIN_PY[1]} is needed: install it, or set PYTHON=/path/to/python3.11 (or newer)."
  local v
  v=$(py_version "$PY")
  [ -n "$v" ] || die "'$PY' does not run as a Python interpreter; set PYTHON=/path/to/python3.11 (or newer)."
  version_ok "$v" ||
    die "Python >= ${MIN_PY[0]}.${MIN_PY[1]} is needed (the pinned numpy 2.4 requires it); '$PY' is Python $v. Set PYTHON=/path/to/python3.11 (or newer). Nothing was created."
  "$PY" -c 'import venv, ensurepip' 2>/dev/null ||
    die "'$PY' (Python $v) has no working venv/ensurepip module (on Debian/Ubuntu: apt-get install python3-venv). Nothing was created."
}

# What a finished set-up was made from: the two files that decide the install, and the interpreter.
fingerprint() { cat requirements.txt pyproject.toml | cksum | tr -s ' ' '-'; echo "python-$(py_version "$VENV/bin/python")"; }

setup_done() {
  [ -x "$VENV/bin/python" ] && [ -f "$MARKER" ] && version_ok "$(py_version "$VENV/bin/python")" &&
    [ "$(cat "$MARKER")" = "$(fingerprint)" ]
}

# Run "$@" with its output appended to $LOG; on failure show the end of what it printed.
quietly() {
  local before
  before=$(wc -l <"$LOG")
  if "$@" >>"$LOG" 2>&1; then return 0; fi
  say "this step failed: $*"
  tail -n "+$((before + 1))" "$LOG" | tail -n 25 | cut -c1-400 | sed 's/^/    /' >&2
  return 1
}

install_into_venv() {
  quietly "$VENV/bin/python" "${PIP[@]}" -r requirements.txt &&
    quietly "$VENV/bin/python" "${PIP[@]}" --no-deps -e .
}

setup() {
  stage "set-up: the Python environment $VENV (requirements.txt, the library installed editable)"
  if setup_done; then say "   $VENV is current (requirements.txt, pyproject.toml and Python unchanged): reused"; stage_done; return 0; fi
  LOG=$(mktemp "${TMPDIR:-/tmp}/pptc-setup.XXXXXX.log")
  rm -f "$MARKER"
  if [ -x "$VENV/bin/python" ] && version_ok "$(py_version "$VENV/bin/python")"; then
    say "   updating the existing $VENV: pip installs the pinned requirements (about a minute the first time) ..."
    if install_into_venv; then
      fingerprint >"$MARKER"; rm -f "$LOG"; stage_done; return 0
    fi
    say "the existing $VENV could not be updated; rebuilding it from scratch."
  fi
  check_python
  say "   creating $VENV with $PY (Python $(py_version "$PY")), then pip installs the pinned requirements (about a minute) ..."
  rm -rf "$VENV"
  if quietly "$PY" -m venv "$VENV" && install_into_venv; then
    fingerprint >"$MARKER"; rm -f "$LOG"; stage_done; return 0
  fi
  die "set-up failed; the full log is $LOG. $VENV is left without its completion marker, so the next ./run.sh starts the set-up again."
}

# The book's system packages (npm; chromium and shellcheck with --test) and the vendored JavaScript.
setup_book() {
  stage "set-up: system packages (npm, chromium${1:+; shellcheck and poppler-utils for the tests}; installed with apt-get only when missing)"
  bash tools/book.sh sysdeps "$@"; stage_done
  stage "set-up: the JavaScript (MathJax and the widget manager into book/_vendor; axe-core, for the browser check, into tools/js/vendor) vendored from npm"
  bash tools/book.sh vendor; stage_done
}

# --------------------------------------------------------------------------- jobs
stage() { say "== $1"; STAGE_START=$SECONDS; }
stage_done() { say "   done in $((SECONDS - STAGE_START)) s"; }

job_reproduce() {
  stage "reproduce the paper's figures into out/"; .venv/bin/python -m pptc reproduce all --out out; stage_done
  stage "the sweep pages' tables into _sweeps/ (6,918 runs, about 3 min on 2 cores the first time, read afterwards)"
  bash tools/book.sh sweeps; stage_done
  stage "build the book into _build/html"; bash tools/book.sh build; stage_done
  job_editions
  say "open _build/html/index.html in a browser (everything it needs is in _build/html, the PDF and the bundle too)"
}

# The two editions beside the HTML, made from the html build: the PDF (Chromium prints the single-page build
# of the same Sphinx environment: no notebook runs again) and the reproduction bundle (the executed notebooks,
# the figure data in out/, the sweep tables, the environment and a manifest).
# With the argument 'figures', the figure data out/ that the bundle packs is written first, beside the PDF's printing
# (./run.sh reproduce writes it before the build).
job_editions() {
  local pid=0 log failed=0
  if [ "${1:-}" = figures ]; then
    log=$(mktemp "${TMPDIR:-/tmp}/pptc-reproduce.XXXXXX.log")
    .venv/bin/python -m pptc reproduce all --out out --no-progress >"$log" 2>&1 &
    pid=$!
  fi
  stage "the PDF edition: _build/html/pptc-book.pdf${1:+ (and beside it Figs. 1-12 with their data into out/, for the bundle)}"
  bash tools/book.sh pdf || failed=1
  if [ "$pid" != 0 ]; then
    if wait "$pid"; then say "   figures: $(tail -n 1 "$log")"
    else failed=1; say "   reproducing the figures into out/ FAILED:"; tail -n 30 "$log" >&2
    fi
    rm -f "$log"
  fi
  [ "$failed" = 0 ] || die "the PDF edition or the figures failed: see above."
  stage_done
  stage "the reproduction bundle: _build/html/pptc-book-reproduction.zip"; bash tools/book.sh bundle; stage_done
}

# JupyterLab on the book's notebooks. Jupyter refuses to start as root without --allow-root ("Running as root
# is not recommended. Use --allow-root to bypass."); the set-up installs system packages as root, so the flag
# is added then, and only then.
job_lab() {
  local root=()
  [ "$(id -u)" != 0 ] || root=(--allow-root)
  say "starting JupyterLab on book/${root[*]:+ (as root: ${root[*]})}; stop it with Ctrl-C"
  exec "$VENV/bin/jupyter" lab "${root[@]}" book/ "$@"
}

# The perturbed stage plays another machine: every run that sets no tolerance of its own is solved with the
# default tolerances times a factor. Which factor exposes a test that asserts more digits than the solve knows
# is a lottery, as a change of machine is (the two tests of issue 11, on the code before it: the fig3 stop test
# failed at 1.01, 1.1, 2 and passed at 0.8-0.99, 1.05, 1.2, 1.5; the fig8 breakpoint test failed at 0.99, 1.05,
# 1.2, 1.5), so the unit tests that simulate run at two factors, and nbval at the first over every page but the
# sweep pages (their 6,918 runs would be recomputed at that tolerance, 3 minutes; `./run.sh converged` checks
# them at 1000x tighter tolerances). The three run side by side on the 2 cores. Left out: the probes of bad
# input (tests/test_robust_cli.py, 105 s, and tests/test_robust_probe.py), which check refusals, exit codes and
# messages, no simulated number.
PERTURB_SCALES=(1.1 1.2)
simulating_tests() {
  grep -l -E 'simulate(_run|_figure|_variant)?\(|RUNS\[|run_sweep|tolerance_nudge' tests/test_*.py |
    grep -v -E 'tests/test_robust_(cli|probe)\.py'
}
non_sweep_pages() { local p; for p in book/*.ipynb; do case "$p" in book/sweep_*) ;; *) echo "$p" ;; esac; done; }

job_test() {
  job_units_and_perturbed_units "$@"
  stage "notebooks hold exactly their checked outputs"; bash tools/book.sh stored; stage_done
  stage "the sweep pages' tables into _sweeps/"; bash tools/book.sh sweeps; stage_done
  job_nbval_and_build perturbed
  job_editions figures
  stage "browser check of the built book, in light and dark mode, with the accessibility check"; bash tools/book.sh browser; stage_done
  stage "the PDF edition and the bundle hold what they promise (tests/editions)"; bash tools/book.sh editions; stage_done
}

# The unit tests (ARGS go to pytest) on one core and, beside them on the other, the simulating tests at perturbed
# tolerances: each at one of the two factors, chosen by a checksum of its name ($PPTC_TEST_SHARD, tests/conftest.py),
# half the cost of both (./run.sh perturbed runs every one at both).
job_units_and_perturbed_units() {
  local files log tmp pid failed=0
  mapfile -t files < <(simulating_tests)
  stage "unit tests, and beside them the ${#files[@]} unit-test files that simulate, each test at PPTC_TOL_SCALE=${PERTURB_SCALES[0]} or ${PERTURB_SCALES[1]} (by its name)"
  log=$(mktemp "${TMPDIR:-/tmp}/pptc-perturbed.XXXXXX.log")
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/pptc-perturbed.XXXXXX")  # its own: two pytest sessions run at once
  (
    rc=0
    for k in 0 1; do
      echo "== PPTC_TOL_SCALE=${PERTURB_SCALES[$k]}, shard $k/2"
      PPTC_TOL_SCALE=${PERTURB_SCALES[$k]} PPTC_TEST_SHARD=$k/2 MPLBACKEND=Agg .venv/bin/python -m pytest -q \
        -p no:cacheprovider --basetemp "$tmp/t$k" "${files[@]}" || rc=1
    done
    exit "$rc"
  ) >"$log" 2>&1 &
  pid=$!
  MPLBACKEND=Agg .venv/bin/python -m pytest tests/ -q --ignore=tests/editions "$@" || failed=1
  if wait "$pid"; then
    say "   perturbed: $(grep -E '^== |passed|failed' "$log" | tr '\n' ' ')"
  else
    [ "$failed" = 1 ] || failed=2
    say "   the simulating tests at perturbed tolerances FAILED:"
    grep -E '^== |^(FAILED|ERROR)|passed|failed' "$log" | tail -n 40 | sed 's/^/     /' >&2
  fi
  rm -rf "$log" "$tmp"
  [ "$failed" != 1 ] || die "unit tests failed: see above."
  [ "$failed" = 0 ] || die "numbers move when the solver's tolerance is perturbed (another machine would see this): see above."
  stage_done
}

# nbval and the book build each execute every notebook in one kernel, one core each: side by side on the 2
# cores (no notebook writes a file; both only read the sweep tables computed before). With the argument
# 'perturbed', nbval over every page but the sweep pages at PPTC_TOL_SCALE=${PERTURB_SCALES[0]} runs beside them as a
# third job (the sweep pages would recompute their 6,918 runs at that tolerance; ./run.sh converged checks them
# at 1000x tighter tolerances).
job_nbval_and_build() {
  local log plog pages=() pid ppid=0 failed=0
  stage "nbval (every notebook executed, checked outputs compared) and the book build (-W), side by side${1:+, and nbval at PPTC_TOL_SCALE=${PERTURB_SCALES[0]}}"
  log=$(mktemp "${TMPDIR:-/tmp}/pptc-nbval.XXXXXX.log")
  plog=$(mktemp "${TMPDIR:-/tmp}/pptc-nbval-perturbed.XXXXXX.log")
  bash tools/book.sh nbval >"$log" 2>&1 &
  pid=$!
  if [ "${1:-}" = perturbed ]; then
    mapfile -t pages < <(non_sweep_pages)
    PPTC_TOL_SCALE=${PERTURB_SCALES[0]} bash tools/book.sh nbval "${pages[@]}" >"$plog" 2>&1 &
    ppid=$!
  fi
  bash tools/book.sh build || failed=1
  if wait "$pid"; then
    say "   nbval: $(tail -n 1 "$log")"
  else
    failed=1
    say "   nbval FAILED:"
    tail -n 60 "$log" >&2
  fi
  if [ "$ppid" != 0 ]; then
    if wait "$ppid"; then
      say "   nbval at PPTC_TOL_SCALE=${PERTURB_SCALES[0]} over ${#pages[@]} pages: $(tail -n 1 "$plog")"
    else
      failed=1
      say "   nbval at PPTC_TOL_SCALE=${PERTURB_SCALES[0]} FAILED (a checked number moves with the tolerance):"
      tail -n 60 "$plog" >&2
    fi
  fi
  rm -f "$log" "$plog"
  [ "$failed" = 0 ] || die "nbval or the book build failed: see above."
  stage_done
}

job_perturbed() {
  local files pages s log tmp pids=() logs=() tmps=() failed=0 k
  mapfile -t files < <(simulating_tests)
  mapfile -t pages < <(non_sweep_pages)
  stage "perturbed numerics (another machine): the ${#files[@]} unit-test files that simulate at PPTC_TOL_SCALE=${PERTURB_SCALES[*]}, and nbval over ${#pages[@]} pages (all but the sweep pages) at ${PERTURB_SCALES[0]}"
  for s in "${PERTURB_SCALES[@]}"; do
    log=$(mktemp "${TMPDIR:-/tmp}/pptc-perturbed-$s.XXXXXX.log")
    tmp=$(mktemp -d "${TMPDIR:-/tmp}/pptc-perturbed-$s.XXXXXX")  # its own: two pytest sessions and nbval run at once
    PPTC_TOL_SCALE=$s MPLBACKEND=Agg .venv/bin/python -m pytest -q -p no:cacheprovider --basetemp "$tmp/t" \
      "${files[@]}" >"$log" 2>&1 &
    pids+=("$!"); logs+=("$log"); tmps+=("$tmp")
  done
  PPTC_TOL_SCALE=${PERTURB_SCALES[0]} bash tools/book.sh nbval "${pages[@]}" || failed=1
  for k in "${!pids[@]}"; do
    if wait "${pids[$k]}"; then
      say "   unit tests at PPTC_TOL_SCALE=${PERTURB_SCALES[$k]}: $(tail -n 1 "${logs[$k]}")"
    else
      failed=1
      say "   unit tests at PPTC_TOL_SCALE=${PERTURB_SCALES[$k]} FAILED:"
      grep -E '^(FAILED|ERROR)|passed|failed' "${logs[$k]}" | tail -n 30 | sed 's/^/     /' >&2
    fi
    rm -rf "${logs[$k]}" "${tmps[$k]}"
  done
  [ "$failed" = 0 ] || die "numbers move when the solver's tolerance is perturbed (another machine would see this): see above."
  stage_done
}

# Every published number converged: nbval over every page (and the sweep tables they read) with every run that
# sets no tolerance of its own solved 1000 times tighter; a checked number that moves fails.
job_converged() {
  stage "the sweep pages' tables at PPTC_TOL_SCALE=1e-3 (6,918 runs, 1000x tighter: about 10 minutes on 2 cores)"
  PPTC_TOL_SCALE=1e-3 bash tools/book.sh sweeps; stage_done
  stage "nbval over every page at PPTC_TOL_SCALE=1e-3: every checked number as published?"
  PPTC_TOL_SCALE=1e-3 bash tools/book.sh nbval; stage_done
}

job=${1:-reproduce}
if [ $# -gt 0 ]; then shift; fi
case "$job" in reproduce | test | perturbed | converged) JOB=$job ;; esac
case "$job" in
  reproduce) setup; setup_book; job_reproduce ;;
  test) setup; setup_book --test; job_test "$@" ;;
  perturbed) setup; setup_book; job_perturbed ;;
  converged) setup; setup_book; job_converged ;;
  lab) setup; job_lab "$@" ;;
  -h | --help | help) usage ;;
  *) usage >&2; exit 2 ;;
esac
