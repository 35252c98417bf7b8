"""Infeed: the material feed rate, as a feed velocity (the article's 0.5 m/s), kg/s or t/h.

A feed velocity v_f [m/s] is the speed of the bulk stream through the feed opening of area
A [m^2]; its mass flow is  m_dot = rho_bulk * v_f * A  [kg/s]. 1 t/h = 1000/3600 kg/s.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

from afrlift.validation import require_choice, require_known_keys, require_number

_OWNER = "Infeed"
UNITS = ("m/s", "kg/s", "t/h")


@dataclass(frozen=True)
class Infeed:
    """Feed rate ``value`` in ``unit`` (``m/s`` feed velocity, ``kg/s`` or ``t/h``)."""

    value: float = 0.5
    unit: str = "m/s"

    def __post_init__(self) -> None:
        require_choice(_OWNER, "unit", self.unit, UNITS, sentence=False)
        hi = {"m/s": 10.0, "kg/s": 1e4, "t/h": 3.6e4}[self.unit]
        require_number(_OWNER, "value", self.value, 0.0, hi, lo_open=True, sentence=False)

    def mass_flow(self, opening_area: float, bulk_density: float) -> float:
        """Mass flow [kg/s] for the full feed opening of area [m^2] and bulk density [kg/m^3]."""
        require_number(_OWNER, "opening_area", opening_area, 0.0, 100.0, lo_open=True, sentence=False)
        require_number(_OWNER, "bulk_density", bulk_density, 0.0, 2e4, lo_open=True, sentence=False)
        if self.unit == "m/s":
            return float(bulk_density * self.value * opening_area)
        if self.unit == "kg/s":
            return float(self.value)
        return float(self.value * 1000.0 / 3600.0)

    def tonnes_per_hour(self, opening_area: float, bulk_density: float) -> float:
        """The same feed in t/h."""
        return self.mass_flow(opening_area, bulk_density) * 3.6

    def to_dict(self) -> dict:
        return {"value": self.value, "unit": self.unit}

    @classmethod
    def from_dict(cls, d: dict) -> "Infeed":
        require_known_keys(_OWNER, d, (f.name for f in fields(cls)))
        return cls(**dict(d))
