"""Navigation for the engine-out laws: the wind estimate, the 3-D glide path replanned in flight, the L1 bank
command, and the along-path distance the longitudinal law flies its energy line over.

Frame: the start's track frame (``x`` downrange along the initial track, ``y`` right of it, headings relative to
the initial track), the frame of :class:`core.state.AircraftState`'s ``downrange_ft`` / ``crossrange_ft``; the
runway's aim point and heading are given in it (:class:`core.state.LandingTarget`).

One :func:`nav_update` a law step (a kernel, :mod:`core.jit`, on the record :data:`NAV`):

1. the wind estimate (:mod:`guidance.wind`) from the ground velocity and the air data;
2. the progress along the plan (:func:`guidance.glide_path.progress`); before the key point, every ``replan_s``,
   a replan (:func:`guidance.glide_path.replan`) from the current pose and energy if the plan's energy to go is
   off by more than ``energy_band_ft`` (the longitudinal law's energy line absorbs what is within it), the
   aircraft farther than :data:`OFF_PATH_FT` from the path, or the last plan short of energy;
3. the bank: L1 guidance on the plan's ground path (beyond the key point the plan goes on along the runway's
   centreline), held within ``bank_max_deg``, below ``low_height_ft`` within ``bank_low_deg``, in the flare
   (below ``flare_height_ft``) within ``bank_flare_deg``;
4. ``x_equiv``: the longitudinal law's downrange coordinate. Before the key point it is ``x_key − E_to_go /
   tan_s``: the straight glide that costs the path's remaining energy, so that the law's energy line (Paper I's
   planner, :mod:`guidance.sdre_path`) asks for the plan's glide when the aircraft is on its energy; after it,
   ``x_aim + along``, the position along the runway (``along`` from the aim point, + long).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from core.errors import InputError, finite
from core.jit import as_record, fields_of, kernel, record, record_dtype
from guidance import glide_path as gp
from guidance.approach import ApproachPlan, final_approach, polar_gamma, polar_gamma_turn, tas
from guidance.wind import WIND, air_velocity_ne, wind_update

#: over the final itself the navigator takes it as flown once the energy is within this of the key point's (ft)
FINAL_ENERGY_FT = 100.0
#: farther than this from its path the aircraft is replanned from where it is (ft)
OFF_PATH_FT = 300.0

#: the navigator's record: the path and the wind estimator, the constants, its memory and its outputs
NAV = record_dtype([
    ("path", gp.GLIDE), ("wind", WIND),
    # constants
    ("replan_s", float), ("energy_band_ft", float), ("L1_ft", float), ("bank_max_rad", float), ("bank_low_rad", float),
    ("low_height_ft", float), ("bank_flare_rad", float), ("flare_height_ft", float), ("x_key_ft", float),
    ("x_aim_ft", float),
    # memory
    ("t_next_s", float), ("t_last_s", float), ("has_last", bool), ("s_ft", float), ("final", bool), ("replans", int),
    ("short_plans", int), ("approx_plans", int), ("kept_plans", int),
    # outputs
    ("bank_cmd_rad", float), ("x_equiv_ft", float), ("along_ft", float), ("cross_ft", float),
    ("energy_to_go_ft", float), ("wn_fps", float), ("we_fps", float), ("energy_ft", float), ("status", int)])


@kernel
def nav_update(rec, t, x, y, vg_x, vg_y, V, alpha, beta, phi, theta, psi, hw, sink, g):
    """:func:`nav_step` of ``rec[0]``: the entry from Python."""
    return nav_step(rec[0], t, x, y, vg_x, vg_y, V, alpha, beta, phi, theta, psi, hw, sink, g)


@kernel
def mean_air_energy(hw, vg_x, vg_y, sink, wn, we, g):
    """The specific energy (ft) relative to the mean wind (wn, we): main-wheel height hw plus the kinetic energy of
    the ground velocity (vg_x, vg_y, −sink) less the wind. In a steady wind it is hw + V²/2g of the true airspeed;
    in turbulence it leaves out the gusts, whose airspeed is not energy the glide keeps (a 5 ft/s gust at 150 ft/s
    would be 23 ft of it)."""
    vx, vy = vg_x - wn, vg_y - we
    return hw + (vx * vx + vy * vy + sink * sink) / (2.0 * g)


@kernel
def nav_step(r, t, x, y, vg_x, vg_y, V, alpha, beta, phi, theta, psi, hw, sink, g):
    """One step (module docstring) of the navigator ``r`` (a :data:`NAV` record) from the measurements at t:
    position (x, y) and ground velocity (vg_x, vg_y) in the track frame (ft, ft/s), true airspeed V, α, β,
    attitude φ, θ, ψ (ψ from the initial track), the main wheels' height above the field hw (ft), the sink rate
    (ft/s), gravity g. The energy it plans and flies on is :func:`mean_air_energy` in its wind estimate (output
    ``energy_ft``). Returns the last plan's status."""
    p = r.path
    wn, we = wind_update(r.wind, t, V, alpha, beta, phi, theta, psi, vg_x, vg_y)
    r.wn_fps, r.we_fps = wn, we
    E = mean_air_energy(hw, vg_x, vg_y, sink, wn, we, g)
    r.energy_ft = E
    h_agl = hw
    # the air velocity's direction: the heading the planner starts from
    an, ae = vg_x - wn, vg_y - we
    psi_air = math.atan2(ae, an) if an * an + ae * ae > 1.0 else psi
    dt = t - r.t_last_s if r.has_last else 0.0
    r.has_last = True
    r.t_last_s = t
    if p.has_plan:
        r.s_ft = gp.progress(p, x, y, r.s_ft + max(dt, 0.0) * p.V_fps)
    if not r.final and (not p.has_plan or t >= r.t_next_s):
        # a replan when the plan's energy is off by more than the band, or the aircraft off its path
        gn, ge, _trk, _sg = gp.ground_at(p, r.s_ft)
        err = (E - p.E_key_ft) - gp.energy_to_go(p, r.s_ft)
        off = math.hypot(x - gn, y - ge) > OFF_PATH_FT
        # (an approximate plan misses its energy by construction: replanned only when it misses by three bands)
        band = r.energy_band_ft * (3.0 if p.status == gp.APPROXIMATE else 1.0)
        replan = not p.has_plan or abs(err) > band or off or p.status == gp.SHORT
        if replan and p.has_plan and p.status != gp.SHORT and not off:
            # a feasible plan is not given up for one that finds no energy: replanned from where the aircraft
            # heads away from the key point (in a loop, say) even the shortest path can cost more than is left,
            # while the plan being flown still gets there; it is kept, and asked again at the next replan. Asked
            # in the wind the replan would plan in: on the final's entry circle, a few feet inside or outside it,
            # the shortest Dubins path to the key point jumps by a whole loop (the aircraft's turning circle and
            # the entry circle nearly coincide, and the word's first arc turns to the direction of their tiny
            # offset), and which way it jumps can hang on a hundredth of a foot per second of the wind estimate
            wn0, we0 = p.wn_fps, p.we_fps
            p.wn_fps, p.we_fps = wn, we
            direct = gp.path_to_key(p, x, y, psi_air, 0, 0.0)
            p.wn_fps, p.we_fps = wn0, we0
            if E - p.E_key_ft < direct[13]:
                replan = False
                r.kept_plans += 1
        if replan:
            status = gp.replan(p, t, x, y, psi_air, E, wn, we)
            r.status = status
            r.replans += 1
            if status == gp.SHORT:
                r.short_plans += 1
            elif status != gp.OK:
                r.approx_plans += 1
            r.s_ft = 0.0
        r.t_next_s = t + r.replan_s
    s = r.s_ft
    # along and across the runway, from the aim point
    c, sn = math.cos(p.rwy_psi_rad), math.sin(p.rwy_psi_rad)
    dx, dy = x - p.aim_n_ft, y - p.aim_e_ft
    r.along_ft = dx * c + dy * sn
    r.cross_ft = -dx * sn + dy * c
    if not r.final:
        # past the key point on the plan, or over the final itself: on the centreline's side of the key point,
        # within a turn's radius of it, tracking within 30° of it, with no more energy than the key point's
        # and FINAL_ENERGY_FT
        trk = math.atan2(vg_y, vg_x) - p.rwy_psi_rad
        trk = (trk + math.pi) % (2.0 * math.pi) - math.pi
        on_final = (r.along_ft >= -p.d_key_ft and abs(r.cross_ft) <= p.R_ft and abs(trk) < math.radians(30.0)
                    and E - p.E_key_ft <= FINAL_ENERGY_FT)
        if s >= p.L_air_ft or on_final:
            r.final = True
    # the bank: L1 on the plan's path, on the final L1 on the centreline
    if r.final:
        phi_c = gp.l1_line_bank(x, y, vg_x, vg_y, p.aim_n_ft, p.aim_e_ft, p.rwy_psi_rad, r.L1_ft, p.g_fps2)
    else:
        phi_c = gp.l1_bank(p, x, y, vg_x, vg_y, s, r.L1_ft, p.g_fps2)
    lim = r.bank_flare_rad if h_agl < r.flare_height_ft else (r.bank_low_rad if h_agl < r.low_height_ft
                                                               else r.bank_max_rad)
    r.bank_cmd_rad = -lim if phi_c < -lim else (lim if phi_c > lim else phi_c)
    # the longitudinal law's coordinate
    if r.final:
        r.energy_to_go_ft = 0.0
        r.x_equiv_ft = r.x_aim_ft + r.along_ft
    else:
        r.energy_to_go_ft = gp.energy_to_go(p, s)
        r.x_equiv_ft = r.x_key_ft - r.energy_to_go_ft / p.tan_s
    return r.status


