#!/usr/bin/env bash
# Runs every test: the Rust unit and integration tests, then the Python tests
# that drive the built FMU with fmpy. Makes the Python venv it needs.
#   bash tests/run_all.sh          everything (what CI runs)
#   bash tests/run_all.sh --quick  the quick tier: leaves out the long runs
#                                  (Rust tests named long_*, pytest marked slow)
set -euo pipefail
cd "$(dirname "$0")/.."
quick=false
case "${1:-}" in
  --quick) quick=true ;;
  "") ;;
  *) echo "usage: bash tests/run_all.sh [--quick]" >&2; exit 2 ;;
esac
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
if $quick; then
  cargo test -- --skip long_
  # The pytest session builds the FMU from this checkout (tests/python/conftest.py).
  .venv/bin/python -m pytest tests/python -q -p no:cacheprovider -m "not slow"
else
  cargo test
  .venv/bin/python -m pytest tests/python -q -p no:cacheprovider
fi
