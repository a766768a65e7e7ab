"""Plots of the LAR's modes from `cargo run --release --example linearise -- --sweep -o out/linear`.

usage: python examples/linear_plots.py [out/linear]

Writes into that directory:
- modes_vs_wind.png: frequency and damping ratio of every mode below 1 Hz against
  the steady wind speed, zenith 0 and 60 deg, controller off / scenario-A / scenario-B
  gains (colour: the payload's amplitude in the mode, relative to the largest node);
- stability.png: the least damping ratio against wind speed, per zenith and controller
  (below zero: unstable), i.e. the stability boundary;
- poles.png: closed-loop poles at 10 m/s with the paper's gains at zenith 0 (A) and 60 (B),
  and the open loop's.
Needs numpy and matplotlib only.
"""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(d):
    with open(Path(d) / "sweep.json") as f:
        return json.load(f)


def select(points, za, ctl):
    return sorted((p for p in points if p["zenith_deg"] == za and p["controller"] == ctl), key=lambda p: p["wind_m_s"])


def modes_vs_wind(points, out):
    fig, ax = plt.subplots(2, 3, figsize=(14, 7.5), sharex=True, sharey="row")
    for c, ctl in enumerate(["off", "A", "B"]):
        for za, marker in [(0.0, "o"), (60.0, "^")]:
            for p in select(points, za, ctl):
                m = [x for x in p["modes"] if x["frequency_hz"] > 0]
                u = np.full(len(m), p["wind_m_s"])
                amp = np.array([np.linalg.norm(x["payload_amplitude"]) for x in m])
                f = np.array([x["frequency_hz"] for x in m])
                z = np.array([x["damping_ratio"] for x in m])
                kw = dict(c=np.clip(amp, 0, 1), cmap="viridis", vmin=0, vmax=1, s=9, marker=marker)
                sc = ax[0, c].scatter(u, f, **kw)
                ax[1, c].scatter(u, z, **kw)
        title = {"off": "controller off", "A": "PID, scenario-A gains (5, 5, 2)", "B": "PID, scenario-B gains (1, 1, 4)"}[ctl]
        ax[0, c].set_title(title + "\no: zenith 0, ^: zenith 60")
        ax[1, c].axhline(0, color="r", lw=0.8)
        ax[1, c].set_xlabel("steady wind U_g [m/s]")
    ax[0, 0].set_ylabel("damped frequency [Hz]")
    ax[1, 0].set_ylabel("damping ratio")
    ax[1, 0].set_ylim(-0.15, 0.6)
    fig.colorbar(sc, ax=ax, label="payload amplitude (largest node = 1)")
    fig.savefig(out / "modes_vs_wind.png", dpi=90)


def stability(points, out):
    fig, ax = plt.subplots(1, 3, figsize=(14, 4), sharey=True)
    for c, ctl in enumerate(["off", "A", "B"]):
        for za in sorted({p["zenith_deg"] for p in points}):
            ps = select(points, za, ctl)
            u = [p["wind_m_s"] for p in ps]
            zmin = [min((x["damping_ratio"] for x in p["modes"] if x["frequency_hz"] > 0), default=np.nan) for p in ps]
            ax[c].plot(u, zmin, marker=".", label=f"zenith {za:g}")
        ax[c].axhline(0, color="r", lw=0.8)
        ax[c].set_title({"off": "controller off", "A": "scenario-A gains", "B": "scenario-B gains"}[ctl])
        ax[c].set_xlabel("steady wind U_g [m/s]")
    ax[0].set_ylabel("least damping ratio of the modes < 1 Hz")
    ax[0].legend()
    fig.tight_layout()
    fig.savefig(out / "stability.png", dpi=90)


def poles(points, out):
    fig, ax = plt.subplots(figsize=(7, 5))
    for za, ctl, style in [(0.0, "off", "k."), (0.0, "A", "bo"), (60.0, "off", "kx"), (60.0, "B", "g^"), (60.0, "A", "rs")]:
        p = [q for q in select(points, za, ctl) if q["wind_m_s"] == 10.0][0]
        re = [x["re"] for x in p["modes"]]
        im = [x["im"] for x in p["modes"]]
        ax.plot(re, im, style, ms=5, mfc="none", label=f"zenith {za:g}, {'open loop' if ctl == 'off' else 'PID ' + ctl + ' gains'}")
    ax.axvline(0, color="r", lw=0.8)
    ax.set_xlabel("Re λ [1/s]")
    ax.set_ylabel("Im λ [rad/s]")
    ax.set_xlim(-1.0, 0.1)
    ax.set_ylim(0, 3.0)
    ax.set_title("poles below 0.5 Hz at U_g = 10 m/s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "poles.png", dpi=90)


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/linear")
    points = load(out)
    modes_vs_wind(points, out)
    stability(points, out)
    poles(points, out)
    print(f"wrote {out}/modes_vs_wind.png, stability.png, poles.png")


if __name__ == "__main__":
    main()
