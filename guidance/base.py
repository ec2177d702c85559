"""What every longitudinal law exchanges with the loop.

A law is a plain object; the loop calls ``reset`` once, then ``update`` at the law's
own rate and holds the returned :class:`Command` (zero-order hold) until the next
call. Laws never import JSBSim: the same law flies the papers' design model and
JSBSim's c182/c172p.

Protocol::

    class MyLaw:
        name = "mylaw"
        rate_hz = 10.0                      # the loop runs update() at this rate
        def reset(self, state: AircraftState, target: LandingTarget) -> None: ...
        def update(self, t_s: float, state: AircraftState) -> Command: ...
        def internals(self) -> dict[str, float]: ...   # law variables for history/telemetry
        def stats(self) -> dict[str, float]: ...       # run totals (e.g. riccati_fallbacks)

``internals()`` names carry units or are the paper's symbols (``sigma``, ``phi_hat``);
values must be finite floats. A law whose internals always have the same names may also give
``internals_names`` (a tuple of them) and ``internals_values()`` (their values in that order as a 1-D
float64 numpy array, so that ``internals() == dict(zip(internals_names, internals_values().tolist()))``;
the loop copies it at once, so it may be the law's own buffer): the loop then records each update's
internals as one row of floats instead of a dict (what the history becomes is the same).

A law that fails numerically raises :class:`LawFailure` with a reason; the loop ends the run as
``crash`` with that reason and writes nothing into the plant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from landing.state import AircraftState, LandingTarget, fast_constructor


class LawFailure(RuntimeError):
    """A law cannot produce a finite command; the message is the recorded reason."""


@dataclass(frozen=True, slots=True)
class Command:
    """Longitudinal command; ``None`` leaves that control where it is.

    elevator_deg: surface angle, + trailing edge down (c182 range −28…+23).
    throttle_norm: 0…1.
    thrust_lbf: thrust request; the plant's own inner loop maps it to throttle
        (used by thrust-only laws; exclusive with throttle_norm).
    flaps_deg: flap setting 0…30 (c182/c172p detents 0, 10, 20, 30).
    """

    elevator_deg: float | None = None
    throttle_norm: float | None = None
    thrust_lbf: float | None = None
    flaps_deg: float | None = None

    def __post_init__(self):
        e, t, f, d = self.elevator_deg, self.throttle_norm, self.thrust_lbf, self.flaps_deg
        # (one expression for the common case: this runs once per law update)
        if not ((e is None or math.isfinite(e)) and (t is None or math.isfinite(t))
                and (f is None or math.isfinite(f)) and (d is None or math.isfinite(d))):
            for name, v in (("elevator_deg", e), ("throttle_norm", t), ("thrust_lbf", f), ("flaps_deg", d)):
                if v is not None and not math.isfinite(v):
                    raise LawFailure(f"law produced non-finite {name}={v}")
        if t is not None and f is not None:
            raise LawFailure("command sets both throttle_norm and thrust_lbf")


make_command = fast_constructor(Command, "make_command")
make_command.__doc__ = """``Command(...)`` at under half the cost, for a law's hot path (it runs at every update): the
    same frozen object, refused by the same check (:class:`LawFailure` for a non-finite value or for throttle
    and thrust both set); :func:`landing.state.fast_constructor`."""


class LongitudinalLaw(Protocol):
    name: str
    rate_hz: float

    def reset(self, state: AircraftState, target: LandingTarget) -> None: ...

    def update(self, t_s: float, state: AircraftState) -> Command: ...

    def internals(self) -> dict[str, float]: ...

    def stats(self) -> dict[str, float]: ...
