"""The aerostat FMU as fmpy sees it: validation, defaults, simulate_fmu,
hand-written master loops, and reuse of one instance through reset()."""
import csv
import math
import pathlib
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import REPO
from fmu_helpers import Aerostat, run


def test_validate_fmu_finds_no_problem(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], problems


def test_fmpy_validate_cli_exits_zero(fmu_path):
    fmpy = pathlib.Path(REPO, ".venv", "bin", "fmpy")
    exe = str(fmpy) if fmpy.exists() else "fmpy"
    subprocess.run([exe, "validate", str(fmu_path)], check=True)


def test_start_values_equal_the_fmus_own_defaults(fmu_path):
    """fmpy sets only the start values a user names: every other variable runs
    on the FMU's defaults, which must be the XML start values. Both come from
    Params::default() by design; this reads them back through the built
    binary, so it catches a getter that reads another field than its setter
    writes, an FMU built from other sources than its XML, or a start value
    that does not survive the text round trip."""
    sim = Aerostat(fmu_path)
    sim.slave.setupExperiment(startTime=0.0)
    sim.slave.enterInitializationMode()
    checked = 0
    for v in sim.md.modelVariables:
        if v.causality not in ("parameter", "input"):
            continue
        if v.type == "Real":
            got = sim.slave.getReal([v.valueReference])[0]
            assert got == float(v.start), (v.name, got, v.start)
        elif v.type == "Integer":
            got = sim.slave.getInteger([v.valueReference])[0]
            assert got == int(v.start), (v.name, got, v.start)
        elif v.type == "String":
            got = sim.slave.getString([v.valueReference])[0]
            got = got.decode() if isinstance(got, bytes) else got
            assert got == (v.start or ""), (v.name, got, v.start)
        else:
            got = sim.slave.getBoolean([v.valueReference])[0]
            assert bool(got) == (str(v.start).lower() in ("true", "1")), (v.name, got, v.start)
        checked += 1
    sim.slave.exitInitializationMode()
    sim.close()
    assert checked > 30


def test_model_description_contract(fmu_path):
    md = read_model_description(str(fmu_path))
    names = {v.name: v for v in md.modelVariables}
    for j in (1, 2, 3):
        assert names[f"winch{j}.payout"].causality == "input"
        assert names[f"winch{j}.payout"].unit == "m"
        assert names[f"winch{j}.tension"].causality == "output"
        assert names[f"winch{j}.tension"].unit == "N"
    assert names["controller.kp"].variability == "tunable"
    assert names["wind.speed"].variability == "tunable"
    assert names["tether.elements"].variability == "fixed"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.coSimulation.canGetAndSetFMUstate
    assert md.coSimulation.canSerializeFMUstate
    assert md.defaultExperiment.stopTime == "60"
    assert md.defaultExperiment.stepSize == "0.01"


def rust_peaks(tmp_path, duration):
    """Peaks of the Rust paper_scenarios example (the library run without FMI)."""
    out = tmp_path / "rust"
    subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--example", "paper_scenarios", "--",
         "--out", str(out), "--duration", str(duration)],
        cwd=REPO, check=True, capture_output=True,
    )
    peaks = {}
    for run_name in ("controlled", "uncontrolled"):
        with open(out / f"scenario_a_{run_name}.csv") as f:
            rows = [r for r in csv.DictReader(f) if float(r["time_s"]) > 5.0]
        peaks[run_name] = max(float(r["focal_plane_error_m"]) for r in rows)
    return peaks


def test_simulate_fmu_gives_the_rust_peaks(fmu_path, tmp_path):
    duration = 20.0
    rust = rust_peaks(tmp_path, duration)
    for run_name, enabled in (("controlled", True), ("uncontrolled", False)):
        res = simulate_fmu(
            str(fmu_path), stop_time=duration, step_size=0.01, output_interval=0.01,
            start_values={"controller.enabled": enabled}, output=["error.focal_plane"],
        )
        after = res["error.focal_plane"][res["time"] > 5.0]
        peak = float(np.max(after))
        # Same code, same 10 ms sampling; the example's CSV writes {:.6e}
        # (7 significant digits: relative rounding up to 5e-7).
        assert peak == pytest.approx(rust[run_name], rel=6e-7), (run_name, peak, rust[run_name])
    assert rust["uncontrolled"] > 10 * rust["controlled"]


def _variable_grid(t_end):
    """Communication points with steps cycling through 3.5, 6.5, 10, 12.5 and
    17.5 ms: mostly not multiples of the 1 ms solver step."""
    steps = [0.0035, 0.0065, 0.010, 0.0125, 0.0175]
    times, t, k = [0.0], 0.0, 0
    while t < t_end - 1e-12:
        t = min(t + steps[k % len(steps)], t_end)
        times.append(t)
        k += 1
    return times