# ------------------------------------------------------------------------------ the options, and a navigator for Python laws
@dataclass(frozen=True)
class PathGuidance:
    """The 3-D path's options, for every law that flies it (the SDRE's :class:`guidance.sdre_path.SDREPathConfig`,
    the classical baseline's :class:`guidance.baseline.BaselineLaw`).

    Planning (:func:`plan_path`): the final from ``h_key_ft`` (main-wheel height), turns planned at
    ``bank_plan_deg``, the glide at the setting's slowest glide speed plus ``glide_margin_kt``, at most
    ``loops_max`` loops; ``float_short_ft``: how much less than the flap table's float the law's flare floats at
    the end of this final. Flying (:func:`nav_step`): replanned every ``replan_s`` when the energy leaves
    ±``energy_band_ft``; L1 guidance of period ``L1_period_s`` and damping ``L1_damping``; the bank within
    ``bank_max_deg``, ``bank_low_deg`` below ``low_height_ft``, ``bank_flare_deg`` in the flare; the wind estimated
    with time constant ``wind_tau_s``. ``flaps_max_deg``: the most flap the planner may choose for the final (None:
    any setting of the table); a stuck flap is flown where it is stuck.
    """

    h_key_ft: float = 800.0  # the final starts here, so that it is stabilized by 500 ft
    bank_plan_deg: float = 25.0
    bank_max_deg: float = 35.0  # (the inner loop's overshoot stays below 45)
    bank_low_deg: float = 15.0
    low_height_ft: float = 300.0
    bank_flare_deg: float = 5.0
    replan_s: float = 1.0
    energy_band_ft: float = 40.0
    L1_period_s: float = 20.0
    L1_damping: float = 0.75
    wind_tau_s: float = 10.0
    glide_margin_kt: float = 0.0
    loops_max: int = 40
    float_short_ft: float = 0.0
    flaps_max_deg: float | None = None

    def __post_init__(self):
        for name in ("h_key_ft", "bank_plan_deg", "bank_max_deg", "bank_low_deg", "bank_flare_deg", "replan_s",
                     "L1_period_s", "L1_damping", "wind_tau_s", "low_height_ft"):
            finite(name, getattr(self, name), lo=0.0, lo_open=True)
        finite("glide_margin_kt", self.glide_margin_kt, lo=0.0)
        finite("energy_band_ft", self.energy_band_ft, lo=0.0)
        finite("float_short_ft", self.float_short_ft, lo=-1000.0, hi=1000.0)
        if self.flaps_max_deg is not None:
            finite("flaps_max_deg", self.flaps_max_deg, lo=0.0)
        if not self.bank_plan_deg <= self.bank_max_deg < 90.0:
            raise InputError("bank_plan_deg", self.bank_plan_deg, f"at most bank_max_deg = {self.bank_max_deg} < 90")

    def plan(self, polars: dict, flaps: tuple, state, target, *, flaps_deg: float | None, flare_height_ft: float,
             explain: bool = True) -> PathPlan | str:
        """:func:`plan_path` with these options, in the wind the aircraft measures in ``state``."""
        return plan_path(polars, flaps, state, target, flaps_deg=flaps_deg, h_key_ft=self.h_key_ft,
                         h_flare_ft=flare_height_ft, bank_plan_deg=self.bank_plan_deg,
                         glide_margin_kt=self.glide_margin_kt, loops_max=self.loops_max,
                         wind_ne_fps=measured_wind(state, target), float_short_ft=self.float_short_ft,
                         flaps_max_deg=self.flaps_max_deg, explain=explain)


