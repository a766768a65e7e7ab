"""The communication step with and without input derivatives: the table of README.md.

    .venv/bin/python examples/coupled/input_derivatives.py [--ssp out/coupled/CoupledAerostat.ssp] [--stop 60] [--jobs 2]

The coupled SSP (generous drive limits, plain master) at communication steps of
10, 20, 30 and 50 ms, three ways:
* hold: every input held over the step (what fmpy.ssp does);
* speed: our FMU's payout inputs also get their rate, the drive's rope speed at
  the step's start (fmi2SetRealInputDerivatives): the payout is a ramp;
* difference: the rate is the payout's change over the last step instead.
Each against the same system at 1 ms with holds. Writes
out/coupled/input_derivatives.{json,md} and prints the table.
"""
import argparse
import concurrent.futures
import json
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import build_ssp  # noqa: E402
import coupled  # noqa: E402
import plain_master  # noqa: E402
from results import band_amplitude  # noqa: E402

OUT = HERE.parents[1] / "out" / "coupled"
STEPS = [0.01, 0.02, 0.03, 0.05]
MODES = [None, "speed", "difference"]
FOCAL = "aerostat.error.focal_plane"


def _run(ssp, step, stop, mode):
    """The run's results, or the error that stopped it (an FMU refusing an input or a step)."""
    try:
        return plain_master.run(ssp, step, stop, coupled.GENEROUS, derivatives=mode)
    except Exception as e:  # noqa: BLE001 - fmpy's FMICallException does not pickle back
        return {"error": f"{type(e).__name__}: {e}"}


def summarise(run: dict, ref: dict, stop: float) -> dict:
    """Peak error, gap to the 1 ms run, peak power, and whether the 3-4 Hz loop mode decays."""
    if "error" in run:
        return {"focal_plane_m": float("inf"), "max_gap_to_1ms_m": float("inf"), "motor_power_w": float("nan"),
                "osc_3_4hz_m_s": [float("nan")] * 2, "stable": False, "error": run["error"]}
    t = run["time"]
    finite = bool(np.all(np.isfinite(run[FOCAL])))
    gap = float(np.max(np.abs(run[FOCAL] - np.interp(t, ref["time"], ref[FOCAL])))) if finite else float("inf")
    v = run["winch2.speed"]
    early, late = band_amplitude(t, v, 10.0, 20.0), band_amplitude(t, v, stop - 10.0, stop)
    return {**coupled.peaks(run), "max_gap_to_1ms_m": gap, "osc_3_4hz_m_s": [early, late],
            # Stable: the loop's fastest mode decays over the run and the error stays bounded.
            "stable": finite and late < early and gap < 0.05}


def table(s: dict) -> str:
    lines = [f"Scenario A, 0 to {s['stop_s']:g} s, generous drive limits, plain master; "
             f"1 ms reference (holds): peak focal-plane error {100 * s['reference']['focal_plane_m']:.2f} cm.", "",
             "| step | inputs | peak focal-plane error | max gap to the 1 ms run | peak motoring power "
             "| 3–4 Hz rope speed, 10–20 s / last 10 s | stable (that mode decays) |",
             "|---|---|---|---|---|---|---|"]
    for r in s["runs"]:
        if "error" in r:
            why = "a payout rate beyond ±100 m/s" if "SetRealInputDerivatives" in r["error"] else r["error"].splitlines()[0][:80]
            lines.append(f"| {r['step_s'] * 1e3:g} ms | {r['mode']} | diverged (the FMU refused {why}) | | | | no |")
            continue
        early, late = r["osc_3_4hz_m_s"]
        lines.append(f"| {r['step_s'] * 1e3:g} ms | {r['mode']} | {100 * r['focal_plane_m']:.2f} cm "
                     f"| {100 * r['max_gap_to_1ms_m']:.3g} cm | {r['motor_power_w'] / 1e3:.3g} kW "
                     f"| {1e3 * early:.3g} / {1e3 * late:.3g} mm/s | {'yes' if r['stable'] else 'no'} |")
    lines.append("")
    lines.append("Inputs: hold = every input held over the step; speed = our payouts also get the drive's rope "
                 "speed as their rate (a ramp); difference = the payout's change over the last step as the rate.")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", type=pathlib.Path, help="CoupledAerostat.ssp (default: build it)")
    ap.add_argument("--stop", type=float, default=60.0)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    ssp = args.ssp or build_ssp.package_ssp(build_ssp.build_aerostat_fmu(), OUT / "CoupledAerostat.ssp")
    tasks = {("ref", 0.001): (ssp, 0.001, args.stop, None)}
    tasks |= {(mode or "hold", h): (ssp, h, args.stop, mode) for h in STEPS for mode in MODES}
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {k: pool.submit(_run, *v) for k, v in tasks.items()}
        res = {k: f.result() for k, f in futures.items()}
    ref = res[("ref", 0.001)]
    summary = {"stop_s": args.stop, "reference": coupled.peaks(ref), "runs": []}
    for h in STEPS:
        for mode in MODES:
            name = mode or "hold"
            summary["runs"].append({"step_s": h, "mode": name, **summarise(res[(name, h)], ref, args.stop)})
    (OUT / "input_derivatives.json").write_text(json.dumps(summary, indent=2))
    md = table(summary)
    (OUT / "input_derivatives.md").write_text(md)
    print(md)


if __name__ == "__main__":
    main()
