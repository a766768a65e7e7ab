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

Shipping the code: worker.py goes by value (cloudpickle), inside the plugin
and inside every task, so no worker imports anything of this repository; a
worker that joins late, or that its nanny restarted, gets the plugin from
the scheduler like the others. A study registers one plugin, named after its
table, replaces it when rerun and removes it when it ends.
"""
from __future__ import annotations

import collections
import dataclasses
import datetime
import hashlib
import logging
import os
import pathlib
import pickle
import re
import shutil
import sys
import tempfile
import time
import uuid
from typing import Any, Callable, Sequence

from .grid import Case
from .table import ResultTable, write_parquet
from . import worker as worker_mod
from .worker import UNZIP_PREFIX, FmuCaseRunner, file_sha256

#: Prefix of the scratch directory of a sweep (LocalCluster or serial; the pid of the sweep follows).
SCRATCH_PREFIX = "aerostat_sweep_"


class SweepSetupError(RuntimeError):
    """The sweep could not start (no scheduler, no workers): one line for the user, no traceback."""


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
    not_run: int = 0    #: cases left out because the sweep stopped early
    stopped: str = ""   #: why the sweep stopped early ("" if it did not)
    #: Of the grid's cases, by their status in the table after the sweep (failed ones of earlier runs
    #: included; 'missing' = no row).
    final: dict = dataclasses.field(default_factory=dict)

    @property
    def cases_per_min(self) -> float:
        return 60.0 * self.computed / self.wall_s if self.wall_s > 0 else float("nan")

    def describe(self) -> str:
        return (f"{self.computed} cases run ({self.ok} ok, {self.failed} failed, {self.lost} lost), "
                f"{self.skipped} already done, of {self.total}"
                + (f", {self.not_run} not run" if self.not_run else "")
                + f"; wall {self.wall_s:.1f} s (start-up {self.startup_s:.1f} s) on {self.workers} worker(s): "
                f"{self.cases_per_min:.1f} cases/min")

    @property
    def complete(self) -> bool:
        """Every case of the grid has a row with status ok or failed."""
        return self.final.get("lost", 0) == 0 and self.final.get("missing", 0) == 0


def check_settings(fmu_path, cases: Sequence[Case]) -> None:
    """Fails early, before any worker starts, if a case sets a variable the FMU lacks or cannot take,
    or a value outside its declared type or range (see validate.py)."""
    from .validate import check_cases

    check_cases(fmu_path, cases)


def _row(case: Case, result: dict[str, Any], run_id: str, fmu_sha: str) -> dict[str, Any]:
    row = {"case_id": case.case_id, **case.inputs(), **result}
    row["run_id"] = run_id
    row["fmu_sha256"] = fmu_sha[:16]
    row["finished_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    return row


def _lost(case: Case, why: str) -> dict[str, Any]:
    return {"case_id": case.case_id, "status": "lost", "error": why}


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def prune_stale_dirs(base=None) -> list[str]:
    """Removes the temporary directories of sweeps (and their FMU runners) whose process is gone:
    a sweep killed with SIGKILL cannot clean up after itself; the next one does."""
    base = pathlib.Path(base or tempfile.gettempdir())
    removed = []
    pat = re.compile(rf"^(?:{re.escape(UNZIP_PREFIX)}|{re.escape(SCRATCH_PREFIX)})(\d+)_")
    try:
        entries = list(base.iterdir())
    except OSError:
        return removed
    for p in entries:
        m = pat.match(p.name)
        if m and p.is_dir() and not _pid_alive(int(m.group(1))):
            shutil.rmtree(p, ignore_errors=True)
            removed.append(str(p))
    return removed


class _ErrorGate:
    """Prints each distinct error once, and says stop after `limit` cases with the same error."""

    def __init__(self, limit: int):
        self.limit = limit
        self.counts: collections.Counter = collections.Counter()

    def see(self, error: str) -> tuple[bool, bool]:
        """-> (first time this error is seen, the limit is reached)."""
        self.counts[error] += 1
        n = self.counts[error]
        return n == 1, bool(self.limit) and n >= self.limit


def run_sweep(cases: Sequence[Case], fmu_path, table_path, *, scheduler: str | None = None,
              workers: int | None = None, serial: bool = False, fresh_instance: bool = False,
              retry_failed: bool = False, progress: bool = True, allow_other_fmu: bool = False,
              on_row: Callable[[dict[str, Any]], None] | None = None,
              local_directory: str | os.PathLike | None = None, max_in_flight: int | None = None,
              max_same_error: int = 5, connect_timeout: float = 10.0, worker_timeout: float = 60.0,
              timeseries: bool = False, parquet: bool = True) -> SweepResult:
    """Runs the cases of `cases` that `table_path` does not hold yet and appends their rows.

    scheduler: address of an existing Dask scheduler (tcp://HOST:8786); None starts a LocalCluster
    with `workers` single-threaded worker processes (default: one per core). serial: no Dask, one
    FMU instance in this process (fresh_instance: a new instance per case instead of fmi2Reset).
    on_row: called with every row written (tests use it to act mid-sweep).
    max_same_error: stop after this many cases failed or were lost with the same error (0: never).
    connect_timeout / worker_timeout: how long to wait for the scheduler, and for its first worker.
    timeseries: also save each case's outputs at every communication point, as
    timeseries/<case_id>.parquet next to the table. parquet: write the table as Parquet too.
    """
    fmu_path = pathlib.Path(fmu_path)
    fmu_sha = file_sha256(fmu_path)
    # Before anything is written or started: the whole study against the FMU's declarations.
    check_settings(fmu_path, cases)
    table = ResultTable(table_path)
    others = {r["fmu_sha256"] for r in table.rows.values() if r.get("fmu_sha256")} - {fmu_sha[:16]}
    if others and not allow_other_fmu:
        raise RuntimeError(f"{table.path} holds results of another FMU build ({sorted(others)}; this one is "
                           f"{fmu_sha[:16]}): use another table, or allow_other_fmu / --allow-other-fmu to mix them")
    done = table.finished(retry_failed)
    todo = [c for c in cases if c.case_id not in done]
    run_id = uuid.uuid4().hex[:12]
    counts = {"ok": 0, "failed": 0, "lost": 0}
    gate = _ErrorGate(max_same_error)
    stop: list[str] = []
    first_case: dict[str, str] = {}
    series_dir = table.path.parent / "timeseries"
    prune_stale_dirs()

    from tqdm import tqdm

    bar = tqdm(total=len(cases), initial=len(cases) - len(todo), unit="case", desc="sweep", disable=not progress,
               dynamic_ncols=True, smoothing=0.1, file=sys.stderr)

    def emit(case: Case, result: dict[str, Any]) -> bool:
        """Writes the row; False once the sweep should stop."""
        series = result.pop("timeseries", None)
        if series is not None:
            _write_series(series_dir / f"{case.case_id}.parquet", series, case.step_s)
        row = _row(case, result, run_id, fmu_sha)
        table.append(row)
        counts[row["status"]] = counts.get(row["status"], 0) + 1
        bar.update(1)
        if row["status"] != "ok":
            first, limit = gate.see(row["error"] or "")
            if first:
                first_case[row["error"] or ""] = case.case_id
                bar.write(f"case {case.case_id} ({case.controller.label}, zenith {case.zenith_deg:g}, azimuth "
                          f"{case.azimuth_deg:g}, wind dir {case.wind_direction_deg:g}, seed {case.seed}) "
                          f"{row['status']}: {row['error']}", file=sys.stderr)
            if limit and not stop:
                stop.append(f"{gate.counts[row['error'] or '']} cases {row['status']} with the same error (printed "
                            f"above, for case {first_case[row['error'] or '']})")
        if on_row is not None:
            on_row(row)
        return not stop

    tasks = {c.case_id: dict(c.task(), timeseries=bool(timeseries)) for c in todo}
    t0 = time.perf_counter()
    n_workers = 1
    startup = 0.0
    try:
        if not todo:
            pass
        elif serial:
            with tempfile.TemporaryDirectory(prefix=f"{SCRATCH_PREFIX}{os.getpid()}_") as work:
                runner = None if fresh_instance else FmuCaseRunner(fmu_path, workdir=work)
                try:
                    for case in todo:
                        r = FmuCaseRunner(fmu_path, workdir=work) if fresh_instance else runner
                        try:
                            if not emit(case, r.run(tasks[case.case_id])):
                                break
                        finally:
                            if fresh_instance:
                                r.close()
                finally:
                    if runner is not None:
                        runner.close()
        else:
            n_workers, startup = _run_dask(todo, tasks, fmu_path, fmu_sha, emit, table.path, scheduler=scheduler,
                                           workers=workers, local_directory=local_directory,
                                           max_in_flight=max_in_flight, connect_timeout=connect_timeout,
                                           worker_timeout=worker_timeout)
    finally:
        bar.close()
        table.compact()
        if parquet:
            try:
                write_parquet(table)
            except ImportError:
                print("warning: no Parquet copy of the table: pyarrow is not installed (pip install -r "
                      "requirements.txt)", file=sys.stderr)
    wall = time.perf_counter() - t0
    computed = sum(counts.values())
    final = collections.Counter(table.rows[c.case_id]["status"] if c.case_id in table.rows else "missing"
                                for c in cases)
    return SweepResult(total=len(cases), skipped=len(cases) - len(todo), computed=computed,
                       ok=counts["ok"], failed=counts["failed"], lost=counts["lost"], wall_s=wall,
                       workers=n_workers, run_id=run_id, startup_s=startup, not_run=len(todo) - computed,
                       stopped=stop[0] if stop else "", final=dict(final))


def _write_series(path: pathlib.Path, buf, step_s: float) -> None:
    """One case's outputs at every communication point (time_s and the worker's OUTPUTS), as Parquet."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    path.parent.mkdir(parents=True, exist_ok=True)
    cols = {"time_s": np.arange(len(buf)) * step_s}
    cols.update({name: buf[:, j] for j, name in enumerate(worker_mod.OUTPUTS)})
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    pq.write_table(pa.table(cols), tmp)
    os.replace(tmp, path)