def reset_nav(nav: np.ndarray, guidance: PathGuidance, plan: PathPlan, t_s: float, flare_height_ft: float) -> None:
    """A :data:`NAV` record ``nav`` (one element) set for a flight: the plan's first path, the wind estimator,
    ``guidance``'s limits; the first update at ``t_s`` replans in the wind measured then."""
    reset_nav_path(nav, guidance, plan.path, plan.V_plan_fps, plan.status, t_s, flare_height_ft,
                   x_key_ft=plan.approach.x_key_ft, x_aim_ft=plan.approach.x_target_ft)


def reset_nav_path(nav: np.ndarray, guidance: PathGuidance, path: np.ndarray, V_fps: float, status: int, t_s: float,
                   flare_height_ft: float, *, x_key_ft: float = 0.0, x_aim_ft: float = 0.0) -> None:
    """:func:`reset_nav` from a path record (:data:`~guidance.glide_path.GLIDE`) planned at the true airspeed
    ``V_fps`` with ``status``; ``x_key_ft``, ``x_aim_ft``: the longitudinal law's downrange coordinate of the key
    and aim points (output ``x_equiv_ft``; a law that flies the energy to go itself may leave them 0)."""
    nav[...] = 0
    nav["path"] = path
    nav["wind"]["tau_s"] = guidance.wind_tau_s
    nv = fields_of(as_record(nav))
    nv.replan_s, nv.energy_band_ft = guidance.replan_s, guidance.energy_band_ft
    nv.L1_ft = guidance.L1_damping * guidance.L1_period_s * V_fps / math.pi  # Park, Deyst & How: ζ P V / π
    nv.bank_max_rad, nv.bank_low_rad = math.radians(guidance.bank_max_deg), math.radians(guidance.bank_low_deg)
    nv.bank_flare_rad, nv.low_height_ft = math.radians(guidance.bank_flare_deg), guidance.low_height_ft
    nv.flare_height_ft = flare_height_ft
    nv.x_key_ft, nv.x_aim_ft = x_key_ft, x_aim_ft
    nv.t_next_s = t_s
    nv.status = status


