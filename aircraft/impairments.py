"""Impairments: faults that hold on the controls whatever a law commands.

Every control a plant writes is one of :data:`CONTROLS`. An impairment is one class that says which of
them it holds (``holds``), how (``apply``: it overrides them on the :class:`ControlSet` the plant is about to
write, from its onset on), what it is called (``label``) and how it is written on the command line and in
campaign files (``kind`` and ``syntax``; :func:`parse_impairment`). Both plants (JSBSim and the design model)
apply the same objects, so a law sees the same fault on either; a plant counts the commands an impairment
refused, by control. A new impairment is a new class added to :data:`IMPAIRMENTS`.

- :class:`EngineCut` (``engine-out``) holds the throttle: mixture 0 (idle cut-off), magnetos off, throttle 0.
  On JSBSim's piston engine ``propulsion/engine/set-running = 0`` is not enough: the windmilling propeller
  restarts it; fuel and ignition off stop it (thrust ≈ 0, propeller stopped within ~10 s).
- :class:`ElevatorStuck` (``elevator-stuck:DEG``) holds the elevator: the surface frozen at DEG (+ trailing
  edge down), pitch trim zeroed; ``elevator-stuck:hold`` freezes it wherever the surface is at the onset (a
  jam): the plant latches the angle then (:func:`latch_due`), and no law is told it.
- :class:`AileronStuck` (``aileron-stuck:DEG``) holds the aileron: the surface frozen at DEG (+ rolls right),
  roll trim zeroed; the plant's lateral hold then banks with the rudder alone.
- :class:`FlapsStuck` (``flaps-stuck:DEG``) holds the flaps at DEG.

Each may start later than the flight: ``KIND[:ARG]@ONSET_S``. An impairment that holds a control where it is
at its onset (``latched``) is completed by the plant at that moment from the surfaces it measures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Protocol

from core.errors import InputError, PlantFailure, finite

#: the controls a plant writes
CONTROLS = ("elevator", "throttle", "aileron", "rudder", "flaps")


@dataclass
class ControlSet:
    """The controls a plant applies on the next step, in physical units (angles in degrees; the plant's
    actuators map them onto JSBSim's command inputs through the aircraft's control ranges)."""

    elevator_deg: float = 0.0  # + trailing edge down
    pitch_trim_norm: float = 0.0
    throttle_norm: float = 0.0
    thrust_lbf_request: float | None = None  # a thrust-only law's request; the plant's inner loop maps it to throttle
    mixture_norm: float = 1.0
    magnetos: int = 3
    aileron_deg: float = 0.0  # + rolls right
    roll_trim_norm: float = 0.0
    rudder_norm: float = 0.0  # + yaws the nose left (JSBSim's c182/c172p)
    flaps_deg: float = 0.0

    def copy_to(self, other: ControlSet) -> None:
        """Every field into ``other`` (a plant keeps one resolved set and refills it)."""
        other.__dict__.update(self.__dict__)


class Impairment(Protocol):
    """What an impairment is (module docstring)."""

    kind: ClassVar[str]  # its name on the command line: "engine-out", "elevator-stuck", ...
    syntax: ClassVar[str]  # how it is written, for help and refusals
    holds: ClassVar[tuple[str, ...]]  # the controls it holds (a subset of CONTROLS)
    onset_s: float
    hold: bool  # to be latched by the plant at its onset (:meth:`latched`)

    @property
    def label(self) -> str: ...

    def active(self, t_s: float) -> bool: ...

    def apply(self, controls: ControlSet, t_s: float) -> None: ...

    def check(self, spec) -> None: ...

    def latched(self, surfaces: dict) -> Impairment: ...

    @classmethod
    def parse(cls, arg: str | None, onset_s: float, text: str) -> Impairment: ...


def _onset(self) -> None:
    finite("impairment onset_s", self.onset_s, lo=0.0)


def _angle(text: str, arg: str | None, kind_syntax: str) -> float:
    if arg is None or arg == "":
        raise InputError("--impairment", text, kind_syntax)
    try:
        v = float(arg)
    except ValueError:
        raise InputError("--impairment", text, kind_syntax) from None
    if not math.isfinite(v):
        raise InputError("--impairment", text, kind_syntax)
    return v


class _Timed:
    """Onset handling shared by the impairments (each is a frozen dataclass with ``onset_s``)."""

    onset_s: float
    hold: ClassVar[bool] = False  # (overridden by an impairment that is completed at its onset)

    def active(self, t_s: float) -> bool:
        return t_s >= self.onset_s

    @property
    def label(self) -> str:
        return self.kind if self._arg() is None else f"{self.kind}:{self._arg()}"

    def _arg(self) -> str | None:
        return None

    def check(self, spec) -> None:
        """Refuse (InputError) what ``spec``'s aircraft cannot have (an angle beyond its surface's travel)."""

    def latched(self, surfaces: dict) -> Impairment:
        """This impairment completed at its onset from the ``surfaces`` the plant measures then
        ({"elevator_deg": ...}); itself if it needs nothing."""
        return self


@dataclass(frozen=True)
class EngineCut(_Timed):
    onset_s: float = 0.0

    kind: ClassVar[str] = "engine-out"
    syntax: ClassVar[str] = "engine-out"
    holds: ClassVar[tuple[str, ...]] = ("throttle",)

    def __post_init__(self):
        _onset(self)

    def apply(self, controls: ControlSet, t_s: float) -> None:
        """Fuel and ignition off, throttle closed, from onset on."""
        if t_s < self.onset_s:
            return
        controls.throttle_norm = 0.0
        controls.thrust_lbf_request = None
        controls.mixture_norm = 0.0
        controls.magnetos = 0

    @classmethod
    def parse(cls, arg, onset_s, text):
        if arg is not None:
            raise InputError("--impairment", text, "engine-out takes no argument")
        return cls(onset_s=onset_s)


@dataclass(frozen=True)
class ElevatorStuck(_Timed):
    """The elevator frozen at ``angle_deg``, or (``angle_deg`` None: ``hold``) wherever it is at the onset."""

    angle_deg: float | None
    onset_s: float = 0.0

    kind: ClassVar[str] = "elevator-stuck"
    syntax: ClassVar[str] = ("elevator-stuck:DEG (the surface angle, + trailing edge down) or elevator-stuck:hold "
                             "(frozen where it is at the onset)")
    holds: ClassVar[tuple[str, ...]] = ("elevator",)

    def __post_init__(self):
        if self.angle_deg is not None:
            finite("elevator-stuck angle_deg", self.angle_deg)
        _onset(self)

    @property
    def hold(self) -> bool:
        """Frozen where it is at the onset, the angle not known yet."""
        return self.angle_deg is None

    def _arg(self):
        return "hold" if self.angle_deg is None else f"{self.angle_deg:+g}"

    def apply(self, controls: ControlSet, t_s: float) -> None:
        if t_s < self.onset_s or self.angle_deg is None:  # (a hold is latched by the plant at its onset)
            return
        controls.elevator_deg = self.angle_deg
        controls.pitch_trim_norm = 0.0

    def check(self, spec) -> None:
        if self.angle_deg is not None:
            spec.check_elevator_deg(f"--impairment {self.label}", self.angle_deg)

    def latched(self, surfaces: dict) -> ElevatorStuck:
        if self.angle_deg is not None:
            return self
        angle = surfaces.get("elevator_deg", math.nan)
        if not math.isfinite(angle):  # (the plant's state gone non-finite: the plant cannot go on)
            raise PlantFailure(f"elevator-stuck:hold: no finite elevator angle to hold at its onset ({angle!r})")
        return ElevatorStuck(angle_deg=float(angle), onset_s=self.onset_s)

    @classmethod
    def parse(cls, arg, onset_s, text):
        if arg == "hold":
            return cls(angle_deg=None, onset_s=onset_s)
        return cls(angle_deg=_angle(text, arg, cls.syntax), onset_s=onset_s)


@dataclass(frozen=True)
class AileronStuck(_Timed):
    angle_deg: float
    onset_s: float = 0.0

    kind: ClassVar[str] = "aileron-stuck"
    syntax: ClassVar[str] = "aileron-stuck:DEG (the surface angle, + rolls right)"
    holds: ClassVar[tuple[str, ...]] = ("aileron",)

    def __post_init__(self):
        finite("aileron-stuck angle_deg", self.angle_deg)
        _onset(self)

    def _arg(self):
        return f"{self.angle_deg:+g}"

    def apply(self, controls: ControlSet, t_s: float) -> None:
        if t_s < self.onset_s:
            return
        controls.aileron_deg = self.angle_deg
        controls.roll_trim_norm = 0.0

    def check(self, spec) -> None:
        lo, hi = spec.controls.aileron_deg
        if not lo <= self.angle_deg <= hi:
            raise InputError(f"--impairment {self.label}", self.angle_deg,
                             f"an aileron angle in {lo:g}..{hi:g} deg on the {spec.name}")

    @classmethod
    def parse(cls, arg, onset_s, text):
        return cls(angle_deg=_angle(text, arg, cls.syntax), onset_s=onset_s)


@dataclass(frozen=True)
class FlapsStuck(_Timed):
    angle_deg: float
    onset_s: float = 0.0

    kind: ClassVar[str] = "flaps-stuck"
    syntax: ClassVar[str] = "flaps-stuck:DEG (the flap angle)"
    holds: ClassVar[tuple[str, ...]] = ("flaps",)

    def __post_init__(self):
        finite("flaps-stuck angle_deg", self.angle_deg)
        _onset(self)

    def _arg(self):
        return f"{self.angle_deg:g}"

    def apply(self, controls: ControlSet, t_s: float) -> None:
        if t_s < self.onset_s:
            return
        controls.flaps_deg = self.angle_deg

    def check(self, spec) -> None:
        full = spec.controls.flap_full_deg
        if not 0.0 <= self.angle_deg <= full:
            raise InputError(f"--impairment {self.label}", self.angle_deg, f"a flap angle in 0..{full:g} deg on the {spec.name}")

    @classmethod
    def parse(cls, arg, onset_s, text):
        return cls(angle_deg=_angle(text, arg, cls.syntax), onset_s=onset_s)


#: every impairment, by its name on the command line
IMPAIRMENTS: dict[str, type] = {c.kind: c for c in (EngineCut, ElevatorStuck, AileronStuck, FlapsStuck)}
IMPAIRMENT_SYNTAX = ("; ".join(c.syntax for c in IMPAIRMENTS.values())
                     + "; each optionally @ONSET_S (seconds after the start)")


def parse_impairment(text: str):
    """``engine-out``, ``elevator-stuck:+2``, ``flaps-stuck:10@30`` ... into an impairment (InputError if not)."""
    spec, at, onset = str(text).strip().partition("@")
    onset_s = 0.0
    if at:
        try:
            onset_s = float(onset)
        except ValueError:
            onset_s = math.nan
        if not (math.isfinite(onset_s) and onset_s >= 0.0):
            raise InputError("--impairment", text, "an onset in seconds >= 0 after '@', e.g. engine-out@30")
    kind, colon, arg = spec.partition(":")
    cls = IMPAIRMENTS.get(kind)
    if cls is None:
        raise InputError("--impairment", text, IMPAIRMENT_SYNTAX)
    return cls.parse(arg if colon else None, onset_s, text)


def check_impairments(impairments, spec) -> None:
    """Refuse a set of impairments that cannot be: one the aircraft cannot have (its ``check``), or two
    that hold the same control (which would win is not a fault)."""
    held: dict[str, str] = {}
    for imp in impairments:
        imp.check(spec)
        for c in imp.holds:
            if c in held:
                raise InputError("impairments", [i.label for i in impairments],
                                 f"at most one impairment holding the {c} ({held[c]} and {imp.label} both do)")
            held[c] = imp.label


def latch_due(impairments: tuple, t_s: float, surfaces) -> tuple[tuple, list[str]]:
    """The impairments with those active at ``t_s`` latched (:meth:`latched`) from the surfaces now:
    ``surfaces()`` gives them (called only if one is due); and the events of the latching."""
    due = [k for k, imp in enumerate(impairments) if imp.hold and imp.active(t_s)]
    if not due:
        return impairments, []
    now = surfaces()
    out, events = list(impairments), []
    for k in due:
        out[k] = impairments[k].latched(now)
        events.append(f"{impairments[k].label}: frozen where it was at the onset ({out[k].label})")
    return tuple(out), events


def holds(impairments, control: str) -> bool:
    """Whether any of ``impairments`` holds ``control`` (at some time of the flight)."""
    return any(control in imp.holds for imp in impairments)


#: the controls a law commands (the aileron and rudder are the plant's own lateral hold's)
COMMANDED = ("elevator", "throttle", "flaps")


def refused(impairments, cmd, t_s: float) -> list[str]:
    """The controls a law's command ``cmd`` tries to move that an impairment active at ``t_s`` holds: an
    elevator or flap angle given, power asked (a throttle or thrust above zero). A plant counts them."""
    out = []
    for imp in impairments:
        if t_s >= imp.onset_s:
            held = imp.holds
            if cmd.elevator_deg is not None and "elevator" in held:
                out.append("elevator")
            if (cmd.throttle_norm or cmd.thrust_lbf) and "throttle" in held:
                out.append("throttle")
            if cmd.flaps_deg is not None and "flaps" in held:
                out.append("flaps")
    return out
