"""The plant-neutral aircraft state a law sees, and the target it flies to.

Both plants (JSBSim and the papers' design model) produce an :class:`AircraftState`
at every step; laws read it and never touch a plant. Every field carries its unit.
Angles in radians (the laws' working unit), with degree views for reports.
Sign conventions: body axes x forward, z down; α, θ, γ positive nose/path up;
``sink_rate_fps`` positive going down; elevator positive trailing edge down.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, fields
from operator import attrgetter


@dataclass(frozen=True, slots=True)
class AircraftState:
    time_s: float
    # air data
    airspeed_tas_fps: float  # true airspeed V
    airspeed_kcas: float
    u_fps: float  # body-axis velocity components (relative to the air mass)
    w_fps: float
    alpha_rad: float
    beta_rad: float
    qbar_psf: float
    density_slug_ft3: float
    # attitude and rates
    phi_rad: float
    theta_rad: float
    psi_rad: float  # true heading
    p_radps: float
    q_radps: float
    r_radps: float
    gamma_rad: float  # flight-path angle, positive climbing
    # position relative to the start and the ground
    downrange_ft: float  # along the initial track from the start point
    crossrange_ft: float  # right of the initial track
    altitude_agl_ft: float  # CG height above ground
    wheel_height_ft: float  # lowest main-wheel contact point above ground
    sink_rate_fps: float  # −dh/dt of the CG, positive down
    ground_speed_fps: float
    # propulsion, controls, mass
    thrust_lbf: float
    throttle_norm: float  # 0..1, as commanded to the engine
    elevator_deg: float  # surface position, + trailing edge down
    flaps_deg: float
    mass_slug: float
    # ground contact: weight on wheels
    main_contact: bool
    nose_contact: bool
    other_contact: bool  # tail skid, wing tips, structure

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha_rad)

    @property
    def theta_deg(self) -> float:
        return math.degrees(self.theta_rad)

    @property
    def gamma_deg(self) -> float:
        return math.degrees(self.gamma_rad)

    @property
    def phi_deg(self) -> float:
        return math.degrees(self.phi_rad)

    @property
    def any_contact(self) -> bool:
        return self.main_contact or self.nose_contact or self.other_contact

    def is_finite(self) -> bool:
        # a NaN or inf anywhere makes the sum non-finite (inf - inf is NaN); _float_values reads the
        # float fields as one tuple in one C call (the judge asks this at every law step)
        return math.isfinite(sum(_float_values(self)))


STATE_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(AircraftState))
_FLOAT_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(AircraftState) if f.type == "float")
_float_values = attrgetter(*_FLOAT_FIELDS)
#: A state's fields in STATE_COLUMNS order, as one tuple (one C call): a history row
state_values = attrgetter(*STATE_COLUMNS)


def fast_constructor(cls, name: str, *, from_row: bool = False):
    """``cls(...)`` for a frozen, slotted dataclass at a fraction of the cost, for the hot path: a function
    ``name`` with the parameters of the dataclass's ``__init__`` (the same names, order and defaults) that
    builds the very same frozen object (equal, same hash, same repr) and runs its ``__post_init__`` check.
    ``from_row``: the function takes one tuple instead, every field's value in field order (``cls(*row)``;
    no defaults), unpacked into the slots in one step.

    A frozen dataclass's ``__init__`` stores each field through ``object.__setattr__`` (≈ 0.2–0.3 µs a
    field here, ~8 µs for AircraftState's 30); plain slot stores on a mutable twin (the same slots in the
    same order, nothing else) are several times cheaper, and Python allows ``__class__`` assignment between
    classes with the same slot layout. The source is generated from the dataclass's own field names (so it
    cannot fall out of step with the fields), the way dataclasses generates ``__init__``.
    """
    fs = fields(cls)
    if any(f.default_factory is not MISSING for f in fs):
        raise TypeError(f"{cls.__name__}: fields with a default_factory are not supported")
    names = tuple(f.name for f in fs)
    if tuple(getattr(cls, "__slots__", ())) != names:
        raise TypeError(f"{cls.__name__}: a slotted dataclass (slots=True) is needed")
    twin = type(f"_{cls.__name__}Builder", (), {"__slots__": names, "__doc__": f"Mutable twin of {cls.__name__}."})
    params = ", ".join(f.name if f.default is MISSING else f"{f.name}=_default_{f.name}" for f in fs)
    stores = ("".join(f"    _obj.{n} = {n}\n" for n in names) if not from_row else
              f"    ({', '.join(f'_obj.{n}' for n in names)},) = _row\n")  # (a wrong length: ValueError)
    source = (f"def {name}({'_row' if from_row else params}):\n"
              + "    _obj = _new(_twin)\n"
              + stores
              + "    _obj.__class__ = _cls\n"
              + ("    _post_init(_obj)\n" if hasattr(cls, "__post_init__") else "")
              + "    return _obj\n")
    namespace = {"__name__": __name__, "_new": object.__new__, "_twin": twin, "_cls": cls,
                 "_post_init": getattr(cls, "__post_init__", None),
                 **{f"_default_{f.name}": f.default for f in fs if f.default is not MISSING}}
    exec(source, namespace)  # source built from the dataclass's own field names only
    return namespace[name]


make_state = fast_constructor(AircraftState, "make_state")
make_state.__doc__ = """``AircraftState(*values)`` (positional, in STATE_COLUMNS order) at a fraction of the cost:
    the same frozen object (equal, same hash, same repr), built as its mutable twin and then given its
    class. For the plants' hot path; anywhere else call ``AircraftState(...)``."""

make_state_from_row = fast_constructor(AircraftState, "make_state_from_row", from_row=True)
make_state_from_row.__doc__ = """``AircraftState(*row)`` from one tuple of every field's value in STATE_COLUMNS order: the
    same object as :func:`make_state`'s, for a plant that keeps the row (the loop's history row, see
    ``state_row()`` in landing.loop)."""


@dataclass(frozen=True, slots=True)
class LandingTarget:
    """Where the law must put the wheels down: a point on the initial track."""

    downrange_ft: float  # touchdown point, along the initial track from the start
    field_elevation_ft: float = 0.0  # ground elevation (flat terrain), ft above sea level