def nav_inputs(state, frame_heading_rad: float) -> tuple:
    """:func:`nav_update`'s measurements from ``state`` after ``t``: (x, y, vg_x, vg_y, V, α, β, φ, θ, ψ) in the
    track frame of heading ``frame_heading_rad`` (every law on the 3-D path takes them from here)."""
    gs, trk = state.ground_speed_fps, state.track_rad - frame_heading_rad
    return (state.downrange_ft, state.crossrange_ft, gs * math.cos(trk), gs * math.sin(trk), state.airspeed_tas_fps,
            state.alpha_rad, state.beta_rad, state.phi_rad, state.theta_rad, state.psi_rad - frame_heading_rad)


class Navigator:
    """The navigator of a law written in Python (the SDRE's compiled update steps its own record inside its own):
    its :data:`NAV` record, reset for a plan and stepped from the state."""

    def __init__(self, guidance: PathGuidance, flare_height_ft: float):
        self.guidance, self.flare_height_ft = guidance, flare_height_ft
        self.rec = record(NAV)
        self.nav = fields_of(as_record(self.rec))
        self.plan: PathPlan | None = None

    def reset(self, state, target, plan: PathPlan) -> None:
        self.plan = plan
        self._h0 = math.radians(target.frame_heading_deg)
        reset_nav(self.rec, self.guidance, plan, state.time_s, self.flare_height_ft)

    def reset_path(self, state, target, path: np.ndarray, V_fps: float, status: int) -> None:
        """:meth:`reset` from a path record planned at ``V_fps`` (:func:`reset_nav_path`); no :class:`PathPlan`."""
        self.plan = None
        self._h0 = math.radians(target.frame_heading_deg)
        reset_nav_path(self.rec, self.guidance, path, V_fps, status, state.time_s, self.flare_height_ft)

    def update(self, t_s: float, state, g_fps2: float) -> int:
        """One step at ``t_s``; the outputs are the record's (``self.nav``: bank_cmd_rad, x_equiv_ft, final,
        energy_ft, energy_to_go_ft, ...)."""
        return int(nav_update(self.rec, t_s, *nav_inputs(state, self._h0), state.wheel_height_ft,
                              state.sink_rate_fps, g_fps2))

    def energy_error_ft(self) -> float:
        """The energy above the plan's (+ high): before the final, E − E_key − the plan's energy to go (E the
        navigator's, :func:`mean_air_energy`); on the final, 0 (the law flies its final line)."""
        nv = self.nav
        return 0.0 if nv.final else float(nv.energy_ft) - float(nv.path.E_key_ft) - float(nv.energy_to_go_ft)

    def stats(self) -> dict[str, float]:
        return nav_stats(self.nav, self.plan)


