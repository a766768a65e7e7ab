"""A plain co-simulation master for the SSP: fmpy's FMU2Slave and a loop.

    .venv/bin/python examples/coupled/plain_master.py out/coupled/CoupledAerostat.ssp [--step 0.01] [--stop 60]

It reads the same SystemStructure.ssd and parameter set as fmpy's SSP master
and runs the same fixed-step Jacobi scheme (every FMU steps from t to t + h
with inputs from the outputs at t), with two differences that are the FMI
way of doing it: the initial outputs reach the inputs before the first step
(fmpy.ssp feeds zeros), and the time is k h rather than a running sum.

With ``--derivatives speed`` or ``difference`` it also hands each input of an
FMU that declares ``canInterpolateInputs`` (ours: the winch payouts) its rate,
fmi2SetRealInputDerivatives, so that the input is a ramp over the step instead
of a hold: ``speed`` takes the source's own rate output (the drive's rope
``speed`` for its ``payout``), ``difference`` the change over the last step.

:func:`simulate` takes several systems at once: it steps all their FMUs in one
loop, which is how the tests run two coupled systems in one process.
"""
import argparse
import dataclasses
import pathlib
import shutil
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.ssd import Component, read_ssd

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from coupled import load_parameters  # noqa: E402


@dataclasses.dataclass
class System:
    """The instantiated FMUs of one SSP, its connections and what to record."""
    fmus: dict        # component name -> FMU2Slave (initialised)
    links: list       # (source FMU, output vr, destination FMU, input vr), one per connection
    probes: list      # (component.connector, FMU, vr) of every output connector in the SSD
    dirs: list        # unzipped folders to remove
    ramps: list = dataclasses.field(default_factory=list)
    # (link index, source's rate output vr or None) of each link into an input that can be interpolated


# The output that is the time derivative of another, by name (the drive's rope speed is
# the rate of its payout): what ``--derivatives speed`` hands on.
RATE_OF = {"payout": "speed"}


def _set(fmu, variable, value):
    vr = [variable.valueReference]
    if variable.type == "Real":
        fmu.setReal(vr, [float(value)])
    elif variable.type in ("Integer", "Enumeration"):
        fmu.setInteger(vr, [int(value)])
    elif variable.type == "Boolean":
        fmu.setBoolean(vr, [bool(value)])
    else:
        raise TypeError(f"{variable.name}: unsupported type {variable.type}")


def load(ssp, stop: float, overrides: dict | None = None, tag: str = "") -> System:
    """Instantiates, parametrises and initialises every component of ``ssp``."""
    ssd = read_ssd(str(ssp))
    params = load_parameters(ssp) | (overrides or {})
    ssp_dir = pathlib.Path(extract(str(ssp)))
    fmus, variables, dirs, interpolates = {}, {}, [ssp_dir], {}
    for comp in (e for e in ssd.system.elements if isinstance(e, Component)):
        path = ssp_dir / comp.source
        md = read_model_description(str(path))
        unzipped = extract(str(path))
        dirs.append(pathlib.Path(unzipped))
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=tag + comp.name)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0, stopTime=stop)
        variables[comp.name] = {v.name: v for v in md.modelVariables}
        interpolates[comp.name] = md.coSimulation.canInterpolateInputs
        for name, value in params.items():
            if name.startswith(comp.name + "."):
                _set(fmu, variables[comp.name][name[len(comp.name) + 1:]], value)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmus[comp.name] = fmu
    vr = lambda comp, name: variables[comp][name].valueReference  # noqa: E731
    links = [(fmus[c.startElement], vr(c.startElement, c.startConnector),
              fmus[c.endElement], vr(c.endElement, c.endConnector)) for c in ssd.system.connections]
    probes = [(f"{comp.name}.{c.name}", fmus[comp.name], vr(comp.name, c.name))
              for comp in ssd.system.elements if isinstance(comp, Component)
              for c in comp.connectors if c.kind == "output"]
    ramps = []
    for i, c in enumerate(ssd.system.connections):
        if interpolates[c.endElement] and variables[c.endElement][c.endConnector].type == "Real":
            rate = variables[c.startElement].get(RATE_OF.get(c.startConnector, ""))
            ramps.append((i, rate.valueReference if rate is not None else None))
    return System(fmus, links, probes, dirs, ramps)


