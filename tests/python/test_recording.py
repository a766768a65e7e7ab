import pytest
"""A recording written by examples/record.rs against the FMU run through fmpy:
at every recorded time the payload's and the aerostat's nodes in the file are
the FMU's payload.* and aerostat.* outputs, and the file's errors its error.*
outputs. (The FMU's own recording, `viewer.record_file`, gets the same check.)"""
import pathlib
import subprocess

import numpy as np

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