def nav_stats(nv, plan: PathPlan) -> dict[str, float]:
    """A flight's navigation counters and first plan (``nv``: the fields of its :data:`NAV` record)."""
    return dict(plan_replans=float(nv.replans), plan_short=float(nv.short_plans),
                plan_approximate=float(nv.approx_plans), plan_kept=float(nv.kept_plans),
                plan_V_kcas=plan.V_plan_kcas, plan_needed_ft=plan.needed_ft, plan_reach_ft=plan.reach_ft,
                plan_loops_first=float(fields_of(plan.path).k),
                wind_estimate_n_fps=float(nv.wn_fps), wind_estimate_e_fps=float(nv.we_fps))


# ------------------------------------------------------------------------------ planning before flight (Python)
@dataclass(frozen=True)
class PathPlan:
    """The 3-D plan made before flight: the flap setting's final (an :class:`~guidance.approach.ApproachPlan` in
    a downrange coordinate whose origin is the aircraft and whose aim point is at ``x_aim_ft``), the glide's
    constants, and the first path (a :data:`~guidance.glide_path.GLIDE` record)."""

    approach: ApproachPlan
    V_plan_fps: float
    V_plan_kcas: float
    tan_s: float
    tan_t: float
    d_key_ft: float
    path: np.ndarray  # the GLIDE record of the first plan
    status: int
    needed_ft: float  # path from the aircraft to the aim point, shortest (air)
    reach_ft: float  # path the energy allows to the aim point, straight at the plan's glide (air)
    candidates: dict  # {flaps_deg: (status, loops, needed_ft, reach_ft)}


def frame_inputs(state, target):
    """(x, y, ψ_air) of ``state`` in the track frame of ``target`` (the air heading from the heading and β)."""
    h0 = math.radians(target.frame_heading_deg)
    return state.downrange_ft, state.crossrange_ft, state.psi_rad - h0 + state.beta_rad


def measured_wind(state, target) -> tuple[float, float]:
    """The wind the aircraft measures in ``state`` (ground velocity minus air velocity, :mod:`guidance.wind`,
    unfiltered) in ``target``'s track frame (towards x, y; ft/s): what the planner knows before flight."""
    _x, _y, vg_x, vg_y, V, alpha, beta, phi, theta, psi = nav_inputs(state, math.radians(target.frame_heading_deg))
    an, ae = air_velocity_ne(V, alpha, beta, phi, theta, psi)
    wn, we = vg_x - an, vg_y - ae
    return (wn, we) if math.isfinite(wn) and math.isfinite(we) else (0.0, 0.0)


