"""Issue 9 (b), (d) and the loop's share of (a): what the closed loop costs above bare JSBSim.

Run: ``OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/bench_loop.py [--repeats 3] [--out CSV]
[--laws baseline,sdre]``

Every figure is a ratio of two CPU times (``time.process_time``) taken in this run, each the minimum
over ``--repeats`` repetitions; each repetition runs every timed figure once, in an order rotated from one
repetition to the next, so a load change on the shared machine hits all alike and no figure always runs in
the same place.

- (b) ``fly()`` of the c182 engine-out landing (5000 ft → 45 kft) with a law, divided by bare JSBSim
  flying the same flight: an untimed run records every property write of the plant with its step;
  the bare run replays those writes at the same steps around ``FGFDMExec.run`` in a plain Python loop
  (checked: it ends in the same state, bit for bit). The timed flight is the law as the loop gets it
  (no timing wrapper: its ``process_time()`` calls would be the benchmark's cost); the law's own time
  comes from another flight of the same landing with the law wrapped (:class:`TimedLaw`). For
  comparison also the reference of
  ``bench_speed.py`` (``run()`` from the trimmed start with the controls held; that glide spirals in
  and JSBSim's state is NaN for most of its steps).
- loop share: (closed loop − bare − the law's own ``update``) / bare, i.e. everything the loop adds
  per step besides the law, in bare steps. This is the loop's part of (a) when the law is ``sdre``.
- floor of (a): the bare replay plus only what a law cannot do without, at the law's steps of the
  recorded flight: the state read (``state()``), then also the law's ``update`` on it (nothing of the
  loop's own work: no lateral hold, judge, history, control resolution). The replayed flight is the
  recorded one, so the law sees the same states and gives the same commands (checked). Whatever the
  loop around it costs comes on top, so a law whose floor is above 1.5 cannot meet (a) in this loop.
- (d) per-call costs in flight (a fresh trimmed plant, high above the ground): ``run()``,
  ``advance(12)`` per step, ``state()``, the lateral hold, ``contacts()``, the judge's check, each in
  µs and in bare steps.
"""

from __future__ import annotations

import argparse
import csv
import gc
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from aircraft.impairments import ElevatorStuck, EngineCut  # noqa: E402
from aircraft.jsbsim import properties as P  # noqa: E402
from core.files import atomic_path  # noqa: E402
from landing.judge import TouchdownJudge  # noqa: E402
from landing.laws import make_law  # noqa: E402
from landing.loop import fly  # noqa: E402
from landing.run import build_plant  # noqa: E402
from landing.scenario import Scenario  # noqa: E402


class TimedLaw:
    """Wraps a law and adds up the process time spent in its ``update`` (the law's own cost)."""

    def __init__(self, law, plant=None):
        self.law, self.cpu_s = law, 0.0
        self.name, self.rate_hz = law.name, law.rate_hz
        self._plant = plant  # given: each update's plant step and elevator command are logged (untimed runs)
        self.log: list[tuple[int, float | None]] = []
        if getattr(law, "internals_names", None) is not None:  # the loop's fixed-internals path, as for the law
            self.internals_names, self.internals_values = law.internals_names, law.internals_values

    def reset(self, state, target):
        self.cpu_s = 0.0
        self.law.reset(state, target)

    def update(self, t_s, state):
        if self._plant is not None:
            cmd = self.law.update(t_s, state)
            self.log.append((self._plant._steps, cmd.elevator_deg))
            return cmd
        t0 = time.process_time()
        try:
            return self.law.update(t_s, state)
        finally:
            self.cpu_s += time.process_time() - t0

    def internals(self):
        return self.law.internals()

    def stats(self):
        return self.law.stats()


def scenario(controller: str) -> Scenario:
    """The c182 engine-out landing 5000 ft → 45 kft (``sdre``: → 50 kft, as it refuses 45 kft); for
    ``sosm``, which flies on thrust alone, Paper II's case 2 (elevator stuck at −2°, 4000 ft → 100 kft)."""
    if controller == "sdre-path":  # issue 19: the 3-D path with turns, to a runway abeam at 30 kft, across it
        return Scenario(aircraft="c182", impairments=(EngineCut(),), altitude_ft=5000.0, downrange_ft=45_000.0,
                        controller="sdre", guidance="path", site_bearing_deg=90.0, site_distance_ft=30_000.0,
                        runway_heading_deg=180.0)
    if controller == "sosm":
        return Scenario(aircraft="c182", impairments=(ElevatorStuck(-2.0),), altitude_ft=4000.0,
                        downrange_ft=100_000.0, controller="sosm", t_max_s=1800.0)
    return Scenario(aircraft="c182", impairments=(EngineCut(),), altitude_ft=5000.0,
                    downrange_ft=50_000.0 if controller == "sdre" else 45_000.0, controller=controller)


