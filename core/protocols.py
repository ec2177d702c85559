"""What a plant and a law are to the loop (``landing.loop.fly``), as typing protocols.

A **law** is a plain object; the loop calls ``reset`` once, then ``update`` at the law's own rate, and holds
the returned :class:`~core.state.Command` (zero-order hold) until the next call. Laws never see a plant
(they never import JSBSim): the same law flies the papers' design model and JSBSim's aircraft.

``internals()`` names carry units or are the paper's symbols (``sigma``, ``phi_hat``); values are finite
floats. A law whose internals always have the same names may give ``internals_names`` (a tuple) and
``internals_values()`` (their values in that order, a 1-D float64 array; the loop copies it at once) so the
loop records them as rows of floats. A law may keep ``events``, a list of ``(t_s, text)`` it appends to (what it
found and what it will do about it: a trim with no mains-first landing, say); the loop passes them on like the
plant's, each marked ``law: ``. A law that fails numerically raises :class:`~core.errors.LawFailure`
(or a subclass) with the reason; the loop ends the run as ``law-failure`` and writes nothing more into the
plant.

A **plant** integrates at its own ``dt_s``. ``state()`` reads the current state (the loop calls it at the
law's steps and after each ``advance``); ``command(cmd)`` holds a law's command (the plant's impairments act
on it: :mod:`aircraft.impairments`); ``advance(n)`` runs up to n steps and stops early after a step that
ends with ground contact, returning the steps taken; ``events`` is a list of ``(t_s, text)`` the plant
appends to (impairment onsets, trim notes); ``stats()`` gives run totals; ``close()`` releases it.
A plant that cannot go on raises :class:`~core.errors.PlantFailure`.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from core.state import AircraftState, Command, LandingTarget


class Law(Protocol):
    name: str
    rate_hz: float

    def reset(self, state: AircraftState, target: LandingTarget) -> None: ...

    def update(self, t_s: float, state: AircraftState) -> Command: ...

    def internals(self) -> dict[str, float]: ...

    def stats(self) -> dict[str, float]: ...


class FixedInternalsLaw(Law, Protocol):
    """A law whose internals always have the same names (the loop then records them as float rows)."""

    internals_names: tuple[str, ...]

    def internals_values(self) -> np.ndarray: ...


class Plant(Protocol):
    name: str
    dt_s: float
    events: list[tuple[float, str]]

    def state(self) -> AircraftState: ...

    def command(self, cmd: Command) -> None: ...

    def advance(self, n: int) -> int: ...

    def stats(self) -> dict[str, float]: ...

    def close(self) -> None: ...