def simulate(systems: list, step: float, stop: float, times=None, derivatives: str | None = None) -> list:
    """Runs the systems together from 0 to ``stop``; returns one dict name -> array per system.

    ``times``: the communication points t_0 = 0, t_1, ... (default t_k = k step); the
    step from t_k is doStep(t_k, step). fmpy.ssp's running sum 0, h, h + h, ... gives
    its trajectory to the bit. ``derivatives``: None (inputs held over each step),
    ``"speed"`` or ``"difference"`` (see the module's docstring).
    """
    if derivatives not in (None, "speed", "difference"):
        raise ValueError(f"derivatives must be None, 'speed' or 'difference', got {derivatives!r}")
    n = round(stop / step)
    times = [k * step for k in range(n + 1)] if times is None else list(times)
    fmus = [fmu for s in systems for fmu in s.fmus.values()]
    links = [link for s in systems for link in s.links]
    offsets = np.cumsum([0] + [len(s.links) for s in systems])
    ramps = [(offsets[n] + i, rate_vr) for n, s in enumerate(systems) for i, rate_vr in s.ramps]
    previous = None
    record = lambda t: [[t] + [fmu.getReal([vr])[0] for _, fmu, vr in s.probes] for s in systems]  # noqa: E731
    rows = [[r] for r in record(times[0])]
    # ---- the master loop ---------------------------------------------------------------
    for k in range(len(times) - 1):
        t = times[k]
        # Jacobi: read every connected output at t first, then set the inputs held over [t, t + h].
        values = [src.getReal([out])[0] for src, out, _, _ in links]
        for (_, _, dst, inp), value in zip(links, values):
            dst.setReal([inp], [value])
        for i, rate_vr in ramps if derivatives else ():
            src, _, dst, inp = links[i]
            if derivatives == "speed":
                if rate_vr is None:
                    raise ValueError(f"no rate output for link {links[i]}")
                rate = src.getReal([rate_vr])[0]
            else:
                rate = 0.0 if previous is None else (values[i] - previous[i]) / (t - times[k - 1])
            dst.setRealInputDerivatives([inp], [1], [rate])
        previous = values
        for fmu in fmus:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        for r, row in zip(rows, record(times[k + 1])):
            r.append(row)
    # ------------------------------------------------------------------------------------
    results = []
    for s, r in zip(systems, rows):
        data = np.array(r)
        results.append({"time": data[:, 0]} | {name: data[:, i + 1] for i, (name, _, _) in enumerate(s.probes)})
    return results


def free(system: System):
    for fmu in system.fmus.values():
        try:
            fmu.terminate()
        except Exception:  # noqa: BLE001 - an FMU left in its error state only frees
            pass
        fmu.freeInstance()
    for d in system.dirs:
        shutil.rmtree(d, ignore_errors=True)


def run(ssp, step: float, stop: float, overrides: dict | None = None, times=None, derivatives: str | None = None) -> dict:
    """One system: load, simulate, free."""
    system = load(ssp, stop if times is None else max(stop, times[-1]), overrides)
    try:
        return simulate([system], step, stop, times, derivatives)[0]
    finally:
        free(system)


def main():
    ap = argparse.ArgumentParser(description="Runs the coupled SSP with a plain FMU2Slave master loop")
    ap.add_argument("ssp", type=pathlib.Path)
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s]")
    ap.add_argument("--stop", type=float, default=60.0, help="stop time [s]")
    ap.add_argument("--derivatives", choices=["speed", "difference"],
                    help="hand the interpolating inputs their rates (default: hold them)")
    args = ap.parse_args()
    res = run(args.ssp, args.step, args.stop, derivatives=args.derivatives)
    print(f"peak focal-plane error {res['aerostat.error.focal_plane'].max():.4f} m, "
          f"peak motor power {max(res[f'winch{j}.motor.peak_power'][-1] for j in (1, 2, 3)) / 1e3:.1f} kW")


if __name__ == "__main__":
    main()
