"""Co-simulation with FMUs we did not write (issue 4): examples/coupled/.

The system: our aerostat FMU (internal PID off), three winch-drive FMUs and
the paper's PID as a controller FMU, both built here with pythonfmu, wired
by examples/coupled/SystemStructure.ssd and run by fmpy's SSP master and by
the plain FMU2Slave loop of plain_master.py.

Communication step 10 ms: the pythonfmu FMUs cost about 0.1 ms of Python per
call, so 20 s at 1 ms would take over ten seconds per run and this module runs
about a dozen; 10 ms is also the example's default and sits inside the range
where the loose coupling does not matter (README: at 10 ms the peak error is
within 0.2 mm of the 1 ms run; the loop starts losing damping at 15-20 ms).
"""
import pathlib
import sys

import numpy as np
import pytest
from fmpy.validation import validate_fmu

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "examples" / "coupled"))
import build_ssp  # noqa: E402
import coupled  # noqa: E402
import plain_master  # noqa: E402

# Long runs: left out of the quick tier (tests/run_all.sh --quick).
pytestmark = pytest.mark.slow

STEP = 0.01
STOP = 20.0
# Focal-plane error bound [m]: our FMU alone peaks at 4.4 cm with its internal PID and
# at 1.40 m without control over these 20 s (checked below, so the bound separates them).
BOUND = 0.10
FP = "aerostat.error.focal_plane"


@pytest.fixture(scope="session")
def component_fmus(tmp_path_factory):
    """The winch drive and the PID controller, built with pythonfmu for this Python."""
    return build_ssp.build_component_fmus(tmp_path_factory.mktemp("pythonfmu"))


@pytest.fixture(scope="session")
def ssp(fmu_path, component_fmus, tmp_path_factory):
    return build_ssp.package_ssp(fmu_path, tmp_path_factory.mktemp("ssp") / "CoupledAerostat.ssp", component_fmus)


@pytest.fixture(scope="session")
def alone(fmu_path):
    """Our FMU alone over the same 20 s: internal PID on and off."""
    return {c: coupled.run_alone(fmu_path, STOP, controller=c) for c in (True, False)}


@pytest.fixture(scope="session")
def ssp_run(ssp):
    """The SSP as shipped (scenario A, 50 kW drives) through fmpy.ssp.simulation.simulate_ssp."""
    return coupled.run_fmpy_ssp(ssp, STEP, STOP)


def test_every_fmu_of_the_system_validates(fmu_path, component_fmus):
    for path in [fmu_path, component_fmus["winch"], component_fmus["pid"]]:
        assert validate_fmu(str(path)) == [], path.name


def test_the_ssd_and_its_parameter_set_are_read(ssp):
    params = coupled.load_parameters(ssp)
    # A Boolean "false" from the .ssv must stay False (fmpy's own conversion would make it True).
    assert params["aerostat.controller.enabled"] is False
    assert params["pid.controller.kp"] == 5.0 and params["aerostat.turbulence.seed"] == 1
    assert params["winch3.motor.power_max"] == 50e3


def test_the_bound_separates_internal_pid_from_no_control(alone):
    internal, uncontrolled = (alone[c]["error.focal_plane"].max() for c in (True, False))
    assert internal < BOUND < uncontrolled, (internal, uncontrolled)


def test_coupled_ssp_holds_the_payload_like_the_internal_pid(ssp_run, alone):
    assert ssp_run["time"][-1] == pytest.approx(STOP)
    peak = ssp_run[FP].max()
    assert peak < BOUND, f"coupled peak focal-plane error {peak:.3f} m"
    internal = alone[True]
    gap = np.abs(ssp_run[FP] - np.interp(ssp_run["time"], internal["time"], internal["error.focal_plane"]))
    assert gap.max() < 0.01, f"coupled and internal PID differ by {gap.max():.4f} m"
    # The loop closes through the drives: they paid out and hauled in rope under load.
    assert np.abs(ssp_run["winch1.payout"]).max() > 0.2
    assert min(ssp_run[f"aerostat.winch{j}.tension"].min() for j in (1, 2, 3)) > 10e3


