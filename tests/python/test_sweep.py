"""Tests of examples/sweep.py: Dask gives the same table as one-by-one runs,
a killed sweep resumes without recomputing, a killed worker costs only its
case in flight, and a diverging gain set is recorded with the FMU's message.

Grids are tiny (10 s cases, at most 2 workers): the machine is shared.
"""
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "examples"))

from aerostat_sweep import Case, Controller, Grid, ResultTable, comparable, read_table, run_sweep  # noqa: E402
from aerostat_sweep.table import COLUMNS  # noqa: E402

ON = Controller.on(5.0, 5.0, 2.0)
#: Negative derivative gain: the winch loop pumps energy in and the FMU's
#: state goes non-finite within a second (fmi2DoStep returns fmi2Discard).
DIVERGING = Controller.on(5.0, 5.0, -50.0)


def four_cases():
    """Four different 10 s cases: zenith, azimuth, wind direction, control and seed all vary."""
    return [
        Case(zenith_deg=0.0, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0, controller=ON, seed=1,
             duration_s=10.0),
        Case(zenith_deg=0.0, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=60.0,
             controller=Controller.off(), seed=2, duration_s=10.0),
        Case(zenith_deg=45.0, azimuth_deg=30.0, wind_speed_m_s=10.0, wind_direction_deg=120.0, controller=ON, seed=3,
             duration_s=10.0),
        Case(zenith_deg=45.0, azimuth_deg=90.0, wind_speed_m_s=8.0, wind_direction_deg=0.0,
             controller=Controller.off(), seed=1, duration_s=10.0),
    ]


def complete_rows(path):
    """Rows fully written so far (read only: the sweep is still writing)."""
    return max(0, path.read_bytes().count(b"\n") - 1) if path.exists() else 0


def dask_dir(tmp_path):
    d = tmp_path / "dask"
    d.mkdir(exist_ok=True)
    return d


def test_dask_table_is_bit_identical_to_one_by_one_runs(fmu_path, tmp_path):
    cases = four_cases()
    serial = run_sweep(cases, fmu_path, tmp_path / "serial.csv", serial=True, fresh_instance=True, progress=False)
    dask = run_sweep(cases, fmu_path, tmp_path / "dask.csv", workers=2, progress=False,
                     local_directory=dask_dir(tmp_path))
    assert (serial.ok, dask.ok, dask.workers) == (4, 4, 2)
    a, b = read_table(tmp_path / "serial.csv"), read_table(tmp_path / "dask.csv")
    assert {r["case_id"] for r in a} == {c.case_id for c in cases}
    # Every input and every number, floats compared exactly (they round-trip through repr).
    assert comparable(a) == comparable(b)
    # The numbers are real: the cases differ, and control cuts the error at zenith 0.
    peaks = {r["case_id"]: r["peak_focal_m"] for r in b}
    assert len(set(peaks.values())) == 4
    assert peaks[cases[0].case_id] < 0.5 * peaks[cases[1].case_id]
    # On Dask the instances were reused through fmi2Reset (serial runs had a fresh one per case).
    assert max(r["instance_runs"] for r in b) >= 2
    assert {r["instance_runs"] for r in a} == {1}
    assert len({r["worker"] for r in b}) == 2


def test_killed_sweep_resumes_without_recomputing(fmu_path, tmp_path):
    table = tmp_path / "cases.csv"
    grid = ["--zenith", "0,30,60", "--azimuth", "0", "--wind-direction", "0,60", "--controller", "on,off",
            "--seeds", "1", "--duration", "10"]
    cmd = [sys.executable, str(REPO / "examples" / "sweep.py"), "run", *grid, "--out", str(table),
           "--fmu", str(fmu_path), "--workers", "1", "--no-report", "--no-progress"]
    total = 3 * 2 * 2
    # Its own session, so that the kill takes the LocalCluster's worker processes too.
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 300
        while complete_rows(table) < 3:
            assert proc.poll() is None, f"the sweep ended before it could be killed: {proc.stdout.read()}"
            assert time.monotonic() < deadline, "no rows after 300 s"
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    first = read_table(table)
    assert 3 <= len(first) < total, "the kill was meant to land midway"
    lines_before = table.read_text().splitlines()
    # As if the kill had torn the line being written: the rerun must drop it.
    with open(table, "a") as f:
        f.write("0123456789abcdef,30.0,0.0,10.0")

    grid_obj = Grid.default().update({"zenith_deg": "0,30,60", "azimuth_deg": "0", "wind_direction_deg": "0,60",
                                      "controller": "on,off", "seeds": 1, "duration_s": 10.0})
    cases = grid_obj.cases()
    assert len(cases) == total
    again = run_sweep(cases, fmu_path, table, workers=1, progress=False, local_directory=dask_dir(tmp_path))
    assert (again.skipped, again.computed, again.ok) == (len(first), total - len(first), total - len(first))
    final = read_table(table)
    assert sorted(r["case_id"] for r in final) == sorted(c.case_id for c in cases)
    # The rows of the killed run are untouched (same lines, same run), the rest are new.
    assert table.read_text().splitlines()[: len(lines_before)] == lines_before
    old_runs = {r["run_id"] for r in first}
    assert len(old_runs) == 1
    assert sum(r["run_id"] in old_runs for r in final) == len(first)
    assert sum(r["run_id"] == again.run_id for r in final) == total - len(first)
    assert len(table.read_text().splitlines()) == total + 1  # header + one row per case
    # And the resumed table is the table an uninterrupted run gives.
    ref = run_sweep(cases, fmu_path, tmp_path / "ref.csv", serial=True, progress=False)
    assert comparable(final) == comparable(read_table(tmp_path / "ref.csv"))
    # A third run has nothing left to do.
    assert run_sweep(cases, fmu_path, table, serial=True, progress=False).computed == 0