def plan_path(polars: dict, flaps: tuple, state, target, *, flaps_deg: float | None, h_key_ft: float,
              h_flare_ft: float, bank_plan_deg: float, glide_margin_kt: float, loops_max: int,
              energy_margin: float = 0.08, speed_margin: float = 0.15,
              wind_ne_fps: tuple[float, float] = (0.0, 0.0), float_short_ft: float = 0.0,
              flaps_max_deg: float | None = None, explain: bool = True) -> PathPlan | str:
    """The 3-D plan from ``state`` to ``target``'s runway, or why there is none (a string with the numbers).

    The glide is planned clean (in ``flaps_deg`` if given: a stuck flap) at its slowest glide speed plus
    ``glide_margin_kt`` (the turns at ``bank_plan_deg``) to the final of each flap setting (only ``flaps_deg`` if
    given; :func:`guidance.approach.final_approach` from ``h_key_ft``; with no more flap than ``flaps_max_deg`` if
    given), whose flap comes at the key point; of the settings that reach, the one with the fewest loops (then the
    least flap) is flown: little excess energy is burnt with flap, much in loops. ``wind_ne_fps``: the wind known
    before flight (the plan in flight uses the estimate).

    Margins: the path is sized to spend ``1 / (1 + energy_margin)`` of the energy the polar says it costs, so
    that flown on plan the law glides a little steeper than the polar at the planned speed and keeps, by slowing
    to the best glide, a reserve for what the plan did not foresee (a steeper turn, a wind the estimate has not
    caught yet); the turns are sized for ``1 + speed_margin`` times the planned speed at the planned bank.

    ``float_short_ft``: how much shorter than the flap setting's ``float_ft`` (measured on straight finals) the
    flare floats at the end of the 3-D path's final, which arrives at the gate in its own speed band.

    Out of reach, the sentence gives the path needed and the path the energy allows, and (``explain``) the reach
    along the runway's bearing from the aircraft: the farthest the same runway could be and still be planned."""
    options_kw = dict(flaps_deg=flaps_deg, h_key_ft=h_key_ft, h_flare_ft=h_flare_ft, bank_plan_deg=bank_plan_deg,
                      glide_margin_kt=glide_margin_kt, loops_max=loops_max, energy_margin=energy_margin,
                      speed_margin=speed_margin, wind_ne_fps=wind_ne_fps, float_short_ft=float_short_ft,
                      flaps_max_deg=flaps_max_deg)
    field = target.field_elevation_ft
    E0_of = lambda g: state.wheel_height_ft + state.airspeed_tas_fps ** 2 / (2.0 * g)  # noqa: E731
    x, y, psi_air = frame_inputs(state, target)
    settings = [f for f in flaps if (f.flaps_deg == flaps_deg if flaps_deg is not None
                                     else flaps_max_deg is None or f.flaps_deg <= flaps_max_deg)]
    candidates = {}
    glide = settings[0] if flaps_deg is not None else flaps[0]  # the glide clean, unless the flap is held elsewhere
    for margin, speed_kt in ((energy_margin, glide_margin_kt), (0.0, 0.0)):  # with the margins, else at the edge
        options = _options(polars, glide, settings, state, target, x, y, psi_air, E0_of, field, h_key_ft,
                           h_flare_ft, bank_plan_deg, speed_kt, loops_max, margin, speed_margin, wind_ne_fps,
                           float_short_ft, candidates)
        if options:
            break
    if not options:
        cfg = settings[0]  # the least flap reaches farthest
        st, k, needed, reach = candidates[cfg.flaps_deg]
        if st == gp.LONG:
            what = "too much energy even with the most loops"
        else:
            what = f"needs {needed / 1000:.1f} kft of path, energy for {reach / 1000:.1f} kft"
            if explain:  # the same runway moved along the bearing from the aircraft: how far it could be
                bearing, distance = math.atan2(target.crossrange_ft - y, target.downrange_ft - x), \
                    math.hypot(target.downrange_ft - x, target.crossrange_ft - y)

                def planned(d):
                    moved = dataclasses.replace(target, downrange_ft=x + d * math.cos(bearing),
                                                crossrange_ft=y + d * math.sin(bearing))
                    return isinstance(plan_path(polars, flaps, state, moved, explain=False, **options_kw), PathPlan)

                lo = next((d for d in (0.5 * distance, 0.25 * distance, 0.1 * distance) if planned(d)), None)
                if lo is not None:
                    what += (f"; the reach at this bearing is {farthest_planned(planned, lo, distance) / 1000:.1f} "
                             f"kft, the runway {distance / 1000:.1f} kft away")
        return (f"runway aim point {target.downrange_ft:.0f} ft downrange, {target.crossrange_ft:+.0f} ft across "
                f"is out of reach: {what} (flaps {cfg.flaps_deg:g}, engine out)")
    return min(options, key=lambda o: o[0])[1]


def final_ground_factor(V_fps: float, wind_ne_fps: tuple[float, float], runway_heading_rad: float) -> float:
    """How much longer over the ground than in the air a final flown at ``V_fps`` is, in the wind ``wind_ne_fps``
    (towards, track frame) along a runway of heading ``runway_heading_rad`` (track frame): the ground speed over the
    airspeed, (V + w_along) / V, w_along + with a tailwind; held within 0.3…2."""
    w_along = wind_ne_fps[0] * math.cos(runway_heading_rad) + wind_ne_fps[1] * math.sin(runway_heading_rad)
    return min(max((V_fps + w_along) / V_fps, 0.3), 2.0)