#: the plant's checked writers (aircraft.jsbsim.actuation.Actuators) and the properties they write; the bare
#: replay writes the same values with the properties' own setters (no check: that is the loop's cost)
_WRITERS = {"_elevator": P.ELEVATOR_CMD_NORM, "_pitch_trim": P.PITCH_TRIM_CMD_NORM, "_aileron": P.AILERON_CMD_NORM,
            "_roll_trim": P.ROLL_TRIM_CMD_NORM, "_rudder": P.RUDDER_CMD_NORM, "_throttle": P.THROTTLE_CMD_NORM,
            "_mixture": P.MIXTURE_CMD_NORM, "_magnetos": P.MAGNETO_CMD, "_flaps": P.FLAP_CMD_NORM}


def closed_loop_once(controller: str, *, record: bool = False, timed_law: bool = True):
    """(CPU s of fly(), steps flown, law CPU s, outcome, replay schedule or None, final-state probe).

    With ``record`` (an untimed run) every property write of the plant is logged with its step, so
    that :func:`bare_replay_once` can fly the same flight with nothing of ours around ``run()``.
    ``timed_law``: the law wrapped in :class:`TimedLaw` (its own CPU time then known); without it the
    law flies as the loop gets it (law CPU s NaN), which is what (a) and (b) time: TimedLaw's two
    ``process_time()`` calls an update (≈ 0.4 µs each here, a system call) are the benchmark's, not the loop's.
    """
    s = scenario(controller)
    plant = build_plant(s)
    writes = record_writes(plant) if record else None
    law = make_law(s, plant)
    if timed_law or record:
        law = TimedLaw(law, plant if record else None)
    with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        gc.collect()  # garbage of earlier runs is not this run's cost (as timeit, but gc stays on)
        t0 = time.process_time()
        res = fly(plant, law, s.target(), s.spec.limits,
                  t_max_s=s.t_max_s)
        cpu = time.process_time() - t0
    steps = plant._steps
    probe = _probe(plant)
    plant.close()
    if record:  # the law's steps and commands, for floor_once
        writes = (writes, law.log)
    return cpu, steps, law.cpu_s if isinstance(law, TimedLaw) else math.nan, res.outcome, writes, probe


def record_writes(plant) -> list[tuple[int, str, float]]:
    """Log every property write of ``plant`` from now on as (step, writer name, value) (untimed runs only)."""
    writes: list[tuple[int, str, float]] = []
    act = plant.actuators
    for name in _WRITERS:
        f = getattr(act, name)
        setattr(act, name, lambda v, f=f, name=name: (writes.append((plant._steps, name, v)), f(v))[1])
    return writes


def replay_cpu(plant, writes, steps: int) -> float:
    """CPU s of bare JSBSim on ``plant`` (a fresh one, built as the recorded flight's) replaying
    ``writes``: the writes at their steps, ``run()`` in a plain Python loop in between."""
    blocks = replay_schedule(plant, writes, steps)
    run = plant._fdm.run
    gc.collect()  # garbage of earlier runs is not this run's cost (as timeit, but gc stays on)
    t0 = time.process_time()
    for _k, pending, n in blocks:
        for f, v in pending:
            f(v)
        for _ in range(n):
            run()
    cpu = time.process_time() - t0
    plant._steps = steps
    return cpu


def _probe(plant) -> tuple[float, ...]:
    """A few end-of-flight properties, to check that a replay flew the very same flight."""
    return tuple(plant.io.get(p) for p in (P.SIM_TIME_S, P.FROM_START_N_FT, P.FROM_START_E_FT, P.H_AGL_FT,
                                            P.VTRUE_FPS, P.THETA_RAD, P.PHI_RAD, P.Q_RADPS))


def replay_schedule(plant, writes, steps, starts=()):
    """[(first step, writes before it, steps in the block)]: property writes grouped by the step they precede;
    a block also begins at each step of ``starts`` (:func:`floor_once`: the law's steps)."""
    nodes = {name: plant.io.node(prop).set_double_value for name, prop in _WRITERS.items()}
    schedule = {0: []}
    for step, name, v in writes:
        schedule.setdefault(step, []).append((nodes[name], v))
    for k in starts:
        schedule.setdefault(k, [])
    marks = sorted(schedule) + [steps]
    return [(k, schedule[k], marks[i + 1] - k) for i, k in enumerate(marks[:-1])]


