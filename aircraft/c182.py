"""The Cessna 182: JSBSim's ``c182`` and the papers' design model (Roskam's derivatives).

Design model (:data:`C182`, the papers' own longitudinal model, also the SDRE's design model on JSBSim at
every flap setting — the observer learns the rest, flaps included). Sources, number by number:

- Aerodynamic derivatives: J. Roskam, *Airplane Flight Dynamics and Automatic Flight Controls*, Part I,
  Appendix B (Cessna 182, cruise), the same numbers JSBSim's ``aircraft/c182/c182.xml`` uses (CDo 0.027,
  CLo 0.307, CLalpha 4.41, CLde 0.43, Cmo 0.04, Cmalpha -0.613, Cmde -1.122, Cmq -12.4), and that Paper I
  §3.2 / Paper II §4 quote (Paper I writes "C_L0 = 4.41", a typo for C_Lα).
- CDα = 0.121: Paper II §4. (JSBSim tabulates drag against α instead.)
- Geometry: S = 174 ft², c̄ = 4.9 ft: c182.xml ``<wingarea>``, ``<chord>``.
- Mass: W = 2650 lb, so m = 2650 / 32.174 = 82.37 slug and S/m = 2.1126 ft²/slug, the ratio Paper I §3.2
  states.
- Iyy = 1346 slug·ft²: c182.xml ``<iyy>``.
- K_I = 0.0475 (induced-drag factor): Paper I §3.2 quotes it; the papers' drag polar (Paper I eq. 52,
  Paper II eq. 16) is linear in α and does not use it.
- h_T = 0 ft: the papers do not give the thrust-line offset; JSBSim's c182 puts the propeller hub 9.9 in
  below the CG (z 26.6 in vs 36.5 in) — a 0.8 ft offset kept as a documented alternative
  (:data:`HT_JSBSIM_FT`).
- Scale height H of the exponential atmosphere (Paper I eq. 50, Paper II eq. 14): not given by the papers;
  33,000 ft is the least-squares fit of ρ0·exp(-h/H) to the 1976 standard atmosphere over 0–10,000 ft (max
  error 0.26 %).

Aircraft facts (:data:`SPEC`):

- controls: c182.xml's FCS (``aerosurface_scale`` ranges: elevator −28…+23°, aileron −20…+15°; flaps a
  kinematic with settings 0/10/20/30°, ``fcs/flap-cmd-norm`` = 1 at 30°);
- gear: unit 0 nose, 1 and 2 mains (c182.xml ``<ground_reactions>``); the CG-to-wheel vectors for the
  design plant from the contact locations and the loaded CG (43.24, 39.53 in); no contact point is farther
  than the half span, 17.9 ft, from the CG;
- limits: V_NE 175 KIAS (C182 POH), α at C_L,max 16° (c182.xml's C_L(α) table), the limit descent velocity
  of 14 CFR 23.473(d) at the C182P's maximum weight, 2950 lb, and 174 ft²: 8.93 ft/s;
- flaps (the SDRE planner's table, KCAS): glide min = the identified polar's minimum-drag speed (82/80/76/74
  kt); glide max 125 kt clean (V_NO 140), 115 kt at 10°, and 10 kt above the POH's V_FE (95 KIAS) at 20–30°
  (JSBSim models no flap load limit; flying them at up to V_FE + 10 kt gives the short-field reach of issue
  3, 35 kft from 5000 ft); approach 70 KCAS (about 1.3 V_S plus a margin); the float from the 35 ft flare
  gate to touchdown measured with the SDRE law's flare in calibration flights that are not among the
  acceptance cases (``scripts/calibrate_float.py``, docs/notes/issue-3.md);
- baseline: best glide 80 KCAS (measured on JSBSim 1.3.3: L/D ≈ 10.5), 125 KCAS fastest, 68 KCAS approach;
- idle glides with the elevator frozen (flaps 0, throttle 0, mean over 150–200 s after the freeze from
  220.1 ft/s at 6000 ft, measured on JSBSim 1.3.3): +2°: −5.20° at 88.9 KCAS; −2°: −5.23° at 67.1 KCAS.
"""

from aircraft.longitudinal import LongitudinalAircraft
from aircraft.spec import (AircraftSpec, BaselineSpeeds, ControlRanges, FlapSetting, Gear, IdleGlide, Limits,
                           limit_sink_fps)
from core.units import IN_TO_FT

HT_JSBSIM_FT = (36.5 - 26.6) * IN_TO_FT

C182 = LongitudinalAircraft(
    name="c182",
    wing_area_ft2=174.0,
    chord_ft=4.9,
    weight_lbf=2650.0,
    iyy_slug_ft2=1346.0,
    CL0=0.307,
    CLalpha_per_rad=4.41,
    CLde_per_rad=0.43,
    CD0=0.027,
    CDalpha_per_rad=0.121,
    Cm0=0.04,
    Cmalpha_per_rad=-0.613,
    Cmde_per_rad=-1.122,
    Cmq_per_rad=-12.4,
)

#: c182.xml's FCS and ground reactions (see the module docstring)
CONTROLS = ControlRanges(elevator_deg=(-28.0, 23.0), aileron_deg=(-20.0, 15.0), flap_detents_deg=(0.0, 10.0, 20.0, 30.0),
                         flap_full_deg=30.0)
GEAR = Gear(nose_unit=0, main_units=(1, 2),
            main_wheel_body_ft=(-(58.2 - 43.24) * IN_TO_FT, (39.53 + 17.9) * IN_TO_FT),
            nose_wheel_body_ft=(-(-6.8 - 43.24) * IN_TO_FT, (39.53 + 20.0) * IN_TO_FT),
            reach_ft=30.0, mains_first_pitch_deg=1.85)
LIMITS = Limits(vne_kcas=175.0, alpha_stall_deg=16.0, limit_sink_fps=limit_sink_fps(2950.0, 174.0))

SPEC = AircraftSpec(
    name="c182",
    description="Cessna 182 (JSBSim c182; the papers' aircraft)",
    jsbsim_model="c182",
    controls=CONTROLS,
    gear=GEAR,
    limits=LIMITS,
    wing_area_ft2=174.0,
    design_model=C182,
    flaps=(
        FlapSetting(0.0, 82.0, 125.0, 70.0, 999.0, 950.0),
        FlapSetting(10.0, 80.0, 115.0, 70.0, 140.0, 940.0),
        FlapSetting(20.0, 76.0, 105.0, 70.0, 105.0, 1000.0),
        FlapSetting(30.0, 74.0, 105.0, 70.0, 105.0, 940.0),
    ),
    # path_float_short_ft: on the 3-D path's clean final the baseline's touchdowns fell a median -61 ft from
    # the aim point with -956 ft (12 landings, 3000/5000 ft, bearings 0/135/270, 30/70 % of the reach,
    # 2026-12-21); corrected by that median
    baseline=BaselineSpeeds(best_glide_kcas=80.0, max_glide_kcas=125.0, approach_kcas=68.0,
                             path_float_short_ft=-895.0),
    idle_glides=(IdleGlide(2.0, -5.20, 88.9), IdleGlide(-2.0, -5.23, 67.1)),
    start_tas_fps=220.1,
)
