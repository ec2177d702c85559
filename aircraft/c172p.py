"""The Cessna 172P: JSBSim's ``c172p``.

No paper gives a c172p model, so the laws' design model is fitted from JSBSim's own c172p aerodynamics at
each flap setting (``design_model="identified"``: ``aircraft.jsbsim.identify``, issue 3 item 5).

- controls: c172p.xml's FCS (elevator −28…+23°, aileron −20…+15°; flaps 0/10/20/30°, full at 30°);
- gear: unit 0 nose, 1 and 2 mains; units 3–6 are STRUCTURE contacts (tail skid, wing tips), read under
  ``contact/unit[i]/WOW``; half span 18.0 ft;
- limits: V_NE 158 KIAS (C172P POH), α at C_L,max 16° (c172p.xml), the limit descent velocity of 14 CFR
  23.473(d) at the C172P's maximum weight, 2400 lb, and 174 ft²: 8.48 ft/s;
- flaps (KCAS): glide min = the identified polar's minimum-drag speed (77/75/73/71 kt); glide max 110 kt
  clean (V_NO 127) and 10 kt above the POH's V_FE (85 KIAS) at 20–30°; approach 70 KCAS clean, 65 KCAS
  with flap (about 1.3 V_S plus a margin; clean at 65 KCAS left too little energy to flare: 3.7 ft/s at
  52 KCAS in a calibration flight); the float from the 35 ft flare gate measured with the SDRE law's flare
  in calibration flights (docs/notes/issue-3.md);
- baseline: best glide 65 KIAS and approach 60 KIAS (C172P POH), 125 KCAS fastest;
- idle glides with the elevator frozen (flaps 0, throttle 0, mean over 150–200 s after the freeze from
  220.1 ft/s at 6000 ft, measured on JSBSim 1.3.3 for the redesign, issue 18, by the method of the c182's):
  +2°: −6.78° at 83.6 KCAS (peak pitch in the freeze transient 27°); −2°: −6.21° at 71.1 KCAS (at the
  stall, α 16°; peak pitch 49.7°). Before, the c172p silently used the c182's.
"""

from aircraft.spec import (AircraftSpec, BaselineSpeeds, ControlRanges, FlapSetting, Gear, IdleGlide, Limits,
                           limit_sink_fps)

SPEC = AircraftSpec(
    name="c172p",
    description="Cessna 172P (JSBSim c172p)",
    jsbsim_model="c172p",
    controls=ControlRanges(elevator_deg=(-28.0, 23.0), aileron_deg=(-20.0, 15.0),
                           flap_detents_deg=(0.0, 10.0, 20.0, 30.0), flap_full_deg=30.0),
    gear=Gear(nose_unit=0, main_units=(1, 2), reach_ft=30.0, mains_first_pitch_deg=3.52),
    limits=Limits(vne_kcas=158.0, alpha_stall_deg=16.0, limit_sink_fps=limit_sink_fps(2400.0, 174.0)),
    wing_area_ft2=174.0,
    design_model="identified",
    flaps=(
        FlapSetting(0.0, 77.0, 110.0, 70.0, 999.0, 950.0),
        FlapSetting(10.0, 75.0, 100.0, 65.0, 110.0, 780.0),
        FlapSetting(20.0, 73.0, 95.0, 65.0, 95.0, 780.0),
        FlapSetting(30.0, 71.0, 95.0, 65.0, 95.0, 750.0),
    ),
    # path_float_short_ft: on the 3-D path's clean final the baseline's touchdowns fell a median -236 ft from
    # the aim point with -956 ft (12 landings, 3000/5000 ft, bearings 0/135/270, 30/70 % of the reach,
    # 2026-12-21); corrected by that median
    baseline=BaselineSpeeds(best_glide_kcas=65.0, max_glide_kcas=125.0, approach_kcas=60.0,
                             path_float_short_ft=-720.0),
    idle_glides=(IdleGlide(2.0, -6.78, 83.6), IdleGlide(-2.0, -6.21, 71.1)),
    start_tas_fps=220.1,
    # the thrust-only flare's τ: 2 s, not the c182's 3. Its climb answers a thrust request faster: a 60 lbf step
    # at the −2° freeze's trim gives +3.90 ft/s of climb in 4 s (0.065 ft/s a lbf; the c182 at its −2° / +2°
    # trims 0.043 / 0.045), its V/W 1.27× the c182's and its engine's thrust loop overshooting the request by 25 %
    # (the c182's 7 %); flown with 3 s its flare cycled the throttle 0 → 0.9 every 4.5 s and floated 0.8 kft
    # (−2° and −1° from 186 ft/s, 4,500 ft → 40 kft: +813 / +873 ft; 2.5 s: +49 ft at 2.4 ft/s; 2 s: +74 / +114 ft,
    # 0.7 / 1.7 ft/s; 1.5 s floated +425 ft: too little thrust asked; issue 20)
    frozen_flare_tau_s=2.0,
)
