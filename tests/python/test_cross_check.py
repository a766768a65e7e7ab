"""The cross-check bundle (issue 17, part 6): `build_fmu --cross-check DIR`.

The bundle follows the FMI cross-check repository's layout and CSV rules; its
reference (RK4 at 0.25 ms) is replayed through fmpy at the default settings
and passes the bundle's own rule, and the rule fails replays that sample the
inputs worse than the stated communication step.
"""
import csv
import importlib.util
import pathlib
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description

REPO = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).resolve().parent
MODEL = "TetheredAerostat"
sys.path.insert(0, str(HERE))
from fmu_helpers import Aerostat  # noqa: E402

# Long runs: left out of the quick tier (tests/run_all.sh --quick).
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    """(model folder, loaded check.py) of a freshly written bundle."""
    root = tmp_path_factory.mktemp("cross-check")
    out = subprocess.run(["cargo", "run", "--release", "--quiet", "--bin", "build_fmu", "--", "--cross-check", str(root)],
                         cwd=REPO, check=True, capture_output=True, text=True).stdout.strip().splitlines()
    fmu = pathlib.Path(out[-1])
    folder = root / "fmus" / "2.0" / "cs" / "linux64" / "tethered_aerostat"
    (version,) = [p.name for p in folder.iterdir()]
    folder = folder / version / MODEL
    assert fmu == folder / f"{MODEL}.fmu" and fmu.is_file()
    spec = importlib.util.spec_from_file_location("bundle_check", folder / "check.py")
    check = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(check)
    return folder, check


def test_layout_and_csv_rules(bundle):
    folder, check = bundle
    names = {p.name for p in folder.iterdir()}
    assert {f"{MODEL}.fmu", f"{MODEL}_ref.csv", f"{MODEL}_in.csv", f"{MODEL}_ref.opt", "ReadMe.md", "check.py"} <= names
    md = read_model_description(str(folder / f"{MODEL}.fmu"))
    causality = {v.name: v.causality for v in md.modelVariables}
    for name, role, most in [(f"{MODEL}_ref.csv", "output", 10), (f"{MODEL}_in.csv", "input", None)]:
        path = folder / name
        assert path.stat().st_size < 1_000_000, f"{name} over the rules' 1 MB"
        lines = path.read_text().splitlines()
        header = next(csv.reader([lines[0]]))
        assert lines[0].startswith('"time",') and all(f'"{h}"' in lines[0] for h in header), "quoted names"
        assert header[0] == "time" and all(causality.get(h) == role for h in header[1:]), header
        if most:
            assert len(header) - 1 <= most
        rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
        assert rows.shape[1] == len(header) and np.all(np.isfinite(rows))
        assert np.all(np.diff(rows[:, 0]) > 0), f"{name}: time not increasing"
    # Every payout input of the FMU is driven (the pointing inputs stay at
    # their start values: held over a step, a moving pointing feeds the PID's
    # k_p and the errors at once, and would measure the hold, not the import).
    inputs = {v.name for v in md.modelVariables if v.causality == "input" and not v.name.startswith("pointing.")}
    assert set(next(csv.reader([(folder / f"{MODEL}_in.csv").read_text().splitlines()[0]]))[1:]) == inputs
    inputs, reference, opts = check.load(folder)
    assert opts["StartTime"] == reference["time"][0] == inputs["time"][0]
    assert opts["StopTime"] == reference["time"][-1] <= inputs["time"][-1]
    assert 0 < opts["StepSize"] < opts["OutputIntervalLength"]
    # The inputs move (ramps of metres), or replaying them would prove nothing.
    assert all(np.ptp(inputs[n]) >= 1.0 for n in inputs.dtype.names[1:])
    with zipfile.ZipFile(folder / f"{MODEL}.fmu") as z:
        assert f"binaries/linux64/{MODEL}.so" in z.namelist()


def test_check_script_passes_the_fmu_replayed_through_fmpy(bundle):
    folder, _ = bundle
    r = subprocess.run([sys.executable, str(folder / "check.py")], capture_output=True, text=True)
    print(r.stdout)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.strip().splitlines()[-1] == "passed"


def test_rule_within_stated_tolerance_and_not_vacuous(bundle):
    """The default replay sits inside the bound with room; a replay whose inputs
    lag by one communication step, or are held for two, does not."""
    folder, check = bundle
    inputs, reference, opts = check.load(folder)
    fmu = folder / f"{MODEL}.fmu"

    def worst(**kw):
        result = check.replay(fmu, inputs, reference, opts, **kw)
        rows = check.compare(result, reference, opts)
        return max(dev / bound for _, dev, bound in rows), check.passed(rows, result, opts)

    share, ok = worst()
    assert ok and share < 0.75, share
    for kw in [dict(input_delay=opts["StepSize"]), dict(step=2 * opts["StepSize"]), dict(input_delay=1e3)]:
        share, ok = worst(**kw)
        assert not ok and share > 1.0, (kw, share)


def test_reference_is_the_fmu_resolved_finely(bundle):
    """The reference is the FMU's own model: stepping the FMU at the
    reference's 0.25 ms with each step's input at its midpoint reproduces
    it to rounding (over the first 6 s: the payout ramp and the wind onset)."""
    folder, check = bundle
    inputs, reference, opts = check.load(folder)
    names = list(reference.dtype.names[1:])
    h, every, stop = 2.5e-4, 40, 6.0
    sim = Aerostat(folder / f"{MODEL}.fmu")
    sim.start(solver__step=h)
    payout = [sim.vr(f"winch{j}.payout") for j in (1, 2, 3)]
    rows = [sim.get(*names)]
    for k in range(int(round(stop / h))):
        t = k * h
        sim.slave.setReal(payout, [float(np.interp(t + h / 2, inputs["time"], inputs[n])) for n in inputs.dtype.names[1:]])
        sim.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        if (k + 1) % every == 0:
            rows.append(sim.get(*names))
    sim.close()
    got = np.array(rows)
    ref = np.array([reference[n][:len(rows)] for n in names]).T
    scale = np.maximum(np.abs(ref).max(axis=0), 1.0)
    assert np.all(np.abs(got - ref) <= 1e-9 * scale), np.abs(got - ref).max(axis=0)
    # ... and the payload did move under the inputs before the wind (mm or more).
    assert np.ptp(reference["payload.x"][reference["time"] < 5.0]) > 1e-3