def test_a_10_kw_power_limit_binds_and_the_payload_still_holds(ssp):
    res = coupled.run_fmpy_ssp(ssp, STEP, STOP, coupled.power_limit(10e3))
    p = coupled.peaks(res)
    assert 9.5e3 < p["motor_power_w"] <= 10e3 * (1 + 1e-9), p
    assert np.max([res[f"winch{j}.motor.power"] for j in (1, 2, 3)]) <= 10e3 * (1 + 1e-9)
    assert p["focal_plane_m"] < BOUND, p


def test_plain_master_agrees_with_fmpy_ssp(ssp, ssp_run):
    n = len(ssp_run["time"])
    # Same communication points as fmpy (its running sum 0, h, h + h, ...): the same
    # trajectory to the bit, except the drives' torque after the first step, where fmpy
    # fed them a zero tension instead of the aerostat's initial output.
    times, t = [0.0], 0.0
    while t < STOP:
        t += STEP
        times.append(t)
    same = plain_master.run(ssp, STEP, STOP, times=times)
    for name in same:
        if name == "time":
            continue
        first = 1 if name.endswith("motor.torque") else 0
        assert np.array_equal(same[name][1 + first:n + 1], ssp_run[name][first:]), name
    # The plain master's own points t_k = k h differ from fmpy's running sum by up to
    # ~1e-12 s over 20 s. The payload moves at under 1 m/s, so a trajectory that depends
    # continuously on the communication grid moves by ~1e-12 m (seen: 5e-12 m over 60 s,
    # 6e-7 N); 1e-6 m and 0.01 N leave orders of magnitude for the loop to amplify that,
    # and still catch a grid sensitivity like our FMU's before f4d9b3c (3.5e-5 m).
    plain = plain_master.run(ssp, STEP, STOP)
    assert np.abs(plain["time"][1:n + 1] - ssp_run["time"]).max() < 1e-11
    assert np.abs(plain[FP][1:n + 1] - ssp_run[FP]).max() < 1e-6
    for j in (1, 2, 3):
        name = f"aerostat.winch{j}.tension"
        assert np.abs(plain[name][1:n + 1] - ssp_run[name]).max() < 1e-2, name


def test_two_coupled_systems_in_one_process_match_each_alone(ssp):
    """Two aerostat, six winch and two PID instances stepped in one loop."""
    a = {}
    b = {"aerostat.turbulence.seed": 7, "pid.controller.kp": 4.0, "pid.controller.ki": 3.0,
         "pid.controller.kd": 2.5} | coupled.power_limit(10e3)
    alone_a = plain_master.run(ssp, STEP, STOP, a)
    alone_b = plain_master.run(ssp, STEP, STOP, b)
    systems = [plain_master.load(ssp, STOP, a, tag="A."), plain_master.load(ssp, STOP, b, tag="B.")]
    try:
        together = plain_master.simulate(systems, STEP, STOP)
    finally:
        for s in systems:
            plain_master.free(s)
    assert np.abs(alone_a[FP] - alone_b[FP]).max() > 1e-3, "the two systems must differ to tell them apart"
    for alone_res, joint in zip((alone_a, alone_b), together):
        for name in alone_res:
            assert np.array_equal(alone_res[name], joint[name]), name


def test_input_derivatives_from_the_drives_bring_a_20_ms_coupling_closer_to_a_fine_one(ssp):
    """At a 20 ms communication step, handing our FMU the drives' rope speed as the
    payout rate (fmi2SetRealInputDerivatives: the payout is a ramp over the step)
    brings the focal-plane error closer to a 5 ms run than holding the payout does
    (table: 1.5 mm against 2.3 mm over 20 s), and keeps the loop's 3-4 Hz mode from
    growing as it does with holds."""
    from results import band_amplitude
    stop, name = 20.0, "aerostat.error.focal_plane"
    ref = plain_master.run(ssp, 0.005, stop, coupled.GENEROUS)
    gap, growth = {}, {}
    for mode in (None, "speed"):
        r = plain_master.run(ssp, 0.02, stop, coupled.GENEROUS, derivatives=mode)
        gap[mode] = float(np.max(np.abs(r[name] - np.interp(r["time"], ref["time"], ref[name]))))
        v = r["winch2.speed"]
        growth[mode] = band_amplitude(r["time"], v, 13.0, 20.0) / band_amplitude(r["time"], v, 6.0, 13.0)
    assert gap["speed"] < 0.75 * gap[None], gap
    assert growth["speed"] < growth[None] - 0.15, growth
