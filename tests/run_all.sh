#!/usr/bin/env bash
# Runs every test: the Rust unit and integration tests, then the Python tests
# that drive the built FMU with fmpy. Makes the Python venv it needs.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
cargo test
# The pytest session builds the FMU from this checkout (tests/python/conftest.py).
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider
