"""The report of a sweep: heat maps, the spread over gust seeds, and a
Markdown summary that checks the paper's three qualitative findings against
the numbers.

Everything is computed from the table's 'ok' rows. Per case without its seed
(every input but the seed) the statistic is the median over seeds of the
peak focal-plane error after the wind onset; the 95th percentile over seeds
(numpy's linear interpolation) shows the gust spread. Rows are pooled over
seeds only: inputs besides the grid axes that differ within the table
(turbulence, duration, step, onset, further FMU parameters) split the
report into one group per combination, named in its heading.

How the findings are decided (the thresholds are ours; the paper gives none):
  * "much worse at large zenith": the mean over azimuths and wind directions
    of the seed-median peak error at the largest zenith is at least
    ZENITH_RATIO times that at the smallest zenith.
  * "not very sensitive to azimuth": for every (zenith > 0, wind direction)
    the relative range over azimuths (max - min) / mean is computed; the
    finding holds if the median of those is below AZIMUTH_MAX.
  * "somewhat sensitive to wind direction": the same relative range over
    wind directions, per (zenith, azimuth); the finding holds if its median
    is at least WIND_MIN and larger than the azimuth one (wind direction
    matters, and more than azimuth).
Zenith 0 is left out of the azimuth measure: there azimuth names the same
point, and the report checks that those cases indeed agree.
"""
from __future__ import annotations

import collections
import csv
import math
import pathlib
import warnings
from typing import Any, Iterable

import numpy as np

from .table import read_table

ZENITH_RATIO = 2.0
AZIMUTH_MAX = 0.25
WIND_MIN = 0.10


def _ctrl_label(r: dict[str, Any]) -> str:
    if r["controller"] != "on":
        return "off"
    return f"on kp={r['kp']:g} ki={r['ki']:g} kd={r['kd']:g}"


def _ctrl_slug(label: str) -> str:
    if label == "off":
        return "uncontrolled"
    return "controlled_" + label[3:].replace("=", "").replace(" ", "_").replace(".", "p").replace("-", "m")


def _mode_name(label: str) -> str:
    return "uncontrolled" if label == "off" else f"controlled ({label[3:]})"


def _group_name(group) -> str:
    """'uncontrolled', or with the differing inputs: 'uncontrolled (turbulence off, duration_s 20)'."""
    return _mode_name(group[1]) + (f" [{group[2]}]" if group[2] else "")


#: Inputs that are neither a heat-map axis, the wind speed, the controller nor the seed: when they
#: differ within a table, each combination is a group of its own.
VARIANT_COLUMNS = ("turbulence", "duration_s", "step_s", "wind_onset_s", "extra")


def differing_inputs(rows: list[dict[str, Any]]) -> list[str]:
    """The VARIANT_COLUMNS that take more than one value in `rows`."""
    return [c for c in VARIANT_COLUMNS if len({r.get(c) for r in rows}) > 1]


def _variant(r: dict[str, Any], cols: list[str]) -> str:
    parts = []
    for c in cols:
        v = r.get(c)
        if c == "extra":
            parts.append(f"parameters {v}" if v else "no extra parameters")
        elif c == "turbulence":
            parts.append(f"turbulence {v}")
        else:
            parts.append(f"{c} {v:g}" if isinstance(v, float) else f"{c} {v}")
    return ", ".join(parts)


class Stats:
    """Seed statistics per case-without-seed, grouped by (wind speed, controller, variant): the variant
    names the values of the inputs in differing_inputs() ('' when none differ)."""

    def __init__(self, rows: Iterable[dict[str, Any]], metric: str = "peak_focal_m"):
        self.metric = metric
        self.values: dict[tuple, list[float]] = collections.defaultdict(list)
        self.failed: dict[tuple, int] = collections.Counter()
        self.rows = list(rows)
        self.differing = differing_inputs(self.rows)
        for r in self.rows:
            key = (r["wind_speed_m_s"], _ctrl_label(r), _variant(r, self.differing), r["zenith_deg"],
                   r["azimuth_deg"], r["wind_direction_deg"])
            if r["status"] == "ok" and r.get(metric) is not None:
                self.values[key].append(r[metric])
            else:
                self.failed[key] += 1
                self.values.setdefault(key, [])
        self.groups = sorted({k[:3] for k in self.values}, key=lambda g: (g[0], g[1] != "off", g[1], g[2]))

    def axes(self, group):
        keys = [k for k in self.values if k[:3] == group]
        z = sorted({k[3] for k in keys})
        a = sorted({k[4] for k in keys})
        w = sorted({k[5] for k in keys})
        return z, a, w

    def cube(self, group, stat: str = "median") -> np.ndarray:
        """Array [zenith, azimuth, wind direction] of the seed statistic (NaN where no ok seed)."""
        z, a, w = self.axes(group)
        out = np.full((len(z), len(a), len(w)), np.nan)
        for i, zz in enumerate(z):
            for j, aa in enumerate(a):
                for k, ww in enumerate(w):
                    v = self.values.get(group + (zz, aa, ww), [])
                    if v:
                        out[i, j, k] = seed_stat(v, stat)
        return out


