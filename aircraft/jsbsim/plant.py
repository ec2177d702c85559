"""A JSBSim aircraft as a landing plant: the parts of :mod:`aircraft.jsbsim` put together.

- building (:mod:`~aircraft.jsbsim.build`): the model with its dispersions, the start, the trim;
- actuation (:mod:`~aircraft.jsbsim.actuation`): the controls onto the property tree, every write checked;
- inner loops: the lateral hold (:mod:`~aircraft.jsbsim.lateral`, 20 Hz) and the thrust PI of thrust-only
  laws (:mod:`~aircraft.jsbsim.thrust`, every step);
- sensing (:mod:`~aircraft.jsbsim.sensing`): the state and the contacts.

The loop (:mod:`landing.loop`) holds a law's command here (:meth:`JSBSimPlant.command`); before every step the
held command is resolved through the impairments (:mod:`aircraft.impairments`) and written when it changes
(a new command, an impairment's onset), so the impairments hold on the property tree whatever a law writes.
:meth:`JSBSimPlant.advance` runs steps until the next law step, and stops after a step that ends in ground
contact (the CG height is read after every step; the contact flags once the CG is within the gear's reach).
"""

from __future__ import annotations

import math

from aircraft.impairments import COMMANDED, ControlSet, latch_due, refused
from aircraft.jsbsim import properties as P
from aircraft.jsbsim.actuation import Actuators
from aircraft.jsbsim.build import Start, build, wind_north_east_fps
from aircraft.jsbsim.lateral import LateralGains, LateralHold, lateral_update
from aircraft.jsbsim.sensing import Sensors
from aircraft.jsbsim.thrust import ThrustLoop
from aircraft.spec import AircraftSpec
from core.errors import PlantFailure
from core.jit import fields_of
from core.state import AircraftState, Command
from core.units import DEG_TO_RAD

#: the downward acceleration (ft/s², 10 g) a block's contact bound allows (:meth:`JSBSimPlant.advance`): five
#: times the c182's limit load factor, far beyond anything a flight that the judge lets go on can reach
BLOCK_ACCEL_FPS2 = 10.0 * 32.174


