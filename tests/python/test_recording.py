"""A recording written by examples/record.rs against the FMU run through fmpy:
at every recorded time the payload's and the aerostat's nodes in the file are
the FMU's payload.* and aerostat.* outputs, and the file's errors its error.*
outputs. (The FMU's own recording, `viewer.record_file`, gets the same check.)"""
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

import recording_format
from fmu_helpers import Aerostat, run

# Long runs: left out of the quick tier (tests/run_all.sh --quick).
pytestmark = pytest.mark.slow

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_example_recording_matches_the_fmu_outputs(fmu_path, tmp_path):
    path = tmp_path / "a.rec"
    subprocess.run(["cargo", "run", "--release", "--quiet", "--example", "record", "--",
                    "--scenario", "a", "--t-end", "7", "--precision", "f64", "-o", str(path)],
                   cwd=REPO, check=True, capture_output=True, text=True)
    rec = recording_format.read(path)
    body = {b["kind"]: b["node"] for b in rec["bodies"]}
    t = rec["t"]
    np.testing.assert_allclose(np.diff(t), 0.01, atol=1e-12)
    assert t[-1] == 7.0

    names = ("payload.x", "payload.y", "payload.z", "aerostat.x", "aerostat.y", "aerostat.z",
             "error.focal_plane", "error.out_of_plane")
    sim = Aerostat(fmu_path)
    try:
        sim.start()
        first = np.array(sim.get(*names))
        fmu = np.vstack([first, np.array(run(sim, list(t), names))])
    finally:
        sim.close()
    assert fmu.shape == (len(t), len(names))
    positions = rec["positions"]
    np.testing.assert_allclose(positions[:, body["payload"]], fmu[:, 0:3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(positions[:, body["aerostat"]], fmu[:, 3:6], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rec["focal_plane"], fmu[:, 6], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rec["out_of_plane"], fmu[:, 7], rtol=0, atol=1e-9)
    # The run moved after the onset at 5 s (the check is not of a still picture).
    assert np.ptp(fmu[:, 0]) > 1e-3
    # Every tether ends at its winch in every frame.
    for c, w in zip([c for c in rec["cables"] if c["kind"] == "tether"], rec["winches"]):
        np.testing.assert_allclose(positions[:, c["elements"][0][0]], np.broadcast_to(w, (len(t), 3)), atol=1e-9)


def test_the_fmus_own_recording_through_fmpy_round_trips(fmu_path, tmp_path):
    """`viewer.record_file` set through fmpy: the FMU writes a frame at the
    start and at every communication point, flushed at fmi2Terminate; every
    frame's payload and aerostat nodes are the outputs fmpy recorded then
    (to the file's f32 positions), and its tensions are the winch outputs."""
    path = tmp_path / "fmu.rec"
    names = ["payload.x", "payload.y", "payload.z", "aerostat.x", "aerostat.y", "aerostat.z",
             "winch1.tension", "winch2.tension", "winch3.tension", "error.focal_plane"]
    res = simulate_fmu(str(fmu_path), stop_time=7.0, output_interval=0.01, output=names,
                       start_values={"viewer.record_file": str(path), "wind.onset": 1.0})
    rec = recording_format.read(path)
    t = rec["t"]
    np.testing.assert_allclose(t, res["time"], atol=1e-9)
    body = {b["kind"]: b["node"] for b in rec["bodies"]}
    pos = rec["positions"]
    for k, axis in enumerate("xyz"):
        np.testing.assert_allclose(pos[:, body["payload"], k], res[f"payload.{axis}"], rtol=0, atol=1e-3)
        np.testing.assert_allclose(pos[:, body["aerostat"], k], res[f"aerostat.{axis}"], rtol=0, atol=1e-3)
    np.testing.assert_allclose(rec["focal_plane"], res["error.focal_plane"], rtol=1e-6, atol=1e-7)
    # The first element of tether j (its winch end) carries winch j's tension.
    first = np.cumsum([0] + [len(c["elements"]) for c in rec["cables"]])[:-1]
    for j in range(3):
        np.testing.assert_allclose(rec["tensions"][:, first[j]], res[f"winch{j + 1}.tension"], rtol=1e-6)
    assert np.ptp(res["payload.x"]) > 1e-3  # the wind moved it: not a still picture


def test_a_recording_path_that_cannot_be_written_is_an_error_at_initialisation(fmu_path, tmp_path):
    from fmpy.fmi1 import FMICallException
    bad = tmp_path / "no" / "such" / "dir" / "x.rec"
    with pytest.raises(FMICallException, match="fmi2ExitInitializationMode"):
        simulate_fmu(str(fmu_path), stop_time=0.1, start_values={"viewer.record_file": str(bad)})
