"""Command line of examples/sweep.py: `run` a grid (then report), or `report` a table."""
from __future__ import annotations

import argparse
import pathlib
import shutil
import signal
import subprocess
import sys

from .grid import FLAGS, Grid, GridError, parse_values
from .report import write_report
from .runner import SweepSetupError, run_sweep

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_OUT = REPO / "out" / "sweep" / "cases.csv"

#: Exit codes (also in examples/sweep_README.md).
EXIT_OK, EXIT_ERROR, EXIT_INCOMPLETE, EXIT_FAILED, EXIT_INTERRUPTED = 0, 1, 3, 4, 130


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
    """The grid: the default study, updated by --config, then by the command line. Errors name the
    file and key, or the flag."""
    grid = Grid.from_toml(args.config) if args.config else Grid.default()
    seeds = args.seeds
    if args.seed_list:
        try:
            seeds = parse_values(args.seed_list, kind=int)
        except ValueError as e:
            raise ValueError(f"--seed-list: {e}") from None
    over = {
        "zenith_deg": args.zenith, "azimuth_deg": args.azimuth, "wind_speed_m_s": args.wind_speed,
        "wind_direction_deg": args.wind_direction, "controller": args.controller,
        "seeds": seeds,
        "duration_s": args.duration,
        "wind_onset_s": args.onset, "step_s": args.step,
        "turbulence": None if args.turbulence is None else args.turbulence == "on",
    }
    if args.param:
        over["fmu_parameters"] = args.param
    try:
        return grid.update(over)
    except GridError as e:
        raise ValueError(f"{FLAGS.get(e.key, e.key)}: {e.message}") from None


def build_cases(args, grid: Grid):
    """The study's cases: the full grid, a Latin hypercube over it (--lhs), or a case list (--cases)."""
    if args.cases and args.lhs:
        raise ValueError("--cases and --lhs exclude each other")
    if args.cases:
        return grid.cases_from_csv(args.cases)
    if args.lhs:
        try:
            return grid.sample_lhs(args.lhs, args.lhs_seed)
        except GridError as e:
            raise ValueError(f"{FLAGS.get(e.key, e.key)}: {e.message}") from None
    return grid.cases()


def parser() -> argparse.ArgumentParser:
    # allow_abbrev=False: '--zenit' is an error, not '--zenith'.
    p = argparse.ArgumentParser(prog="sweep.py", description=__doc__, allow_abbrev=False)
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a grid of cases (resumable), then write the report", allow_abbrev=False,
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
                   help="any other FMU parameter for every case (repeatable), e.g. solver.step=0.0005; "
                        "not one the grid sets (payload.zenith: use --zenith)")
    r.add_argument("--cases", metavar="FILE.csv",
                   help="an explicit list of cases instead of the full grid: one row per case, columns "
                        "zenith_deg, azimuth_deg, wind_speed_m_s, wind_direction_deg, controller, seed, duration_s, "
                        "wind_onset_s, turbulence, step_s or FMU parameter names; an axis without a column is "
                        "crossed with the grid's values")
    r.add_argument("--lhs", type=int, metavar="N",
                   help="a Latin hypercube of N points over zenith, azimuth, wind speed and direction (each "
                        "between the grid's smallest and largest value), crossed with the controllers and seeds")
    r.add_argument("--lhs-seed", type=int, default=1, help="random seed of --lhs (default 1)")
    r.add_argument("--out", default=str(DEFAULT_OUT), help=f"result table (CSV), default {DEFAULT_OUT}")
    r.add_argument("--fmu", help="FMU to run (default: build it from this checkout)")
    r.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://HOST:8786")
    r.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    r.add_argument("--serial", action="store_true", help="no Dask: run the cases one by one in this process")
    r.add_argument("--connect-timeout", type=float, default=10.0,
                   help="seconds to wait for --scheduler (default 10)")
    r.add_argument("--worker-timeout", type=float, default=60.0,
                   help="seconds to wait for the first worker of --scheduler (default 60)")
    r.add_argument("--max-same-error", type=int, default=5, metavar="N",
                   help="stop after N cases failed or were lost with the same error (default 5; 0: never)")
    r.add_argument("--timeseries", action="store_true",
                   help="also save each case's outputs at every step: timeseries/<case_id>.parquet beside the table")
    r.add_argument("--no-parquet", action="store_true", help="do not write the table as Parquet too")
    r.add_argument("--retry-failed", action="store_true", help="rerun cases recorded as failed, too")
    r.add_argument("--allow-other-fmu", action="store_true",
                   help="let a table hold results of different FMU builds")
    r.add_argument("--report-dir", help="where the report goes (default: report/ next to the table)")
    r.add_argument("--no-report", action="store_true")
    r.add_argument("--no-progress", action="store_true")
    r.add_argument("--dry-run", action="store_true", help="print the number of cases and exit")

    q = sub.add_parser("report", help="write heat maps, seed spread and summary.md from a table", allow_abbrev=False)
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
        try:
            print(write_report(args.table, out_dir))
        except ValueError as e:
            raise SystemExit(f"error: {e}")
        return EXIT_OK

    try:
        grid = build_grid(args)
        cases = build_cases(args, grid)
    except (ValueError, OSError) as e:
        raise SystemExit(f"bad study: {e}")
    if args.dry_run:
        print(f"{len(cases)} cases")
        return EXIT_OK
    fmu = locate_fmu(args.fmu)
    # SIGTERM unwinds like Ctrl-C: the cluster is shut down, finished rows are already on disk.
    signal.signal(signal.SIGTERM, _terminate)
    try:
        result = run_sweep(cases, fmu, args.out, scheduler=args.scheduler, workers=args.workers,
                           serial=args.serial, retry_failed=args.retry_failed, progress=not args.no_progress,
                           allow_other_fmu=args.allow_other_fmu, max_same_error=args.max_same_error,
                           connect_timeout=args.connect_timeout, worker_timeout=args.worker_timeout,
                           timeseries=args.timeseries, parquet=not args.no_parquet)
    except (KeyboardInterrupt, _Terminated):
        print(f"interrupted: the finished cases are in {args.out}; rerun the same command to resume",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except SweepSetupError as e:  # no scheduler, no worker
        raise SystemExit(f"error: {e}")
    except (RuntimeError, ValueError) as e:  # another FMU's table, a value the FMU does not take
        raise SystemExit(f"error: {e}")
    print(result.describe())
    print(f"table: {args.out}")
    if result.stopped:
        print(f"stopped: {result.stopped}; {result.not_run} case(s) not run. Fix the cause and rerun the same "
              "command (finished cases are kept)", file=sys.stderr)
    if not args.no_report:
        try:
            print(f"report: {write_report(args.out, args.report_dir or pathlib.Path(args.out).parent / 'report')}")
        except ValueError as e:
            print(f"no report: {e}", file=sys.stderr)
    final = result.final
    missing = final.get("lost", 0) + final.get("missing", 0)
    if missing:
        print(f"{missing} case(s) of the study have no result (lost or not run): rerun the same command to "
              "retry them", file=sys.stderr)
        return EXIT_INCOMPLETE
    if final.get("failed", 0):
        print(f"{final['failed']} case(s) of the study failed (the FMU reported an error; see the table's error "
              "column): --retry-failed reruns them", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK
