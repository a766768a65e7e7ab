"""Scenario A through the coupled SSP: the numbers and figures of README.md.

    .venv/bin/python examples/coupled/results.py [--aerostat PATH] [--stop 60] [--jobs 2]

Writes out/coupled/: CoupledAerostat.ssp, results.json, results.md (the
tables) and the figures fig_error.png, fig_tension.png, fig_power.png and
fig_steps.png, and prints the tables.

Runs (communication step 10 ms unless said otherwise):
* our FMU alone, internal PID on and off (fmpy.simulate_fmu);
* the coupled SSP with fmpy.ssp.simulation.simulate_ssp: motor limits generous,
  50 kW (the SSP as shipped) and 10 kW, plus 5 kW and 2 kW to find where the
  power starts to matter;
* the same generous system with the plain FMU2Slave master (agreement);
* the generous system at communication steps of 1, 5, 10, 15, 20, 30, 40, 50 ms
  (plain master: it runs any step the same way as fmpy.ssp, see README).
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

OUT = HERE.parents[1] / "out" / "coupled"
STEP = 0.01
STEPS = [0.001, 0.005, 0.01, 0.015, 0.02, 0.03, 0.04, 0.05]
POWERS = [("50 kW", 50e3), ("10 kW", 10e3), ("5 kW", 5e3), ("2 kW", 2e3)]


def _task(kind, path, stop, step=STEP, overrides=None, controller=None):
    if kind == "alone":
        return coupled.run_alone(path, stop, controller)
    if kind == "ssp":
        return coupled.run_fmpy_ssp(path, step, stop, overrides)
    return plain_master.run(path, step, stop, overrides)


def band_amplitude(t, x, t0, t1, f0=3.0, f1=4.0):
    """Largest Fourier amplitude of x between f0 and f1 [Hz] over t0 <= t < t1."""
    m = (t >= t0) & (t < t1)
    y = x[m] - x[m].mean()
    f = np.fft.rfftfreq(len(y), t[1] - t[0])
    a = np.abs(np.fft.rfft(y)) * 2.0 / len(y)
    return float(a[(f >= f0) & (f <= f1)].max())


def _max_gap(a, b, name="aerostat.error.focal_plane", ref="error.focal_plane"):
    """Largest |a - b| of the focal-plane error, b interpolated onto a's times."""
    return float(np.max(np.abs(a[name] - np.interp(a["time"], b["time"], b[ref]))))


def main():
    ap = argparse.ArgumentParser(description="Scenario A through the coupled SSP")
    ap.add_argument("--aerostat", type=pathlib.Path, help="TetheredAerostat.fmu (default: build it)")
    ap.add_argument("--stop", type=float, default=60.0)
    ap.add_argument("--jobs", type=int, default=2, help="runs in parallel (processes)")
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    aerostat = args.aerostat or build_ssp.build_aerostat_fmu()
    ssp = build_ssp.package_ssp(aerostat, OUT / "CoupledAerostat.ssp")
    stop = args.stop

    tasks = {
        "internal": ("alone", aerostat, stop, STEP, None, True),
        "uncontrolled": ("alone", aerostat, stop, STEP, None, False),
        "generous": ("ssp", ssp, stop, STEP, coupled.GENEROUS),
        "plain generous": ("plain", ssp, stop, STEP, coupled.GENEROUS),
    }
    for label, watts in POWERS:
        tasks[label] = ("ssp", ssp, stop, STEP, coupled.power_limit(watts))
    # The loops closed at t = 0 instead of 1 s: harmless for a master that hands the initial
    # outputs on, not for fmpy.ssp, which feeds the controller a payload at the origin.
    tasks["fmpy start 0"] = ("ssp", ssp, stop, STEP, {"pid.controller.start_time": 0.0})
    tasks["plain start 0"] = ("plain", ssp, stop, STEP, {"pid.controller.start_time": 0.0})
    tasks["plain start 1"] = ("plain", ssp, stop, STEP, None)
    for h in STEPS:
        if h != STEP:
            tasks[f"step {h * 1e3:g} ms"] = ("plain", ssp, stop, h, coupled.GENEROUS)
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {k: pool.submit(_task, *v) for k, v in tasks.items()}
        res = {k: f.result() for k, f in futures.items()}
    res[f"step {STEP * 1e3:g} ms"] = res["plain generous"]

    internal, uncontrolled = res["internal"], res["uncontrolled"]
    summary = {
        "stop_s": stop, "step_s": STEP,
        "internal_pid_peak_m": float(internal["error.focal_plane"].max()),
        "uncontrolled_peak_m": float(uncontrolled["error.focal_plane"].max()),
        "runs": {}, "steps": [], "masters": {},
    }
    for label in ["generous"] + [p for p, _ in POWERS]:
        r = res[label]
        summary["runs"][label] = coupled.peaks(r) | {"max_gap_to_internal_m": _max_gap(r, internal)}
    summary["start_time"] = {
        key: coupled.peaks(res[key]) | {
            "first_command_m": float(res[key]["pid.winch1.payout_command"][0 if key.startswith("fmpy") else 1]),
            "max_payout_before_wind_m": float(np.abs(res[key]["winch1.payout"][res[key]["time"] < 5.0]).max())}
        for key in ("fmpy start 0", "plain start 0", "plain start 1")}
    a, b = res["generous"], res["plain generous"]
    n = len(a["time"])
    summary["masters"] = {
        "max_abs_diff_focal_plane_m": float(np.max(np.abs(a["aerostat.error.focal_plane"]
                                                          - b["aerostat.error.focal_plane"][1:n + 1]))),
        "max_abs_diff_tension_n": max(float(np.max(np.abs(a[f"aerostat.winch{j}.tension"]
                                                          - b[f"aerostat.winch{j}.tension"][1:n + 1])))
                                      for j in (1, 2, 3)),
        "max_abs_diff_time_s": float(np.max(np.abs(a["time"] - b["time"][1:n + 1]))),
    }
    ref = res["step 1 ms"]
    for h in STEPS:
        r = res[f"step {h * 1e3:g} ms"]
        gap_1ms = float(np.max(np.abs(r["aerostat.error.focal_plane"]
                                      - np.interp(r["time"], ref["time"], ref["aerostat.error.focal_plane"]))))
        # The loop's fastest mode (about 3.5 Hz, seen in the drives' rope speed): its amplitude
        # early and late in the run says whether the coupled loop still damps it.
        v = r["winch2.speed"]
        osc = [band_amplitude(r["time"], v, 10.0, 20.0), band_amplitude(r["time"], v, stop - 10.0, stop)]
        summary["steps"].append({"step_s": h, **coupled.peaks(r), "max_gap_to_1ms_m": gap_1ms,
                                 "max_gap_to_internal_m": _max_gap(r, internal),
                                 "osc_3_4hz_m_s": osc})
    (OUT / "results.json").write_text(json.dumps(summary, indent=2))
    md = tables(summary)
    (OUT / "results.md").write_text(md)
    print(md)
    figures(res, summary)
    print(f"wrote {OUT}")


