"""The case grid: what one case is, how a grid is read from TOML or the
command line, and the stable identity (case_id) that makes sweeps resumable.

A case is a plain, hashable record of every input that changes the result.
Its id is a hash of those inputs in canonical form, so the same case gets the
same id in every run, on every machine, whatever order the grid lists it in.
"""
from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import tomllib
from typing import Any, Iterable, Sequence

#: Gains of the FMU's built-in PID (the paper's controlled scenario A).
DEFAULT_GAINS = (5.0, 5.0, 2.0)


@dataclasses.dataclass(frozen=True)
class Controller:
    """The winch controller of a case: off, or on with gains (kp, ki [1/s], kd [s])."""

    enabled: bool
    kp: float | None = None
    ki: float | None = None
    kd: float | None = None

    @staticmethod
    def off() -> "Controller":
        return Controller(False)

    @staticmethod
    def on(kp: float, ki: float, kd: float) -> "Controller":
        return Controller(True, float(kp), float(ki), float(kd))

    @property
    def label(self) -> str:
        """'off', or 'on kp=5 ki=5 kd=2' (used in reports)."""
        if not self.enabled:
            return "off"
        return f"on kp={self.kp:g} ki={self.ki:g} kd={self.kd:g}"

    @property
    def slug(self) -> str:
        """A file-name-safe label."""
        if not self.enabled:
            return "uncontrolled"
        return f"controlled_kp{self.kp:g}_ki{self.ki:g}_kd{self.kd:g}".replace("-", "m").replace(".", "p")


@dataclasses.dataclass(frozen=True)
class Case:
    """One simulation: every input that changes the result."""

    zenith_deg: float
    azimuth_deg: float
    wind_speed_m_s: float
    wind_direction_deg: float
    controller: Controller
    seed: int
    duration_s: float
    wind_onset_s: float = 5.0
    turbulence: bool = True
    step_s: float = 0.01
    #: Further FMU parameters applied as start values, as sorted (name, value) pairs.
    extra: tuple[tuple[str, Any], ...] = ()

    def inputs(self) -> dict[str, Any]:
        """The case as the input columns of the result table."""
        return {
            "zenith_deg": self.zenith_deg,
            "azimuth_deg": self.azimuth_deg,
            "wind_speed_m_s": self.wind_speed_m_s,
            "wind_direction_deg": self.wind_direction_deg,
            "wind_onset_s": self.wind_onset_s,
            "controller": "on" if self.controller.enabled else "off",
            "kp": self.controller.kp,
            "ki": self.controller.ki,
            "kd": self.controller.kd,
            "turbulence": "on" if self.turbulence else "off",
            "seed": self.seed,
            "duration_s": self.duration_s,
            "step_s": self.step_s,
            "extra": json.dumps(dict(self.extra), sort_keys=True) if self.extra else "",
        }

    @property
    def case_id(self) -> str:
        """Stable identity: a hash of the canonical inputs (floats by repr)."""
        canon = json.dumps({k: (repr(v) if isinstance(v, float) else v) for k, v in self.inputs().items()}, sort_keys=True)
        return hashlib.sha256(canon.encode()).hexdigest()[:16]

    def fmu_settings(self) -> dict[str, Any]:
        """Start values to give the FMU, by variable name (the FMU's defaults otherwise)."""
        s: dict[str, Any] = {
            "payload.zenith": self.zenith_deg,
            "payload.azimuth": self.azimuth_deg,
            "wind.speed": self.wind_speed_m_s,
            "wind.direction": self.wind_direction_deg,
            "wind.onset": self.wind_onset_s,
            "turbulence.enabled": self.turbulence,
            "turbulence.seed": self.seed,
            "controller.enabled": self.controller.enabled,
        }
        if self.controller.enabled:
            s["controller.kp"] = self.controller.kp
            s["controller.ki"] = self.controller.ki
            s["controller.kd"] = self.controller.kd
        s.update(dict(self.extra))
        return s

    def task(self) -> dict[str, Any]:
        """What a worker needs to run the case (plain data, cheap to ship)."""
        return {
            "case_id": self.case_id,
            "settings": self.fmu_settings(),
            "duration_s": self.duration_s,
            "step_s": self.step_s,
            "onset_s": self.wind_onset_s,
        }


