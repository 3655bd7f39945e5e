# yaml-language-server: $schema=cvtsize.schema.json
# cvtsize reference spec: the truck constant-speed power take-off (CS-PTO) of
# chapter 2 of Aladağlı (2015), "Advanced CVT Modeling and Control".
# Values marked ASSUMPTION are not given by the thesis; see
# docs/models.md §10 for how they were chosen.
# A bare number is read in the unit named in the field's description
# (README, "The spec"); a string may carry its own unit ("3000 rpm", "40 bar").
name: CS-PTO (thesis ch. 2)
layout: pto

engine:
  name: truck Diesel engine
  speeds:                      # fig. 2.8
    idle: 550 rpm
    cruise: 1200 rpm
    nominal: 1900 rpm
    overspeed: 2500 rpm        # long-term over-speed: the top of the served band
    peak: 3000 rpm             # short-term peak
    misuse: 3500 rpm
  max_acceleration: 1200 rpm/s # section 2.3.1

load:
  kind: generator
  speed: 3000 rpm              # 400 V at constant frequency
  tolerance: 5 %
  power: 30 kW                 # section 2.3.1: up to 30 kW continuous
  power_basis: shaft           # read at the generator shaft: the 116 N·m it puts on the
                               # secondary sits just below the 120 N·m measured peak;
                               # the electrical reading (30 kW / 0.87) would exceed it
  efficiency: 0.87             # generator efficiency, section 2.5

load_cases:
  - name: rated
    kind: continuous
    power: rated
  - name: part load
    kind: continuous
    power: 10 kW               # the thesis's efficiency measurements (section 2.5.1)
  - name: start-up peak
    kind: peak
    torque: 120 N*m            # section 2.3.1: measured at generator start-up
    shaft: secondary

drive:
  initial_belt:
    ratio: auto                # the rule gives the thesis's 2.4
  final_belt:
    ratio: auto                # the rule gives the thesis's 1.22
  ratio_step: 0.01

variator:
  type: chain
  name: PIV RHVF 143           # section 2.3.2, rated output 40 kW
  half_sheave_angle: 11 deg    # ASSUMPTION: common half sheave angle (docs/models.md §10)
  traction_coefficient: 0.09   # eq. 2.27
  centre_distance: 140 mm      # ASSUMPTION: A.13 fits 120 … 160 mm; 140 mm keeps sheaves
                               # of radius_max clear of each other (a > 2 r_max)
  radius_min: 27.7 mm          # ASSUMPTION: the radii A.13 implies (docs/models.md §10)
  radius_max: 67.6 mm          # ASSUMPTION: idem; belt length derived from both radii
  rated_power: 40 kW
  max_input_speed: 6000 rpm    # fig. 2.8: primary speed at the long-term over-speed

clamping:
  c_s: 0.3                     # eq. 2.27
  tau_max: 120 N*m             # eq. 2.27
  required_safety_factor: 1.2  # ASSUMPTION: not stated in the thesis
  kappa_model: fit             # eq. A.18
  speed_side_floor: true       # NOT in the thesis: without it the down-shift arrangement
                               # leaves the secondary at F_κ/κ (s_f ≈ 0.8 at 30 kW);
                               # `cvtsize check` with `false` shows the shortfall

actuation:
  max_pressure: 60 bar         # ASSUMPTION: the original system ran 40 bar
  oil_density: 870 kg/m^3      # ASSUMPTION: mineral ATF
  primary:
    piston_geometry:           # ASSUMPTION: area 117 cm² (docs/models.md §10: 7 L/min at 10 mm/s)
      outer_radius: 64.2 mm
      inner_radius: 20 mm
      feed_radius: 20 mm
  secondary:
    piston_geometry:           # ASSUMPTION: as the primary
      outer_radius: 64.2 mm
      inner_radius: 20 mm
      feed_radius: 20 mm
    spring:                    # ASSUMPTION: spring to UD (section 2.3.2), values not given
      preload: 2000 N
      stiffness: 50 N/mm

requirements:
  ratio_margin: 0              # the thesis uses the variator down to its UD
  coverage_margin: 0.2

