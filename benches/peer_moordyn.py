"""Side-by-side speed against the peer lumped-mass code MoorDyn (PyPI `moordyn`).

The same system in both: 3 tethers of 10 segments from ground winches to the
payload point, a 2-segment leash from the payload up to the aerostat point,
still air, RK4 at 1 ms. MoorDyn models it "in water" of density 1.225 kg/m³
with everything well below the surface (all of the system shifted down by
SHIFT_M, seabed far below), so its lines are fully submerged in air.

Both are driven the same way from this one Python process: a 10 ms
communication step, one position read per step (the FMU through fmpy's
ctypes bindings of the FMI functions, with preallocated arrays). Only the stepping loop is
timed (not the set-up or MoorDyn's initial-condition solve). The runs are
made round by round, each once per round, and the best wall time of each
kept, since the machine is shared.

    .venv/bin/pip install -r benches/requirements.txt
    .venv/bin/python benches/peer_moordyn.py [--fmu PATH] [--seconds 30]

Differences that do not change the cost per step: MoorDyn's line elements
also feel the (negligible, 1.225/840) buoyancy of their own volume; its
payload point has no added mass (a point's added mass comes with a buoyant
volume, which the payload has not); its sphere drag is a constant C_d·A.
"""
import os

# fmpy imports numpy/scipy, whose OpenBLAS threads busy-wait after a call and
# would take the second core from whichever run comes next: one thread only.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import math
import pathlib
import shutil
import subprocess
import tempfile
import time

import moordyn
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2True, fmi2ValueReference

REPO = pathlib.Path(__file__).resolve().parents[1]
COMM_STEP = 0.01
SHIFT_M = 1000.0  # MoorDyn's water surface is z = 0: the system sits below it.

# The paper's rope and spheres (the FMU's defaults).
D = 0.0185
AREA = math.pi * D * D / 4
MU = 840.0 * AREA
EA = 1.7e10 * AREA
RHO = 1.225
G = 9.81


def build_fmu() -> pathlib.Path:
    out = subprocess.run(["cargo", "run", "--release", "--quiet", "--bin", "build_fmu"], cwd=REPO, check=True,
                         capture_output=True, text=True).stdout.strip().splitlines()
    return pathlib.Path(out[-1])


class Fmu:
    """The aerostat FMU through fmpy's low-level API (no per-step recording)."""

    def __init__(self, path: pathlib.Path):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def run(self, seconds: float, still_air: bool, method: int = 0) -> tuple[float, dict]:
        fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                        modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="aerostat")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        if still_air:
            fmu.setBoolean([self.vr["turbulence.enabled"], self.vr["controller.enabled"]], [False, False])
            fmu.setReal([self.vr["wind.speed"]], [0.0])
        fmu.setInteger([self.vr["solver.method"]], [method])
        fmu.exitInitializationMode()
        names = ["winch1.length", "winch2.length", "winch3.length", "payload.z", "aerostat.z"]
        start = dict(zip(names, fmu.getReal([self.vr[n] for n in names])))
        # fmpy's own ctypes bindings with preallocated arrays: FMU2Slave.getReal
        # builds two ctypes arrays per call (~8 us), which would be timed as ours.
        vr_z = (fmi2ValueReference * 1)(self.vr["payload.z"])
        z = (fmi2Real * 1)()
        do_step, get_real, c = fmu.fmi2DoStep, fmu.fmi2GetReal, fmu.component
        n = round(seconds / COMM_STEP)
        wall = time.perf_counter()
        t = 0.0
        for k in range(n):
            do_step(c, t, COMM_STEP, fmi2True)
            t = (k + 1) * COMM_STEP
            get_real(c, vr_z, 1, z)
        wall = time.perf_counter() - wall
        fmu.terminate()
        fmu.freeInstance()
        return wall, start

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def moordyn_input(start: dict) -> str:
    """MoorDyn v2 input of the same system, at the FMU's initial equilibrium."""
    z0 = -SHIFT_M
    pay = start["payload.z"] + z0
    aer = start["aerostat.z"] + z0
    v_aer = 40_870.0 / (RHO * G)                      # buoyant volume giving the aerostat's lift
    ca_aer = 0.5 * (math.pi * 19.7 ** 3 / 6) / v_aer  # added mass 0.5 ρ V_sphere
    cda = lambda d: 0.4 * math.pi * d * d / 4         # subcritical sphere drag
    cdax = 1.2 * 0.02008 / math.pi                    # f_q(0)·C_d over MoorDyn's πd reference
    winches = [(1200 * math.cos(2 * math.pi * j / 3), 1200 * math.sin(2 * math.pi * j / 3)) for j in range(3)]
    pts = "\n".join(f"{j + 1} Fixed {x:.6f} {y:.6f} {z0} 0 0 0 0" for j, (x, y) in enumerate(winches))
    lines = "\n".join(f"{j + 1} rope {j + 1} 4 {start[f'winch{j + 1}.length']:.9f} 10 -" for j in range(3))
    return f"""--------------------- MoorDyn Input File ------------------------------------
Triple-tethered aerostat in air (peer benchmark)
---------------------- LINE TYPES -----------------------------------------------
TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx
(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)
rope {D} {MU:.9f} {EA:.6f} -0.02 0 1.2 0 {cdax:.6f} 0
---------------------- POINTS ---------------------------------------------------
ID Attachment X Y Z Mass Volume CdA Ca
(#) (word/ID) (m) (m) (m) (kg) (m^3) (m^2) (-)
{pts}
4 Free 0 0 {pay:.9f} 500 0 {cda(6.0):.6f} 0
5 Free 0 0 {aer:.9f} 610 {v_aer:.6f} {cda(19.7):.6f} {ca_aer:.6f}
---------------------- LINES ----------------------------------------------------
ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs
(#) (name) (ID) (ID) (m) (-) (-)
{lines}
4 rope 4 5 100.0 2 -
---------------------- OPTIONS --------------------------------------------------
0 writeLog
0.001 dtM
RK4 tScheme
9.81 g
{RHO} rho
2000 WtrDpth
1 disableOutput
1 disableOutTime
------------------------- need this line ----------------------------------------
"""


