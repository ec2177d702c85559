"""Wind that varies with height: the plant's atmosphere, never a law's (the laws estimate the wind they fly in).

A profile scales the wind given at the reference height, :data:`REFERENCE_HEIGHT_FT` (10 m above the ground, the
height surface winds are reported at), to the height h above the ground:

- ``uniform``: the same wind at every height (the default; the scenario's wind is then the wind everywhere);
- ``power[:ALPHA]``: the power law W(h) = W_ref (h / h_ref)^α (Hellmann), α = 1/7 by default (neutral stability
  over open country; 0.1 over water, 0.25–0.4 over towns or in a stable night-time layer);
- ``log[:Z0_FT]``: the neutral logarithmic law W(h) = W_ref ln(h / z0) / ln(h_ref / z0), roughness length z0 =
  0.1 ft (3 cm, open grass) by default;

both up to the top of the surface layer, :data:`PROFILE_TOP_FT` above the ground, and constant above it (the
geostrophic wind aloft; the profile's factor there is its value at the top), and zero at or below the ground (the
log law: at or below z0). The direction is the same at every height (no Ekman turning).

Sources: the power law and its exponents, e.g. Peterson & Hennessey, *J. Appl. Meteor.* 17 (1978) 390; the log
law, e.g. Stull, *An Introduction to Boundary Layer Meteorology* (1988), §9.7. The aviation standard's
low-altitude wind model (MIL-F-8785C §3.7.2.1) is the log law with z0 = 0.15 ft for category C (terminal flight
phases) and h_ref = 20 ft.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core.errors import InputError

#: the height the profile's reference wind is given at (ft above the ground): 10 m
REFERENCE_HEIGHT_FT = 32.8
#: the top of the surface layer (ft above the ground): the profile's wind is constant above it
PROFILE_TOP_FT = 2_000.0
#: ``KIND[:PARAMETER]`` and each kind's default parameter
KINDS = {"uniform": None, "power": 1.0 / 7.0, "log": 0.1}
SYNTAX = "uniform, power[:ALPHA] (0 < ALPHA <= 1, default 1/7) or log[:Z0_FT] (0 < Z0_FT < 32.8, default 0.1)"


@dataclass(frozen=True)
class WindProfile:
    """A wind profile (module docstring): ``kind`` one of :data:`KINDS`, ``parameter`` its α or z0 (ft)."""

    kind: str = "uniform"
    parameter: float | None = None

    @classmethod
    def parse(cls, text: str, field: str = "wind_profile") -> WindProfile:
        """``uniform``, ``power``, ``power:0.2``, ``log``, ``log:0.3``; :class:`InputError` naming ``field``
        otherwise."""
        if not isinstance(text, str):
            raise InputError(field, text, SYNTAX)
        kind, _, arg = text.strip().partition(":")
        if kind not in KINDS or (kind == "uniform" and arg):
            raise InputError(field, text, SYNTAX)
        if kind == "uniform":
            return cls()
        try:
            value = float(arg) if arg else KINDS[kind]
        except ValueError:
            raise InputError(field, text, SYNTAX) from None
        ok = (0.0 < value <= 1.0) if kind == "power" else (0.0 < value < REFERENCE_HEIGHT_FT)
        if not (math.isfinite(value) and ok):
            raise InputError(field, text, SYNTAX)
        return cls(kind, value)

    @property
    def text(self) -> str:
        """The profile as :meth:`parse` reads it."""
        return self.kind if self.kind == "uniform" else f"{self.kind}:{self.parameter:g}"

    @property
    def uniform(self) -> bool:
        return self.kind == "uniform"

    def factor(self, h_agl_ft: float) -> float:
        """W(h) / W_ref at ``h_agl_ft`` above the ground (module docstring)."""
        if self.kind == "uniform":
            return 1.0
        h = min(h_agl_ft, PROFILE_TOP_FT)
        if self.kind == "power":
            return (h / REFERENCE_HEIGHT_FT) ** self.parameter if h > 0.0 else 0.0
        z0 = self.parameter
        return math.log(h / z0) / math.log(REFERENCE_HEIGHT_FT / z0) if h > z0 else 0.0
