"""Refusing bad input where it enters, and the typed failures a run can end with.

- :class:`InputError` — bad input: one line naming the field, the value and what is allowed (the CLI
  prints it and exits with code 2);
- :class:`Unreachable` — a target refused before flight, with the reason (outcome ``unreachable``);
- :class:`LawFailure` — a law cannot produce a finite command (outcome ``law-failure``, the message is the
  recorded reason); laws raise it or a subclass of it (e.g. ``guidance.sdre.SDRESolveError``);
- :class:`PlantFailure` — a plant cannot go on (JSBSim's ``run()`` failed, its state went non-finite;
  outcome ``error``), or cannot start (:class:`TrimFailure`: outcome ``unreachable``).

Anything else raised during a run is a bug of ours: the run ends as outcome ``error`` naming the exception
and the file and line it came from (never ``crash``: that outcome is kept for aircraft that really crashed).
"""

from __future__ import annotations

import math


class InputError(Exception):
    """Bad input: names the field, the value given and what is allowed.

    ``str(err)`` is the one line the CLI prints before exiting with code 2.
    """

    def __init__(self, field: str, value, allowed: str):
        self.field, self.value, self.allowed = field, value, allowed
        super().__init__(f"{field}: {value!r} is not allowed; expected {allowed}")

    def __reduce__(self):  # (pickled, as from a worker process, with its three arguments: Exception's has one)
        return type(self), (self.field, self.value, self.allowed)


class Unreachable(Exception):
    """The target cannot be reached; ``reason`` says why and gives the reachable range."""

    def __init__(self, reason: str, reachable_ft: tuple[float, float] | None = None):
        super().__init__(reason)
        self.reason = reason
        self.reachable_ft = reachable_ft


class LawFailure(RuntimeError):
    """A law cannot produce a finite command; the message is the recorded reason."""


class PlantFailure(RuntimeError):
    """A plant cannot go on (or cannot start); the message is the recorded reason."""


class TrimFailure(PlantFailure):
    """The plant cannot trim the requested start condition (the run is refused before flight)."""


def finite(field: str, value, *, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as a float if it is finite and inside the bounds, else raise InputError."""
    lo_txt = "" if lo is None else (f"> {lo:g}" if lo_open else f">= {lo:g}")
    hi_txt = "" if hi is None else (f"< {hi:g}" if hi_open else f"<= {hi:g}")
    allowed = "a finite number" + (" " + " and ".join(t for t in (lo_txt, hi_txt) if t) if (lo_txt or hi_txt) else "")
    if isinstance(value, bool):
        raise InputError(field, value, allowed)
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(field, value, allowed) from None
    if not math.isfinite(v):
        raise InputError(field, value, allowed)
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise InputError(field, value, allowed)
    if hi is not None and (v >= hi if hi_open else v > hi):
        raise InputError(field, value, allowed)
    return v


def choice(field: str, value, allowed: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``allowed``, else raise InputError."""
    try:
        ok = value in allowed
    except TypeError:  # an unhashable or incomparable value
        ok = False
    if not ok:
        raise InputError(field, value, "one of " + ", ".join(f"{a:g}" if isinstance(a, float) else str(a) for a in allowed))
    return value
