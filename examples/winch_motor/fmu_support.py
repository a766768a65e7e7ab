"""What the example's pythonfmu FMUs share: Real variables with units, checked
setters, and a modelDescription with <UnitDefinitions> (pythonfmu writes no
units). Shipped inside each FMU as a project file next to its script."""
import math
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real

# Unit name -> SI base-unit exponents (and factor), written to <UnitDefinitions>.
UNITS = {
    "m": dict(m=1),
    "s": dict(s=1),
    "1/s": dict(s=-1),
    "m/s": dict(m=1, s=-1),
    "rad/s": dict(rad=1, s=-1),
    "deg": dict(rad=1, factor=repr(math.pi / 180)),
    "N": dict(kg=1, m=1, s=-2),
    "N.m": dict(kg=1, m=2, s=-2),
    "N.m.s/rad": dict(kg=1, m=2, s=-1, rad=-1),
    "kg.m2": dict(kg=1, m=2),
    "W": dict(kg=1, m=2, s=-3),
}


class UnitSlave(Fmi2Slave):
    """An Fmi2Slave whose Real variables live in ``self.v`` and carry units."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._initialized = False
        self._units = {}
        self.v = {}

    def _var(self, name, causality, variability, start, unit, description):
        """Registers Real ``name``; outputs get initial="exact" (fmpy validate)."""
        self.v[name] = float(start)
        self._units[name] = unit
        writable = causality != Fmi2Causality.output
        initial = Fmi2Initial.exact if causality == Fmi2Causality.output else None
        self.register_variable(
            Real(name, start=start, causality=causality, variability=variability, initial=initial,
                 description=description if unit is None else f"{description} [{unit}]",
                 getter=lambda: self.v[name],
                 setter=(lambda x: self._set(name, variability, x)) if writable else None),
            nested=False)

    def _set(self, name, variability, value):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value}")
        if self._initialized and variability == Fmi2Variability.fixed:
            raise ValueError(f"{name} is fixed: it cannot change after initialization")
        self.v[name] = value

    def to_xml(self, model_options=dict()):
        """pythonfmu's modelDescription plus units (UnitDefinitions and Real@unit)."""
        root = super().to_xml(model_options)
        for sv in root.iter("ScalarVariable"):
            unit = self._units.get(sv.get("name"))
            if unit is not None:
                sv.find("Real").set("unit", unit)
        defs = Element("UnitDefinitions")
        for name in sorted({u for u in self._units.values() if u is not None}):
            SubElement(SubElement(defs, "Unit", name=name), "BaseUnit",
                       {k: str(e) for k, e in UNITS[name].items()})
        root.insert(list(root).index(root.find("CoSimulation")) + 1, defs)
        return root
