"""The Piper PA-28-180 Cherokee: JSBSim's ``pa28`` (issue 18, the third aircraft).

Why this one. Of the single-engine light aircraft JSBSim 1.3.3 ships, it is the only one that is not a Cessna,
loads, and trims (c172r and c172x are the same Cessna airframe; J3Cub, Camel, p51d and wrightFlyer1903 do not
trim at the project's start or are not light aircraft; L17 and dr1 fail to load: the survey in the measurement
report, below). And it differs from the two Cessnas where the code could have hidden assumptions: a low wing with
a constant 5.25 ft chord; nine BOGEY contact units (no STRUCTURE contacts) with a nose wheel that hangs 7.6 in
lower than the mains; a continuous 40° flap; its own FCS (aileron −30…+15°); a stiffer pitch (identified
Cmα −2.36/rad against Cmδe −0.78/rad) that needs far more up-elevator than the Cessnas.

No paper gives a pa28 model, so the laws' design model is fitted from JSBSim's own pa28 aerodynamics
(``design_model="identified"``: ``aircraft.jsbsim.identify``), like the c172p's.

Sources. "pa28.xml" is JSBSim 1.3.3's ``aircraft/pa28/pa28.xml`` (PA28-180, revision 1.18). "The report" is
the measurement report on JSBSim's pa28 written for this issue (scripts and raw results in the issue's scratch
area; dt 1/120 s, JSBSim 1.3.3). "The sheet" is a PA-28-180 operating-information summary (flight-school
material, not the POH: V_NE 171 mph = 148 KCAS, V_NO 121 KCAS, V_FE 100 KCAS, V_S 58 KCAS clean and 49 KCAS at
40°, best glide 71 KIAS, approach 74 KIAS flaps up and 66 KIAS full flap); "the handbook" is the Cherokee 180 E
owner's handbook (flaps up to 115 mph; approach about 85 mph flaps up, 3 mph less per notch of flap), whose
Cherokee (140) sibling adds: contact the ground close to the stall, 55–65 mph, and hold the nose wheel off.
The rest are runs made for this spec (the identification and calibration flights named below).

- controls: pa28.xml's FCS (``aerosurface_scale`` gain 0.01745: elevator −28…+23°, left aileron −30…+15°, the
  right one mirrored); the flap is a kinematic with ``fcs/flap-pos-deg`` = 40 × ``fcs/flap-cmd-norm``,
  continuous (the report: any command gives that angle, nothing snaps to the file's 0/15/25/40 steps), full at
  40°. The detents are the Cherokee's lever: up, 10°, 25° (two notches, as owners quote the PA-28 manual),
  40° (10° and 40° from general knowledge).
- gear: unit 0 nose, 1 and 2 mains; units 3–8 are the tail skid, two fin points, the wing tips and the spinner
  (all BOGEY, read under ``gear/unit[i]/WOW``). No point is farther than 17 ft from the CG (the fin tip). The
  mains touch first only above 5.76° pitch (the nose contact at x 35.8 in, z −50 in, the mains at 111.1 in,
  −42.4 in: atan(7.6 / 75.3)); the tail skid touches at 14.2°.
- limits: V_NE 148 KCAS (the sheet); α at C_L,max 18° (pa28.xml's CLwbh table peaks at 0.314 rad); the limit
  descent velocity of 14 CFR 23.473(d) at the Cherokee 180's maximum weight, 2400 lb (the sheet's V_A weight),
  and 160 ft²: 8.66 ft/s. JSBSim loads it at 1980 lb.
- identification α range −2…10° (the c182's and c172p's 0…10° would miss this wing: its glides fly α −2…5°,
  its lift at α 0 is already C_L 0.52). Over −2…10° the identified clean polar gives the glides the report
  measured on JSBSim (engine stopped, speed held, 65–100 KCAS) within 0.26° (0.06° from 65 to 85 KCAS) and its
  minimum-drag speed, 87.3 KCAS, against the measured best glide, 88 KCAS (flat from 86 to 95); above 100 KCAS
  it glides up to 1.1° too flat (at 110 KCAS: JSBSim's drag has a kink where the elevator passes 0, CDDe =
  0.06 |δe|). α at which no elevator within the stops trims are left out of the fit (clean above 7°).
- flaps (the SDRE planner's table, KCAS): **clean only.** The identified polars (−2…10°): clean C_D,min
  0.0419, K 0.189, C_L,md 0.089, (L/D)max 6.78 at 87.3 KCAS; 10°: 0.0420, 0.163, −0.022, 5.79 at 84.8;
  25°: 0.0704, 0.169, −0.085, 4.02 at 75.0; 40°: 0.0925, 0.154, 0.033, 4.37 at 68.7. With any flap the pa28
  cannot land mains first: its elevator stop holds α only to ≈ 6.6° at 10°, 5.3° at 25°, 3.7° at 40° in free
  air (clean 7.9°; in ground effect, where more lift acts behind the CG, 7.0–7.3° at the clean touchdowns),
  below the 5.76° + |γ| the mains need, and at 25–40° the glide is too steep (−13° to −15°) for the elevator
  left to flare. Calibration flights (3500 ft, mid-window, flare as below): 10° nose first at 70 KCAS
  and 6.5 ft/s (approach 75 KCAS) or at 73 KCAS, pitch 1.6° (approach 88); 25° and 40° nose first at 23–28
  ft/s (40° at approach 90 KCAS: pitch −8°). So the planner flies clean: glide min 87 KCAS (the identified
  polar's minimum-drag speed; the elevator-limited minimum is lower, 61.2 KCAS), glide max 110 KCAS (about 10
  below V_NO, 121 KCAS), approach 75 KCAS (the handbook's 85 mph flaps up, the sheet's 74 KIAS; 1.3 V_S =
  75 KCAS; at 75 KCAS the glide needs −12° of elevator, which leaves the flare 16°), no flap extension speed;
  the float from the 35 ft gate to touchdown measured with the SDRE law's flare
  (``scripts/calibrate_float.py --aircraft pa28``, mid-window targets, not acceptance cases): 697 ft from
  3500 ft, 711 from 4500, 709 from 2500: 700 ft.
- touchdown sink 0.5 ft/s (both laws' flares; the Cessnas' 1.5): the pa28 reaches the mains-first attitude
  only within about 1° of its elevator stop, at ≈ 59–60 KCAS, so its flare holds off until it has slowed
  there (the handbook's "hold the nose wheel off"). With 1.5 ft/s the SDRE touched nose first (5.2° pitch at
  61 KCAS), with 1.0 ft/s at 5.7–5.9° (at the edge), with 0.5 ft/s at 6.3–6.6° and 1.1–1.2 ft/s sink.
- baseline: best glide 88 KCAS (measured on JSBSim, L/D 6.89; the sheet's 71 KIAS is on the back side of
  JSBSim's polar, L/D 6.1, where speed-on-path control reverses), 110 KCAS fastest, approach 75 KCAS (as the
  SDRE's); flare pitch floor 6.5° (the mains-first attitude, 5.76°, plus 0.7°; the elevator stop ends the
  flare at 6.0° pitch): without it (touchdown sink 1.5 or 0.5 ft/s) the baseline touched nose first at 67–71
  KCAS and 1.9–3.3° pitch; a floor of 6.0° touched nose first or flat in 2 of 6 calibration flights, 7.0° flat
  in the one tried. The margin is small: the baseline's touchdowns are at 6.0° pitch, 0.24° above the
  mains-first attitude.
- idle glides with the elevator frozen (flaps 0, throttle 0, engine idling, mean over 150–200 s after the
  freeze at 6000 ft; the report): +2°: −9.05° at 101.6 KCAS; −2°: −8.31° at 91.9 KCAS. From the project's
  start at 150 ft/s (no trim at 220.1 ft/s exists; here it trims as a −1.5° powered descent at 81.3 KCAS); an
  untrimmed start at 220.1 ft/s gives the same means within 0.02° and 0.1 KCAS. No zoom, no stall, pitch
  within 30°: the pa28 needs so much up-elevator that ±2° dives it to 92–102 KCAS.
- start: 150 ft/s TAS (the report: no level trim at 220.1 ft/s at any height, the propeller held at full
  coarse pitch by the project's ``fcs/advance-cmd-norm`` 0 leaves 110–117 hp); at 150 ft/s it trims level
  at 3000 ft (85.0 KCAS, throttle 0.91) and 4000 ft (83.8 KCAS, throttle 0.95), and as a −0.5° descent at
  4500–5000 ft.

What is not believable about JSBSim's pa28 (so read its results as those of a pa28-like aircraft):

- its engine-out glide: (L/D)max 6.89 at 88 KCAS (the report), where a real Cherokee 180 glides at about 9
  (general knowledge, not checked against a source) at the sheet's 71 KIAS; at 71 KCAS the model gives 6.1.
  The fixed gear adds ΔC_D 0.03 to C_Do 0.019 (pa28.xml). From 5000 ft it glides 5.6 nm, the Cessnas 9.2–9.3;
- its pitch authority: power off it cannot be slowed below 61.2 KCAS clean or 68.4 KCAS at full flap (the
  elevator stop; C_mo +0.07 and C_mδe −0.603/rad in pa28.xml), so it cannot stall, where the sheet's V_S is 58
  KCAS clean and 49 KCAS at 40°; and it cannot land mains first with flap;
- its flap lift: CLDf is 0.065 at 15°, 0.016 at 25° and 0.254 at 40° (not monotonic), and CmDf ends at 35°;
- its propulsion: a 180 hp IO-360 with a constant-speed propeller, where the Cherokee 180 has a carburetted
  O-360 and a fixed-pitch propeller; the real aircraft's all-moving stabilator is modelled as an elevator.
"""