def bare_replay_once(controller: str, writes, steps: int):
    """CPU s of bare JSBSim flying the recorded flight: the same property writes at the same steps,
    then ``run()`` in a plain loop (the writes are JSBSim's inputs, so they belong to the bare cost)."""
    plant = build_plant(scenario(controller))
    cpu = replay_cpu(plant, writes, steps)
    probe = _probe(plant)
    plant.close()
    return cpu, probe


def floor_once(controller: str, writes, steps: int, law_log, with_law: bool, probe_rec):
    """CPU s of the bare replay of the recorded flight plus, before the writes of each step at which the
    recorded flight's law ran (``law_log``: (step, elevator command)), ``state()`` and, ``with_law``, the
    law's ``update`` on that state; and whether the law gave the recorded commands (None without the law).
    ``probe_rec``: the recorded flight's end state, which the replay must reach.

    The floor of (a): what the law and its one state read cost where the loop calls them, with none of
    the loop's other work around them (the replay writes the controls the loop resolved)."""
    s = scenario(controller)
    plant = build_plant(s)
    law = make_law(s, plant)
    law.reset(plant.state(), s.target())
    at = dict(law_log)  # law step → its recorded elevator command
    blocks = [(k, k in at, pending, n) for k, pending, n in replay_schedule(plant, writes, steps, at)]
    run, read_state, update = plant._fdm.run, plant.state, law.update
    commands = []
    with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        gc.collect()  # garbage of earlier runs is not this run's cost (as timeit, but gc stays on)
        t0 = time.process_time()
        for k, law_step, pending, n in blocks:
            if law_step:
                plant._steps = k
                state = read_state()
                if with_law:
                    commands.append(update(state.time_s, state).elevator_deg)
            for f, v in pending:
                f(v)
            for _ in range(n):
                run()
        cpu = time.process_time() - t0
    plant._steps = steps
    same = _probe(plant) == probe_rec
    plant.close()
    if not same:
        raise RuntimeError("floor replay flew another flight")
    return cpu, (commands == [e for _, e in sorted(at.items())]) if with_law else None


def bare_held_once(steps: int, controller: str = "baseline") -> float:
    """bench_speed.py's reference: ``steps`` bare ``run()`` calls from the trimmed start, controls held.
    The uncontrolled engine-out c182 spirals in and JSBSim's state turns NaN after ~60 s, so most of
    these steps are NaN steps: shown for comparison only."""
    plant = build_plant(scenario(controller))
    run = plant._fdm.run
    gc.collect()  # garbage of earlier runs is not this run's cost (as timeit, but gc stays on)
    t0 = time.process_time()
    for _ in range(steps):
        run()
    cpu = time.process_time() - t0
    plant.close()
    return cpu


