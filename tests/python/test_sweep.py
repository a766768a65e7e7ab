"""Tests of examples/sweep.py: Dask gives the same table as one-by-one runs,
a killed sweep resumes without recomputing, a killed worker costs only its
case in flight (on a LocalCluster and on a real loopback `dask scheduler` /
`dask worker` cluster), a diverging gain set is recorded with the FMU's
message, bad studies are refused before anything runs, the report never
pools cases that differ, exit codes tell scripts what happened, and no
temporary directory is left behind.

Grids are tiny (3-10 s cases, at most 2 workers): the machine is shared.
Every Dask listener binds to 127.0.0.1.
"""
import contextlib
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "examples"))

from aerostat_sweep import Case, Controller, Grid, ResultTable, comparable, read_table, run_sweep  # noqa: E402
from aerostat_sweep.table import COLUMNS  # noqa: E402

ON = Controller.on(5.0, 5.0, 2.0)
#: Negative derivative gain: the winch loop pumps energy in and the FMU's
#: state goes non-finite within a second (fmi2DoStep returns fmi2Discard),
#: once the winches' speed and power limits, which would hold it back, are off.
DIVERGING = Controller.on(5.0, 5.0, -50.0)
LIMITS_OFF = (("winch.limits", False),)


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


@pytest.mark.slow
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


@pytest.mark.slow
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


@pytest.mark.slow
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