def parse_values(text: str | Sequence[Any] | float | int, kind=float) -> list:
    """'0:60:15' (inclusive range), '0,60,120', a number, or a list -> list of values."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return [kind(text)]
    if isinstance(text, dict):
        return _range(kind(text["start"]), kind(text["stop"]), kind(text["step"]), kind)
    if not isinstance(text, str):
        if isinstance(text, bool) or not isinstance(text, (list, tuple)):
            raise ValueError(f"{text!r} is not a value, a list or a range")
        for v in text:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"{v!r} is not a number")
        return [kind(v) for v in text]
    out: list = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if ":" in part:
            bits = part.split(":")
            if len(bits) != 3:
                raise ValueError(f"a range is START:STOP:STEP, got '{part}'")
            out += _range(kind(bits[0]), kind(bits[1]), kind(bits[2]), kind)
        else:
            out.append(kind(part))
    if not out:
        raise ValueError(f"no values in '{text}'")
    return out


def _range(start, stop, step, kind) -> list:
    if step <= 0:
        raise ValueError(f"the step of a range must be positive, got {step}")
    n = int(math.floor((stop - start) / step + 1e-9))
    if n < 0:
        raise ValueError(f"empty range {start}:{stop}:{step}")
    # start + k*step (not repeated addition) keeps 15.0, 30.0, ... exact.
    return [kind(start + k * step) for k in range(n + 1)]


def parse_controllers(spec: Any) -> list[Controller]:
    """'on', 'off', 'on,off', 'kp/ki/kd' gain triples, or TOML entries
    ("off", "on", {kp=..., ki=..., kd=...}) -> list of Controller."""
    items: Iterable[Any]
    if isinstance(spec, str):
        items = [s.strip() for s in spec.split(",") if s.strip()]
    else:
        items = spec
    out: list[Controller] = []
    for it in items:
        if isinstance(it, dict):
            missing = [k for k in ("kp", "ki", "kd") if k not in it]
            unknown = sorted(set(it) - {"kp", "ki", "kd"})
            if missing or unknown:
                raise ValueError(f"a gain set needs exactly kp, ki and kd; {it!r} "
                                 + (f"lacks {', '.join(missing)}" if missing else f"has unknown {', '.join(unknown)}"))
            bad = [k for k in ("kp", "ki", "kd") if isinstance(it[k], bool) or not isinstance(it[k], (int, float))]
            if bad:
                raise ValueError(f"gains must be numbers, got {', '.join(f'{k}={it[k]!r}' for k in bad)}")
            out.append(Controller.on(it["kp"], it["ki"], it["kd"]))
        elif it == "off":
            out.append(Controller.off())
        elif it == "on":
            out.append(Controller.on(*DEFAULT_GAINS))
        elif isinstance(it, str) and it.count("/") == 2:
            out.append(Controller.on(*(float(x) for x in it.split("/"))))
        else:
            raise ValueError(f"controller must be on, off or KP/KI/KD, got {it!r}")
    if not out:
        raise ValueError("no controller setting given")
    return list(dict.fromkeys(out))


def parse_extra(items: Sequence[str] | dict | None) -> tuple[tuple[str, Any], ...]:
    """NAME=VALUE strings (or a TOML table) -> sorted (name, value) pairs.
    Values: true/false, integers, floats (anything else is an error)."""
    if not items:
        return ()
    out = {}
    if isinstance(items, dict):
        pairs = list(items.items())
    else:
        pairs = []
        for s in items:
            if "=" not in s:
                raise ValueError(f"--param takes NAME=VALUE, got {s!r}")
            pairs.append(tuple(s.split("=", 1)))
    for name, value in pairs:
        name = name.strip()
        if not name:
            raise ValueError("a parameter without a name")
        if isinstance(value, str):
            value = parse_scalar(value, what=name)
        elif not isinstance(value, (bool, int, float)):
            raise ValueError(f"{name}: a parameter value is a number or true/false, got {value!r}")
        out[name] = value
    return tuple(sorted(out.items()))


def parse_scalar(text: str, what: str) -> Any:
    """'true'/'false' -> bool, an integer -> int, else a float; anything else is an error naming `what`."""
    v = text.strip()
    if v in ("true", "false"):
        return v == "true"
    try:
        return int(v)
    except ValueError:
        pass
    try:
        return float(v)
    except ValueError:
        raise ValueError(f"{what}: {text!r} is not a number or true/false") from None


def parse_bool(v: Any, what: str = "turbulence") -> bool:
    """Only true booleans: a bool (TOML true/false), or the words on/off/true/false (command line, CSV)."""
    if isinstance(v, bool):
        return v
    if isinstance(v, str) and v.strip() in ("on", "true", "off", "false"):
        return v.strip() in ("on", "true")
    raise ValueError(f"{what} must be true or false (on/off), got {v!r}")


#: FMU variables that the grid's own axes set, by the grid key that sets them: a --param
#: (fmu_parameters) entry may not set them too, or rows would be labelled with values they do not hold.
AXIS_VARIABLES = {
    "payload.zenith": "zenith_deg", "payload.azimuth": "azimuth_deg", "wind.speed": "wind_speed_m_s",
    "wind.direction": "wind_direction_deg", "wind.onset": "wind_onset_s", "turbulence.enabled": "turbulence",
    "turbulence.seed": "seeds", "controller.enabled": "controller", "controller.kp": "controller",
    "controller.ki": "controller", "controller.kd": "controller",
}


#: The command-line flag of each grid key (for error messages).
FLAGS = {"zenith_deg": "--zenith", "azimuth_deg": "--azimuth", "wind_speed_m_s": "--wind-speed",
         "wind_direction_deg": "--wind-direction", "controller": "--controller", "seeds": "--seeds/--seed-list",
         "duration_s": "--duration", "wind_onset_s": "--onset", "step_s": "--step", "turbulence": "--turbulence",
         "fmu_parameters": "--param", "samples": "--lhs"}


class GridError(ValueError):
    """A bad grid value: `key` is the grid key (TOML) it came from."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key = key
        self.message = message


