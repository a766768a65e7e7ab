"""The survival envelope from a sweep table (examples/sweep_envelope.toml).

Per case: peak focal-plane error, highest and lowest tension anywhere against
the breaking load, aerostat altitude loss, peak winch power. Per zenith: the
highest wind at which control holds the payload within 5 cm and within 85 cm
in every wind direction. Writes envelope.md and envelope.png next to the table.

    python examples/envelope_report.py out/sweep/envelope/cases.csv [--breaking-load 3.2e5]
"""

import argparse
import pathlib

import csv
from collections import defaultdict


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("table")
    ap.add_argument("--breaking-load", type=float, default=3.2e5, help="tether.breaking_load [N]")
    a = ap.parse_args()
    path = pathlib.Path(a.table)
    rows = list(csv.DictReader(path.open()))
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] != "ok"]
    groups = defaultdict(list)
    for r in ok:
        groups[(float(r["zenith_deg"]), r["controller"], float(r["wind_speed_m_s"]))].append(r)
    f = lambda rs, k, agg: agg(float(r[k]) for r in rs)
    worst = []
    for (z, c, w), rs in sorted(groups.items()):
        worst.append(dict(zenith=z, control=c, wind=w, focal=f(rs, "peak_focal_m", max), tmax=f(rs, "max_tension_anywhere_n", max),
                          tmin=f(rs, "min_tension_anywhere_n", min), alt=f(rs, "aerostat_altitude_loss_m", max),
                          power=f(rs, "peak_winch_power_kw", max), low=f(rs, "lowest_point_m", min)))
    lines = ["# Survival envelope (worst over 4 wind directions, 1 gust seed, 60 s)", "",
             f"Breaking load {a.breaking_load:.3g} N. {len(ok)} cases ran, {len(failed)} failed.", "",
             "| zenith [deg] | control | wind [m/s] | peak focal [m] | max tension [kN] (/ breaking) | min tension [N] | altitude loss [m] | peak winch power [kW] | lowest point [mm] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in worst:
        lines.append(f"| {r['zenith']:.0f} | {r['control']} | {r['wind']:.0f} | {r['focal']:.3f} | {r['tmax'] / 1e3:.1f} ({r['tmax'] / a.breaking_load:.2f}) | "
                     f"{r['tmin']:.0f} | {r['alt']:.1f} | {r['power']:.1f} | {1e3 * r['low']:.1f} |")
    lines += ["", "Highest wind at which the controlled payload stays within a bound in every direction:", "",
              "| zenith [deg] | within 5 cm [m/s] | within 85 cm [m/s] |", "|---|---|---|"]
    for z in sorted({r["zenith"] for r in worst}):
        g = sorted((r for r in worst if r["zenith"] == z and r["control"] == "on"), key=lambda r: r["wind"])
        def highest(bound):
            held = None
            for r in g:
                if r["focal"] > bound:
                    break
                held = r["wind"]
            return "below 10" if held is None else f"{held:.0f}"
        lines.append(f"| {z:.0f} | {highest(0.05)} | {highest(0.85)} |")
    if failed:
        lines += ["", "Failed cases:", ""] + [f"- {r['case_id']}: {r['error'][:200]}" for r in failed]
    (path.parent / "envelope.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
        for z in sorted({r["zenith"] for r in worst}):
            for c in ("on", "off"):
                g = sorted((r for r in worst if r["zenith"] == z and r["control"] == c), key=lambda r: r["wind"])
                if not g:
                    continue
                style = "-" if c == "on" else "--"
                ws = [r["wind"] for r in g]
                ax1.semilogy(ws, [r["focal"] for r in g], style, marker="o", label=f"zenith {z:.0f}, control {c}")
                ax2.plot(ws, [r["tmax"] / a.breaking_load for r in g], style, marker="o", label=f"zenith {z:.0f}, control {c}")
        ax1.axhline(0.05, color="k", lw=0.5)
        ax1.axhline(0.85, color="k", lw=0.5)
        ax1.set(xlabel="wind [m/s]", ylabel="peak focal-plane error [m]", title="worst over 4 directions")
        ax2.axhline(1.0, color="k", lw=0.5)
        ax2.set(xlabel="wind [m/s]", ylabel="max tension / breaking load")
        ax1.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(path.parent / "envelope.png", dpi=110)
    except ImportError:
        pass


if __name__ == "__main__":
    main()
