"""The papers' design model (Paper I form) as a plant behind the same loop as JSBSim.

State ``[U ft/s, α rad, q rad/s, h ft, θ rad]`` plus downrange ``x ft`` (ẋ = U cos(θ − α)), integrated with
classical RK4 (:func:`core.integrate.rk4_step`) at ``dt_s`` on the model's own equations
(:mod:`aircraft.longitudinal`). ``h`` is the CG height above the ground. Contact is judged from the spec's
gear geometry (the CG-to-wheel vectors), like JSBSim's.

The start is a trimmed powered level flight (α, δe, T solved so that U̇ = α̇ = q̇ = 0); impairments act through
the same :class:`aircraft.impairments.ControlSet` as on JSBSim. Thrust: a law's ``thrust_lbf`` request is
applied as is; a throttle command gives ``throttle_norm × max_thrust_lbf``; mixture or magnetos off (the
engine cut) give none. Longitudinal only: bank, sideslip, yaw and crossrange stay zero.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import fsolve

from aircraft.impairments import COMMANDED, ControlSet, latch_due, refused
from aircraft.longitudinal import LongitudinalAircraft, PaperIModel
from aircraft.spec import AircraftSpec
from core.errors import PlantFailure, TrimFailure
from core.integrate import rk4_step
from core.state import AircraftState, Command
from core.units import DEG_TO_RAD, FPS_TO_KT, RAD_TO_DEG


def _wheel_height_ft(h_ft: float, theta_rad: float, wheel) -> float:
    rx, rz = wheel
    return h_ft - (-rx * math.sin(theta_rad) + rz * math.cos(theta_rad))


class DesignModelPlant:
    """Paper I's longitudinal model as a landing plant; see the module docstring."""

    def __init__(self, spec: AircraftSpec, *, altitude_agl_ft: float, airspeed_fps: float = 220.1,
                 impairments: tuple = (), dt_s: float = 0.01, aircraft: LongitudinalAircraft | None = None):
        self.spec, self.name = spec, spec.name
        self.aircraft = ac = aircraft if aircraft is not None else spec.design_model
        if not isinstance(ac, LongitudinalAircraft):
            raise ValueError(f"{spec.name}: the design plant needs a LongitudinalAircraft design model")
        self.model = PaperIModel(ac)
        self.dt_s = float(dt_s)
        self.impairments = tuple(impairments)
        self.max_thrust_lbf = spec.max_thrust_lbf
        self.elevator_range_deg = spec.controls.elevator_deg
        self._main, self._nose = spec.gear.main_wheel_body_ft, spec.gear.nose_wheel_body_ft
        self.events: list[tuple[float, str]] = []
        self._onsets_reported: set[int] = set()
        self.refused = {c: 0 for c in COMMANDED}
        self.elevator_saturated_s = 0.0
        alpha, de, thrust = self.trim_level(airspeed_fps, altitude_agl_ft)
        self.trim = {"elevator_deg": de * RAD_TO_DEG, "thrust_lbf": thrust, "alpha_deg": alpha * RAD_TO_DEG}
        self.x = np.array([airspeed_fps, alpha, 0.0, altitude_agl_ft, alpha, 0.0])
        self._commanded = ControlSet(elevator_deg=de * RAD_TO_DEG, thrust_lbf_request=thrust,
                                     throttle_norm=thrust / self.max_thrust_lbf)
        self._steps = 0
        self._applied = (de, thrust)
        self._resolve_controls()

    def trim_level(self, U: float, h: float) -> tuple[float, float, float]:
        """(α rad, δe rad, T lbf) for level flight at U, h: U̇ = α̇ = q̇ = 0 with θ = α, q = 0."""

        def residual(z):
            a, de, T = z
            d = self.model.rhs(0.0, [U, a, 0.0, h, a], de, T)
            return [d[0], d[1], d[2]]

        sol, info, ier, msg = fsolve(residual, [0.02, 0.0, 300.0], full_output=True)
        if ier != 1:
            raise TrimFailure(f"design model: no level trim at {U:g} ft/s, {h:g} ft ({msg})")
        return float(sol[0]), float(sol[1]), float(sol[2])

    @property
    def time_s(self) -> float:
        return self._steps * self.dt_s

    def command(self, cmd: Command) -> None:
        t = self.time_s
        for control in refused(self.impairments, cmd, t):
            self.refused[control] += 1
        c = self._commanded
        if cmd.elevator_deg is not None:
            c.elevator_deg = cmd.elevator_deg
        if cmd.throttle_norm is not None:
            c.throttle_norm = min(max(cmd.throttle_norm, 0.0), 1.0)
            c.thrust_lbf_request = None
        if cmd.thrust_lbf is not None:
            c.thrust_lbf_request = max(cmd.thrust_lbf, 0.0)
        if cmd.flaps_deg is not None:
            c.flaps_deg = cmd.flaps_deg  # the design model has no flaps; recorded only

    def _resolve_controls(self) -> None:
        t = self.time_s
        c = ControlSet()
        self._commanded.copy_to(c)
        self.impairments, latched = latch_due(self.impairments, t,
                                              lambda: {"elevator_deg": self._applied[0] * RAD_TO_DEG})
        self.events.extend((t, e) for e in latched)
        for k, imp in enumerate(self.impairments):
            imp.apply(c, t)
            if imp.active(t) and k not in self._onsets_reported:
                self._onsets_reported.add(k)
                self.events.append((t, f"impairment onset: {imp.label}"))
        lo, hi = self.elevator_range_deg
        e = c.elevator_deg
        if e < lo or e > hi:
            self.elevator_saturated_s += self.dt_s
            e = min(max(e, lo), hi)
        if c.mixture_norm <= 0.0 or c.magnetos == 0:  # fuel or ignition off: no thrust
            thrust = 0.0
        elif c.thrust_lbf_request is not None:
            thrust = min(c.thrust_lbf_request, self.max_thrust_lbf)
        else:
            thrust = c.throttle_norm * self.max_thrust_lbf
        self._applied = (e * DEG_TO_RAD, thrust)
        self._throttle = thrust / self.max_thrust_lbf

    def _rhs(self, _t, x):
        de, T = self._applied
        d = self.model.rhs(0.0, x[:5], de, T)
        return np.append(d, self.model.downrange_rate_fps(x[:5]))

    def step(self) -> None:
        self._resolve_controls()
        self.x = rk4_step(self._rhs, 0.0, self.x, self.dt_s)
        self._steps += 1
        if not np.all(np.isfinite(self.x)):
            raise PlantFailure("design model state is not finite")

    def advance(self, n: int) -> int:
        """Run up to ``n`` steps; stop early after the first step that ends with ground contact."""
        for i in range(n):
            self.step()
            if any(self.contacts()):
                return i + 1
        return n

    def contacts(self) -> tuple[bool, bool, bool]:
        _U, _a, _q, h, theta, _x = self.x
        return (_wheel_height_ft(h, theta, self._main) <= 0.0, _wheel_height_ft(h, theta, self._nose) <= 0.0, False)

    def state(self) -> AircraftState:
        U, alpha, q, h, theta, x = (float(v) for v in self.x)
        ac = self.aircraft
        rho = float(ac.density_slug_ft3(h))
        hdot = U * (theta - alpha)  # Paper I eq. (42)
        main, nose, other = self.contacts()
        gamma = math.asin(max(-1.0, min(1.0, hdot / U))) if U > 1 else 0.0
        return AircraftState(
            time_s=self.time_s,
            airspeed_tas_fps=U,
            airspeed_kcas=U * math.sqrt(rho / ac.rho0_slug_ft3) * FPS_TO_KT,
            u_fps=U * math.cos(alpha),
            w_fps=U * math.sin(alpha),
            alpha_rad=alpha,
            beta_rad=0.0,
            qbar_psf=0.5 * rho * U * U,
            density_slug_ft3=rho,
            phi_rad=0.0,
            theta_rad=theta,
            psi_rad=0.0,
            p_radps=0.0,
            q_radps=q,
            r_radps=0.0,
            gamma_rad=gamma,
            downrange_ft=x,
            crossrange_ft=0.0,
            altitude_agl_ft=h,
            wheel_height_ft=_wheel_height_ft(h, theta, self._main),
            sink_rate_fps=-hdot,
            ground_speed_fps=U * math.cos(theta - alpha),
            track_rad=0.0,  # the longitudinal model flies along its heading, 0
            thrust_lbf=self._applied[1],
            throttle_norm=self._throttle,
            elevator_deg=self._applied[0] * RAD_TO_DEG,
            flaps_deg=0.0,
            mass_slug=ac.mass_slug,
            main_contact=main,
            nose_contact=nose,
            other_contact=other,
        )

    def stats(self) -> dict[str, float]:
        s = {f"refused_{c}_writes": float(v) for c, v in self.refused.items()}
        s["elevator_saturated_s"] = self.elevator_saturated_s
        return s

    def close(self) -> None:
        pass
