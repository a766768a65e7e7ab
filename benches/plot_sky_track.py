"""Draws the sky-track runs of examples/sky_track.rs: errors, tensions,
tether lengths (feed-forward dashed), winch power and the tethers' element
counts (they change with --remesh) along the track.

    cargo run --release --example sky_track -- track
    cargo run --release --example sky_track -- slew
    .venv/bin/python benches/plot_sky_track.py [out/sky]

Writes <name>.png beside each <name>.csv in the folder (not committed).
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(csv: pathlib.Path) -> pathlib.Path:
    d = np.genfromtxt(csv, delimiter=",", names=True)
    t = d["t"] / 60.0
    counts = "n1" in d.dtype.names  # CSVs written before the element counts lack them
    fig, ax = plt.subplots(6 if counts else 5, 1, figsize=(9, 15 if counts else 13), sharex=True)
    ax[0].plot(t, d["zenith"], label="zenith")
    ax[0].plot(t, d["azimuth"], label="azimuth")
    ax[0].set_ylabel("pointing [deg]")
    ax[1].plot(t, d["focal_plane"] * 100, label="focal plane")
    ax[1].plot(t, d["out_of_plane"] * 100, label="out of plane", lw=0.8)
    ax[1].set_ylabel("error [cm]")
    for j in (1, 2, 3):
        ax[2].plot(t, d[f"T{j}"] / 1e3, label=f"winch {j}", lw=0.8)
        line, = ax[3].plot(t, d[f"l{j}"], label=f"tether {j}")
        ax[3].plot(t, d[f"ff{j}"], "--", color=line.get_color(), lw=0.8)
        ax[4].plot(t, d[f"P{j}"] / 1e3, label=f"winch {j}", lw=0.8)
        if counts:
            ax[5].step(t, d[f"n{j}"], where="post", label=f"tether {j}")
    ax[2].set_ylabel("tension [kN]")
    ax[3].set_ylabel("length [m] (dashed: feed-forward)")
    ax[4].set_ylabel("winch power [kW] (+: reeling in)")
    if counts:
        ax[5].set_ylabel("elements per tether")
    ax[-1].set_xlabel("time [min]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(loc="best", fontsize=8)
    fig.suptitle(csv.stem)
    fig.tight_layout()
    out = csv.with_suffix(".png")
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv):
    folder = pathlib.Path(argv[1] if len(argv) > 1 else "out/sky")
    for csv in sorted(folder.glob("*.csv")):
        print(plot(csv))


if __name__ == "__main__":
    main(sys.argv)