def check_extra(extra: Iterable[tuple[str, Any]]) -> None:
    for name, _ in extra:
        if name in AXIS_VARIABLES:
            key = AXIS_VARIABLES[name]
            raise ValueError(f"the FMU parameter '{name}' is what the grid's {key} sets: set it there ({FLAGS[key]} "
                             "on the command line), not as a parameter, or the rows would be labelled with values "
                             "they do not hold")


def whole_steps(duration_s: float, step_s: float) -> int:
    """The number of communication steps in duration_s; an error unless it is a whole number."""
    if not (step_s > 0 and math.isfinite(step_s)) or step_s > duration_s:
        raise ValueError(f"bad communication step {step_s} s for a duration of {duration_s} s")
    steps = duration_s / step_s
    n = round(steps)
    if abs(steps - n) > 1e-9 * max(1.0, n):
        lo, hi = math.floor(steps) * step_s, math.ceil(steps) * step_s
        raise ValueError(f"duration_s {duration_s:g} is not a whole number of communication steps of {step_s:g} s "
                         f"({steps:.6g} steps): use {lo:.10g} or {hi:.10g}, or another step")
    return n


@dataclasses.dataclass
class Grid:
    """A full-factorial grid of cases (or, with `sample`, a Latin hypercube over its numeric axes)."""

    zenith_deg: list[float]
    azimuth_deg: list[float]
    wind_speed_m_s: list[float]
    wind_direction_deg: list[float]
    controllers: list[Controller]
    seeds: list[int]
    duration_s: float = 60.0
    wind_onset_s: float = 5.0
    turbulence: bool = True
    step_s: float = 0.01
    extra: tuple[tuple[str, Any], ...] = ()

    #: Keys accepted in a TOML file's [grid] table (and their CLI flags).
    KEYS = ("zenith_deg", "azimuth_deg", "wind_speed_m_s", "wind_direction_deg", "controller",
            "seeds", "duration_s", "wind_onset_s", "turbulence", "step_s")
    #: The numeric axes (a Latin hypercube samples them between their smallest and largest value).
    AXES = ("zenith_deg", "azimuth_deg", "wind_speed_m_s", "wind_direction_deg")

    @staticmethod
    def default() -> "Grid":
        """The issue's default study: 5 x 5 x 3 directions x on/off x 3 seeds = 450 cases of 60 s."""
        return Grid(
            zenith_deg=parse_values("0:60:15"),
            azimuth_deg=parse_values("0:120:30"),
            wind_speed_m_s=[10.0],
            wind_direction_deg=parse_values("0,60,120"),
            controllers=[Controller.on(*DEFAULT_GAINS), Controller.off()],
            seeds=[1, 2, 3],
        )

    def update(self, values: dict[str, Any]) -> "Grid":
        """Overrides fields from a mapping of KEYS (TOML [grid] or parsed CLI); a bad value raises
        GridError naming its key."""
        unknown = set(values) - set(self.KEYS) - {"fmu_parameters"}
        if unknown:
            raise GridError(sorted(unknown)[0], f"unknown grid key (known: {', '.join(self.KEYS)})")
        for key, v in values.items():
            if v is None:
                continue
            try:
                if key in self.AXES:
                    setattr(self, key, [_number(x, key) for x in parse_values(v)])
                elif key == "controller":
                    self.controllers = parse_controllers(v)
                elif key == "seeds":
                    self.seeds = seed_list(v)
                elif key in ("duration_s", "wind_onset_s", "step_s"):
                    setattr(self, key, _number(v, key))
                elif key == "turbulence":
                    self.turbulence = parse_bool(v)
                elif key == "fmu_parameters":
                    extra = parse_extra(v)
                    check_extra(extra)
                    self.extra = tuple(sorted({**dict(self.extra), **dict(extra)}.items()))
            except GridError:
                raise
            except (ValueError, TypeError, KeyError) as e:
                msg = str(e) if not isinstance(e, KeyError) else f"missing {e}"
                raise GridError(key, msg) from None
        self.check()
        return self

    def check(self) -> None:
        if self.duration_s <= self.wind_onset_s:
            raise GridError("duration_s", f"{self.duration_s:g} must exceed wind_onset_s ({self.wind_onset_s:g}): "
                            "the metrics are taken after the wind onset")
        try:
            whole_steps(self.duration_s, self.step_s)
        except ValueError as e:
            raise GridError("step_s" if "bad communication step" in str(e) else "duration_s", str(e)) from None
        if any(s < 0 for s in self.seeds):
            raise GridError("seeds", "turbulence seeds must be 0 or more")
        try:
            check_extra(self.extra)
        except ValueError as e:
            raise GridError("fmu_parameters", str(e)) from None

    @staticmethod
    def from_toml(path) -> "Grid":
        """The default study updated from a TOML file; every error names the file (and the key)."""
        try:
            with open(path, "rb") as f:
                doc = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"{path}: not valid TOML: {e}") from None
        except OSError as e:
            raise ValueError(f"{path}: {e.strerror or e}") from None
        unknown = set(doc) - {"grid", "fmu_parameters"}
        if "grid" in doc and unknown:
            raise ValueError(f"{path}: unknown table(s) {sorted(unknown)}; a study file has [grid] and "
                             "[fmu_parameters]")
        table = dict(doc.get("grid", doc))
        if "fmu_parameters" in doc:
            table["fmu_parameters"] = doc["fmu_parameters"]
        try:
            return Grid.default().update(table)
        except GridError as e:
            where = "[fmu_parameters]" if e.key == "fmu_parameters" else f"[grid] {e.key}"
            raise ValueError(f"{path}: {where}: {e.message}") from None

    def _case(self, z, a, u, w, c, s, **over) -> Case:
        kw = dict(zenith_deg=z, azimuth_deg=a, wind_speed_m_s=u, wind_direction_deg=w, controller=c, seed=s,
                  duration_s=self.duration_s, wind_onset_s=self.wind_onset_s, turbulence=self.turbulence,
                  step_s=self.step_s, extra=self.extra)
        kw.update(over)
        return Case(**kw)

    def cases(self) -> list[Case]:
        out = [self._case(z, a, u, w, c, s) for z, a, u, w, c, s in itertools.product(
            self.zenith_deg, self.azimuth_deg, self.wind_speed_m_s, self.wind_direction_deg, self.controllers,
            self.seeds)]
        return _unique(out)

    def sample_lhs(self, n: int, seed: int) -> list[Case]:
        """A Latin hypercube of n points over the numeric axes (zenith, azimuth, wind speed, wind direction),
        each between the smallest and the largest value the grid gives it (an axis with one value stays at
        it), crossed with every controller setting and gust seed. The same (grid, n, seed) gives the same
        cases on every machine (numpy's PCG64)."""
        import numpy as np

        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise GridError("samples", f"the number of samples must be 1 or more, got {n!r}")
        rng = np.random.Generator(np.random.PCG64(seed))
        points = []
        cols = []
        for key in self.AXES:
            vals = getattr(self, key)
            lo, hi = min(vals), max(vals)
            # One stratum per sample, a uniform point in each, strata shuffled per axis.
            u = (rng.permutation(n) + rng.random(n)) / n
            cols.append([float(x) for x in (lo + u * (hi - lo))] if hi > lo else [float(lo)] * n)
        for i in range(n):
            points.append(tuple(col[i] for col in cols))
        return _unique([self._case(z, a, u, w, c, s) for (z, a, u, w) in points for c in self.controllers
                        for s in self.seeds])

    def cases_from_csv(self, path) -> list[Case]:
        """An explicit list of cases: one CSV row per point. Columns: any of KEYS' case fields
        (zenith_deg, azimuth_deg, wind_speed_m_s, wind_direction_deg, controller = on/off/KP/KI/KD, seed,
        duration_s, wind_onset_s, turbulence = on/off, step_s) and FMU parameter names (containing a dot,
        e.g. solver.step). An axis without a column is crossed with the grid's values for it; a scalar
        without a column takes the grid's value."""
        import csv

        known = ("zenith_deg", "azimuth_deg", "wind_speed_m_s", "wind_direction_deg", "controller", "seed",
                 "duration_s", "wind_onset_s", "turbulence", "step_s")
        try:
            with open(path, newline="") as f:
                reader = csv.reader(f)
                header = [h.strip() for h in next(reader, [])]
                rows = [(reader.line_num, r) for r in reader if any(x.strip() for x in r)]
        except OSError as e:
            raise ValueError(f"{path}: {e.strerror or e}") from None
        if not header:
            raise ValueError(f"{path}: empty case list (the first line names the columns)")
        bad = [h for h in header if h not in known and "." not in h]
        if bad:
            raise ValueError(f"{path}: unknown column(s) {bad}; known: {', '.join(known)} and FMU parameter names "
                             "(with a dot, e.g. solver.step)")
        dup = sorted({h for h in header if header.count(h) > 1})
        if dup:
            raise ValueError(f"{path}: column(s) {dup} given twice")
        for h in header:
            if h in AXIS_VARIABLES:
                raise ValueError(f"{path}: column {h}: the FMU parameter is the grid axis {AXIS_VARIABLES[h]}; "
                                 f"name the column {AXIS_VARIABLES[h].rstrip('s') if h == 'turbulence.seed' else AXIS_VARIABLES[h]}")
        if not rows:
            raise ValueError(f"{path}: no cases (only a header)")
        out: list[Case] = []
        for line, rec in rows:
            if len(rec) != len(header):
                raise ValueError(f"{path}:{line}: {len(rec)} fields, the header has {len(header)}")
            vals = dict(zip(header, (x.strip() for x in rec)))
            try:
                axes = {}
                for key in self.AXES:
                    axes[key] = [_csv_float(vals[key], key)] if key in vals else getattr(self, key)
                ctrls = parse_controllers(vals["controller"]) if "controller" in vals else self.controllers
                if "controller" in vals and len(ctrls) != 1:
                    raise GridError("controller", "one controller setting per row")
                seeds = [_int(vals["seed"], "seed")] if "seed" in vals else self.seeds
                over: dict[str, Any] = {}
                for key in ("duration_s", "wind_onset_s", "step_s"):
                    if key in vals:
                        over[key] = _csv_float(vals[key], key)
                if "turbulence" in vals:
                    over["turbulence"] = parse_bool(vals["turbulence"])
                extra = dict(self.extra)
                extra.update({h: parse_scalar(vals[h], h) for h in header if "." in h})
                over["extra"] = tuple(sorted(extra.items()))
                duration, onset = over.get("duration_s", self.duration_s), over.get("wind_onset_s", self.wind_onset_s)
                if duration <= onset:
                    raise GridError("duration_s", f"{duration:g} must exceed wind_onset_s ({onset:g})")
                try:
                    whole_steps(duration, over.get("step_s", self.step_s))
                except ValueError as e:
                    raise GridError("duration_s", str(e)) from None
                if any(s < 0 for s in seeds):
                    raise GridError("seed", "turbulence seeds must be 0 or more")
            except GridError as e:
                raise ValueError(f"{path}:{line}: {e.key}: {e.message}") from None
            except (ValueError, KeyError) as e:
                raise ValueError(f"{path}:{line}: {e}") from None
            for z, a, u, w, c, s in itertools.product(axes["zenith_deg"], axes["azimuth_deg"],
                                                      axes["wind_speed_m_s"], axes["wind_direction_deg"], ctrls,
                                                      seeds):
                out.append(self._case(z, a, u, w, c, s, **over))
        return _unique(out)