def seed_stat(v: list[float], stat: str) -> float:
    x = np.asarray(v, dtype=float)
    if stat == "median":
        return float(np.median(x))
    if stat == "p95":
        return float(np.percentile(x, 95))
    if stat == "min":
        return float(x.min())
    if stat == "max":
        return float(x.max())
    raise ValueError(stat)


def _rel_range(x: np.ndarray, axis: int) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        return (np.nanmax(x, axis=axis) - np.nanmin(x, axis=axis)) / np.nanmean(x, axis=axis)


def findings(stats: Stats, group) -> dict[str, Any]:
    """The three findings for one (wind speed, controller) group, from the numbers."""
    z, a, w = stats.axes(group)
    m = stats.cube(group, "median")
    out: dict[str, Any] = {"zenith": z, "azimuth": a, "wind_direction": w}
    with np.errstate(invalid="ignore"):
        by_zenith = np.nanmean(m.reshape(len(z), -1), axis=1)
    out["by_zenith"] = by_zenith
    # Zenith.
    if len(z) >= 2 and np.isfinite(by_zenith[[0, -1]]).all() and by_zenith[0] > 0:
        ratio = float(by_zenith[-1] / by_zenith[0])
        out["zenith_ratio"] = ratio
        out["zenith_holds"] = ratio >= ZENITH_RATIO
    else:
        out["zenith_ratio"], out["zenith_holds"] = math.nan, None
    # Azimuth (zenith > 0 only).
    zi = [i for i, zz in enumerate(z) if zz > 0]
    if len(a) >= 2 and zi:
        r = _rel_range(m[zi], axis=1)  # [zenith>0, wind dir]
        out["azimuth_rel_range_cells"] = r
        out["azimuth_rel_range"] = float(np.nanmedian(r))
        out["azimuth_rel_range_max"] = float(np.nanmax(r))
        out["azimuth_holds"] = out["azimuth_rel_range"] < AZIMUTH_MAX
    else:
        out["azimuth_rel_range"], out["azimuth_holds"] = math.nan, None
    # Wind direction.
    if len(w) >= 2:
        r = _rel_range(m, axis=2)  # [zenith, azimuth]
        out["wind_rel_range_cells"] = r
        out["wind_rel_range"] = float(np.nanmedian(r))
        out["wind_rel_range_max"] = float(np.nanmax(r))
        az = out.get("azimuth_rel_range", math.nan)
        out["wind_holds"] = bool(out["wind_rel_range"] >= WIND_MIN and (math.isnan(az) or out["wind_rel_range"] > az))
    else:
        out["wind_rel_range"], out["wind_holds"] = math.nan, None
    # Per zenith: the median relative range over azimuth and over wind direction.
    with np.errstate(invalid="ignore"):
        out["azimuth_by_zenith"] = np.nanmedian(_rel_range(m, axis=1), axis=1) if len(a) >= 2 else None
        out["wind_by_zenith"] = np.nanmedian(_rel_range(m, axis=2), axis=1) if len(w) >= 2 else None
    # The winches sit 120 deg apart, so the system is symmetric under the mirror (azimuth, wind
    # direction) -> (120 - azimuth, 120 - wind direction): those cases should agree.
    pairs = []
    for j, aa in enumerate(a):
        for k, ww in enumerate(w):
            if (120.0 - aa) in a and (120.0 - ww) in w and (aa, ww) != (120.0 - aa, 120.0 - ww):
                x, y = m[:, j, k], m[:, a.index(120.0 - aa), w.index(120.0 - ww)]
                with np.errstate(invalid="ignore", divide="ignore"):
                    pairs.extend(np.abs(x - y) / np.maximum(np.abs(x), np.abs(y)))
    if pairs:
        out["mirror_rel_diff"] = (float(np.nanmedian(pairs)), float(np.nanmax(pairs)))
    # Zenith 0: azimuth is degenerate there; the cases should agree.
    if 0.0 in z and len(a) >= 2:
        m0 = m[z.index(0.0)]
        with np.errstate(invalid="ignore"):
            out["zenith0_azimuth_spread"] = float(np.nanmax(np.nanmax(m0, axis=0) - np.nanmin(m0, axis=0)))
    return out


# -- figures -----------------------------------------------------------------------


def _heatmaps(stats: Stats, group, path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    z, a, w = stats.axes(group)
    m = stats.cube(group, "median")
    finite = m[np.isfinite(m)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    # A log scale when the errors span more than a decade (e.g. a controller near instability at one zenith).
    log = vmin > 0 and vmax / vmin > 10
    norm = matplotlib.colors.LogNorm(vmin=vmin, vmax=vmax) if log else matplotlib.colors.Normalize(vmin, vmax)
    fig, axs = plt.subplots(1, len(w), figsize=(3.6 * len(w) + 1.2, 3.4), squeeze=False, constrained_layout=True)
    im = None
    for k, ww in enumerate(w):
        ax = axs[0, k]
        im = ax.imshow(m[:, :, k], origin="lower", aspect="auto", cmap="viridis", norm=norm)
        ax.set_xticks(range(len(a)), [f"{x:g}" for x in a])
        ax.set_yticks(range(len(z)), [f"{x:g}" for x in z])
        ax.set_xlabel("payload azimuth [deg]")
        if k == 0:
            ax.set_ylabel("payload zenith [deg]")
        ax.set_title(f"wind toward {ww:g} deg")
        for i in range(len(z)):
            for j in range(len(a)):
                v = m[i, j, k]
                failed = stats.failed.get(group + (z[i], a[j], ww), 0)
                txt = "fail" if not np.isfinite(v) else (f"{v:.3g}" + ("*" if failed else ""))
                shade = 0.5 if not np.isfinite(v) else float(norm(v))
                ax.text(j, i, txt, ha="center", va="center", fontsize=7, color="white" if shade < 0.6 else "black")
    fig.colorbar(im, ax=axs[0, :].tolist(),
                 label="peak focal-plane error [m]\n(median over seeds" + (", log scale)" if log else ")"))
    fig.suptitle(f"{_group_name(group)}, wind {group[0]:g} m/s" + ("  (* some seeds failed)" if any(
        stats.failed.get(k) for k in stats.values if k[:3] == group) else ""), fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _seed_plot(stats: Stats, path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(len(stats.groups), 1, figsize=(11, 2.8 * len(stats.groups)), squeeze=False,
                            constrained_layout=True)
    for gi, group in enumerate(stats.groups):
        ax = axs[gi, 0]
        z, a, w = stats.axes(group)
        x = 0
        ticks, labels = [], []
        for zz in z:
            start = x
            for ww in w:
                for aa in a:
                    v = stats.values.get(group + (zz, aa, ww), [])
                    if v:
                        lo, hi = min(v), max(v)
                        ax.plot([x, x], [lo, hi], color="0.7", lw=1)
                        ax.plot(x, seed_stat(v, "median"), "o", color="C0", ms=3)
                        ax.plot(x, seed_stat(v, "p95"), "^", color="C3", ms=3)
                    x += 1
            ticks.append((start + x - 1) / 2)
            labels.append(f"zenith {zz:g}")
            ax.axvline(x - 0.5, color="0.9", lw=0.8)
        ax.set_xticks(ticks, labels)
        vals = [x for k, v in stats.values.items() if k[:3] == group for x in v]
        if vals and min(vals) > 0 and max(vals) / min(vals) > 10:
            ax.set_yscale("log")
        ax.set_ylabel("peak focal error [m]")
        ax.set_title(f"{_group_name(group)}, wind {group[0]:g} m/s: every case over its seeds "
                     f"(dot median, triangle 95th pct, bar min-max); within a zenith: wind direction, then azimuth",
                     fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- the report ---------------------------------------------------------------------


def _verdict(v) -> str:
    return "holds" if v is True else ("does not hold" if v is False else "not testable with this grid")


def write_report(table_path, out_dir, title: str = "Aerostat wind-case sweep") -> pathlib.Path:
    """Writes PNG heat maps, the seed-spread plot, seed_stats.csv and summary.md; returns summary.md."""
    with warnings.catch_warnings():
        # All-NaN slices (a cell whose seeds all failed) are expected: they read as nan.
        warnings.simplefilter("ignore", RuntimeWarning)
        return _write_report(table_path, out_dir, title)


def _write_report(table_path, out_dir, title: str) -> pathlib.Path:
    rows = read_table(table_path)
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stats = Stats(rows)
    rms = Stats(rows, "rms_focal_m")
    oop = Stats(rows, "peak_out_of_plane_m")
    status = collections.Counter(r["status"] for r in rows)

    md: list[str] = [f"# {title}", ""]
    md.append(f"Table: `{table_path}`: {len(rows)} cases ({status.get('ok', 0)} ok, {status.get('failed', 0)} failed"
              f" with an FMU error, {status.get('lost', 0)} lost). Metric: peak focal-plane error after the wind "
              "onset, per case the median over gust seeds unless stated.")
    md.append("")
    if stats.differing:
        md.append(f"Inputs besides the grid axes differ between cases ({', '.join(stats.differing)}): each "
                  "combination is reported as a group of its own (named in brackets), never pooled with another.")
        md.append("")
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        md.append("Cases without a result:")
        md.append("")
        for r in failed[:20]:
            md.append(f"- {_ctrl_label(r)}, zenith {r['zenith_deg']:g}, azimuth {r['azimuth_deg']:g}, wind "
                      f"{r['wind_speed_m_s']:g} m/s toward {r['wind_direction_deg']:g}, seed {r['seed']}: "
                      f"{r['status']}: {r['error']}")
        if len(failed) > 20:
            md.append(f"- ... and {len(failed) - 20} more")
        md.append("")

    with open(out / "seed_stats.csv", "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["wind_speed_m_s", "controller", "variant", "zenith_deg", "azimuth_deg", "wind_direction_deg", "seeds_ok",
                     "seeds_failed", "peak_focal_median_m", "peak_focal_p95_m", "peak_focal_min_m",
                     "peak_focal_max_m", "rms_focal_median_m", "peak_out_of_plane_median_m"])
        for key in sorted(stats.values):
            v = stats.values[key]
            wr.writerow([*key, len(v), stats.failed.get(key, 0),
                         *([repr(seed_stat(v, s)) for s in ("median", "p95", "min", "max")] if v else [""] * 4),
                         repr(seed_stat(rms.values[key], "median")) if rms.values.get(key) else "",
                         repr(seed_stat(oop.values[key], "median")) if oop.values.get(key) else ""])

    verdicts = []
    variants = sorted({g[2] for g in stats.groups})
    for group in stats.groups:
        slug = f"{_ctrl_slug(group[1])}_wind{group[0]:g}".replace(".", "p")
        if len(variants) > 1:
            slug += f"_variant{variants.index(group[2]) + 1}"
        png = out / f"heatmap_peak_focal_{slug}.png"
        _heatmaps(stats, group, png)
        f = findings(stats, group)
        z, a, w = f["zenith"], f["azimuth"], f["wind_direction"]
        name = _group_name(group)
        md += [f"## {name}, wind {group[0]:g} m/s", "", f"![heat maps]({png.name})", ""]
        md.append("Per zenith, over its cases (azimuth x wind direction), of the statistics over gust seeds:")
        md.append("")
        md.append("| zenith [deg] | median of the seed medians [m] | median of the seed 95th pcts [m] | "
                  "largest seed 95th pct [m] | mean seed-median RMS [m] | mean seed-median peak out-of-plane [m] |")
        md.append("|---:|---:|---:|---:|---:|---:|")
        p95 = stats.cube(group, "p95")
        m = stats.cube(group, "median")
        rm = rms.cube(group, "median")
        om = oop.cube(group, "median")
        for i, zz in enumerate(z):
            with np.errstate(invalid="ignore"):
                md.append(f"| {zz:g} | {np.nanmedian(m[i]):.4g} | {np.nanmedian(p95[i]):.4g} | {np.nanmax(p95[i]):.4g} | "
                          f"{np.nanmean(rm[i]):.4g} | {np.nanmean(om[i]):.4g} |")
        md.append("")
        md.append(f"- Large zenith: mean seed-median peak error {f['by_zenith'][0]:.4g} m at zenith {z[0]:g} and "
                  f"{f['by_zenith'][-1]:.4g} m at zenith {z[-1]:g} (ratio {f['zenith_ratio']:.3g}; the finding "
                  f"needs >= {ZENITH_RATIO:g}): **{_verdict(f['zenith_holds'])}**.")
        if not math.isnan(f["azimuth_rel_range"]):
            md.append(f"- Azimuth: relative range over azimuths {min(a):g}-{max(a):g} deg, median over (zenith > 0, "
                      f"wind direction) {f['azimuth_rel_range']:.3f} (largest {f['azimuth_rel_range_max']:.3f}; "
                      f"'not very sensitive' needs < {AZIMUTH_MAX:g}): **{_verdict(f['azimuth_holds'])}**.")
        else:
            md.append(f"- Azimuth: **{_verdict(None)}**.")
        if not math.isnan(f["wind_rel_range"]):
            md.append(f"- Wind direction: relative range over directions {', '.join(f'{x:g}' for x in w)} deg, "
                      f"median over (zenith, azimuth) {f['wind_rel_range']:.3f} (largest "
                      f"{f['wind_rel_range_max']:.3f}; 'somewhat sensitive' needs >= {WIND_MIN:g} and more than "
                      f"azimuth): **{_verdict(f['wind_holds'])}**.")
        else:
            md.append(f"- Wind direction: **{_verdict(None)}**.")
        if f.get("azimuth_by_zenith") is not None and f.get("wind_by_zenith") is not None:
            md.append("- By zenith, median relative range over azimuth / over wind direction: " + "; ".join(
                f"{zz:g}: {ra:.2f} / {rw:.2f}" for zz, ra, rw in zip(z, f["azimuth_by_zenith"], f["wind_by_zenith"]))
                + ".")
        if "mirror_rel_diff" in f:
            med, mx = f["mirror_rel_diff"]
            md.append(f"- Check: the mirror (azimuth, wind direction) -> (120 - azimuth, 120 - wind direction) is a "
                      f"symmetry of the winch layout and the mean wind (not of the random gusts); mirrored cases "
                      f"differ by {100 * med:.2g} percent (median; at most {100 * mx:.2g} percent).")
        if "zenith0_azimuth_spread" in f:
            md.append(f"- Check: at zenith 0 all azimuths name the same point; their largest difference is "
                      f"{f['zenith0_azimuth_spread']:.3g} m.")
        md.append("")
        verdicts.append((name, group[0], f))

    _seed_plot(stats, out / "seed_spread_peak_focal.png")
    md += ["## Spread over gust seeds", "", "![seed spread](seed_spread_peak_focal.png)", "",
           "Per case: `seed_stats.csv` (median, 95th percentile, min, max over seeds).", ""]
    md += ["## The paper's findings in this model", "",
           "| mode | wind [m/s] | much worse at large zenith | not very sensitive to azimuth | "
           "somewhat sensitive to wind direction |", "|---|---:|---|---|---|"]
    for name, speed, f in verdicts:
        md.append(f"| {name} | {speed:g} | {_verdict(f['zenith_holds'])} (x{f['zenith_ratio']:.3g}) | "
                  f"{_verdict(f['azimuth_holds'])} ({f['azimuth_rel_range']:.3f}) | "
                  f"{_verdict(f['wind_holds'])} ({f['wind_rel_range']:.3f}) |")
    md += ["", f"Thresholds (ours; the paper states none): zenith ratio >= {ZENITH_RATIO:g}; median relative range "
           f"over azimuth < {AZIMUTH_MAX:g}; over wind direction >= {WIND_MIN:g} and above the azimuth one. "
           "Relative range = (max - min) / mean of the seed-median peak focal-plane error.", ""]
    path = out / "summary.md"
    path.write_text("\n".join(md))
    return path
