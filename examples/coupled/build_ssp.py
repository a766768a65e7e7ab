"""Packages the coupled system as an SSP: SystemStructure.ssd + resources/.

    .venv/bin/python examples/coupled/build_ssp.py [--aerostat PATH] [-o out/coupled/CoupledAerostat.ssp]

builds the two pythonfmu FMUs (the winch drive of examples/winch_motor/ and
the PID controller of this folder) with ``pythonfmu build --no-external-tool``
into a temporary folder, takes the aerostat FMU (default: build it with
``cargo run --release --bin build_fmu``) and zips

    SystemStructure.ssd               the system, checked in next to this script
    resources/ScenarioA.ssv           its parameter set, checked in too
    resources/TetheredAerostat.fmu    ours
    resources/WinchDrive.fmu          pythonfmu (used by the three winch components)
    resources/WinchPid.fmu            pythonfmu

pythonfmu FMUs run on the Python that built them (they embed the script, not
an interpreter), so build them on the machine that runs them: never ship or
commit the .fmu or .ssp files.
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import zipfile

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
WINCH_SCRIPT = REPO / "examples" / "winch_motor" / "winch_drive.py"
PID_SCRIPT = HERE / "winch_pid.py"
SUPPORT = WINCH_SCRIPT.parent / "fmu_support.py"
SSD = HERE / "SystemStructure.ssd"
SSV = HERE / "ScenarioA.ssv"


def build_python_fmu(script: pathlib.Path, dest: pathlib.Path) -> pathlib.Path:
    """Builds one pythonfmu FMU from ``script`` into ``dest``; returns its path."""
    dest.mkdir(parents=True, exist_ok=True)
    # fmu_support.py (shared by both FMUs) ships in each FMU and must be importable at build time.
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(SUPPORT.parent), os.environ.get("PYTHONPATH")])))
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script), str(SUPPORT), "-d", str(dest),
                    "--no-external-tool"], check=True, capture_output=True, text=True, env=env)
    fmus = {"winch_drive.py": "WinchDrive.fmu", "winch_pid.py": "WinchPid.fmu"}
    path = dest / fmus[script.name]
    if not path.is_file():
        raise RuntimeError(f"pythonfmu build did not write {path}")
    return path


def build_component_fmus(dest: pathlib.Path) -> dict:
    """The two pythonfmu FMUs of the system, built into ``dest``."""
    return {"winch": build_python_fmu(WINCH_SCRIPT, dest), "pid": build_python_fmu(PID_SCRIPT, dest)}


def build_aerostat_fmu() -> pathlib.Path:
    """Our FMU, built from this checkout by the packager; returns the path it prints."""
    out = subprocess.run(["cargo", "run", "--release", "--quiet", "--bin", "build_fmu"], cwd=REPO,
                         check=True, capture_output=True, text=True).stdout.strip().splitlines()
    return pathlib.Path(out[-1])


def package_ssp(aerostat_fmu: pathlib.Path, dest: pathlib.Path, component_fmus: dict | None = None) -> pathlib.Path:
    """Writes the SSP to ``dest``; builds the pythonfmu FMUs unless ``component_fmus`` gives them."""
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="coupled_fmus_") as tmp:
        fmus = component_fmus or build_component_fmus(pathlib.Path(tmp))
        with zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as z:
            z.write(SSD, "SystemStructure.ssd")
            z.write(SSV, "resources/ScenarioA.ssv")
            z.write(aerostat_fmu, "resources/TetheredAerostat.fmu")
            z.write(fmus["winch"], "resources/WinchDrive.fmu")
            z.write(fmus["pid"], "resources/WinchPid.fmu")
    return dest


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aerostat", type=pathlib.Path, help="TetheredAerostat.fmu (default: build it)")
    ap.add_argument("-o", "--output", type=pathlib.Path, default=REPO / "out" / "coupled" / "CoupledAerostat.ssp")
    args = ap.parse_args()
    print(package_ssp(args.aerostat or build_aerostat_fmu(), args.output))


if __name__ == "__main__":
    main()