hydraulics:                    # section 2.3.2; docs/models.md §6, §9
  acceleration:                # ASSUMPTION: the thesis gives one maximum, ~1200 rpm/s, and
                               # designs for 10 mm/s; with this geometry 1200 rpm/s gives
                               # 9.9 mm/s at cruise, so it is read as holding from cruise up.
                               # Below cruise the loaded engine is taken to reach at most
                               # 600 rpm/s (the largest of the analysis grid, eq. 2.18).
                               # A flat 1200 rpm/s would need ~20 mm/s at idle.
    engine_speed: [550 rpm, 1200 rpm, 2500 rpm]
    acceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]
    deceleration: [600 rpm/s, 1200 rpm/s, 1200 rpm/s]
  max_axial_speed: 12 mm/s     # ASSUMPTION: the thesis's 10 mm/s requirement + 20 %
  clutch_flow: 0.5 L/min       # ASSUMPTION: not given
  lubrication_flow: 1 L/min    # ASSUMPTION: not given
  leakage_flow: 0.5 L/min      # ASSUMPTION: not given
  clutch_pressure: 15 bar      # ASSUMPTION: not given
  component_max_pressure: 50 bar  # ASSUMPTION: proportional pressure-reducing valves
  flow_margin: 0.1
  pump:
    drive: generator           # CVT output shaft, constant speed (section 2.3.2)
    speed_ratio: 1.0           # ASSUMPTION: pump at generator speed
    displacement: auto
    volumetric_efficiency: 0.9 # ASSUMPTION: gear pump
    efficiency: 0.98           # section 2.3.2 (η_pump ≈ 0.98)
    max_pressure: 60 bar       # ASSUMPTION
  line_pressure:
    strategy: regulated        # line-pressure valve holds the highest need (section 2.3.2)
    margin: 2 bar              # ASSUMPTION: regulation margin
  baseline:                    # the RHVF 143's own system: 10 L/min at 40 bar, ~700 W
    flow: 10 L/min
    pressure: 40 bar
    efficiency: 0.98

control:                       # section 2.4, appendix A; docs/models.md §5–§8
  sigma_ide:                   # table 2.1 [1/(rad·N)]; goes ≤ 0 below r ≈ 0.474 (reported)
    kind: piecewise
    breaks: [0.67, 0.88, 1.02, 1.39]
    c_m: [7.8e-7, 3.5e-7, 19e-7, 5.5e-7, 19e-7]
    c_n: [-3.7e-7, -0.83e-7, -14e-7, -0.76e-7, -20e-7]
    fitted_on:                 # table 2.1: identified on the CS-PTO's chain variator
      source: table 2.1 (identified on the PIV RHVF 143 chain variator)
      variator_type: chain
      ratio: [0.5, 2.0]         # ASSUMPTION: fig. 2.12's measurements span r_ω 0.5 … 2 (as
                               # fig. 2.11's); the fit's first segment falls to zero at
                               # r = 0.474 below them, where it asks for unbounded shift forces
  grid:                        # eq. 2.18: the thesis's 5 × 6 points at 3000 rpm, rated load
    engine_speed: [550 rpm, 900 rpm, 1300 rpm, 1700 rpm, 2500 rpm]
    engine_acceleration: [-600 rpm/s, -100 rpm/s, -10 rpm/s, 10 rpm/s, 100 rpm/s, 600 rpm/s]
  valve:                       # G_h: valve command [-] → clamping force [N]
    - name: nominal            # ASSUMPTION: 100 dB static gain (fig. 2.14's low-frequency
                               # level), a 5 Hz lag and a 2 ms delay; the text copy gives no
                               # curve between (README "Control": fig. 2.14's −600° at
                               # 100 Hz, read as a 15 ms delay, leaves no gain feasible)
      gain: 1e5 N
      poles: [5 Hz]
      delay: 2 ms
  bounds:                      # eq. 2.33/2.34
    inner_sensitivity: {max: -30 dB, below: 10 rad/s}   # ASSUMPTION: "ω < 10 Hz" read as
                               # ω in rad/s: in Hz no P or PI gain meets it with this valve
                               # (the thesis says its gains meet the bounds at most points)
    speed_sensitivity: {max: -26 dB, below: 0.1 rad/s}       # ASSUMPTION: idem
    disturbance_sensitivity: {max: -16 dB, below: 0.1 rad/s} # ASSUMPTION: idem
  margins:
    gain: 6 dB                 # ASSUMPTION: textbook minimum (GM ≥ 2)
    phase: 30 deg              # ASSUMPTION: textbook minimum
  inner:
    structure: PI              # no P gain is feasible for either loop (README "Control")
  outer:
    structure: PI

