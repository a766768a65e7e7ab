"""The coupled system run two ways, and the reference runs of our FMU alone.

* :func:`run_fmpy_ssp`: fmpy's own SSP master, ``fmpy.ssp.simulation.simulate_ssp``.
* :func:`plain_master.simulate`: a plain ``FMU2Slave`` loop (plain_master.py).

Both read the same SSP: the structure from its SystemStructure.ssd and the
parameters from the set bound to its system (resources/ScenarioA.ssv).

What fmpy 0.3's SSP master does (fmpy/ssp/simulation.py) and how we deal with it:

* It never applies the SSD's ParameterBindings (it parses them); it takes a
  ``parameter_set`` argument instead. :func:`load_parameters` reads the bound
  set and we pass it.
* It converts Boolean values with ``value != 0.0``: the string "false" read from
  an .ssv would become True. :func:`load_parameters` converts by type first.
* It starts every connector at 0.0 and feeds those zeros to every input on the
  first step instead of the FMUs' initial outputs; the controller would see a
  payload at the origin. The parameter set closes the PID loops at 1 s.
* It is a fixed-step Jacobi master: all FMUs step from t to t + h with the
  inputs from the outputs at t, so the loop aerostat -> PID -> drive ->
  aerostat carries three communication steps of delay.
* It stamps each result row with the start of the step although the values
  are those at its end, and it accumulates ``time += step_size`` (it may run
  one step past the stop time). :func:`run_fmpy_ssp` re-stamps and trims.
* It ignores LinearTransformations on connections and unit conversions (we
  use neither) and it does not check that connector kinds match the FMUs.
"""

import numpy as np
from fmpy import simulate_fmu
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Component, Parameter, ParameterSet, read_ssd

# Limits generous enough never to bind in scenario A (the drive then only adds its length-loop lag).
GENEROUS = {f"winch{j}.motor.{k}": v for j in (1, 2, 3)
            for k, v in (("power_max", 1e9), ("torque_max", 1e9), ("speed_max", 1e3))}


def power_limit(watts: float) -> dict:
    """Overrides that set the motor power limit of the three drives."""
    return {f"winch{j}.motor.power_max": float(watts) for j in (1, 2, 3)}


def _typed(parameter):
    if parameter.type == "Real":
        return float(parameter.value)
    if parameter.type in ("Integer", "Enumeration"):
        return int(parameter.value)
    if parameter.type == "Boolean":
        return str(parameter.value).strip().lower() in ("true", "1")
    return parameter.value


def load_parameters(ssp) -> dict:
    """Hierarchical name -> typed value, from the parameter sets bound in the SSD.

    System-level bindings use component.variable names; component-level ones
    are prefixed with the component name. Later bindings win, as in SSP 1.0.
    """
    ssd = read_ssd(str(ssp))
    values = {}
    elements = [(None, ssd.system)] + [(e.name, e) for e in ssd.system.elements if isinstance(e, Component)]
    for prefix, element in elements:
        for binding in element.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    values[p.name if prefix is None else f"{prefix}.{p.name}"] = _typed(p)
    return values


def run_fmpy_ssp(ssp, step: float, stop: float, overrides: dict | None = None) -> dict:
    """Runs the SSP with fmpy.ssp.simulation.simulate_ssp; returns name -> array (and 'time')."""
    params = load_parameters(ssp) | (overrides or {})
    pset = ParameterSet(name="run", parameters=[Parameter(name=k, value=v) for k, v in params.items()])
    res = simulate_ssp(str(ssp), start_time=0.0, stop_time=stop, step_size=step, parameter_set=pset)
    end = res["time"] + step  # the row of the step [t, t + h] holds the values at t + h
    keep = end <= stop + 0.5 * step
    out = {name: np.asarray(res[name][keep], dtype=float) for name in res.dtype.names if name != "time"}
    out["time"] = end[keep]
    return out


def run_alone(fmu, stop: float, controller: bool, output_interval: float = 0.01, **start) -> dict:
    """Our FMU alone (internal PID on or off) through fmpy.simulate_fmu."""
    names = ["error.focal_plane", "error.out_of_plane"] + [f"winch{j}.{q}" for j in (1, 2, 3)
                                                           for q in ("tension", "length")]
    res = simulate_fmu(str(fmu), stop_time=stop, output_interval=output_interval, output=names,
                       start_values={"controller.enabled": controller, **start})
    return {name: np.asarray(res[name], dtype=float) for name in res.dtype.names}


def peaks(result: dict) -> dict:
    """Peak focal-plane error [m], peak motoring and regenerating power [W] of a coupled result."""
    out = {"focal_plane_m": float(np.max(result["aerostat.error.focal_plane"]))}
    if "winch1.motor.peak_power" in result:
        # Running maxima over the drives' internal sub-steps (not just the communication points).
        out["motor_power_w"] = max(float(np.max(result[f"winch{j}.motor.peak_power"])) for j in (1, 2, 3))
        out["regen_power_w"] = max(float(np.max(result[f"winch{j}.motor.peak_regen_power"])) for j in (1, 2, 3))
    return out
