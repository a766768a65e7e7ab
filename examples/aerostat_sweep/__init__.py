"""Wind-case sweeps of the tethered-aerostat FMU on Dask (see examples/sweep_README.md).

Modules: grid (cases and their ids; full grid, case list, Latin hypercube),
validate (the study against the FMU's modelDescription.xml), worker (one
reused FMU instance per worker, shipped by value), table (the resumable CSV
and its Parquet copy), runner (Dask or serial), report (heat maps, seed
spread, findings), cli (the command line of examples/sweep.py).
"""
from .grid import Case, Controller, Grid
from .runner import SweepResult, run_sweep
from .table import ResultTable, comparable, read_table, write_parquet

__all__ = ["Case", "Controller", "Grid", "SweepResult", "run_sweep", "ResultTable", "comparable", "read_table", "write_parquet"]