simulation:                    # the design through the WHTC in the time domain
  cycle: whtc                  # UN GTR No. 4, bundled
  whtc:                        # ASSUMPTION: the cycle's denormalization needs the engine's map
                               # speeds n_lo, n_pref, n_hi; these are a 9 L truck Diesel's (the
                               # thesis's rig engine, the DAF PR 9.2L: its map is not in the text)
    low_speed: 1000 rpm
    preferred_speed: 1300 rpm
    high_speed: 2200 rpm
  switch_blend: 0.5 s          # ASSUMPTION: not in the thesis. A.1 switches arrangements as a
                               # step; the pressure loop's step response then dips the σ side
                               # to s_f 1.14 in the envelope's band runs (0.79 in its
                               # uncertainty corners): 0.5 s blends it out
  floor_margin: 7 %            # ASSUMPTION: not in the thesis. The controller commands the
                               # speed-side floor at s_f 1.284: its pressure loop (28 % step
                               # overshoot) follows a falling σ force to the floor with an
                               # undershoot, which would take a floor commanded at exactly 1.2
                               # down to s_f 1.18 on the nominal plant, 1.13 in the corners
  envelope:                    # the runs besides the WHTC (docs/models.md §11.4)
    load_step_time: 50 ms      # ASSUMPTION: the generator's converter takes its load up over
                               # 50 ms; an instant step from part load to the start-up peak
                               # slips (s_f 0.62 for 9 ms)
    corner_time: 0.2 s         # ASSUMPTION: the engine's acceleration reaches the envelope's
                               # rate over 0.2 s (turbocharger, governor); a step of ω̇_e at
                               # the ramps' ends dips the σ side to s_f 1.19, and in the
                               # uncertainty corners to 0.82 (a slip of 36 ms)
  uncertainty:                 # ASSUMPTION: how far the variator may be from its models
    plant_shift_scale: [0.7, 1.4]  # σ_Ide within −30 % … +40 % of table 2.1
    kappa_error: [-3 %, 3 %]   # κ within ±3 % of the fit (eq. A.18)
    valve_gain: [-3 dB, 3 dB]  # the valves' static gain, unit to unit and with temperature
    valve_delay: [1.5 ms, 3 ms]  # about the 2 ms assumed (run as whole steps: 1.33, 3.33 ms)
    traction_coefficient: [0.08, 0.1]  # μ ±11 % about eq. 2.27's 0.09

waive:                         # accepted model-validity findings, each with its reason, so that
                               # the strict pre-commit hook passes (README "CI and review")
  - check: clamping.kappa_range.*
    reason: eq. A.18's κ fit was measured at Ψ_s 0.2 … 0.5 and r 0.5 … 2 (fig. 2.11); the thesis's own strategy (eq. 2.27, c_s = 0.3) runs at Ψ_s 0.52 … 0.83 and the served band reaches r = 0.41, so the fit is extrapolated, as in the thesis, until κ is measured there on the RHVF 143
  - check: control.kappa_range
    reason: the same extrapolation of eq. A.18 at the control grid's points (Ψ_s 0.76 … 0.83); the fit is the only κ map the thesis gives for this variator
  - check: simulation.model_validity
    reason: the same extrapolation of eq. A.18 over the WHTC and the envelope runs (κ outside its fitted range for nearly the whole run, Ψ_s above 0.5); Ide's σ below its fitted r = 0.5 (and above r = 2 in the uncertainty corners) runs on the hold fallback, σ(0.5) and σ(2), for about 23 s of the WHTC
  - check: control.sigma_valid
    reason: table 2.1's σ_Ide fit crosses zero at r = 0.474, below the r 0.5 … 2 fig. 2.12 measured; the control grid's 2500 rpm points (r = 0.41, the long-term over-speed at UD) lie there and are left out of the loop design, as no shift model of the thesis covers them
  - check: control.open_loop
    reason: M1 > 0 at 1700 rpm, -600 rpm/s is the plant's own dynamics (an open-loop-unstable speed loop there, appendix A's M1), not a model's limit; the loops are designed with the pole counted in the Nyquist test and control.outer.stable passes
  - check: hydraulics.shift_model
    reason: below r = 0.5 (above about 2050 rpm, down to UD at 2500 rpm) table 2.1's σ_Ide is outside the ratios it was fitted over and its shift gain reaches zero at r = 0.464 (no finite shift force); the line is judged while shifting at those 10 of 43 band points on the simulation's hold fallback, σ(0.5), the same as the time domain runs