class _Call:
    """Pickles as the call fn(*args): unpickling it runs the function. With fn's module registered
    for pickling by value, `pickle.loads(cloudpickle.dumps(_Call(fn, ...)))` runs fn's code on a
    worker that has never seen its module. (Dask pickles a task graph by reference, and the scheduler
    unpickles it: a task of pickle.loads on bytes needs nothing but the standard library there.)"""

    def __init__(self, fn, *args):
        self.fn, self.args = fn, args

    def __reduce__(self):
        return self.fn, self.args


def _by_value(obj) -> bytes:
    import cloudpickle

    return cloudpickle.dumps(obj)


def _connect(scheduler: str, connect_timeout: float, worker_timeout: float):
    from distributed import Client

    try:
        client = Client(scheduler, timeout=connect_timeout)
    except (OSError, TimeoutError, ValueError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise SweepSetupError(f"cannot reach the Dask scheduler at {scheduler} within {connect_timeout:g} s "
                              f"({first})") from None
    try:
        client.wait_for_workers(1, timeout=worker_timeout)
    except (TimeoutError, OSError):
        client.close()
        raise SweepSetupError(f"the Dask scheduler at {scheduler} has no worker after {worker_timeout:g} s: start "
                              f"one with `dask worker {scheduler}` (see examples/sweep_README.md), or wait "
                              "longer with --worker-timeout") from None
    return client


def _run_dask(todo: Sequence[Case], tasks: dict[str, dict], fmu_path: pathlib.Path, fmu_sha: str, emit,
              table_path: pathlib.Path, *, scheduler, workers, local_directory, max_in_flight, connect_timeout,
              worker_timeout) -> tuple[int, float]:
    import cloudpickle
    from distributed import Client, LocalCluster, as_completed
    from distributed.scheduler import KilledWorker

    scratch = None
    cluster = None
    t0 = time.perf_counter()
    if scheduler:
        client = _connect(scheduler, connect_timeout, worker_timeout)
    else:
        if local_directory is None:
            scratch = tempfile.TemporaryDirectory(prefix=f"{SCRATCH_PREFIX}{os.getpid()}_")
            local_directory = scratch.name
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None, local_directory=str(local_directory),
                               silence_logs=logging.CRITICAL)
        client = Client(cluster)
    # One plugin per study (per table): a rerun of the study replaces it, the end of the study removes it.
    name = "aerostat-sweep-" + hashlib.sha256(str(table_path.resolve()).encode()).hexdigest()[:12]
    registered = False
    live: dict[str, Any] = {}
    try:
        cloudpickle.register_pickle_by_value(worker_mod)
        try:
            plugin = worker_mod.FmuPlugin(fmu_path.read_bytes(), fmu_sha, name)
            client.register_plugin(plugin, name=name)
            registered = True
            run_case = worker_mod.run_case_on_worker

            def payload(case: Case) -> bytes:
                return _by_value(_Call(run_case, tasks[case.case_id], name))

            # Pickled now, while worker.py is registered by value.
            payloads = {c.case_id: payload(c) for c in todo}
        finally:
            cloudpickle.unregister_pickle_by_value(worker_mod)
        threads = max(1, sum(client.nthreads().values()))
        window = max_in_flight or max(8, 4 * threads)
        startup = time.perf_counter() - t0
        by_key: dict[str, Case] = {}
        queue = list(todo)

        def submit():
            case = queue.pop(0)
            fut = client.submit(pickle.loads, payloads[case.case_id], key=f"aerostat-case-{case.case_id}",
                                pure=False)
            by_key[fut.key] = case
            live[fut.key] = fut
            return fut

        pending = as_completed([submit() for _ in range(min(window, len(queue)))])
        for fut in pending:
            case = by_key.pop(fut.key)
            live.pop(fut.key, None)
            try:
                result = fut.result()
            except KilledWorker as e:
                result = _lost(case, f"lost: its worker died while running it, too often ({e})")
            except Exception as e:  # not an FMU error (those come back as rows): record, go on
                result = _lost(case, f"lost: {type(e).__name__}: {e}")
            fut.release()
            if not emit(case, result):
                break
            if queue:
                pending.add(submit())
        return threads, startup
    finally:
        try:  # stopped early: the cases in flight are not recorded (a rerun runs them)
            if live:
                client.cancel(list(live.values()))
        except Exception:
            pass
        try:
            if registered:
                client.unregister_worker_plugin(name)
        except Exception:
            pass
        client.close()
        if cluster is not None:
            cluster.close()
        if scratch is not None:
            scratch.cleanup()