from aircraft.spec import (AircraftSpec, BaselineSpeeds, ControlRanges, FlapSetting, Gear, IdleGlide, Limits,
                           limit_sink_fps)

SPEC = AircraftSpec(
    name="pa28",
    description="Piper PA-28-180 Cherokee (JSBSim pa28)",
    jsbsim_model="pa28",
    controls=ControlRanges(elevator_deg=(-28.0, 23.0), aileron_deg=(-30.0, 15.0),
                           flap_detents_deg=(0.0, 10.0, 25.0, 40.0), flap_full_deg=40.0),
    gear=Gear(nose_unit=0, main_units=(1, 2), reach_ft=30.0, mains_first_pitch_deg=5.76),
    limits=Limits(vne_kcas=148.0, alpha_stall_deg=18.0, limit_sink_fps=limit_sink_fps(2400.0, 160.0)),
    wing_area_ft2=160.0,
    design_model="identified",
    identification_alpha_deg=(-2.0, 10.0),
    flaps=(
        FlapSetting(0.0, 87.0, 110.0, 75.0, 999.0, 700.0),
    ),
    touchdown_sink_fps=0.5,
    baseline=BaselineSpeeds(best_glide_kcas=88.0, max_glide_kcas=110.0, approach_kcas=75.0,
                            flare_pitch_floor_deg=6.5),
    idle_glides=(IdleGlide(2.0, -9.05, 101.6), IdleGlide(-2.0, -8.31, 91.9)),
    start_tas_fps=150.0,
)
