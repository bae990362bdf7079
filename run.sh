#!/usr/bin/env bash
# pptc-book: one script, two jobs.
#   ./run.sh          set everything up, then reproduce every figure of the paper into out/
#   ./run.sh test     set everything up, then run the test suite
# Setup is a local virtual environment (.venv) with the pinned requirements and the
# library installed editable; it is created on first use and reused after.
set -euo pipefail
cd "$(dirname "$0")"

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
.venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps -e .

case "${1:-reproduce}" in
  reproduce)
    .venv/bin/python -m pptc reproduce all --out out
    ;;
  test)
    shift || true
    MPLBACKEND=Agg .venv/bin/python -m pytest tests/ -q "$@"
    ;;
  *)
    echo "usage: ./run.sh [reproduce|test]" >&2
    exit 2
    ;;
esac
