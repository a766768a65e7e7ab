#!/usr/bin/env bash
# Builds the FMU and runs the paper's scenario A through fmpy (prints the
# peaks, writes out/scenario_a.png). Works on a fresh machine: it makes the
# Python venv it needs.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
fmu=$(cargo run --release --quiet --bin build_fmu | tail -n 1)
.venv/bin/python examples/scenario_a.py "$fmu"
