"""The paper's scenario A through the FMU, the way a user runs it with fmpy.

Simulates 60 s with and without the internal winch PID, prints the peak
focal-plane error after the wind onset next to the paper's values, and writes
out/scenario_a.png (focal-plane and out-of-plane error, winch tensions).

    python examples/scenario_a.py [path/to/TetheredAerostat.fmu]
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
OUTPUTS = ["error.focal_plane", "error.out_of_plane", "winch1.tension", "winch2.tension", "winch3.tension"]


def main():
    fmu = sys.argv[1] if len(sys.argv) > 1 else str(REPO / "target" / "fmu" / "TetheredAerostat.fmu")
    runs = {}
    for label, enabled in (("with PID", True), ("without control", False)):
        runs[label] = simulate_fmu(fmu, stop_time=60.0, step_size=0.01, output_interval=0.01,
                                   start_values={"controller.enabled": enabled}, output=OUTPUTS)
    print("scenario A (zenith 0, 10 m/s from t = 5 s)   peak focal-plane error   paper")
    for label, paper in (("with PID", "< 5 cm"), ("without control", "~1.5 m")):
        r = runs[label]
        peak = np.max(r["error.focal_plane"][r["time"] > 5.0])
        print(f"  {label:<16}                           {peak:8.4f} m             {paper}")

    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for label, style in (("with PID", "-"), ("without control", "--")):
        r = runs[label]
        axes[0].plot(r["time"], r["error.focal_plane"], style, label=label)
        axes[1].plot(r["time"], r["error.out_of_plane"], style, label=label)
        for j in (1, 2, 3):
            axes[2].plot(r["time"], r[f"winch{j}.tension"] / 1e3, style, label=f"winch {j}, {label}")
    axes[0].set_ylabel("focal-plane error [m]")
    axes[1].set_ylabel("out-of-plane error [m]")
    axes[2].set_ylabel("winch tension [kN]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_title("Scenario A through the FMU (fmpy): payload error and winch tensions")
    out = REPO / "out"
    out.mkdir(exist_ok=True)
    fig.tight_layout()
    fig.savefig(out / "scenario_a.png", dpi=110)
    print(f"wrote {out / 'scenario_a.png'}")


if __name__ == "__main__":
    main()