class JSBSimPlant:
    """A JSBSim aircraft flying a landing (module docstring); the loop's plant protocol (:mod:`core.protocols`)."""

    def __init__(self, spec: AircraftSpec, start: Start, impairments: tuple = (), *, dt_s: float = 1.0 / 120.0,
                 lateral: LateralGains = LateralGains(), lateral_rate_hz: float = 20.0, outputs: tuple = ()):
        built = build(spec, start, dt_s, outputs)  # outputs: JSBSim output hooks (build's docstring)
        self.spec, self.name = spec, spec.name
        self._fdm, self.io = built.fdm, built.io
        self._run = built.fdm.run
        self.dt_s = self.io.get(P.SIM_DT_S)
        self.trim, self.start_gamma_deg = built.trim, built.start_gamma_deg
        self.events: list[tuple[float, str]] = list(built.events)
        self.impairments = tuple(impairments)
        heading_rad = start.heading_deg * DEG_TO_RAD
        self.actuators = Actuators(self.io, spec.controls)
        self.sensors = Sensors(self.io, spec.gear, heading_rad)
        self.lateral = LateralHold(lateral, heading_rad=heading_rad)
        self._lateral_rec = self.lateral.rec  # (the kernel called directly: this is every 6th step)
        self._lateral_getters = self.sensors.lateral_getters  # its inputs, in lateral_update's order
        self._bank_cmd_rad = self.lateral.rec["bank_cmd_rad"]  # a law's bank command, NaN for none (a view)
        self._lateral_every = max(1, round(1.0 / (lateral_rate_hz * self.dt_s)))
        self._lateral_dt = self._lateral_every * self.dt_s
        self._thrust = ThrustLoop(built.trim["throttle_norm"], self.dt_s)
        # the law's held command, and the controls as the impairments leave it (refilled at every resolution)
        self._commanded = ControlSet(elevator_deg=built.trim["elevator_deg"], throttle_norm=built.trim["throttle_norm"],
                                     flaps_deg=start.flaps_deg)
        self._resolved = ControlSet()
        self.refused = {c: 0 for c in COMMANDED}
        self._saturated_steps = 0  # steps flown with the elevator command beyond its stops
        self._steps = 0
        self._onsets_reported: set[int] = set()
        self._next_onset_step = 0  # resolve at the first step (and report what is active from the start)
        self._aileron_held = False
        self._throttle_held = False
        self._throttle_rate = spec.controls.throttle_rate_per_s
        # the throttle last written, when, and where a slewing throttle is going
        self._throttle_last, self._throttle_t_s = built.trim["throttle_norm"], 0.0
        self._throttle_target = built.trim["throttle_norm"]
        self._dirty = True
        self._thrust_tracking = False
        self._saturated = False
        self._h = self.sensors.h_agl()
        # a wind that varies with height (aircraft.wind_profile): its north/east at the reference height, written
        # scaled to the CG's height at every lateral update (20 Hz: 0.75 ft of height at 15 ft/s of sink)
        wind = start.wind
        self._wind_ref_ne = (None if wind is None or wind.profile.uniform or wind.speed_kt <= 0
                             else (wind_north_east_fps(wind), wind.profile.factor))
        self._resolve_and_write()

    @property
    def time_s(self) -> float:
        return self._steps * self.dt_s

    # -- the law's command -------------------------------------------------------------------
    def command(self, cmd: Command) -> None:
        """Hold a law's command until the next one; the impairments refuse what they hold (counted)."""
        t = self._steps * self.dt_s
        if self.impairments:
            for control in refused(self.impairments, cmd, t):
                self.refused[control] += 1
        c = self._commanded
        # (min(max(x, lo), hi) written out as conditionals below: the same result, NaN included)
        x = cmd.elevator_deg
        if x is not None:
            c.elevator_deg = x
        x = cmd.throttle_norm
        if x is not None:
            x = 0.0 if 0.0 > x else x
            c.throttle_norm = 1.0 if 1.0 < x else x
            c.thrust_lbf_request = None
        x = cmd.thrust_lbf
        if x is not None:
            c.thrust_lbf_request = 0.0 if 0.0 > x else x
        x = cmd.bank_deg
        if x is not None:
            self._bank_cmd_rad[0] = x * DEG_TO_RAD
        x = cmd.flaps_deg
        if x is not None:
            full = self.spec.controls.flap_full_deg
            x = 0.0 if 0.0 > x else x
            c.flaps_deg = full if full < x else x
        self._dirty = True

    def _resolve_and_write(self) -> None:
        """The held command through the impairments, onto the property tree (the thrust loop's step first if a
        thrust request is held)."""
        t = self._steps * self.dt_s
        c = self._resolved
        self._commanded.copy_to(c)
        if self._steps >= self._next_onset_step:  # (a hold latches the surface where it is, before it applies)
            self.impairments, latched = latch_due(self.impairments, t, self._surfaces)
            self.events.extend((t, e) for e in latched)
        for imp in self.impairments:
            imp.apply(c, t)
        if self._steps >= self._next_onset_step:
            self._track_onsets(t)
        self._dirty = False
        self._thrust_tracking = c.thrust_lbf_request is not None
        if self._thrust_tracking:
            self._thrust_step()
        else:
            self._throttle_target = c.throttle_norm
            c.throttle_norm = self._slewed(c.throttle_norm)
            self.actuators.throttle(c.throttle_norm)
        self._saturated = self.actuators.write(c, aileron_held=self._aileron_held)

    def _slew_step(self) -> None:
        """A slewing throttle a step further towards the law's (every lateral update, until it is there)."""
        u = self._slewed(self._throttle_target)
        self._resolved.throttle_norm = u
        self.actuators.throttle(u)

    def _slewed(self, u: float) -> float:
        """The throttle ``u`` as the throttle gets there: at most the spec's ``throttle_rate_per_s`` times the time
        since the last write away from the last (an impairment's hold is written as it is)."""
        t = self._steps * self.dt_s
        if not self._throttle_held:
            last, step = self._throttle_last, self._throttle_rate * (t - self._throttle_t_s)
            u = last - step if u < last - step else (last + step if u > last + step else u)
        self._throttle_last, self._throttle_t_s = u, t
        return u

    def _surfaces(self) -> dict:
        """The surfaces an impairment may latch at its onset, where they are now."""
        return {"elevator_deg": self.io.get(P.ELEVATOR_POS_DEG)}

    def _track_onsets(self, t: float) -> None:
        """Report the impairments active at ``t`` for the first time (an event each), note whether the aileron is
        held now (the lateral hold then banks with the rudder) and schedule the next onset."""
        next_onset = math.inf
        for k, imp in enumerate(self.impairments):
            if imp.active(t):
                if k not in self._onsets_reported:
                    self._onsets_reported.add(k)
                    self.events.append((t, f"impairment onset: {imp.label}"))
            else:
                next_onset = min(next_onset, imp.onset_s)
        self._throttle_held = any(imp.active(t) and "throttle" in imp.holds for imp in self.impairments)
        held = any(imp.active(t) and "aileron" in imp.holds for imp in self.impairments)
        if held and not self._aileron_held:
            fields_of(self.lateral.rec).rudder_banks = True
        self._aileron_held = held
        self._next_onset_step = (math.ceil(next_onset / self.dt_s - 1e-9) if math.isfinite(next_onset)
                                 else math.inf)

    # -- the inner loops ---------------------------------------------------------------------
    def _thrust_step(self) -> None:
        c = self._resolved
        u = self._thrust.step(c.thrust_lbf_request, self.sensors.thrust_lbf())
        if u == u:  # a NaN thrust reading: nothing is written (the judge ends the flight at the next law step)
            c.throttle_norm = u = self._slewed(u)
            self.actuators.throttle(u)

    def _lateral_step(self) -> None:
        on_ground = self._h <= self.sensors.reach_ft and self.sensors.touching()
        n, e, vn, ve, phi, p, r, beta, vg = self._lateral_getters
        ail, rud = lateral_update(self._lateral_rec, self._lateral_dt, n(), e(), vn(), ve(), phi(), p(), r(), beta(), vg(),
                                  on_ground)
        if ail == ail and rud == rud:  # (the outputs are clamped to ±1, so only NaN is not finite)
            if not self._aileron_held:
                self.actuators.aileron_norm(ail)
            self.actuators.rudder_norm(rud)
        # else: a non-finite lateral state (JSBSim's own state gone NaN) gives NaN, which is never written; the
        # surfaces keep the last command and the judge ends the flight at the next law step

    def _wind_step(self) -> None:
        """The profile's wind at the CG's height onto the atmosphere."""
        (wn, we), factor = self._wind_ref_ne
        f = factor(self._h)
        self.io.set(P.WIND_NORTH_FPS, wn * f)
        self.io.set(P.WIND_EAST_FPS, we * f)

    # -- stepping ----------------------------------------------------------------------------
    def advance(self, n: int) -> int:
        """Run up to ``n`` steps; stop early after the first step that ends with ground contact. Returns the
        steps taken.

        A step: the lateral hold (every ``lateral_every`` steps), the controls resolved and written if a command
        or an onset is due, else the thrust loop's step if a thrust request is held, JSBSim's ``run()``, the CG
        height (and the contact flags within the gear's reach). The steps between lateral updates with nothing
        but ``run()`` to do run as one block; a block that cannot reach the ground runs without the per-step
        height read: the CG's height at its end is bounded below by the measured sink rate and a downward
        acceleration of :data:`BLOCK_ACCEL_FPS2` (10 g) throughout, and when that bound is above the gear's
        reach no step of it can touch. The bound is checked against the height read after the block: a CG
        lower than it ends the flight as a plant failure (a contact the block could have hidden is never
        passed over in silence).
        """
        every = self._lateral_every
        run, h_agl, touching, reach = self._run, self.sensors.h_agl, self.sensors.touching, self.sensors.reach_ft
        hdot, dt = self.sensors.h_dot, self.dt_s
        start = k = self._steps
        end = k + n
        while k < end:
            if k % every == 0:
                self._lateral_step()
                if not self._thrust_tracking and self._throttle_last != self._throttle_target:
                    self._slew_step()
                if self._wind_ref_ne is not None:
                    self._wind_step()
            if self._dirty or k >= self._next_onset_step:
                self._resolve_and_write()
            elif self._thrust_tracking:
                self._thrust_step()
            # the steps to the next lateral update (or the end, or the next onset): nothing changes the thrust
            # tracking or the saturation within them, so they are read once
            m = every - k % every
            if end - k < m:
                m = end - k
            if self._next_onset_step - k < m:
                m = max(1, self._next_onset_step - k)
            tracking, saturated = self._thrust_tracking, self._saturated
            # the lowest the CG can be at the block's end: falling at the measured sink plus BLOCK_ACCEL_FPS2
            # all the way (the docstring); above the gear's reach by then, no step of the block can touch
            t_block = m * dt
            h_low = self._h - max(-hdot(), 0.0) * t_block - 0.5 * BLOCK_ACCEL_FPS2 * t_block * t_block
            if h_low > reach and not tracking:
                for i in range(m):
                    if not run():
                        self._count_steps(k + i, saturated)
                        raise PlantFailure("JSBSim run() returned False")
                h = h_agl()
                if h < h_low:  # the bound checked: broken, the block might have hidden a contact (NaN: the judge's)
                    self._count_steps(k + m, saturated)
                    raise PlantFailure(f"the CG fell {self._h - h:.2f} ft in {t_block:.3f} s, below the contact "
                                       f"check's bound {self._h - h_low:.2f} ft")
            else:
                for i in range(m):
                    if tracking and i:
                        self._thrust_step()
                    if not run():
                        self._count_steps(k + i, saturated)
                        raise PlantFailure("JSBSim run() returned False")
                    if (h := h_agl()) <= reach and touching():
                        self._h = h
                        self._count_steps(k + i + 1, saturated)
                        return self._steps - start
            self._h = h
            k += m
            self._count_steps(k, saturated)
        return k - start

    def _count_steps(self, steps: int, saturated: bool) -> None:
        """The step count is now ``steps``; the steps since the last count flew with the elevator ``saturated``
        or not."""
        if saturated:
            self._saturated_steps += steps - self._steps
        self._steps = steps

    def step(self) -> None:
        """One step (:meth:`advance` of 1)."""
        self.advance(1)

    # -- reading -----------------------------------------------------------------------------
    def state(self) -> AircraftState:
        return self.sensors.read(self._steps * self.dt_s)

    def contacts(self) -> tuple[bool, bool, bool]:
        """(main, nose, other) ground contact now."""
        return self.sensors.contacts(self.sensors.h_agl())

    def stats(self) -> dict[str, float]:
        s = {f"refused_{c}_writes": float(v) for c, v in self.refused.items()}
        s["elevator_saturated_s"] = self._saturated_steps * self.dt_s
        return s

    def close(self) -> None:
        self._fdm = self._run = None


def make_plant(aircraft: str, *, impairments: tuple = (), dt_s: float = 1.0 / 120.0,
               lateral: LateralGains = LateralGains(), **start) -> JSBSimPlant:
    """The JSBSim plant of the registry's ``aircraft`` from the keyword fields of :class:`~aircraft.jsbsim.build.Start`
    (for scripts and tests; a scenario builds its plant in ``landing.run``)."""
    from aircraft.registry import spec as aircraft_spec

    return JSBSimPlant(aircraft_spec(aircraft), Start(**start), impairments, dt_s=dt_s, lateral=lateral)