class Quiet:
    """Silences MoorDyn's C++ console output (file descriptors 1 and 2) while set up."""

    def __enter__(self):
        self.saved = [os.dup(1), os.dup(2)]
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.dup2(null, 2)
        os.close(null)

    def __exit__(self, *exc):
        for fd, saved in zip((1, 2), self.saved):
            os.dup2(saved, fd)
            os.close(saved)


def run_moordyn(path: str, seconds: float) -> tuple[float, float, str, float]:
    """Wall time of `seconds` of MoorDyn, its internal step and scheme, the payload drift."""
    with Quiet():
        system = moordyn.Create(path)
        moordyn.Init(system, [], [])
    payload = moordyn.GetPoint(system, 4)
    z_start = moordyn.GetPointPos(payload)[2]
    import cmoordyn  # moordyn.GetDt/GetTimeScheme drop their result (2.7.2): ask the C module
    dt, scheme = cmoordyn.get_dt(system), cmoordyn.get_tscheme(system)
    n = round(seconds / COMM_STEP)
    wall = time.perf_counter()
    t = 0.0
    for k in range(n):
        moordyn.Step(system, [], [], t, COMM_STEP)
        t = (k + 1) * COMM_STEP
        moordyn.GetPointPos(payload)
    wall = time.perf_counter() - wall
    drift = moordyn.GetPointPos(payload)[2] - z_start
    with Quiet():
        moordyn.Close(system)
    return wall, dt, scheme, drift


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", type=pathlib.Path, help="FMU to use (default: build it)")
    ap.add_argument("--seconds", type=float, default=30.0, help="simulated seconds per run")
    ap.add_argument("--repeat", type=int, default=5, help="rounds of every run, the best of each kept")
    a = ap.parse_args()
    fmu = Fmu(a.fmu or build_fmu())
    work = tempfile.mkdtemp(prefix="peer_moordyn_")
    try:
        _, start = fmu.run(COMM_STEP, still_air=True)
        path = os.path.join(work, "lines.txt")
        with open(path, "w") as f:
            f.write(moordyn_input(start))
        os.chdir(work)  # MoorDyn writes nothing with disableOutput, but keep the tree clean anyway
        # Round by round, every run once: a change in the machine's load
        # between the runs of one code and the other's would bias the ratio.
        cases = {"md": lambda: run_moordyn(path, a.seconds), "still": lambda: fmu.run(a.seconds, still_air=True),
                 "full": lambda: fmu.run(a.seconds, still_air=False)}
        cases.update({m: (lambda m=m: fmu.run(a.seconds, still_air=False, method=m)) for m in (1, 2, 3)})
        runs = {k: [] for k in cases}
        for _ in range(a.repeat):
            for k, run in cases.items():
                runs[k].append(run())
        md = runs["md"]
        md_wall, still, full = (min(r[0] for r in runs[k]) for k in ("md", "still", "full"))
        adaptive = [min(r[0] for r in runs[m]) for m in (1, 2, 3)]
    finally:
        fmu.cleanup()
        shutil.rmtree(work, ignore_errors=True)
    per = lambda w: w / a.seconds * 1e3
    print(f"system: 3 tethers x 10 segments + 2-segment leash, RK4 at 1 ms, {a.seconds:g} s simulated, "
          f"{COMM_STEP * 1e3:g} ms communication step, best of {a.repeat}")
    print(f"MoorDyn (scheme {md[0][2]}, dt = {md[0][1] * 1e3:g} ms), still air: {per(md_wall):8.3f} ms wall per simulated s "
          f"(payload drift {md[0][3]:+.2e} m)")
    print(f"aerostat FMU via fmpy, still air, no control:  {per(still):8.3f} ms wall per simulated s   "
          f"MoorDyn/FMU = {md_wall / still:6.2f}")
    print(f"aerostat FMU via fmpy, scenario A (gusts, PID): {per(full):8.3f} ms wall per simulated s   "
          f"MoorDyn/FMU = {md_wall / full:6.2f}")
    for m, name, wall in zip((1, 2, 3), ("ROS2", "RK4(3)", "BS3(2)"), adaptive):
        print(f"  same, solver.method = {m} ({name + ', adaptive):':<19} {per(wall):8.3f} ms wall per simulated s   "
              f"MoorDyn/FMU = {md_wall / wall:6.2f}")


if __name__ == "__main__":
    main()
