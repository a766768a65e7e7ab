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
    Values: true/false, integers, floats."""
    if not items:
        return ()
    pairs = items.items() if isinstance(items, dict) else (s.split("=", 1) for s in items)
    out = {}
    for name, value in pairs:
        name = name.strip()
        if isinstance(value, str):
            v = value.strip()
            if v.lower() in ("true", "false"):
                value = v.lower() == "true"
            else:
                try:
                    value = int(v)
                except ValueError:
                    value = float(v)
        out[name] = value
    return tuple(sorted(out.items()))


@dataclasses.dataclass
class Grid:
    """A full-factorial grid of cases."""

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
        """Overrides fields from a mapping of KEYS (TOML [grid] or parsed CLI)."""
        unknown = set(values) - set(self.KEYS) - {"fmu_parameters"}
        if unknown:
            raise ValueError(f"unknown grid keys {sorted(unknown)}; known: {list(self.KEYS)}")
        for key, v in values.items():
            if v is None:
                continue
            if key in ("zenith_deg", "azimuth_deg", "wind_speed_m_s", "wind_direction_deg"):
                setattr(self, key, parse_values(v))
            elif key == "controller":
                self.controllers = parse_controllers(v)
            elif key == "seeds":
                self.seeds = seed_list(v)
            elif key in ("duration_s", "wind_onset_s", "step_s"):
                setattr(self, key, float(v))
            elif key == "turbulence":
                self.turbulence = v if isinstance(v, bool) else str(v).lower() in ("on", "true", "1", "yes")
            elif key == "fmu_parameters":
                self.extra = tuple(sorted({**dict(self.extra), **dict(parse_extra(v))}.items()))
        self.check()
        return self

    def check(self) -> None:
        if self.duration_s <= self.wind_onset_s:
            raise ValueError(f"duration_s ({self.duration_s}) must exceed wind_onset_s ({self.wind_onset_s}): "
                             "the metrics are taken after the wind onset")
        if self.step_s <= 0 or self.step_s > self.duration_s:
            raise ValueError(f"bad communication step {self.step_s}")
        if any(s < 0 for s in self.seeds):
            raise ValueError("turbulence seeds must be 0 or more")

    @staticmethod
    def from_toml(path) -> "Grid":
        with open(path, "rb") as f:
            doc = tomllib.load(f)
        table = dict(doc.get("grid", doc))
        if "fmu_parameters" in doc:
            table["fmu_parameters"] = doc["fmu_parameters"]
        return Grid.default().update(table)

    def cases(self) -> list[Case]:
        out = []
        for z, a, u, w, c, s in itertools.product(self.zenith_deg, self.azimuth_deg, self.wind_speed_m_s,
                                                  self.wind_direction_deg, self.controllers, self.seeds):
            out.append(Case(zenith_deg=z, azimuth_deg=a, wind_speed_m_s=u, wind_direction_deg=w, controller=c,
                            seed=s, duration_s=self.duration_s, wind_onset_s=self.wind_onset_s,
                            turbulence=self.turbulence, step_s=self.step_s, extra=self.extra))
        # Duplicates (e.g. a value listed twice) collapse to one case.
        return list({c.case_id: c for c in out}.values())


def seed_list(v: Any) -> list[int]:
    """An int N means seeds 1..N (seed 1 is the FMU's default); a string or list gives them explicitly."""
    if isinstance(v, int) and not isinstance(v, bool):
        if v < 1:
            raise ValueError("the number of seeds must be 1 or more")
        return list(range(1, v + 1))
    if isinstance(v, str) and v.strip().isdigit():
        return seed_list(int(v))
    return [int(x) for x in parse_values(v, kind=int)]
