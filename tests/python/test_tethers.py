"""FMUs of 4 and 6 tethers built from the same variable table
(`build_fmu --tethers N`): each has its own model identifier, file and GUID,
passes fmpy's validation, and runs scenario A through fmpy with the payload
held by the PID on every winch."""
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import REPO


def build(tethers: int) -> pathlib.Path:
    out = subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--bin", "build_fmu", "--", "--tethers", str(tethers)],
        cwd=REPO, check=True, capture_output=True, text=True,
    ).stdout.strip().splitlines()
    return pathlib.Path(out[-1])


@pytest.fixture(scope="module", params=[4, 6])
def tethered(request):
    return request.param, build(request.param)


def test_each_fmu_is_its_own_model(tethered, fmu_path):
    n, path = tethered
    assert path.name == f"TetheredAerostat{n}.fmu"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == f"TetheredAerostat{n}"
    assert md.guid != read_model_description(str(fmu_path)).guid
    names = {v.name: v for v in md.modelVariables}
    for j in range(1, n + 1):
        assert names[f"winch{j}.payout"].causality == "input"
        for out in ("tension", "length", "distance", "feed_forward"):
            assert names[f"winch{j}.{out}"].causality == "output"
    assert f"winch{n + 1}.payout" not in names
    # Every output is listed in the ModelStructure.
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    # 8 payload and error outputs, 9 per winch (tension, length, distance, lowest and
    # highest tension, peak speed and power, feed-forward, elements), aerostat x/y/z, leash
    # tension, lowest point, the desired point's 3.
    assert len(md.outputs) == len(outputs) == 8 + 9 * n + 5 + 3


def test_scenario_a_with_n_tethers_through_fmpy(tethered):
    n, path = tethered
    outs = ["payload.x", "payload.y", "payload.z", "error.focal_plane"] + [f"winch{j}.tension" for j in range(1, n + 1)]
    res = simulate_fmu(str(path), stop_time=20.0, output_interval=0.01, output=outs)
    assert res["time"][-1] == pytest.approx(20.0)
    tensions = np.array([res[f"winch{j}.tension"] for j in range(1, n + 1)])
    # Still air before the onset at 5 s: at the target, every tether taut and
    # (zenith 0, winches symmetric) equally loaded.
    before = res["time"] < 5.0
    assert np.abs(res["payload.z"][before] - 500.0).max() < 1e-6
    t0 = tensions[:, 0]
    assert t0.min() > 1000.0 and (t0.max() - t0.min()) < 1e-3 * t0.max(), t0
    # The wind pushes; the PID holds the payload to centimetres (uncontrolled,
    # a 10 m/s wind moves it by most of a metre: tests/physics_layout.rs).
    peak = res["error.focal_plane"][~before].max()
    assert 1e-3 < peak < 0.1, f"{n} tethers: peak focal-plane error {peak} m"
    assert np.isfinite(tensions).all() and (tensions > 0).all()


def test_a_state_of_another_tether_count_is_refused(tethered, fmu_path):
    """An FMU state carries its model: a three-tether state is no state of the N-tether FMU."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    n, path = tethered

    def slave(p, name):
        md = read_model_description(str(p))
        s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(p)), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    three, many = slave(fmu_path, "three"), slave(path, "many")
    data = three.serializeFMUstate(three.getFMUstate())
    with pytest.raises(Exception, match="fmi2DeSerializeFMUstate"):
        many.deSerializeFMUstate(data)
    three.terminate()
    for s in (three, many):
        s.freeInstance()