def tables(s) -> str:
    lines = [f"Scenario A, 0 to {s['stop_s']:g} s, communication step {s['step_s'] * 1e3:g} ms; "
             f"our FMU alone: internal PID {s['internal_pid_peak_m'] * 100:.2f} cm, "
             f"uncontrolled {s['uncontrolled_peak_m']:.3f} m.", "",
             "| coupled run (fmpy.ssp) | peak focal-plane error | max gap to internal PID | peak motoring power "
             "| peak braking power |", "|---|---|---|---|---|"]
    for label, r in s["runs"].items():
        lines.append(f"| {label} | {_m(r['focal_plane_m'])} | {_m(r['max_gap_to_internal_m'])} "
                     f"| {r['motor_power_w'] / 1e3:.1f} kW | {r['regen_power_w'] / 1e3:.1f} kW |")
    lines += ["", "| loops closed at | master | first PID command | payout before the wind | peak focal-plane error "
                  "| peak motoring power |", "|---|---|---|---|---|---|"]
    for key, r in s["start_time"].items():
        t0 = "0 s" if key.endswith("0") else "1 s (the SSP)"
        master = "fmpy.ssp" if key.startswith("fmpy") else "plain"
        lines.append(f"| {t0} | {master} | {r['first_command_m']:.3g} m | {_m(r['max_payout_before_wind_m'])} "
                     f"| {_m(r['focal_plane_m'])} | {r['motor_power_w'] / 1e3:.3g} kW |")
    m = s["masters"]
    lines += ["", f"fmpy.ssp vs plain master (generous): max |difference| of the focal-plane error "
                  f"{m['max_abs_diff_focal_plane_m']:.2e} m, of the winch tensions {m['max_abs_diff_tension_n']:.2e} N "
                  f"(communication points {m['max_abs_diff_time_s']:.1e} s apart).", "",
              "| communication step | peak focal-plane error | max gap to the 1 ms run | max gap to internal PID "
              "| peak motoring power | 3-4 Hz rope-speed oscillation, 10-20 s / last 10 s |",
              "|---|---|---|---|---|---|"]
    for r in s["steps"]:
        o = r["osc_3_4hz_m_s"]
        lines.append(f"| {r['step_s'] * 1e3:g} ms | {_m(r['focal_plane_m'])} | {_m(r['max_gap_to_1ms_m'])} "
                     f"| {_m(r['max_gap_to_internal_m'])} | {_kw(r['motor_power_w'])} "
                     f"| {_speed(o[0])} / {_speed(o[1])} |")
    return "\n".join(lines) + "\n"


def _kw(x):
    return "at the 1 GW cap" if x >= 0.999e9 else f"{x / 1e3:.3g} kW"


def _speed(x):
    return f"{x * 1e3:.0f} mm/s" if x < 10.0 else f"{x:.2g} m/s"


def _m(x):
    return f"{x * 100:.2f} cm" if x < 1.0 else f"{x:.3g} m"