def turn_sizing_bank_deg(bank_plan_deg: float, speed_margin: float) -> float:
    """The bank whose turn radius at the planned speed is the planned bank's at ``1 + speed_margin`` times that
    speed (R ∝ V² / tan φ): the turns sized so that the planned bank holds when faster."""
    return math.degrees(math.atan(math.tan(math.radians(bank_plan_deg)) / (1.0 + speed_margin) ** 2))


def farthest_planned(planned, lo_ft: float, hi_ft: float, tol_ft: float = 100.0) -> float:
    """The farthest distance in [lo_ft, hi_ft] that ``planned(d)`` accepts, to ``tol_ft``, by bisection from a
    planned ``lo_ft`` and an unplanned ``hi_ft`` (the glide's reach along one bearing)."""
    while hi_ft - lo_ft > tol_ft:
        mid = 0.5 * (lo_ft + hi_ft)
        lo_ft, hi_ft = (mid, hi_ft) if planned(mid) else (lo_ft, mid)
    return lo_ft


def _options(polars, glide, settings, state, target, x, y, psi_air, E0_of, field, h_key_ft, h_flare_ft,
             bank_plan_deg, glide_margin_kt, loops_max, energy_margin, speed_margin, wind_ne_fps, float_short_ft,
             candidates):
    """[((loops, flaps), PathPlan)] of the final's settings that reach, the glide flown in setting ``glide``, with
    these margins; ``candidates`` gets every setting's (status, loops, needed, reach)."""
    options = []
    for cfg in settings:
        U_app, g_app, E_key, final = final_approach(polars[cfg.flaps_deg], cfg, h_key_ft, h_flare_ft, field)
        float_ft = cfg.float_ft - float_short_ft  # the 3-D final's flare floats less (plan_path)
        ground = final_ground_factor(U_app, wind_ne_fps, target.runway_heading_rad)
        final, float_ft = final * ground, float_ft * ground
        d_key = final + float_ft
        pol = polars[glide.flaps_deg]
        ac = pol.aircraft
        h_mid = 0.5 * (state.wheel_height_ft + h_key_ft) + field
        rho = pol.aircraft.density_slug_ft3(h_mid)
        pp = pol.record[0]
        v_kcas = min(glide.v_glide_min_kcas + glide_margin_kt, glide.v_glide_max_kcas)
        V = tas(ac, h_mid, v_kcas)
        # the energy a foot costs, budgeted with the margin (module docstring of plan_path)
        tan_s = (1.0 + energy_margin) * math.tan(-polar_gamma(pp, rho, V))
        tan_t = (1.0 + energy_margin) * math.tan(-polar_gamma_turn(pp, rho, V, 1.0 / math.cos(math.radians(
            bank_plan_deg))))
        # the turns sized for a speed above the planned one, so that the planned bank holds when faster
        rec = gp.glide_record(V_fps=V, bank_deg=turn_sizing_bank_deg(bank_plan_deg, speed_margin),
                              tan_s=tan_s, tan_t=tan_t,
                              aim_n_ft=target.downrange_ft, aim_e_ft=target.crossrange_ft,
                              rwy_psi_rad=target.runway_heading_rad, d_key_ft=d_key, E_key_ft=E_key,
                              k_max=loops_max, g_fps2=ac.g_fps2)
        status = gp.plan(rec, state.time_s, x, y, psi_air, E0_of(ac.g_fps2), *wind_ne_fps)
        r = fields_of(rec)
        avail = E0_of(ac.g_fps2) - E_key
        shortest = gp.path_to_key(rec[0], x, y, psi_air, 0, 0.0)
        needed, reach = shortest[12] + d_key, max(avail, 0.0) / tan_s + d_key
        candidates[cfg.flaps_deg] = (int(status), int(r.k), needed, reach)
        if status in (gp.OK, gp.APPROXIMATE):
            x_aim = float(r.E_path_ft) / tan_s + d_key
            x_gate = x_aim - float_ft
            approach = ApproachPlan(config=cfg, x_target_ft=x_aim, x_gate_ft=x_gate, x_key_ft=x_gate - final,
                                    h_key_ft=h_key_ft, h_flare_ft=h_flare_ft, E_key_ft=E_key, gamma_app_rad=g_app,
                                    U_app_fps=U_app, window_ft=(math.nan, reach), windows_ft={})
            options.append(((int(r.k), cfg.flaps_deg), PathPlan(approach, V, v_kcas, tan_s, tan_t, d_key, rec,
                                                                int(status), needed, reach, candidates)))
    return options
