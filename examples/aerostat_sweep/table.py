"""The result table: one CSV row per case, appended as cases finish.

Rows are written with one write(2) of a whole line and fsync'd, so a sweep
killed at any moment leaves at most a torn last line, which the next open
drops. Floats are written with repr(), so they read back bit for bit.
"""
from __future__ import annotations

import csv
import io
import math
import os
import pathlib
from typing import Any, Iterable

from .worker import METRICS

INPUT_COLUMNS = ("case_id", "zenith_deg", "azimuth_deg", "wind_speed_m_s", "wind_direction_deg", "wind_onset_s",
                 "controller", "kp", "ki", "kd", "turbulence", "seed", "duration_s", "step_s", "extra")
RESULT_COLUMNS = ("status", "error") + METRICS + ("t_end_s",)
META_COLUMNS = ("wall_s", "worker", "instance_runs", "run_id", "fmu_sha256", "finished_utc")
COLUMNS = INPUT_COLUMNS + RESULT_COLUMNS + META_COLUMNS

#: Columns that vary between runs of the same case (timing, placement, provenance).
VOLATILE_COLUMNS = META_COLUMNS

FLOAT_COLUMNS = {"zenith_deg", "azimuth_deg", "wind_speed_m_s", "wind_direction_deg", "wind_onset_s", "kp", "ki",
                 "kd", "duration_s", "step_s", "t_end_s", "wall_s", *METRICS}
INT_COLUMNS = {"seed", "instance_runs"}

#: Statuses that count as finished: a rerun skips them. 'lost' (a case whose
#: worker died too often, or an unexpected error outside the FMU) is retried.
FINISHED = ("ok", "failed")


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def _parse(col: str, s: str) -> Any:
    if s == "":
        return None
    if col in FLOAT_COLUMNS:
        return float(s)
    if col in INT_COLUMNS:
        return int(s)
    return s


def format_row(row: dict[str, Any]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_fmt(row.get(c)) for c in COLUMNS])
    return buf.getvalue()


class ResultTable:
    """An append-only CSV of case rows; the last row of a case_id wins."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.rows: dict[str, dict[str, Any]] = {}
        self.n_lines = 0
        self._open()

    def _open(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not self.path.exists() or self.path.stat().st_size == 0:
            self.path.write_text(",".join(COLUMNS) + "\n")
            return
        data = self.path.read_bytes()
        if not data.endswith(b"\n"):
            # A torn last line (the writer was killed mid-write): drop it.
            keep = data.rfind(b"\n") + 1
            with open(self.path, "r+b") as f:
                f.truncate(keep)
            data = data[:keep]
        lines = data.decode().splitlines()
        header = next(csv.reader([lines[0]])) if lines else []
        if tuple(header) != COLUMNS:
            raise ValueError(f"{self.path} is not a sweep table of this version (its header is {header[:6]}...); "
                             "give another --out")
        for rec in csv.reader(lines[1:]):
            if len(rec) != len(COLUMNS):
                continue
            row = {c: _parse(c, s) for c, s in zip(COLUMNS, rec)}
            self.rows[row["case_id"]] = row
            self.n_lines += 1

    def finished(self, retry_failed: bool = False) -> set[str]:
        ok = ("ok",) if retry_failed else FINISHED
        return {cid for cid, r in self.rows.items() if r["status"] in ok}

    def append(self, row: dict[str, Any]) -> None:
        line = format_row(row).encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        try:
            view = memoryview(line)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)
        self.rows[row["case_id"]] = {c: _parse(c, _fmt(row.get(c))) for c in COLUMNS}
        self.n_lines += 1

    def compact(self) -> bool:
        """Rewrites the file with one row per case if a case was written twice (a retried case)."""
        if self.n_lines == len(self.rows):
            return False
        tmp = self.path.with_suffix(self.path.suffix + ".tmp")
        with open(tmp, "w") as f:
            f.write(",".join(COLUMNS) + "\n")
            for r in self.rows.values():
                f.write(format_row(r))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        self.n_lines = len(self.rows)
        return True


def read_table(path) -> list[dict[str, Any]]:
    """All rows (one per case) of a result table."""
    return list(ResultTable(path).rows.values()) if pathlib.Path(path).exists() else []


def comparable(rows: Iterable[dict[str, Any]]) -> list[tuple]:
    """Rows without the volatile columns, sorted by case_id: equal lists mean
    bit-identical results (floats compare exactly)."""
    keep = [c for c in COLUMNS if c not in VOLATILE_COLUMNS]
    return sorted(tuple(r.get(c) for c in keep) for r in rows)


def write_parquet(table: ResultTable, path=None) -> pathlib.Path:
    """The table (one row per case) as Parquet beside the CSV (cases.csv -> cases.parquet), with typed
    columns: float64 for numbers, int64 for seed and instance_runs, strings otherwise (empty = null)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = pathlib.Path(path) if path else table.path.with_suffix(".parquet")
    rows = list(table.rows.values())
    cols = {}
    for c in COLUMNS:
        typ = pa.float64() if c in FLOAT_COLUMNS else pa.int64() if c in INT_COLUMNS else pa.string()
        cols[c] = pa.array([r.get(c) for r in rows], type=typ)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    pq.write_table(pa.table(cols), tmp)
    os.replace(tmp, path)
    return path