@pytest.mark.parametrize("turbulence", [False, True])
def test_variable_communication_step_matches_fixed(fmu_path, turbulence):
    """The FMU puts the wind onset on a step boundary whatever the
    communication grid, and renews the gust pieces at the start of the step
    that crosses a piece's end from the nodes predicted to it, so off-grid
    communication points only split a 1 ms RK4 sub-step in two (and move a
    renewal by under 1 ms, a second-order change: the references are the
    nodes predicted a fraction of a millisecond ahead). RK4's local error at
    1 ms is O(h^5) ~ 1e-12 m on this motion (5e-12 m measured over 12 s in
    calm air); with gusts the moved renewals add 3.6e-9 m. 1e-8 m leaves room
    for that while still catching a mis-timed event (an onset or gust sample
    off by 1 ms moved the payload by ~1e-4 m, as measured before events were
    aligned)."""
    t_end = 12.0
    fixed_times = [k * 0.01 for k in range(int(t_end / 0.01) + 1)]
    var_times = _variable_grid(t_end)
    results = []
    for times in (fixed_times, var_times):
        sim = Aerostat(fmu_path)
        sim.start(**{"controller.enabled": False, "turbulence.enabled": turbulence})
        rows = run(sim, times, ("payload.x", "payload.y", "payload.z"))
        results.append({round(t, 9): r for t, r in zip(times[1:], rows)})
        sim.close()
    common = sorted(set(results[0]) & set(results[1]))
    assert len(common) > 200
    worst = max(math.dist(results[0][t], results[1][t]) for t in common)
    motion = max(math.dist(results[0][t], results[0][common[0]]) for t in common)
    assert motion > 0.3, "the wind must move the payload for this test to mean anything"
    print(f"turbulence={turbulence}: worst difference {worst:.3e} m over {len(common)} points")
    assert worst < (1e-8 if turbulence else 1e-10), f"variable vs fixed step differ by {worst} m"


def test_sweep_reusing_one_instance_through_reset_matches_fresh_instances(fmu_path):
    """fmpy's parameter-variation pattern: instantiate once, reset() per case."""
    cases = [{"wind.speed": 4.0 + k, "wind.direction": 12.0 * k, "controller.kp": 1.0 + 0.5 * k,
              "turbulence.seed": k} for k in range(10)]
    times = [k * 0.05 for k in range(int(8.0 / 0.05) + 1)]
    outputs = ("error.focal_plane", "winch2.tension", "payload.z")

    reused = Aerostat(fmu_path, "reused")
    reused_rows = []
    for case in cases:
        reused.slave.reset()
        reused.start(**case)
        reused_rows.append(run(reused, times, outputs))
    reused.close()

    for case, rows in zip(cases, reused_rows):
        fresh = Aerostat(fmu_path, "fresh")
        fresh.start(**case)
        assert run(fresh, times, outputs) == rows, case
        fresh.close()
    # The cases really differ from each other.
    assert len({rows[-1] for rows in reused_rows}) == len(cases)


def test_fmpy_reads_directional_derivatives_that_match_set_and_get(fmu_path):
    """providesDirectionalDerivative: fmpy's getDirectionalDerivative gives
    d(tension, length)/d(payout) of winch 1, as a central difference of
    Set/Get without a step says (without the winch limits: with them the
    drum holds the length at the change, and both are zero)."""
    sim = Aerostat(fmu_path)
    try:
        sim.start(**{"wind.onset": 0.0, "winch.limits": False})
        vr = {v.name: v.valueReference for v in sim.md.modelVariables}
        run(sim, [0.01 * k for k in range(51)])
        unknowns = [vr["winch1.tension"], vr["winch1.length"], vr["winch2.tension"]]
        got = sim.slave.getDirectionalDerivative(unknowns, [vr["winch1.payout"]], [1.0])
        h = 1e-4
        sim.slave.setReal([vr["winch1.payout"]], [h])
        plus = sim.slave.getReal(unknowns)
        sim.slave.setReal([vr["winch1.payout"]], [-h])
        minus = sim.slave.getReal(unknowns)
        fd = [(p - m) / (2 * h) for p, m in zip(plus, minus)]
        assert got[0] < -1e3 and got[1] == pytest.approx(1.0) and got[2] == 0.0, got
        assert got == pytest.approx(fd, rel=1e-6, abs=1e-9)
    finally:
        sim.close()


def test_fmpy_sets_input_derivatives_and_reads_output_derivatives(fmu_path):
    """canInterpolateInputs: a payout rate given with fmpy's setRealInputDerivatives
    makes the tether's unstretched length grow as a ramp inside 50 ms steps (PID
    off: length = initial + payout); maxOutputDerivativeOrder: the payload
    position's first derivative is its velocity output."""
    md = read_model_description(str(fmu_path))
    assert md.coSimulation.canInterpolateInputs
    assert md.coSimulation.maxOutputDerivativeOrder == 2
    sim = Aerostat(fmu_path)
    try:
        sim.start(**{"controller.enabled": False, "turbulence.enabled": False, "wind.onset": 1e6})
        vr = {v.name: v.valueReference for v in sim.md.modelVariables}
        l0 = sim.slave.getReal([vr["winch1.length"]])[0]
        sim.slave.setRealInputDerivatives([vr["winch1.payout"]], [1], [0.2])
        run(sim, [0.05 * k for k in range(11)])
        assert sim.slave.getReal([vr["winch1.length"]])[0] == pytest.approx(l0 + 0.2 * 0.5, abs=1e-12)
        vx, vz = sim.slave.getReal([vr["payload.vx"], vr["payload.vz"]])
        dx, dz = sim.slave.getRealOutputDerivatives([vr["payload.x"], vr["payload.z"]], [1, 1])
        assert (dx, dz) == (vx, vz) and abs(vx) > 1e-4
    finally:
        sim.close()


def test_controller_type_selects_the_law_through_fmpy(fmu_path):
    """controller.type through fmpy at zenith 60 deg, 10 m/s with gusts from
    5 s: the gain-scheduled LQR (2) holds the payload within 5 cm with no
    winch above its 50 kW limit, where the paper's gains (0) swing it
    further; an unknown type is refused."""
    peaks = {}
    for code in (0, 2):
        res = simulate_fmu(
            str(fmu_path), stop_time=25.0, step_size=0.01, output_interval=0.01,
            start_values={"payload.zenith": 60.0, "controller.type": code},
            output=["error.focal_plane", "winch1.peak_power", "winch2.peak_power", "winch3.peak_power"],
        )
        after = res["time"] > 5.0
        fp = res["error.focal_plane"][after]
        power = max(float(np.max(res[f"winch{j}.peak_power"])) for j in (1, 2, 3))
        assert np.all(np.isfinite(fp))
        assert power <= 50.0 * (1 + 1e-9), (code, power)
        peaks[code] = float(np.max(fp))
    assert peaks[2] < 0.05, peaks
    assert peaks[0] > 2 * peaks[2], peaks
    with pytest.raises(Exception):
        simulate_fmu(str(fmu_path), stop_time=0.1, step_size=0.01, start_values={"controller.type": 3})


def test_remesh_through_fmpy_follows_a_slew_at_the_winches(fmu_path):
    """tether.remesh through fmpy simulate: the zenith input ramps 0 -> 20 deg
    over 100 s (winch 1 reels in ~165 m, the others pay out); winch 1 loses an
    element (winch1.elements), winches 2 and 3 keep theirs, and the payload
    moves as on the fixed mesh within 1 cm. (fmpy holds the input over each
    0.5 s step: the drums follow the steps at their own pace, so both lag
    the pointing by metres; input derivatives would remove that.)"""
    t = np.linspace(0.0, 120.0, 121)
    signals = np.array(list(zip(t, np.minimum(t, 100.0) * 0.2)), dtype=[("time", np.float64), ("pointing.zenith", np.float64)])
    runs = {}
    for remesh in (False, True):
        runs[remesh] = simulate_fmu(
            str(fmu_path), stop_time=120.0, output_interval=0.5, input=signals,
            start_values={"tether.remesh": remesh, "solver.method": 2, "wind.speed": 0.0, "turbulence.enabled": False},
            output=["error.focal_plane", "payload.x", "winch1.length", "winch1.elements", "winch2.elements", "winch3.elements"],
        )
    fixed, moving = runs[False], runs[True]
    assert fixed["winch1.elements"][-1] == 10 and moving["winch1.elements"][0] == 10
    assert moving["winch1.elements"][-1] == 9, moving["winch1.elements"][-1]
    assert np.all(moving["winch2.elements"] == 10) and np.all(moving["winch3.elements"] == 10)
    assert fixed["winch1.length"][0] - fixed["winch1.length"][-1] > 150.0
    assert float(np.max(np.abs(moving["payload.x"] - fixed["payload.x"]))) < 0.01
    for r in runs.values():
        assert np.all(np.isfinite(r["error.focal_plane"]))
        assert float(np.max(r["error.focal_plane"])) < 5.0


def test_bs32_through_fmpy_stays_with_rk4_at_a_10ms_coupling_step(fmu_path):
    """solver.method = 3 (BS3(2)) through fmpy simulate at a 10 ms step over
    20 s of scenario A with gusts from 5 s: the payload within 1e-5 m of the
    paper's RK4 at 1 ms (over 60 s at 10 ms the simulator's BS3(2) stays
    within 4.8e-7 m, benches/README.md), and not the same run
    (the setting took effect)."""
    runs = {}
    for method in (0, 3):
        runs[method] = simulate_fmu(
            str(fmu_path), stop_time=20.0, step_size=0.01, output_interval=0.01,
            start_values={"solver.method": method}, output=["payload.x", "payload.y", "payload.z"],
        )
    gap = max(math.dist(a, b) for a, b in zip(
        zip(runs[0]["payload.x"], runs[0]["payload.y"], runs[0]["payload.z"]),
        zip(runs[3]["payload.x"], runs[3]["payload.y"], runs[3]["payload.z"])))
    swing = float(np.max(np.abs(runs[0]["payload.x"])))
    assert swing > 1e-2, swing
    assert 0.0 < gap < 1e-5, gap