@pytest.mark.slow
def test_diverging_gains_are_recorded_as_failed_and_the_sweep_goes_on(fmu_path, tmp_path):
    bad = Case(zenith_deg=0.0, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0, controller=DIVERGING, extra=LIMITS_OFF,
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
    assert "fmi2DoStep: the simulation diverged" in failed["error"]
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


#: Every listener of a `dask scheduler` / `dask worker` on loopback: the comm, the nanny and the
#: HTTP (dashboard/metrics) servers (--no-dashboard alone still opens the HTTP server on 0.0.0.0).
LOOPBACK = ["--host", "127.0.0.1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0"]


@contextlib.contextmanager
def dask_cluster(tmp_path, n_workers, nthreads=1):
    """A scheduler and `n_workers` worker processes (each with its nanny, which restarts it when it
    dies) started like a user's cluster (`dask scheduler`, `dask worker`), from a directory outside
    the repository with no PYTHONPATH: they cannot import this repository's code. Yields
    (address, worker Popen objects). Stopped by process group, workers first."""
    dask_cli = pathlib.Path(sys.executable).parent / "dask"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    home = tmp_path / "cluster"
    home.mkdir(exist_ok=True)
    sched_file = home / "scheduler.json"
    procs = []
    try:
        procs.append(subprocess.Popen([str(dask_cli), "scheduler", "--scheduler-file", str(sched_file), "--port", "0",
                                       *LOOPBACK], cwd=home, env=env, start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 120
        while not sched_file.exists():
            assert procs[0].poll() is None and time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
        for i in range(n_workers):
            procs.append(subprocess.Popen([str(dask_cli), "worker", "--scheduler-file", str(sched_file), "--nworkers",
                                           "1", "--nthreads", str(nthreads), *LOOPBACK, "--local-directory",
                                           str(home / f"worker{i}")], cwd=home, env=env, start_new_session=True,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        with Client(scheduler_file=str(sched_file), timeout=60) as c:
            if n_workers:
                c.wait_for_workers(n_workers, timeout=120)
            address = c.scheduler.address
        assert address.startswith("tcp://127.0.0.1:")
        yield address, procs[1:]
    finally:
        # The workers first, while their scheduler is still there to see them off; then the scheduler.
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.fixture
def external_cluster(tmp_path):
    """One 2-thread worker."""
    with dask_cluster(tmp_path, 1, nthreads=2) as (address, _):
        yield address


@pytest.mark.slow
def test_existing_scheduler_by_address(fmu_path, tmp_path, external_cluster):
    """--scheduler: the worker code is uploaded; two FMU instances share one worker process (2 threads),
    each FMU message reaches its own case."""
    bad = Case(zenith_deg=60.0, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0, controller=DIVERGING, extra=LIMITS_OFF,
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


def _worker_pids(client):
    """pid of every worker the scheduler knows now (a dying one may fail to answer: left out)."""
    try:
        return set(client.run(os.getpid, on_error="ignore").values())
    except Exception:
        return set()


@pytest.mark.slow
def test_external_cluster_survives_a_killed_worker(fmu_path, tmp_path):
    """`dask scheduler` + two `dask worker` (nannies) on 127.0.0.1; one worker process is killed mid-study.
    Its nanny restarts it, the restarted worker gets the plugin and the code from the scheduler (nothing
    of this repository is importable there), rejoins and runs cases; every case is in the table once,
    and the table equals a LocalCluster run."""
    from distributed import Client

    cases = [Case(zenith_deg=z, azimuth_deg=a, wind_speed_m_s=10.0, wind_direction_deg=0.0, controller=c, seed=1,
                  duration_s=3.0, wind_onset_s=1.0) for z in (0.0, 30.0, 60.0) for a in (0.0, 60.0)
             for c in (ON, Controller.off())]
    table = tmp_path / "cases.csv"
    with dask_cluster(tmp_path, 2) as (address, worker_procs), Client(address, timeout=60) as watch:
        before = _worker_pids(watch)
        assert len(before) == 2
        killed, rejoined = [], []

        def kill_then_wait_for_the_restart(row):
            if killed:
                return
            pid = int(row["worker"].rsplit(":", 1)[1])
            assert pid in before
            os.kill(pid, signal.SIGKILL)  # the worker process of one of our `dask worker`s (its nanny lives)
            killed.append(pid)
            deadline = time.monotonic() + 120
            while True:  # the study goes on meanwhile on the other worker; hold back the rest until the rejoin
                now = _worker_pids(watch)
                if len(now) == 2 and pid not in now:
                    rejoined.extend(now - before)
                    return
                assert time.monotonic() < deadline, f"the killed worker did not come back: {now}"
                time.sleep(0.2)

        res = run_sweep(cases, fmu_path, table, scheduler=address, progress=False, max_in_flight=2,
                        on_row=kill_then_wait_for_the_restart)
        assert killed and len(rejoined) == 1
        # Both `dask worker` commands are still up (the issue: the nanny's restart failed and it exited).
        assert all(p.poll() is None for p in worker_procs)
        # The study left no plugin behind on the scheduler (and uploaded no file).
        left = watch.run_on_scheduler(lambda dask_scheduler: (
            sorted(dask_scheduler.worker_plugins), sorted(dask_scheduler.plugins)))
        assert not [n for n in left[0] if "aerostat" in n], left
        assert not [n for n in left[1] if "upload" in n.lower() or "aerostat" in n], left
    assert (res.computed, res.ok, res.lost) == (len(cases), len(cases), 0)
    rows = read_table(table)
    assert sorted(r["case_id"] for r in rows) == sorted(c.case_id for c in cases)
    assert len(table.read_text().splitlines()) == 1 + len(cases)
    pids = [int(r["worker"].rsplit(":", 1)[1]) for r in rows]
    assert pids.count(killed[0]) == 1  # only the row written before the kill
    assert rejoined[0] in pids  # the restarted worker ran cases of this study
    ref = run_sweep(cases, fmu_path, tmp_path / "local.csv", workers=2, progress=False,
                    local_directory=dask_dir(tmp_path))
    assert ref.ok == len(cases)
    assert comparable(rows) == comparable(read_table(tmp_path / "local.csv"))


def sweep_cli(*args, env=None, timeout=300):
    cmd = [sys.executable, str(REPO / "examples" / "sweep.py"), *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)


def _free_port():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


SMALL = ["--zenith", "0", "--azimuth", "0", "--wind-direction", "0", "--controller", "off", "--seeds", "1",
         "--duration", "3", "--onset", "1", "--no-report", "--no-progress"]


@pytest.mark.slow
def test_no_worker_and_unreachable_scheduler_are_one_line_errors(fmu_path, tmp_path):
    out = tmp_path / "c.csv"
    nobody = f"tcp://127.0.0.1:{_free_port()}"
    r = sweep_cli("run", *SMALL, "--fmu", str(fmu_path), "--out", str(out), "--scheduler", nobody,
                  "--connect-timeout", "2")
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]  # one line
    assert r.stderr.startswith(f"error: cannot reach the Dask scheduler at {nobody} within 2 s")
    with dask_cluster(tmp_path, 0) as (address, _):
        r = sweep_cli("run", *SMALL, "--fmu", str(fmu_path), "--out", str(out), "--scheduler", address,
                      "--worker-timeout", "2")
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert r.stderr.startswith(f"error: the Dask scheduler at {address} has no worker after 2 s")
    assert read_table(out) == []


def _declared(fmu_path, name):
    """(type, attributes) of a variable, read here from the FMU's modelDescription.xml."""
    import xml.etree.ElementTree as ET
    import zipfile
    with zipfile.ZipFile(fmu_path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    sv = [v for v in root.iter("ScalarVariable") if v.get("name") == name][0]
    el = [e for e in sv if e.tag in ("Real", "Integer", "Boolean")][0]
    return el.tag, el.attrib


def test_a_study_outside_the_model_description_is_refused_before_anything_runs(fmu_path, tmp_path):
    typ, attrs = _declared(fmu_path, "payload.zenith")
    assert typ == "Real" and "max" in attrs
    too_far = float(attrs["max"]) + 5.0
    int_name = "tether.elements"
    assert _declared(fmu_path, int_name)[0] == "Integer"
    out = tmp_path / "c.csv"
    # An unreachable scheduler: had the check come after connecting, this would be a connection error.
    nobody = f"tcp://127.0.0.1:{_free_port()}"
    base = [SMALL[0], f"0,{too_far:g}", *SMALL[2:], "--fmu", str(fmu_path), "--out", str(out), "--scheduler", nobody]
    r = sweep_cli("run", *base, "--param", f"{int_name}=2.5", "--param", "turbulence.sample_interval=true")
    assert r.returncode == 1, r.stderr
    assert "modelDescription.xml" in r.stderr and "cannot reach" not in r.stderr
    assert f"payload.zenith (grid zenith_deg): {too_far!r} (above the declared max {float(attrs['max']):g}" in r.stderr
    assert f"{int_name}: 2.5 (an Integer takes a whole number)" in r.stderr
    assert "turbulence.sample_interval: True (a Real takes a number)" in r.stderr
    assert not out.exists()
    # The same through the API.
    case = Case(zenith_deg=too_far, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0,
                controller=ON, seed=1, duration_s=3.0, wind_onset_s=1.0)
    with pytest.raises(ValueError, match="above the declared max"):
        run_sweep([case], fmu_path, out, serial=True, progress=False)
    assert not out.exists()


def _toml(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("args, expected", [
    (["--zenit", "10"], "unrecognized arguments: --zenit 10"),
    (["--zenith", "0,30", "--param", "payload.zenith=60"], "'payload.zenith' is what the grid's zenith_deg sets"),
    (["--param", "controller.kd=1"], "'controller.kd' is what the grid's controller sets"),
    (["--config", "TOML:bool.toml:[grid]\nturbulence = \"maybe\"\n"],
     "bool.toml: [grid] turbulence: turbulence must be true or false (on/off), got 'maybe'"),
    (["--config", "TOML:syntax.toml:[grid]\nzenith_deg = [0,\n"], "syntax.toml: not valid TOML"),
    (["--config", "TOML:gains.toml:[grid]\ncontroller = [{kp = 1, ki = 1}]\n"],
     "gains.toml: [grid] controller: a gain set needs exactly kp, ki and kd; {'kp': 1, 'ki': 1} lacks kd"),
    (["--config", "TOML:seeds.toml:[grid]\nseeds = true\n"], "seeds.toml: [grid] seeds:"),
    (["--config", "TOML:zen.toml:[grid]\nzenith_deg = [0, true]\n"], "zen.toml: [grid] zenith_deg: True is not a number"),
    (["--duration", "20", "--step", "0.003"],
     "--duration: duration_s 20 is not a whole number of communication steps of 0.003 s"),
    (["--param", "solver.step"], "--param: --param takes NAME=VALUE"),
    (["--param", "solver.step=fast"], "--param: solver.step: 'fast' is not a number or true/false"),
])
def test_bad_studies_are_refused_with_the_file_and_key(tmp_path, args, expected):
    args = [(_toml(tmp_path, *a[5:].split(":", 1)) if a.startswith("TOML:") else a) for a in args]
    r = sweep_cli("run", *args, "--dry-run")
    assert r.returncode in (1, 2), r.stdout
    assert expected in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_the_report_never_pools_cases_that_differ(tmp_path):
    """Two turbulence settings and two durations in one table: four groups, each with its own numbers."""
    from aerostat_sweep.report import Stats, write_report

    table = ResultTable(tmp_path / "t.csv")
    expected = {}
    for turb in (True, False):
        for dur in (10.0, 20.0):
            for s in (1, 2, 3):
                c = Case(zenith_deg=0.0, azimuth_deg=0.0, wind_speed_m_s=10.0, wind_direction_deg=0.0,
                         controller=Controller.off(), seed=s, duration_s=dur, turbulence=turb)
                peak = (2.0 if turb else 1.0) * dur / 10.0 + 0.01 * s
                expected.setdefault((turb, dur), []).append(peak)
                table.append({**c.inputs(), "case_id": c.case_id, "status": "ok", "peak_focal_m": peak,
                              "rms_focal_m": peak / 2, "peak_out_of_plane_m": 0.1})
    rows = read_table(tmp_path / "t.csv")
    st = Stats(rows)
    assert st.differing == ["turbulence", "duration_s"]
    assert len(st.groups) == 4
    medians = sorted(st.cube(g, "median")[0, 0, 0] for g in st.groups)
    assert medians == sorted(float(np.median(v)) for v in expected.values())
    summary = write_report(tmp_path / "t.csv", tmp_path / "report").read_text()
    assert "differ between cases (turbulence, duration_s)" in summary
    for head in ("turbulence on, duration_s 10", "turbulence on, duration_s 20", "turbulence off, duration_s 10",
                 "turbulence off, duration_s 20"):
        assert f"## uncontrolled [{head}], wind 10 m/s" in summary
    assert len(list((tmp_path / "report").glob("heatmap_peak_focal_*.png"))) == 4


@pytest.mark.slow
def test_exit_codes_and_a_stop_after_identical_errors(fmu_path, tmp_path):
    out = tmp_path / "c.csv"
    common = ["--zenith", "0", "--azimuth", "0", "--wind-direction", "0", "--duration", "3", "--onset", "1",
              "--no-report", "--no-progress", "--serial", "--fmu", str(fmu_path), "--out", str(out)]
    ok = sweep_cli("run", *common, "--controller", "on", "--seeds", "1")
    assert ok.returncode == 0, ok.stderr
    # The diverging gains blow up within a second, before the gusts matter: every seed gives the
    # same error. Four seeds, a stop after two: one message, two rows, two cases not run.
    bad = ["--controller", "5/5/-50", "--seed-list", "1,2,3,4", "--param", "winch.limits=false"]
    r = sweep_cli("run", *common, *bad, "--max-same-error", "2")
    assert r.returncode == 3, r.stderr
    assert r.stderr.count("the simulation diverged") == 1, r.stderr
    assert "stopped: 2 cases failed with the same error" in r.stderr
    assert "2 case(s) not run" in r.stderr
    assert sum(x["status"] == "failed" for x in read_table(out)) == 2
    # The rest run; the study is complete but has failed cases: exit code 4 (and again on a rerun).
    r = sweep_cli("run", *common, *bad, "--max-same-error", "0")
    assert r.returncode == 4, r.stderr
    assert sum(x["status"] == "failed" for x in read_table(out)) == 4
    assert sweep_cli("run", *common, *bad).returncode == 4
    assert sweep_cli("run", *common, "--controller", "on", "--seeds", "1").returncode == 0


@pytest.mark.slow
def test_interrupted_runs_leave_no_temporary_directories(fmu_path, tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    table = tmp_path / "c.csv"
    cmd = [sys.executable, str(REPO / "examples" / "sweep.py"), "run", "--zenith", "0,30,60", "--azimuth", "0,60",
           "--wind-direction", "0", "--controller", "on,off", "--seeds", "1", "--duration", "6", "--onset", "1",
           "--workers", "2", "--out", str(table), "--fmu", str(fmu_path), "--no-report", "--no-progress"]

    def run_until(rows, sig):
        proc = subprocess.Popen(cmd, env=env, start_new_session=True, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + 300
            while complete_rows(table) < rows:
                assert proc.poll() is None, proc.stdout.read()
                assert time.monotonic() < deadline
                time.sleep(0.01)
            (os.killpg if sig == signal.SIGKILL else os.kill)(proc.pid, sig)
            return proc.wait(timeout=120)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()

    run_until(2, signal.SIGKILL)  # nothing can clean up after this: the next run does
    assert run_until(complete_rows(table) + 2, signal.SIGTERM) == 130
    assert not [p.name for p in tmp.iterdir() if p.name.startswith("aerostat")]
    # And a run to the end.
    assert subprocess.run(cmd, env=env, capture_output=True).returncode == 0
    assert not [p.name for p in tmp.iterdir() if p.name.startswith("aerostat")]


@pytest.mark.slow
def test_case_list_latin_hypercube_parquet_and_time_series(fmu_path, tmp_path):
    import pyarrow.parquet as pq

    # An explicit case list: controller and seed columns absent, so each row is crossed with the grid's.
    csv_path = tmp_path / "cases_in.csv"
    csv_path.write_text("zenith_deg,azimuth_deg,wind_direction_deg,solver.step\n10,20,30,0.001\n45,0,90,0.0005\n")
    grid = Grid.default().update({"controller": "on,off", "seeds": 1, "duration_s": 3.0, "wind_onset_s": 1.0})
    listed = grid.cases_from_csv(csv_path)
    assert len(listed) == 2 * 2
    assert {(c.zenith_deg, c.azimuth_deg, c.wind_direction_deg, dict(c.extra)["solver.step"]) for c in listed} == {
        (10.0, 20.0, 30.0, 0.001), (45.0, 0.0, 90.0, 0.0005)}
    bad = tmp_path / "bad.csv"
    bad.write_text("zenith_deg,controller\n10,on\nten,off\n")
    with pytest.raises(ValueError, match=r"bad.csv:3: zenith_deg: .ten. is not a number"):
        grid.cases_from_csv(bad)
    bad.write_text("zenith,seed\n10,1\n")
    with pytest.raises(ValueError, match=r"bad.csv: unknown column\(s\) \['zenith'\]"):
        grid.cases_from_csv(bad)

    # A Latin hypercube: one point in each of the n equal strata of every sampled axis.
    g = Grid.default().update({"zenith_deg": "0,60", "azimuth_deg": "0,120", "wind_direction_deg": "0",
                               "controller": "off", "seeds": 1})
    n = 8
    pts = g.sample_lhs(n, seed=7)
    assert len(pts) == n
    for key, lo, hi in (("zenith_deg", 0.0, 60.0), ("azimuth_deg", 0.0, 120.0)):
        strata = sorted(int((getattr(c, key) - lo) / (hi - lo) * n) for c in pts)
        assert strata == list(range(n)), (key, strata)
    assert {c.wind_direction_deg for c in pts} == {0.0}
    assert [c.case_id for c in g.sample_lhs(n, seed=7)] == [c.case_id for c in pts]
    assert {c.case_id for c in g.sample_lhs(n, seed=8)}.isdisjoint({c.case_id for c in pts})
    r = sweep_cli("run", "--zenith", "0,60", "--lhs", "8", "--lhs-seed", "7", "--azimuth", "0,120",
                  "--wind-direction", "0", "--controller", "off", "--seeds", "1", "--dry-run")
    assert r.stdout.strip() == "8 cases"

    # Run the listed cases with time series: the Parquet table equals the CSV, and each case's
    # series gives back its peak (computed here from the series, not by the sweep).
    out = tmp_path / "out" / "cases.csv"
    res = run_sweep(listed, fmu_path, out, serial=True, progress=False, timeseries=True)
    assert res.ok == len(listed)
    rows = read_table(out)
    pt = pq.read_table(out.with_suffix(".parquet")).to_pylist()
    assert sorted(pt, key=lambda r: r["case_id"]) == sorted(rows, key=lambda r: r["case_id"])
    assert pq.read_table(out.with_suffix(".parquet")).schema.field("peak_focal_m").type == "double"
    for row, case in ((r, {c.case_id: c for c in listed}[r["case_id"]]) for r in rows):
        ts = pq.read_table(out.parent / "timeseries" / f"{row['case_id']}.parquet").to_pydict()
        assert len(ts["time_s"]) == round(case.duration_s / case.step_s) + 1
        after = [f for t, f in zip(ts["time_s"], ts["error.focal_plane"]) if t >= case.wind_onset_s - 1e-9]
        assert max(after) == row["peak_focal_m"]
