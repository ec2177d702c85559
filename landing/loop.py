"""The one loop: a plant, a law, a judge and optional sinks, at their own rates.

The plant integrates at its own ``dt_s`` (JSBSim default 1/120 s); the law runs at
``law.rate_hz`` (default 10 Hz, the papers' 0.1 s) and its command is held between
calls (zero-order hold). Ground contact is checked every plant step, the flight
envelope at the law's rate. Scheduling counts plant steps, so float drift never
adds or drops a law call. The flight ends ``bounce_window_s`` after the first
contact, at the time limit, or when the judge or the law ends it.

Plants and laws are what :mod:`core.protocols` says. A law's typed failure (:class:`core.errors.LawFailure`)
ends the run as ``law-failure`` with its reason; a plant's (:class:`core.errors.PlantFailure`) and any other
exception — a bug of ours — as ``error``, the reason naming the exception and the file and line it came
from. Nothing is written into the plant after a failure.

Sinks (telemetry, live plots) are objects with any of ``on_start(state)``,
``on_step(state, command, internals)``, ``on_event(t_s, text)``,
``on_end(result)``; they are called only if given, so a loop without sinks costs
nothing extra. Laws never see the plant; sinks never see the law.
"""

from __future__ import annotations

import math
import struct
import traceback
from dataclasses import dataclass, field
from array import array
from itertools import chain
from operator import itemgetter, methodcaller
from pathlib import Path

import numpy as np

from aircraft.spec import Limits
from core.errors import LawFailure, PlantFailure
from core.files import write_columns_csv
from core.state import STATE_COLUMNS, Command, LandingTarget
from landing.judge import TouchdownJudge, TouchdownReport

COMMAND_COLUMNS = ("cmd_elevator_deg", "cmd_throttle_norm", "cmd_thrust_lbf", "cmd_flaps_deg")

#: A row's values as native doubles (bools as 0.0 / 1.0; every bit of a float kept, NaN too), for
#: ``array('d').frombytes``: one C call converts the row (``array.extend`` takes a tuple item by item:
#: 2.2 µs for a state row here against 0.5 µs packed, issue 9)
_pack_state_row = struct.Struct(f"{len(STATE_COLUMNS)}d").pack
_pack_command_row = struct.Struct(f"{len(COMMAND_COLUMNS)}d").pack


@dataclass(frozen=True)
class FlightResult:
    """A flight: time history (unit-suffixed columns), touchdown report, law and plant statistics."""

    history: dict[str, np.ndarray]
    touchdown: TouchdownReport
    law_stats: dict[str, float] = field(default_factory=dict)
    plant_stats: dict[str, float] = field(default_factory=dict)
    events: tuple[tuple[float, str], ...] = ()

    @property
    def outcome(self) -> str:
        return self.touchdown.outcome

    def column(self, name: str) -> np.ndarray:
        return self.history[name]

    def write_csv(self, path: Path) -> None:
        """Write the time history as CSV, atomically (temp file in the same directory, then rename)."""
        write_columns_csv(path, self.history)


def describe(err: BaseException) -> str:
    """An exception in one line: its type, its message and where it was raised (file:line, innermost frame)."""
    tb = traceback.extract_tb(err.__traceback__)
    where = f" ({Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
    return f"{type(err).__name__}: {err}{where}"


def _failure(err: Exception, what: str) -> tuple[str, str]:
    """(outcome, reason) of an exception raised by the law or the plant during a run."""
    if isinstance(err, LawFailure):
        return "law-failure", f"{what}: {err}"
    if isinstance(err, PlantFailure):
        return "error", f"{what}: {err}"
    return "error", f"{what}: {describe(err)}"


def _call(sinks, method, *args):
    for s in sinks:
        f = getattr(s, method, None)
        if f is not None:
            f(*args)