def _unique(cases: list[Case]) -> list[Case]:
    # Duplicates (e.g. a value listed twice) collapse to one case.
    return list({c.case_id: c for c in cases}.values())


def _number(v: Any, key: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise GridError(key, f"{v!r} is not a number")
    v = float(v)
    if not math.isfinite(v):
        raise GridError(key, f"{v!r} is not a finite number")
    return v


def _csv_float(text: str, key: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise GridError(key, f"{text!r} is not a number") from None
    return _number(v, key)


def _int(text: str, key: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise GridError(key, f"{text!r} is not an integer") from None


def seed_list(v: Any) -> list[int]:
    """An int N means seeds 1..N (seed 1 is the FMU's default); a string or list gives them explicitly."""
    if isinstance(v, bool):
        raise ValueError(f"seeds: {v!r} is not a number of seeds or a list of seeds")
    if isinstance(v, int):
        if v < 1:
            raise ValueError("the number of seeds must be 1 or more")
        return list(range(1, v + 1))
    if isinstance(v, str) and v.strip().isdigit():
        return seed_list(int(v))
    if isinstance(v, float):
        raise ValueError(f"{v!r} is not a whole number of seeds")
    if isinstance(v, (list, tuple)) and any(isinstance(x, bool) or not isinstance(x, int) for x in v):
        raise ValueError(f"seeds must be integers, got {v!r}")
    return [int(x) for x in parse_values(v, kind=int)]
