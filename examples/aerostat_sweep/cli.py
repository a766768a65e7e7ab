"""Command line of examples/sweep.py: `run` a grid (then report), or `report` a table."""
from __future__ import annotations

import argparse
import pathlib
import shutil
import signal
import subprocess
import sys

from .grid import Grid, parse_values
from .report import write_report
from .runner import run_sweep

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_OUT = REPO / "out" / "sweep" / "cases.csv"


def locate_fmu(given: str | None) -> pathlib.Path:
    """--fmu, else the FMU freshly built from this checkout (cargo), else the last one built."""
    if given:
        p = pathlib.Path(given)
        if not p.is_file():
            raise SystemExit(f"no FMU at {p}")
        return p
    built = REPO / "target" / "fmu" / "TetheredAerostat.fmu"
    if shutil.which("cargo") and (REPO / "Cargo.toml").is_file():
        out = subprocess.run(["cargo", "run", "--release", "--quiet", "--bin", "build_fmu"], cwd=REPO,
                             capture_output=True, text=True)
        if out.returncode == 0 and out.stdout.strip():
            return pathlib.Path(out.stdout.strip().splitlines()[-1])
        print(f"warning: building the FMU failed ({out.stderr.strip()[-300:]}); using {built}", file=sys.stderr)
    if not built.is_file():
        raise SystemExit(f"no FMU: build it with `cargo run --release --bin build_fmu` or give --fmu")
    return built


def build_grid(args) -> Grid:
    grid = Grid.from_toml(args.config) if args.config else Grid.default()
    over = {
        "zenith_deg": args.zenith, "azimuth_deg": args.azimuth, "wind_speed_m_s": args.wind_speed,
        "wind_direction_deg": args.wind_direction, "controller": args.controller,
        "seeds": parse_values(args.seed_list, kind=int) if args.seed_list else args.seeds,
        "duration_s": args.duration,
        "wind_onset_s": args.onset, "step_s": args.step, "turbulence": args.turbulence,
    }
    if args.param:
        over["fmu_parameters"] = args.param
    return grid.update(over)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweep.py", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a grid of cases (resumable), then write the report",
                       description="Grid values: a list '0,60,120', an inclusive range 'START:STOP:STEP', or both "
                                   "'0:30:15,60'. Unset values come from --config, else the default study "
                                   "(zenith 0:60:15, azimuth 0:120:30, wind 10 m/s toward 0,60,120, controller "
                                   "on,off, 3 seeds, 60 s).")
    r.add_argument("--config", help="TOML file with a [grid] table (and optionally [fmu_parameters])")
    r.add_argument("--zenith", help="payload zenith angles [deg]")
    r.add_argument("--azimuth", help="payload azimuth angles [deg]")
    r.add_argument("--wind-speed", help="mean wind speeds U_g [m/s]")
    r.add_argument("--wind-direction", help="azimuths the wind blows toward [deg]")
    r.add_argument("--controller", help="comma-separated: on (gains 5/5/2), off, or KP/KI/KD gain triples")
    r.add_argument("--seeds", type=int, help="number of turbulence seeds N (seeds 1..N)")
    r.add_argument("--seed-list", help="explicit turbulence seeds, e.g. 1,7,42")
    r.add_argument("--duration", type=float, help="simulated time per case [s]")
    r.add_argument("--onset", type=float, help="wind onset time [s]; metrics are taken from it on")
    r.add_argument("--step", type=float, help="communication step [s] (default 0.01)")
    r.add_argument("--turbulence", choices=["on", "off"], help="von Karman gusts")
    r.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="any other FMU parameter for every case (repeatable), e.g. solver.step=0.0005")
    r.add_argument("--out", default=str(DEFAULT_OUT), help=f"result table (CSV), default {DEFAULT_OUT}")
    r.add_argument("--fmu", help="FMU to run (default: build it from this checkout)")
    r.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://HOST:8786")
    r.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    r.add_argument("--serial", action="store_true", help="no Dask: run the cases one by one in this process")
    r.add_argument("--retry-failed", action="store_true", help="rerun cases recorded as failed, too")
    r.add_argument("--allow-other-fmu", action="store_true",
                   help="let a table hold results of different FMU builds")
    r.add_argument("--report-dir", help="where the report goes (default: report/ next to the table)")
    r.add_argument("--no-report", action="store_true")
    r.add_argument("--no-progress", action="store_true")
    r.add_argument("--dry-run", action="store_true", help="print the number of cases and exit")

    q = sub.add_parser("report", help="write heat maps, seed spread and summary.md from a table")
    q.add_argument("table")
    q.add_argument("--out-dir", help="default: report/ next to the table")
    return p


class _Terminated(Exception):
    pass


def _terminate(signum, frame):
    raise _Terminated()


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if args.command == "report":
        out_dir = args.out_dir or pathlib.Path(args.table).parent / "report"
        print(write_report(args.table, out_dir))
        return 0

    try:
        grid = build_grid(args)
    except (ValueError, KeyError, OSError) as e:
        raise SystemExit(f"bad grid: {e}")
    cases = grid.cases()
    if args.dry_run:
        print(f"{len(cases)} cases")
        return 0
    fmu = locate_fmu(args.fmu)
    # SIGTERM unwinds like Ctrl-C: the cluster is shut down, finished rows are already on disk.
    signal.signal(signal.SIGTERM, _terminate)
    try:
        result = run_sweep(cases, fmu, args.out, scheduler=args.scheduler, workers=args.workers,
                           serial=args.serial, retry_failed=args.retry_failed, progress=not args.no_progress,
                           allow_other_fmu=args.allow_other_fmu)
    except (KeyboardInterrupt, _Terminated):
        print(f"interrupted: the finished cases are in {args.out}; rerun the same command to resume",
              file=sys.stderr)
        return 130
    except (RuntimeError, ValueError) as e:  # another FMU's table, a variable the FMU lacks
        raise SystemExit(f"error: {e}")
    print(result.describe())
    print(f"table: {args.out}")
    if not args.no_report:
        print(f"report: {write_report(args.out, args.report_dir or pathlib.Path(args.out).parent / 'report')}")
    if result.lost:
        print(f"{result.lost} case(s) lost: rerun the same command to retry them", file=sys.stderr)
        return 3
    return 0