def test_killed_worker_loses_only_its_case_in_flight(fmu_path, tmp_path):
    cases = [Case(zenith_deg=z, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0, controller=c, seed=1,
                  duration_s=10.0) for z in (0.0, 30.0, 60.0) for c in (ON, Controller.off())]
    killed = []

    def kill_first_worker(row):
        if not killed:
            pid = int(row["worker"].rsplit(":", 1)[1])
            assert pid != os.getpid()
            os.kill(pid, signal.SIGKILL)  # a worker process of this test's LocalCluster
            killed.append(pid)

    res = run_sweep(cases, fmu_path, tmp_path / "cases.csv", workers=2, progress=False, on_row=kill_first_worker,
                    local_directory=dask_dir(tmp_path))
    rows = read_table(tmp_path / "cases.csv")
    assert killed
    assert (res.computed, res.ok, res.lost) == (len(cases), len(cases), 0)
    assert len(rows) == len(cases) and all(r["status"] == "ok" for r in rows)
    # Only the first row can come from the killed process; the others ran elsewhere or after a retry.
    assert sum(r["worker"].endswith(f":{killed[0]}") for r in rows) == 1
    ref = run_sweep(cases, fmu_path, tmp_path / "ref.csv", serial=True, progress=False)
    assert ref.ok == len(cases)
    assert comparable(rows) == comparable(read_table(tmp_path / "ref.csv"))


def test_diverging_gains_are_recorded_as_failed_and_the_sweep_goes_on(fmu_path, tmp_path):
    bad = Case(zenith_deg=0.0, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0, controller=DIVERGING,
               seed=1, duration_s=10.0)
    # It really fails on its own, whichever way it is run.
    alone = run_sweep([bad], fmu_path, tmp_path / "alone.csv", serial=True, fresh_instance=True, progress=False)
    assert (alone.failed, alone.ok) == (1, 0)

    cases = [bad, *four_cases()[:3]]
    res = run_sweep(cases, fmu_path, tmp_path / "cases.csv", workers=2, progress=False,
                    local_directory=dask_dir(tmp_path))
    assert (res.computed, res.ok, res.failed, res.lost) == (4, 3, 1, 0)
    rows = {r["case_id"]: r for r in read_table(tmp_path / "cases.csv")}
    failed = rows[bad.case_id]
    assert failed["status"] == "failed"
    # The FMU's own diagnosis, and the FMI status fmpy saw.
    assert "fmi2DoStep: the simulation diverged after t = " in failed["error"]
    assert "status 2 (discard)" in failed["error"]
    assert 0 < failed["t_end_s"] < bad.duration_s
    assert failed["peak_focal_m"] is None
    for c in cases[1:]:
        r = rows[c.case_id]
        assert r["status"] == "ok" and r["error"] is None and r["peak_focal_m"] > 0
        assert r["t_end_s"] == pytest.approx(c.duration_s)
    # The instance that failed kept serving: after its reset, the good cases still match fresh runs.
    ref = run_sweep(cases[1:], fmu_path, tmp_path / "ref.csv", serial=True, fresh_instance=True, progress=False)
    assert comparable([rows[c.case_id] for c in cases[1:]]) == comparable(read_table(tmp_path / "ref.csv"))
    # A failed case counts as finished: a rerun skips it (and --retry-failed runs it again).
    assert run_sweep(cases, fmu_path, tmp_path / "cases.csv", serial=True, progress=False).computed == 0
    again = run_sweep(cases, fmu_path, tmp_path / "cases.csv", serial=True, progress=False, retry_failed=True)
    assert (again.computed, again.failed) == (1, 1)
    assert len((tmp_path / "cases.csv").read_text().splitlines()) == 1 + len(cases)