def fly(plant, law, target: LandingTarget, limits: Limits, *, t_max_s: float = 1200.0,
        bounce_window_s: float = 2.0, sinks: tuple = (), approach_kcas=None) -> FlightResult:
    """Fly ``law`` on ``plant`` to ``target`` until touchdown (+ bounce window) or ``t_max_s``; ``approach_kcas``
    (flap angle → V_app) lets the judge check the approach's speed (:class:`landing.judge.TouchdownJudge`)."""
    dt = plant.dt_s
    law_every = max(1, round(1.0 / (law.rate_hz * dt)))
    n_max = int(math.floor(t_max_s / dt + 0.5))  # half-step guard against float drift
    judge = TouchdownJudge(target, limits, approach_kcas=approach_kcas, bounce_window_s=bounce_window_s)

    # the history: state and command rows flat in float arrays (STATE_COLUMNS, COMMAND_COLUMNS values a
    # law step; each row packed to doubles as it is added, not all at the end), the law's internals
    rows, cmd_rows = array("d"), array("d")
    internals_rows: list[dict] = []
    cmd_row = _NO_COMMAND  # the last command row (held values)
    events: list[tuple[float, str]] = []
    n_events_seen = 0

    state = plant.state()
    try:
        law.reset(state, target)
    except Exception as err:  # a typed failure or a bug of ours: a recorded outcome, never a traceback
        judge.fail(*_failure(err, "law at start"), state)
        return _finish(judge, state, False, [], [], [], [], law, plant, sinks)
    _call(sinks, "on_start", state)
    command = Command()
    timed_out = False
    step = 0
    touched = False  # judge.touched_down, kept in a local (it changes only in observe_contact)
    # the per-step calls bound once (this loop is the hot path)
    advance, read_state, command_plant = plant.advance, plant.state, plant.command
    update, internals_of, observe_flight = law.update, law.internals, judge.observe_flight
    add_row, add_internals, add_cmd_row = rows.frombytes, internals_rows.append, cmd_rows.frombytes
    # a law with fixed internals (core.protocols): its values a row of floats, flat like the state rows
    internals_names = getattr(law, "internals_names", None)
    fixed = internals_names is not None
    if fixed:
        internals_names = tuple(internals_names)
        probe = law.internals_values()  # (core.protocols: a float64 array of one value a name, copied by its bytes)
        if not (isinstance(probe, np.ndarray) and probe.dtype == np.float64 and probe.shape == (len(internals_names),)):
            raise TypeError(f"{type(law).__name__}.internals_values() must give a float64 array of "
                            f"{len(internals_names)} values (one a name of internals_names), got {probe!r}")
        internals_rows = array("d")
        internals_of, add_internals = law.internals_values, internals_rows.frombytes
    law_events = getattr(law, "events", None)  # (optional: (t_s, text) the law states, tagged LAW_EVENT here)
    n_law_events = 0
    while True:
        if not touched and step % law_every == 0:
            if observe_flight(state, math.isfinite(sum(state))):  # (finite=, given positionally)
                break
            try:
                command = update(state.time_s, state)
                command_plant(command)
            except Exception as err:  # a typed failure or a bug of ours: a recorded outcome, never a traceback
                judge.fail(*_failure(err, f"at t = {state.time_s:.2f} s"), state)
                break
            internals = internals_of()
            add_row(_pack_state_row(*state))
            add_internals(internals.tobytes() if fixed else internals)  # (a float64 array: its bytes, one copy)
            cmd_row = _command_row(command, cmd_row)
            add_cmd_row(_pack_command_row(*cmd_row))
            if sinks:
                _call(sinks, "on_step", state, command,
                      dict(zip(internals_names, internals.tolist())) if fixed else internals)
            if law_events and len(law_events) > n_law_events:
                for t_ev, text in law_events[n_law_events:]:
                    events.append((t_ev, LAW_EVENT + text))
                    _call(sinks, "on_event", t_ev, LAW_EVENT + text)
                n_law_events = len(law_events)
        if step >= n_max:
            timed_out = True
            break
        # in flight, run to the next law step in one call (the plant stops early at a contact);
        # after the first contact, one step at a time to watch for a bounce
        if touched:
            n = 1
        else:  # min(law_every - step % law_every, n_max - step), written out
            n = law_every - step % law_every
            if n_max - step < n:
                n = n_max - step
        try:
            step += advance(n)
        except Exception as err:  # the plant cannot go on (PlantFailure) or a bug of ours
            judge.fail(*_failure(err, "plant"), state)
            break
        state = read_state()
        if len(plant.events) > n_events_seen:
            for ev in plant.events[n_events_seen:]:
                events.append(ev)
                _call(sinks, "on_event", *ev)
            n_events_seen = len(plant.events)
        if touched or state.main_contact or state.nose_contact or state.other_contact:  # state.any_contact
            done = judge.observe_contact(state)
            if not touched and judge.touched_down:
                touched = True
                # record the contact state itself as the last row of the flight history
                add_row(_pack_state_row(*state))
                add_internals(internals_of().tobytes() if fixed else internals_of())
                add_cmd_row(_pack_command_row(*_command_row(command, cmd_row)))
            if done:
                break

    return _finish(judge, state, timed_out, rows, internals_rows, cmd_rows, events, law, plant, sinks,
                   internals_names)