def figures(res, s):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    internal, unc = res["internal"], res["uncontrolled"]
    styles = [("generous", "coupled, limits generous", "C0", "-"), ("50 kW", "coupled, 50 kW", "C1", "-"),
              ("10 kW", "coupled, 10 kW", "C2", "-"), ("5 kW", "coupled, 5 kW", "C3", "-")]

    # Figure 7 of the paper: payload motion in and out of the focal plane.
    fig, ax = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    ax[0].plot(unc["time"], unc["error.focal_plane"], "k--", label="FMU alone, no control")
    ax[0].plot(internal["time"], internal["error.focal_plane"], "k-", lw=2.5, alpha=0.35,
               label="FMU alone, internal PID")
    for key, label, c, ls in styles:
        ax[0].plot(res[key]["time"], res[key]["aerostat.error.focal_plane"], color=c, ls=ls, lw=1, label=label)
    ax[0].set_ylabel("focal-plane error [m]")
    ax[0].legend(fontsize=8)
    ax[1].plot(internal["time"], internal["error.focal_plane"] * 100, "k-", lw=2.5, alpha=0.35, label="internal PID")
    for key, label, c, ls in styles[:3]:
        ax[1].plot(res[key]["time"], res[key]["aerostat.error.focal_plane"] * 100, color=c, ls=ls, lw=1, label=label)
    ax[1].set_ylabel("focal-plane error [cm]\n(controlled runs)")
    ax[1].legend(fontsize=8)
    ax[2].plot(unc["time"], unc["error.out_of_plane"], "k--", label="no control")
    ax[2].plot(internal["time"], internal["error.out_of_plane"], "k-", lw=2.5, alpha=0.35, label="internal PID")
    for key, label, c, ls in styles[:3]:
        ax[2].plot(res[key]["time"], res[key]["aerostat.error.out_of_plane"], color=c, ls=ls, lw=1, label=label)
    ax[2].set_ylabel("out-of-plane error [m]")
    ax[2].set_xlabel("time [s]")
    ax[2].legend(fontsize=8)
    fig.suptitle("Scenario A (zenith 0, 10 m/s wind from 5 s): payload error, coupled vs internal PID")
    fig.tight_layout()
    fig.savefig(OUT / "fig_error.png", dpi=120)
    plt.close(fig)

    # Figure 8: winch tensions, with and without control and limits.
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for j in (1, 2, 3):
        a = ax[j - 1]
        a.plot(unc["time"], unc[f"winch{j}.tension"] / 1e3, "k--", label="no control")
        a.plot(internal["time"], internal[f"winch{j}.tension"] / 1e3, "k-", lw=2.5, alpha=0.35, label="internal PID")
        for key, label, c, ls in styles:
            a.plot(res[key]["time"], res[key][f"aerostat.winch{j}.tension"] / 1e3, color=c, ls=ls, lw=1, label=label)
        a.set_ylabel(f"winch {j} tension [kN]")
    ax[0].legend(fontsize=8, ncol=2)
    ax[2].set_xlabel("time [s]")
    fig.suptitle("Scenario A: winch tensions")
    fig.tight_layout()
    fig.savefig(OUT / "fig_tension.png", dpi=120)
    plt.close(fig)

    # Motor power of each drive: generous, 50 kW, 10 kW, 5 kW.
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for j in (1, 2, 3):
        a = ax[j - 1]
        for key, label, c, ls in styles:
            a.plot(res[key]["time"], res[key][f"winch{j}.motor.power"] / 1e3, color=c, ls=ls, lw=1, label=label)
        for w in (10, 5):
            a.axhline(w, color="grey", lw=0.5, ls=":")
        a.set_ylabel(f"winch {j} motor power [kW]")
        a.set_ylim(-60, 30)
    ax[0].legend(fontsize=8, ncol=2)
    ax[2].set_xlabel("time [s]  (positive: motoring, negative: braking)")
    fig.suptitle("Scenario A: motor power of the three winch drives")
    fig.tight_layout()
    fig.savefig(OUT / "fig_power.png", dpi=120)
    plt.close(fig)

    # Communication-step study.
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    ax[0].plot(internal["time"], internal["error.focal_plane"] * 100, "k-", lw=2.5, alpha=0.35, label="internal PID")
    for h in STEPS:
        r = res[f"step {h * 1e3:g} ms"]
        if h <= 0.02:
            ax[0].plot(r["time"], r["aerostat.error.focal_plane"] * 100, lw=1, label=f"{h * 1e3:g} ms")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("focal-plane error [cm]")
    ax[0].set_title("steps up to 20 ms (generous limits)")
    ax[0].legend(fontsize=8)
    hs = [r["step_s"] * 1e3 for r in s["steps"]]
    ax[1].semilogy(hs, [r["focal_plane_m"] for r in s["steps"]], "o-", label="peak error, coupled")
    ax[1].axhline(s["internal_pid_peak_m"], color="k", ls="-", lw=0.8, label="internal PID")
    ax[1].axhline(s["uncontrolled_peak_m"], color="k", ls="--", lw=0.8, label="no control")
    ax[1].set_xlabel("communication step [ms]")
    ax[1].set_ylabel("peak focal-plane error [m]")
    ax[1].set_title("peak error against the communication step")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "fig_steps.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