@pytest.fixture
def external_cluster(tmp_path):
    """A scheduler and one 2-thread worker started like a user's cluster (`dask scheduler`, `dask worker`),
    from a directory outside the repository with no PYTHONPATH: they cannot import this repository's code."""
    dask_cli = pathlib.Path(sys.executable).parent / "dask"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    sched_file = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(subprocess.Popen([str(dask_cli), "scheduler", "--scheduler-file", str(sched_file), "--port", "0",
                                       "--no-dashboard"], cwd=tmp_path, env=env, start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 120
        while not sched_file.exists():
            assert procs[0].poll() is None and time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
        procs.append(subprocess.Popen([str(dask_cli), "worker", "--scheduler-file", str(sched_file), "--nworkers",
                                       "1", "--nthreads", "2", "--no-dashboard", "--local-directory",
                                       str(tmp_path / "worker")], cwd=tmp_path, env=env, start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        with Client(scheduler_file=str(sched_file), timeout=60) as c:
            c.wait_for_workers(1, timeout=120)
            address = c.scheduler.address
        yield address
    finally:
        # The worker first, while its scheduler is still there to see it off; then the scheduler.
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def test_existing_scheduler_by_address(fmu_path, tmp_path, external_cluster):
    """--scheduler: the worker code is uploaded; two FMU instances share one worker process (2 threads),
    each FMU message reaches its own case."""
    bad = Case(zenith_deg=60.0, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0, controller=DIVERGING,
               seed=1, duration_s=10.0)
    cases = [bad, *four_cases()]
    res = run_sweep(cases, fmu_path, tmp_path / "cases.csv", scheduler=external_cluster, progress=False)
    assert (res.ok, res.failed, res.lost, res.workers) == (4, 1, 0, 2)
    rows = read_table(tmp_path / "cases.csv")
    assert len({r["worker"] for r in rows}) == 1
    errors = [r["error"] for r in rows if r["status"] == "failed"]
    assert len(errors) == 1 and "the simulation diverged" in errors[0]
    assert all(r["error"] is None for r in rows if r["status"] == "ok")
    ref = run_sweep(cases, fmu_path, tmp_path / "ref.csv", serial=True, fresh_instance=True, progress=False)
    assert comparable(rows) == comparable(read_table(tmp_path / "ref.csv"))


def test_grid_ids_and_parsing():
    g = Grid.default()
    cases = g.cases()
    assert len(cases) == 5 * 5 * 3 * 2 * 3 == 450
    assert len({c.case_id for c in cases}) == 450
    # Ids are stable: same inputs, same id, whatever the listing order.
    h = Grid.default().update({"zenith_deg": "60,45,30,15,0", "wind_direction_deg": [120, 0, 60]})
    assert sorted(c.case_id for c in h.cases()) == sorted(c.case_id for c in cases)
    assert sorted({c.zenith_deg for c in cases}) == [0.0, 15.0, 30.0, 45.0, 60.0]
    assert g.update({"controller": "off,1/1/4"}).controllers == [Controller.off(), Controller.on(1, 1, 4)]
    with pytest.raises(ValueError):
        Grid.default().update({"duration_s": 4.0})  # before the wind onset: nothing to measure
    with pytest.raises(ValueError):
        Grid.default().update({"zenith": "0:60"})  # unknown key


def test_report_decides_findings_from_the_numbers(tmp_path):
    """A synthetic table where zenith matters a lot, azimuth not at all and wind direction a little."""
    from aerostat_sweep.report import write_report

    table = ResultTable(tmp_path / "t.csv")
    for z in (0.0, 30.0, 60.0):
        for a in (0.0, 60.0):
            for w in (0.0, 90.0):
                for s in (1, 2, 3):
                    c = Case(zenith_deg=z, azimuth_deg=a, wind_speed_m_s=10.0, wind_direction_deg=w,
                             controller=Controller.off(), seed=s, duration_s=10.0)
                    peak = (1.0 + z / 10.0) * (1.3 if w else 1.0) + 0.01 * s
                    table.append({**c.inputs(), "case_id": c.case_id, "status": "ok", "peak_focal_m": peak,
                                  "rms_focal_m": peak / 2, "peak_out_of_plane_m": 0.1})
    summary = write_report(tmp_path / "t.csv", tmp_path / "report").read_text()
    line = [ln for ln in summary.splitlines() if ln.startswith("| uncontrolled |")][0]
    assert line.count("| holds") == 3, line
    assert (tmp_path / "report" / "heatmap_peak_focal_uncontrolled_wind10.png").stat().st_size > 1000
    # Now make azimuth dominate: the azimuth finding must flip to "does not hold".
    table2 = ResultTable(tmp_path / "t2.csv")
    for r in read_table(tmp_path / "t.csv"):
        r = dict(r)
        if r["azimuth_deg"] == 60.0:
            r["peak_focal_m"] *= 3
        table2.append(r)
    summary2 = write_report(tmp_path / "t2.csv", tmp_path / "report2").read_text()
    line2 = [ln for ln in summary2.splitlines() if ln.startswith("| uncontrolled |")][0]
    assert line2.split("|")[4].strip().startswith("does not hold ("), line2
    assert list(COLUMNS)[0] == "case_id"
