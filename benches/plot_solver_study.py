"""Plots out/solver_study/*.csv (from `cargo run --release --example solver_study`).

    .venv/bin/python benches/plot_solver_study.py

Writes out/solver_study/accuracy_speed.png and cost_vs_elements.png.
"""
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.ticker import FormatStrFormatter, NullFormatter

OUT = pathlib.Path(__file__).resolve().parents[1] / "out" / "solver_study"


def rows(name):
    with open(OUT / name) as f:
        return list(csv.DictReader(f))


def accuracy_speed():
    data = rows("accuracy_speed.csv")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, turb in zip(axes, ["true", "false"]):
        ref = next(float(r["cpu_ms_per_s"]) for r in data if r["turbulence"] == turb and r["scheme"] == "RK4" and float(r["setting"]) == 1e-3)
        for scheme, marker, label in [("RK4", "o", "RK4, fixed step (1, 2, 5, 10 ms)"), ("ROS2", "s", "ROS2 (method 1), tolerance 1e-3 ... 1e-6"), ("RK4(3)", "^", "RK4(3) (method 2), tolerance 1e-2 ... 1e-7")]:
            pts = [(float(r["cpu_ms_per_s"]), max(float(r["max_payload_error_m"]), 1e-12), r["setting"]) for r in data if r["turbulence"] == turb and r["scheme"] == scheme]
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], marker=marker, label=label)
            for x, y, s in pts:
                ax.annotate(f"{float(s):g}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
        ax.axhline(1e-3, color="k", lw=0.8, ls="--")
        ax.text(ax.get_xlim()[0] * 1.1, 1.15e-3, "1 mm", fontsize=8)
        ax.axvline(ref / 10, color="grey", lw=0.8, ls=":")
        ax.text(ref / 10 * 1.05, 3e-12, "10x faster than\nRK4 at 1 ms", fontsize=7, color="grey")
        ax.set_title(f"scenario A, 60 s, turbulence {'on' if turb == 'true' else 'off'}")
        ax.set_xlabel("CPU ms per simulated second")
        ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("max payload distance from RK4 at 1 ms [m]\n(1e-12 = identical)")
    axes[0].legend(fontsize=8, loc="center right")
    fig.tight_layout()
    fig.savefig(OUT / "accuracy_speed.png", dpi=130)


def cost_vs_elements():
    data = rows("cost_vs_elements.csv")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for turb, ls in [("false", "-"), ("true", "--")]:
        for scheme, marker in [("RK4", "o"), ("ROS2", "s"), ("RK4(3)", "^")]:
            pts = [(int(r["elements"]), float(r["cpu_ms_per_s"])) for r in data if r["turbulence"] == turb and r["scheme"] == scheme]
            name = {"RK4": "RK4 1 ms", "ROS2": "ROS2 tol 1e-4", "RK4(3)": "RK4(3) tol 1e-4"}[scheme]
            label = f"{name}, turbulence {'on' if turb == 'true' else 'off'}"
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], marker=marker, ls=ls, label=label)
    n = [10, 160]
    ax.loglog(n, [0.4 * x / 10 for x in n], color="k", lw=0.6, ls=":", label="slope 1 (linear)")
    ax.set_xlabel("elements per tether")
    ax.set_ylabel("CPU ms per simulated second")
    ax.set_title("cost against mesh size (20 s of scenario A)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / "cost_vs_elements.png", dpi=130)


if __name__ == "__main__":
    accuracy_speed()
    cost_vs_elements()
    print(f"wrote {OUT / 'accuracy_speed.png'} and {OUT / 'cost_vs_elements.png'}")
