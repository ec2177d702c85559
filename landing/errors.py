"""Refusing bad input where it enters: one error type, one line per refusal."""

from __future__ import annotations

import math


class InputError(Exception):
    """Bad input: names the field, the value given and what is allowed.

    ``str(err)`` is the one line the CLI prints before exiting with code 2.
    """

    def __init__(self, field: str, value, allowed: str):
        self.field, self.value, self.allowed = field, value, allowed
        super().__init__(f"{field}: {value!r} is not allowed; expected {allowed}")


def finite(field: str, value, *, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as a float if it is finite and inside the bounds, else raise InputError."""
    lo_txt = "" if lo is None else (f"> {lo:g}" if lo_open else f">= {lo:g}")
    hi_txt = "" if hi is None else (f"< {hi:g}" if hi_open else f"<= {hi:g}")
    allowed = "a finite number" + (" " + " and ".join(t for t in (lo_txt, hi_txt) if t) if (lo_txt or hi_txt) else "")
    try:
        v = float(value)
    except (TypeError, ValueError):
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
    if value not in allowed:
        raise InputError(field, value, "one of " + ", ".join(f"{a:g}" if isinstance(a, float) else str(a) for a in allowed))
    return value
