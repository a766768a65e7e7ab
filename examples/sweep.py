#!/usr/bin/env python3
"""Wind-case sweeps of the tethered-aerostat FMU on Dask.

    python examples/sweep.py run --config examples/sweep_default.toml
    python examples/sweep.py run --zenith 0:60:30 --azimuth 0 --seeds 1 --duration 20 --workers 2
    python examples/sweep.py run ... --scheduler tcp://HOST:8786
    python examples/sweep.py run --cases my_cases.csv --seeds 3 ...
    python examples/sweep.py run --lhs 50 --lhs-seed 1 --zenith 0,60 --azimuth 0,120 ...
    python examples/sweep.py report out/sweep/default/cases.csv

See examples/sweep_README.md.
"""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from aerostat_sweep.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