def per_call(repeats: int, n: int = 1200) -> dict[str, float]:
    """Per-call CPU µs in flight, min over repeats; each repeat on a fresh plant (5000 ft, 10 s of flight)."""
    best: dict[str, float] = {}

    def keep(name, dt, count):
        best[name] = min(best.get(name, math.inf), dt / count * 1e6)

    for _ in range(repeats):
        plant = build_plant(scenario("baseline"))
        run = plant._fdm.run
        t0 = time.process_time()
        for _ in range(n):
            run()
        keep("run()", time.process_time() - t0, n)
        plant._h = plant.sensors.h_agl()  # (the raw run()s went past the plant: its contact bound starts from here)
        t0 = time.process_time()
        for _ in range(n // 12):
            plant.advance(12)
        keep("advance(12) per step", time.process_time() - t0, n // 12 * 12)
        state = plant.state
        t0 = time.process_time()
        for _ in range(n):
            state()
        keep("state()", time.process_time() - t0, n)
        lat = plant._lateral_step
        t0 = time.process_time()
        for _ in range(n):
            lat()
        keep("lateral hold (one 20 Hz update)", time.process_time() - t0, n)
        contacts = plant.contacts
        t0 = time.process_time()
        for _ in range(n):
            contacts()
        keep("contacts() above the gear's reach", time.process_time() - t0, n)
        judge = TouchdownJudge(45_000.0, plant.spec.limits)
        s = plant.state()
        obs = judge.observe_flight
        t0 = time.process_time()
        for _ in range(n):
            obs(s)
        keep("judge.observe_flight()", time.process_time() - t0, n)
        plant.close()
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=None, help="CSV of the table (default: none)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--laws", default="baseline,sdre")
    args = ap.parse_args(argv)
    reps = args.repeats
    rows = []

    def row(name, ratio, detail):
        rows.append((name, ratio, detail))
        print(f"{name:58s} {ratio:8.3f}  {detail}", flush=True)

    print(f"process_time, min of {reps}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}; "
          f"load={os.getloadavg()[0]:.2f}")
    print(f"{'figure':58s} {'ratio':>8s}  detail")
    for controller in args.laws.split(","):
        _, steps, _, _, (writes, law_log), probe_rec = closed_loop_once(controller, record=True)
        # each repetition times all six, their order rotated by one from one repetition to the next, so
        # that no figure always runs in the same place (right after the closed loop, say)
        runs = {"loop": lambda: closed_loop_once(controller, timed_law=False),
                "timed": lambda: closed_loop_once(controller),  # the law's own time (TimedLaw)
                "bare": lambda: bare_replay_once(controller, writes, steps),
                "held": lambda: (bare_held_once(steps, controller),),
                "floor_state": lambda: floor_once(controller, writes, steps, law_log, False, probe_rec),
                "floor_law": lambda: floor_once(controller, writes, steps, law_log, True, probe_rec)}
        order = list(runs)
        got = {k: [] for k in order}
        for r in range(reps):
            for k in order[r % len(order):] + order[:r % len(order)]:
                got[k].append(runs[k]())
        loop, _, _, outcome, _, probe = min(got["loop"])
        law = min(r[2] for r in got["timed"])
        bare, probe_bare = min(got["bare"])
        held = min(got["held"])[0]
        floor_state, floor_law = min(got["floor_state"])[0], min(got["floor_law"])[0]
        same_commands = all(same for _, same in got["floor_law"])
        # (loop, bare, law) and (bare, + state(), + state() and the law) of each repetition: close in time
        pairs = [(c[0], b[0], t[2]) for c, b, t in zip(got["loop"], got["bare"], got["timed"])]
        floor_pairs = [(b[0], f[0], g[0]) for b, f, g in zip(got["bare"], got["floor_state"], got["floor_law"])]
        same = ("replay = same flight" if probe_bare == probe == probe_rec == min(got["timed"])[5]
                else "REPLAY DIFFERS")
        med = statistics.median(c / b for c, b, _ in pairs)
        med_share = statistics.median((c - b - w) / b for c, b, w in pairs)
        row(f"(b) {controller} landing / bare JSBSim replay", loop / bare,
            f"min/min; median of the {reps} adjacent pairs {med:.3f}; {steps} steps; loop {loop:.3f} s, bare "
            f"{bare:.3f} s ({bare / steps * 1e6:.2f} us/step), law {law:.3f} s; {outcome}; {same}")
        row(f"loop share ({controller}): (loop - bare - law) / bare", (loop - bare - law) / bare,
            f"min/min; median of pairs {med_share:.3f}; {(loop - bare - law) / steps * 1e6:.2f} us per step")
        row(f"({controller}) loop / bare held controls (bench_speed's ref)", loop / held,
            f"held {held:.3f} s ({held / steps * 1e6:.2f} us/step, mostly NaN steps)")
        n_law = len(law_log)
        row(f"floor ({controller}): bare replay + state() at the law steps / bare", floor_state / bare,
            f"min/min; median of pairs {statistics.median(f / b for b, f, _ in floor_pairs):.3f}; "
            f"{n_law} law steps; {(floor_state - bare) / n_law * 1e6:.1f} us per state()")
        row(f"floor ({controller}): bare replay + state() + law.update() / bare", floor_law / bare,
            f"min/min; median of pairs {statistics.median(f / b for b, _, f in floor_pairs):.3f}; "
            f"{(floor_law - floor_state) / n_law * 1e6:.1f} us per update; "
            f"{'the recorded commands' if same_commands else 'COMMANDS DIFFER'}")
    pc = per_call(reps)
    t_run = pc["run()"]
    for name, us in pc.items():
        row(f"(d) {name} / run()", us / t_run, f"{us:.2f} us")
    print(f"load={os.getloadavg()[0]:.2f}")
    if args.out is not None:
        with atomic_path(args.out) as tmp, open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["figure", "ratio", "detail", "timer", "load_1min"])
            for name, ratio, detail in rows:
                w.writerow([name, f"{ratio:.4g}", detail, "process_time", f"{os.getloadavg()[0]:.2f}"])
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
