"""What `fmpy simulate` adds per step on top of a bare fmi2DoStep loop, and
MoorDyn side by side (issue 19, parts 1 and 2).

Scenario A (the FMU's defaults: gusts and PID, RK4 at 1 ms), a 10 ms output
interval, in one Python process, round by round (every case once per round),
the median of the rounds and of the per-round ratios kept:

- `bare`: fmi2DoStep alone through fmpy's ctypes function, instance built
  and initialised outside the timing;
- `get all`: the same and one fmi2GetReal of every output per step
  (preallocated ctypes arrays): what is ours of the recording;
- `fmpy get`: the same read through `FMU2Slave.getReal` (fmpy's binding,
  which builds its arrays per call);
- `simulate`: `fmpy.simulate_fmu(fmu, output_interval=0.01, stop_time=T)`,
  everything: the model description read and validated, the extraction,
  instantiation, initialisation (the initial equilibrium solve), the loop
  and fmpy's recording of every output;
- its pieces timed alone: `read md` (read_model_description, validated),
  `extract`, `init` (instantiate + setupExperiment + initialisation modes,
  terminate and free);
- `MoorDyn`: benches/peer_moordyn.py's still-air RK4 1 ms run of the same system.

    .venv/bin/python benches/importer_loop.py [--fmu PATH] [--seconds 30] [--rounds 7] [--schemes]

`--schemes` adds the adaptive schemes (solver.method 1, 2, 3) with every output
read after each step and through `simulate`, each against RK4 1 ms round by round.

Times are this thread's CPU time (`time.thread_time`), both codes' (MoorDyn
runs in this thread too): on the shared 2-core machine wall time also counts
the moments another process held the core. `--wall` takes wall time instead.

Set TETHERED_AEROSTAT_SIMD=avx2 to time the AVX2 path on an AVX-512 machine.
"""
import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import pathlib
import shutil
import statistics
import sys
import tempfile
import time

import fmpy
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2True, fmi2ValueReference

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import peer_moordyn  # noqa: E402

STEP = 0.01
clock = time.thread_time


def outputs_of(md):
    return [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]


class Loop:
    """One FMU instance per run, driven through fmpy's ctypes functions."""

    def __init__(self, path):
        self.path = str(path)
        self.md = read_model_description(self.path)
        self.dir = extract(self.path)
        self.out_vrs = [v.valueReference for v in outputs_of(self.md)]

    def slave(self, method=0):
        fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier,
                        instanceName="aerostat")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        if method:
            vr = next(v.valueReference for v in self.md.modelVariables if v.name == "solver.method")
            fmu.setInteger([vr], [method])
        fmu.exitInitializationMode()
        return fmu

    def init_only(self):
        t = clock()
        fmu = self.slave()
        fmu.terminate()
        fmu.freeInstance()
        return clock() - t

    def run(self, seconds, read, method=0):
        fmu = self.slave(method)
        n = round(seconds / STEP)
        vrs = (fmi2ValueReference * len(self.out_vrs))(*self.out_vrs)
        vals = (fmi2Real * len(self.out_vrs))()
        do_step, get_real, c, nv = fmu.fmi2DoStep, fmu.fmi2GetReal, fmu.component, len(self.out_vrs)
        getter, out_list = fmu.getReal, list(self.out_vrs)
        wall = clock()
        t = 0.0
        for k in range(n):
            do_step(c, t, STEP, fmi2True)
            t = (k + 1) * STEP
            if read == "ctypes":
                get_real(c, vrs, nv, vals)
            elif read == "fmpy":
                getter(out_list)
        wall = clock() - wall
        fmu.terminate()
        fmu.freeInstance()
        return wall

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def timed(f):
    t = clock()
    r = f()
    return clock() - t, r


def run_moordyn(path, seconds):
    """benches/peer_moordyn.py's MoorDyn loop (one position read per step), on `clock`."""
    import moordyn
    with peer_moordyn.Quiet():
        system = moordyn.Create(path)
        moordyn.Init(system, [], [])
    payload = moordyn.GetPoint(system, 4)
    n = round(seconds / STEP)
    t0 = clock()
    t = 0.0
    for k in range(n):
        moordyn.Step(system, [], [], t, STEP)
        t = (k + 1) * STEP
        moordyn.GetPointPos(payload)
    elapsed = clock() - t0
    with peer_moordyn.Quiet():
        moordyn.Close(system)
    return elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", type=pathlib.Path, help="FMU to use (default: build it)")
    ap.add_argument("--seconds", type=float, default=30.0, help="simulated seconds per run")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--no-moordyn", action="store_true")
    ap.add_argument("--wall", action="store_true", help="wall time instead of this thread's CPU time")
    ap.add_argument("--schemes", action="store_true",
                    help="also the adaptive schemes (solver.method 1-3): every output read, and through simulate")
    a = ap.parse_args()
    global clock
    if a.wall:
        clock = time.perf_counter
    path = a.fmu or peer_moordyn.build_fmu()
    loop = Loop(path)
    work = tempfile.mkdtemp(prefix="importer_loop_")
    md_path = None
    if not a.no_moordyn:
        _, start = peer_moordyn.Fmu(path).run(STEP, still_air=True)
        md_path = os.path.join(work, "lines.txt")
        with open(md_path, "w") as f:
            f.write(peer_moordyn.moordyn_input(start))
    n = round(a.seconds / STEP)
    cases = {
        "bare": lambda: loop.run(a.seconds, None),
        "get all": lambda: loop.run(a.seconds, "ctypes"),
        "fmpy get": lambda: loop.run(a.seconds, "fmpy"),
        "simulate": lambda: timed(lambda: fmpy.simulate_fmu(str(path), output_interval=STEP, stop_time=a.seconds))[0],
        "read md": lambda: timed(lambda: read_model_description(str(path), validate=True))[0],
        "extract": lambda: timed(lambda: shutil.rmtree(extract(str(path)), ignore_errors=True))[0],
        "init": loop.init_only,
    }
    schemes = {1: "ROS2", 2: "RK4(3)", 3: "BS3(2)"} if a.schemes else {}
    for m in schemes:
        cases[f"get all {m}"] = lambda m=m: loop.run(a.seconds, "ctypes", m)
        cases[f"simulate {m}"] = lambda m=m: timed(lambda: fmpy.simulate_fmu(
            str(path), output_interval=STEP, stop_time=a.seconds, start_values={"solver.method": m}))[0]
    if md_path:
        cwd = os.getcwd()
        os.chdir(work)
        cases["MoorDyn"] = lambda: run_moordyn(md_path, a.seconds)
    runs = {k: [] for k in cases}
    loads = []
    try:
        for _ in range(a.rounds):
            loads.append(os.getloadavg()[0])
            for k, f in cases.items():
                runs[k].append(f())
    finally:
        loop.cleanup()
        if md_path:
            os.chdir(cwd)
        shutil.rmtree(work, ignore_errors=True)
    med = {k: statistics.median(v) for k, v in runs.items()}
    per_step = lambda s: s / n * 1e6
    per_sim = lambda s: s / a.seconds * 1e3
    print(f"scenario A (FMU defaults), {a.seconds:g} s simulated, {STEP * 1e3:g} ms steps, {len(loop.out_vrs)} Real outputs, "
          f"median of {a.rounds} rounds; load average {min(loads):.2f}-{max(loads):.2f}; "
          f"SIMD cap {os.environ.get('TETHERED_AEROSTAT_SIMD', '(none)')}; {'wall' if a.wall else 'thread CPU'} time")
    for k in ("bare", "get all", "fmpy get", "simulate"):
        print(f"  {k:<10} {per_sim(med[k]):7.3f} ms/s   {per_step(med[k]):7.2f} us/step   "
              f"(+{per_step(med[k] - med['bare']):6.2f} us/step over bare)")
    for k in ("read md", "extract", "init"):
        print(f"  {k:<10} {med[k] * 1e3:7.2f} ms once = {per_step(med[k]):6.2f} us/step over this run")
    rest = med["simulate"] - med["read md"] - med["extract"] - med["init"] - med["bare"]
    print(f"  simulate minus (read md + extract + init + bare): {per_step(rest):6.2f} us/step (fmpy's loop and recording, our getters)")
    for m, name in schemes.items():
        for k in ("get all", "simulate"):
            r = [x / y for x, y in zip(runs[k], runs[f"{k} {m}"])]
            print(f"  {name:<7} {k:<9} {per_sim(med[f'{k} {m}']):7.3f} ms/s   RK4 1 ms / {name}: median {statistics.median(r):5.2f}  "
                  f"(rounds {min(r):.2f}-{max(r):.2f})")
    if md_path:
        ratio = lambda k: statistics.median(m / x for m, x in zip(runs["MoorDyn"], runs[k]))
        print(f"  MoorDyn    {per_sim(med['MoorDyn']):7.3f} ms/s (range {per_sim(min(runs['MoorDyn'])):.2f}-{per_sim(max(runs['MoorDyn'])):.2f})")
        for k in ("bare", "get all", "simulate"):
            r = [m / x for m, x in zip(runs["MoorDyn"], runs[k])]
            print(f"  MoorDyn / {k:<9} median {ratio(k):5.2f}  (rounds {min(r):.2f}-{max(r):.2f})")


if __name__ == "__main__":
    main()
