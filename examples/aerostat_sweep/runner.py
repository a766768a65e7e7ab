"""Running a sweep: the cases still to do, on Dask (a LocalCluster by default,
or an existing scheduler) or one by one in this process, with every finished
row appended to the table as it arrives.

Partitioning: every case is its own Dask task, but no task builds an FMU.
Each worker holds one FMU instance (per thread) in a worker plugin and runs
whichever cases the scheduler hands it through fmi2Reset, so an instance is
instantiated once per worker, as in fmpy's parameter-variation example,
while the scheduler still balances load case by case, a dead worker costs
only the case it was running (Dask reschedules it), and the progress bar and
the table advance one case at a time.
"""
from __future__ import annotations

import dataclasses
import datetime
import hashlib
import importlib.util
import logging
import os
import pathlib
import sys
import tempfile
import time
import uuid
from typing import Any, Callable, Sequence

from .grid import Case
from .table import ResultTable
from . import worker as worker_mod
from .worker import FmuCaseRunner, file_sha256


@dataclasses.dataclass
class SweepResult:
    """What a sweep did."""

    total: int          #: cases in the grid
    skipped: int        #: already in the table (finished), not recomputed
    computed: int       #: run now
    ok: int             #: of those, finished normally
    failed: int         #: of those, the FMU reported an error
    lost: int           #: of those, no result (worker died repeatedly or infrastructure error); retried next run
    wall_s: float       #: wall time of the whole sweep, cluster start-up included
    workers: int        #: worker threads used (1 for serial)
    run_id: str
    startup_s: float = 0.0  #: of wall_s, starting the cluster (or connecting) and shipping the FMU

    @property
    def cases_per_min(self) -> float:
        return 60.0 * self.computed / self.wall_s if self.wall_s > 0 else float("nan")

    def describe(self) -> str:
        return (f"{self.computed} cases run ({self.ok} ok, {self.failed} failed, {self.lost} lost), "
                f"{self.skipped} already done, of {self.total}; wall {self.wall_s:.1f} s (start-up "
                f"{self.startup_s:.1f} s) on {self.workers} worker(s): {self.cases_per_min:.1f} cases/min")