#: the prefix of the events a law states (the report shows them as notes)
LAW_EVENT = "law: "


def _finish(judge, state, timed_out, rows, internals_rows, cmd_rows, events, law, plant, sinks,
            internals_names=None) -> FlightResult:
    report = judge.report(state, timed_out=timed_out)
    for ev in _touchdown_events(report):
        events.append(ev)
        _call(sinks, "on_event", *ev)
    history = _history(rows, internals_rows, cmd_rows, internals_names)
    result = FlightResult(history=history, touchdown=report, law_stats=dict(law.stats()),
                          plant_stats=dict(plant.stats()), events=tuple(events))
    _call(sinks, "on_end", result)
    return result


_NO_COMMAND = (math.nan,) * len(COMMAND_COLUMNS)


def _command_row(command: Command, previous: tuple) -> tuple:
    """Held command values (the ``previous`` row's value when a field is None), in COMMAND_COLUMNS order
    (as given: the history's float array converts them)."""
    e0, t0, f0, d0 = previous
    e, t, f, d = command.elevator_deg, command.throttle_norm, command.thrust_lbf, command.flaps_deg
    return (e0 if e is None else e, t0 if t is None else t, f0 if f is None else f, d0 if d is None else d)


def _touchdown_events(report: TouchdownReport) -> list[tuple[float, str]]:
    t = report.flight_time_s
    if report.first_contact == "none":
        return [(t, f"{report.outcome}: {report.reason}"[:50])]
    return [(t, f"TD {report.outcome} {report.sink_rate_fps:.1f}fps {report.downrange_error_ft:+.0f}ft"[:50])]


def _history(rows, internals_rows, cmd_rows, internals_names=None) -> dict[str, np.ndarray]:
    """The flight history's columns from :func:`fly`'s flat state and command rows and its internals rows
    (each state and command column a view of one 2-D array of its rows, each law column an array).
    ``internals_names``: the law's fixed internals (core.protocols), whose rows are then flat floats too
    (``internals_rows`` an ``array('d')``); otherwise ``internals_rows`` is a list of dicts."""
    hist: dict[str, np.ndarray] = {}
    if rows:
        arr = np.frombuffer(rows, dtype=float).reshape(-1, len(STATE_COLUMNS))
        for j, name in enumerate(STATE_COLUMNS):
            hist[name] = arr[:, j]
        carr = np.frombuffer(cmd_rows, dtype=float).reshape(-1, len(COMMAND_COLUMNS))
        for j, name in enumerate(COMMAND_COLUMNS):
            hist[name] = carr[:, j]
        if internals_names is not None:
            if len(internals_rows) != len(arr) * len(internals_names):
                raise ValueError(f"the law's internals_values() gave {len(internals_rows)} values for {len(arr)} "
                                 f"updates of {len(internals_names)} internals_names")
            table = np.frombuffer(internals_rows, dtype=float).reshape(-1, len(internals_names))
            for j in sorted(range(len(internals_names)), key=internals_names.__getitem__):  # (the dict path's order)
                hist[f"law_{internals_names[j]}"] = table[:, j]
            return hist
        keys = sorted(set().union(*internals_rows))
        if keys and min(map(len, internals_rows)) == len(keys):  # (no row holds a key outside keys)
            # every row has every key (the common case): one C call a row, all rows' values into one array
            values = map(itemgetter(*keys), internals_rows)  # a tuple a row (the value itself for one key)
            table = np.fromiter(chain.from_iterable(values) if len(keys) > 1 else values, dtype=float,
                                count=len(internals_rows) * len(keys)).reshape(-1, len(keys))
            for j, k in enumerate(keys):
                hist[f"law_{k}"] = table[:, j]
        else:
            # a key missing from a row (a law that reports it only in some phases) is NaN there
            for k in keys:
                hist[f"law_{k}"] = np.fromiter(map(methodcaller("get", k, math.nan), internals_rows), dtype=float,
                                               count=len(internals_rows))
    else:
        for name in STATE_COLUMNS + COMMAND_COLUMNS:
            hist[name] = np.empty(0)
    return hist
