"""Checks a study against the FMU's modelDescription.xml before anything runs.

Every start value a case would set is checked against the variable the FMU
declares: that it exists, that it can be set (a parameter or an input), its
type (Real: a finite number; Integer: a whole number; Boolean: a true
boolean) and every min/max the modelDescription gives it, on the variable or
on its declared type. The attributes are read generically from the XML, so a
range the FMU declares later is checked without a change here.
"""
from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
import zipfile
from typing import Any, Iterable

from .grid import AXIS_VARIABLES, Case

TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


@dataclasses.dataclass(frozen=True)
class Variable:
    name: str
    type: str
    causality: str
    variability: str
    min: float | None = None
    max: float | None = None
    unit: str = ""


def read_variables(fmu_path) -> dict[str, Variable]:
    """The scalar variables of the FMU's modelDescription.xml, with their declared ranges."""
    with zipfile.ZipFile(fmu_path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    declared: dict[str, dict[str, str]] = {}
    for st in root.iterfind("TypeDefinitions/SimpleType"):
        for el in st:
            if el.tag in TYPES:
                declared[st.get("name")] = dict(el.attrib)
    out = {}
    for sv in root.iterfind("ModelVariables/ScalarVariable"):
        el = next((e for e in sv if e.tag in TYPES), None)
        if el is None:
            continue
        attrs = {**declared.get(el.get("declaredType", ""), {}), **el.attrib}
        out[sv.get("name")] = Variable(
            name=sv.get("name"), type=el.tag, causality=sv.get("causality", "local"),
            variability=sv.get("variability", "continuous"),
            min=float(attrs["min"]) if "min" in attrs else None, max=float(attrs["max"]) if "max" in attrs else None,
            unit=attrs.get("unit", ""))
    return out


def _type_problem(var: Variable, value: Any) -> str | None:
    if var.type == "Boolean":
        return None if isinstance(value, bool) else "a Boolean takes only true or false"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"a {var.type} takes a number"
    if var.type == "Integer" and not (isinstance(value, int) or float(value).is_integer()):
        return "an Integer takes a whole number"
    if var.type == "Real" and not math.isfinite(value):
        return "not a finite number"
    if var.type not in ("Real", "Integer"):
        return f"{var.type} variables cannot be set by the sweep"
    return None


def check_cases(fmu_path, cases: Iterable[Case]) -> None:
    """Raises ValueError naming every bad setting (at most a few values each) before any case runs."""
    variables = read_variables(fmu_path)
    seen: dict[str, set] = {}
    for case in cases:
        for name, value in case.fmu_settings().items():
            seen.setdefault(name, set()).add((type(value).__name__, value))
    problems = []
    for name, values in seen.items():
        var = variables.get(name)
        where = f" (grid {AXIS_VARIABLES[name]})" if name in AXIS_VARIABLES else ""
        if var is None:
            problems.append(f"the FMU has no variable '{name}'{where}")
            continue
        if var.causality not in ("parameter", "input") or var.variability == "constant":
            problems.append(f"'{name}' is a {var.variability} {var.causality}, not a parameter or input")
            continue
        bad = []
        for _, v in sorted(values, key=lambda tv: (tv[0], tv[1])):
            why = _type_problem(var, v)
            if why is None and var.min is not None and v < var.min:
                why = f"below the declared min {var.min:g}{' ' + var.unit if var.unit else ''}"
            if why is None and var.max is not None and v > var.max:
                why = f"above the declared max {var.max:g}{' ' + var.unit if var.unit else ''}"
            if why:
                bad.append(f"{v!r} ({why})")
        if bad:
            shown = "; ".join(bad[:3]) + (f"; and {len(bad) - 3} more" if len(bad) > 3 else "")
            problems.append(f"{name}{where}: {shown}")
    if problems:
        raise ValueError("the study does not fit the FMU's modelDescription.xml: " + "; ".join(problems))