def check_settings(fmu_path, cases: Sequence[Case]) -> None:
    """Fails early, before any worker starts, if a case sets a variable the FMU lacks or cannot take."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    variables = {v.name: v for v in md.modelVariables}
    for case in cases[:1] + [c for c in cases if c.extra][:1]:
        for name in case.fmu_settings():
            v = variables.get(name)
            if v is None:
                raise ValueError(f"the FMU has no variable '{name}'")
            if v.causality not in ("parameter", "input"):
                raise ValueError(f"'{name}' is an {v.causality}, not a parameter")


def _row(case: Case, result: dict[str, Any], run_id: str, fmu_sha: str) -> dict[str, Any]:
    row = {"case_id": case.case_id, **case.inputs(), **result}
    row["run_id"] = run_id
    row["fmu_sha256"] = fmu_sha[:16]
    row["finished_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    return row


def _lost(case: Case, why: str) -> dict[str, Any]:
    return {"case_id": case.case_id, "status": "lost", "error": why}


def run_sweep(cases: Sequence[Case], fmu_path, table_path, *, scheduler: str | None = None,
              workers: int | None = None, serial: bool = False, fresh_instance: bool = False,
              retry_failed: bool = False, progress: bool = True, allow_other_fmu: bool = False,
              on_row: Callable[[dict[str, Any]], None] | None = None,
              local_directory: str | os.PathLike | None = None, max_in_flight: int | None = None) -> SweepResult:
    """Runs the cases of `cases` that `table_path` does not hold yet and appends their rows.

    scheduler: address of an existing Dask scheduler (tcp://HOST:8786); None starts a LocalCluster
    with `workers` single-threaded worker processes (default: one per core). serial: no Dask, one
    FMU instance in this process (fresh_instance: a new instance per case instead of fmi2Reset).
    on_row: called with every row written (tests use it to act mid-sweep).
    """
    fmu_path = pathlib.Path(fmu_path)
    fmu_sha = file_sha256(fmu_path)
    table = ResultTable(table_path)
    others = {r["fmu_sha256"] for r in table.rows.values() if r.get("fmu_sha256")} - {fmu_sha[:16]}
    if others and not allow_other_fmu:
        raise RuntimeError(f"{table.path} holds results of another FMU build ({sorted(others)}; this one is "
                           f"{fmu_sha[:16]}): use another table, or allow_other_fmu / --allow-other-fmu to mix them")
    done = table.finished(retry_failed)
    todo = [c for c in cases if c.case_id not in done]
    run_id = uuid.uuid4().hex[:12]
    counts = {"ok": 0, "failed": 0, "lost": 0}
    if todo:
        check_settings(fmu_path, todo)

    from tqdm import tqdm

    bar = tqdm(total=len(cases), initial=len(cases) - len(todo), unit="case", desc="sweep", disable=not progress,
               dynamic_ncols=True, smoothing=0.1, file=sys.stderr)

    def emit(case: Case, result: dict[str, Any]) -> None:
        row = _row(case, result, run_id, fmu_sha)
        table.append(row)
        counts[row["status"]] = counts.get(row["status"], 0) + 1
        bar.update(1)
        if row["status"] != "ok":
            bar.write(f"case {case.case_id} ({case.controller.label}, zenith {case.zenith_deg:g}, azimuth "
                      f"{case.azimuth_deg:g}, wind dir {case.wind_direction_deg:g}, seed {case.seed}) "
                      f"{row['status']}: {row['error']}", file=sys.stderr)
        if on_row is not None:
            on_row(row)

    t0 = time.perf_counter()
    n_workers = 1
    startup = 0.0
    try:
        if not todo:
            pass
        elif serial:
            runner = None if fresh_instance else FmuCaseRunner(fmu_path)
            try:
                for case in todo:
                    r = FmuCaseRunner(fmu_path) if fresh_instance else runner
                    try:
                        emit(case, r.run(case.task()))
                    finally:
                        if fresh_instance:
                            r.close()
            finally:
                if runner is not None:
                    runner.close()
        else:
            n_workers, startup = _run_dask(todo, fmu_path, fmu_sha, emit, scheduler=scheduler, workers=workers,
                                  local_directory=local_directory, max_in_flight=max_in_flight)
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    table.compact()
    return SweepResult(total=len(cases), skipped=len(cases) - len(todo), computed=sum(counts.values()),
                       ok=counts["ok"], failed=counts["failed"], lost=counts["lost"], wall_s=wall,
                       workers=n_workers, run_id=run_id, startup_s=startup)


def _versioned_worker_module(directory: pathlib.Path):
    """worker.py (self-contained) as module aerostat_sweep_worker_<hash of its source>, written to
    `directory` and imported here under that name too, so tasks pickle by reference to it."""
    src = pathlib.Path(worker_mod.__file__).read_bytes()
    name = f"aerostat_sweep_worker_{hashlib.sha256(src).hexdigest()[:12]}"
    path = directory / f"{name}.py"
    path.write_bytes(src)
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return path, sys.modules[name]


def _run_dask(todo: Sequence[Case], fmu_path: pathlib.Path, fmu_sha: str, emit, *, scheduler, workers,
              local_directory, max_in_flight) -> tuple[int, float]:
    from distributed import Client, LocalCluster, as_completed
    from distributed.scheduler import KilledWorker

    scratch = None
    cluster = None
    t0 = time.perf_counter()
    wmod = worker_mod
    if scheduler:
        client = Client(scheduler)
        # The scheduler and workers of an existing cluster need not have this repository, and may
        # be long-lived: ship the worker module under a name unique to its content, so that a
        # worker never runs a stale copy imported for an earlier sweep.
        with tempfile.TemporaryDirectory(prefix="aerostat_sweep_pkg_") as d:
            path, wmod = _versioned_worker_module(pathlib.Path(d))
            client.upload_file(str(path))
    else:
        if local_directory is None:
            scratch = tempfile.TemporaryDirectory(prefix="aerostat_sweep_dask_")
            local_directory = scratch.name
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None, local_directory=str(local_directory),
                               silence_logs=logging.CRITICAL)
        client = Client(cluster)
    try:
        plugin = wmod.FmuPlugin(fmu_path.read_bytes(), fmu_sha)
        client.register_plugin(plugin, name=plugin.name)
        threads = max(1, sum(client.nthreads().values()))
        window = max_in_flight or max(8, 4 * threads)
        startup = time.perf_counter() - t0
        by_key: dict[str, Case] = {}
        queue = list(todo)

        def submit():
            case = queue.pop(0)
            fut = client.submit(wmod.run_case_on_worker, case.task(), plugin.name,
                                key=f"aerostat-case-{case.case_id}", pure=False)
            by_key[fut.key] = case
            return fut

        pending = as_completed([submit() for _ in range(min(window, len(queue)))])
        for fut in pending:
            case = by_key.pop(fut.key)
            try:
                result = fut.result()
            except KilledWorker as e:
                result = _lost(case, f"lost: its worker died while running it, too often ({e})")
            except Exception as e:  # not an FMU error (those come back as rows): record, go on
                result = _lost(case, f"lost: {type(e).__name__}: {e}")
            fut.release()
            emit(case, result)
            if queue:
                pending.add(submit())
        return threads, startup
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        if scratch is not None:
            scratch.cleanup()
