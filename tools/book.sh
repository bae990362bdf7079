#!/usr/bin/env bash
# The book's stages, called by ./run.sh (which sets up .venv first):
#   tools/book.sh sysdeps   npm (to vendor JavaScript) and, with --test, Debian's chromium (the browser
#                           check) and shellcheck (actionlint's check of the workflow's scripts)
#   tools/book.sh vendor    MathJax 3 and the widget manager into book/_vendor (tools/vendor_js.sh)
#   tools/book.sh build     jupyter-book build . -W from scratch into _build/html (every notebook executed)
#   tools/book.sh sweeps    every table of the sweep pages into _sweeps/ (computed, resumed or read:
#                           python -m pptc.sweepstudy), so that nbval and the build only read them
#   tools/book.sh nbval     every book notebook executed by nbval; checked outputs compared
#   tools/book.sh browser   the browser check of _build/html (tools/check_site.py)
#   tools/book.sh stored    every notebook holds exactly its checked outputs (tools/nbstore.py check)
#   tools/book.sh pdf       the PDF edition _build/html/pptc-book.pdf from the html build (tools/pdf_edition.py:
#                           Chromium prints the single-page build made from the same Sphinx environment)
#   tools/book.sh bundle    the reproduction bundle _build/html/pptc-book-reproduction.zip (tools/bundle.py:
#                           executed notebooks, figure data from out/, sweep tables, environment, manifest)
#   tools/book.sh editions  the tests that read the PDF and the bundle (tests/editions)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
say() { echo "book.sh: $*" >&2; }
die() { say "$*"; exit 1; }

as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"
  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then sudo "$@"
  else die "installing system packages needs root: run '$*' as root, then ./run.sh again."
  fi
}

apt_install() {  # apt_install PACKAGE...: quiet, with an index update only when the first try fails
  local log
  log=$(mktemp "${TMPDIR:-/tmp}/pptc-apt.XXXXXX.log")
  if as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@" >"$log" 2>&1 ||
     { as_root apt-get update -q >>"$log" 2>&1 && as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@" >>"$log" 2>&1; }; then
    rm -f "$log"
  else
    tail -n 20 "$log" >&2
    die "apt-get install $* failed (log: $log)."
  fi
}

# npm vendors MathJax and the widget JavaScript; chromium prints the PDF edition (and, in the tests, runs the
# browser check); with --test, shellcheck (actionlint's check of the workflow's scripts) and poppler-utils
# (pdftotext and pdfinfo, with which the tests read the PDF).
sysdeps() {
  local missing=()
  command -v npm >/dev/null || missing+=(npm)
  [ -x /usr/bin/chromium ] || missing+=(chromium)
  if [ "${1:-}" = "--test" ]; then
    command -v shellcheck >/dev/null || missing+=(shellcheck)
    command -v pdftotext >/dev/null && command -v pdfinfo >/dev/null || missing+=(poppler-utils)
  fi
  if [ ${#missing[@]} -gt 0 ]; then
    say "installing ${missing[*]} (Debian) ..."
    apt_install "${missing[@]}"
  fi
}

vendor() { bash tools/vendor_js.sh; }

build() {
  rm -rf _build
  local start=$SECONDS
  # -W: any warning fails the build; --keep-going lists them all first
  # (jupyter-book 1 has no __main__: its console script is the entry point)
  if ! .venv/bin/jupyter-book build . -W --keep-going >_build.log 2>&1; then
    grep -E "WARNING|ERROR|Error|Traceback" _build.log | grep -v "Kernel is running over TCP" | head -n 60 >&2 || true
    die "the book did not build (full log: _build.log)."
  fi
  local n
  n=$(find _build/html/book -name '*.html' | wc -l)
  say "book built in $((SECONDS - start)) s: $n pages in _build/html (open _build/html/index.html)"
}

# With notebooks among its arguments, nbval runs those alone: pytest drops a path given twice, so adding them to
# book/*.ipynb would run every page (the perturbed stage once ran the sweep pages that way, recomputing their
# 6,918 runs at its tolerance). Other arguments go to pytest.
nbval() {
  local a pages=(book/*.ipynb)
  for a in "$@"; do case "$a" in *.ipynb) pages=(); break ;; esac; done
  MPLBACKEND=module://matplotlib_inline.backend_inline "$PY" -m pytest --nbval-lax --nbval-current-env \
    -p no:cacheprovider -q "${pages[@]}" "$@"
}

browser() { "$PY" tools/check_site.py _build/html --report _build/browser-check.json "$@"; }

stored() { "$PY" tools/nbstore.py check; }

sweeps() { "$PY" -m pptc.studies.sweepstudy; }

pdf() { "$PY" tools/pdf_edition.py "$@"; }

bundle() { "$PY" tools/bundle.py "$@"; }

editions() { MPLBACKEND=Agg "$PY" -m pytest -q -p no:cacheprovider tests/editions "$@"; }

stage=${1:?usage: tools/book.sh sysdeps|vendor|sweeps|build|nbval|browser|stored|pdf|bundle|editions}
shift
case "$stage" in
  sysdeps) sysdeps "$@" ;;
  vendor) vendor ;;
  sweeps) sweeps ;;
  build) build ;;
  nbval) nbval "$@" ;;
  browser) browser "$@" ;;
  stored) stored ;;
  pdf) pdf "$@" ;;
  bundle) bundle "$@" ;;
  editions) editions "$@" ;;
  *) die "unknown stage '$stage'" ;;
esac
