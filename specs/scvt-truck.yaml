# yaml-language-server: $schema=cvtsize.schema.json
# cvtsize reference spec: the series CVT (SCVT) of chapter 4 of Aladağlı (2015) for a
# DAF LF45 truck: 4.5 L Diesel, 700 N·m, 136 kW, ratio coverage 11.6 (section 4.2).
# The thesis gives no variator geometry, piston data or shift-model constants for the
# SCVT; every such value is marked ASSUMPTION.
name: SCVT truck (thesis ch. 4)
layout: scvt

engine:
  name: 4.5 L turbocharged Diesel (DAF LF45)
  speeds:
    idle: 600 rpm              # ASSUMPTION: truck Diesel idle
    overspeed: 2500 rpm        # ASSUMPTION: rated-speed governor
  max_acceleration: 1000 rpm/s # ASSUMPTION

driveline:                     # section 4.2
  max_torque: 700 N*m
  max_power: 136 kW
  input_ratio: 1.0             # ASSUMPTION: engine drives A's primary directly
  required_coverage: 11.6

load_cases:
  - name: full load
    kind: continuous
    power: rated               # 700 N·m up to the full-load curve's corner
  - name: torque peak
    kind: peak
    torque: 770 N*m            # ASSUMPTION: +10 % dynamic overshoot
    shaft: engine

variators:                     # A's secondary and B's primary on the intermediate shaft
  coupling: multiply           # both shift the same way: coverage = product
  A:
    type: chain
    name: GCI chain            # section 4.2: Gear Chain Industrial chains
    half_sheave_angle: 11 deg  # ASSUMPTION
    traction_coefficient: 0.09 # ASSUMPTION: as the CS-PTO's chain
    centre_distance: 170 mm    # ASSUMPTION
    radius_min: 40 mm          # ASSUMPTION
    radius_max: 79 mm          # ASSUMPTION: radii of A and B chosen so that the coupled
                               # travel gives the thesis's 11.6
    rated_power: 150 kW        # ASSUMPTION
    max_input_speed: 3000 rpm  # ASSUMPTION
  B:                           # larger pulleys: B carries the larger torque (section 4.2)
    type: chain
    name: GCI chain
    half_sheave_angle: 11 deg  # ASSUMPTION
    traction_coefficient: 0.09 # ASSUMPTION
    centre_distance: 220 mm    # ASSUMPTION
    radius_min: 52 mm          # ASSUMPTION
    radius_max: 91 mm          # ASSUMPTION: B's primary span = A's secondary span
    rated_power: 150 kW        # ASSUMPTION
    max_input_speed: 6000 rpm  # ASSUMPTION

clamping:
  c_s: 0.3                     # ASSUMPTION: as the CS-PTO (eq. 2.27); not used by the chain
  tau_max: 700 N*m             #   strategy of the SCVT, which clamps every pulley at s_f ≥ 1.3
  required_safety_factor: 1.3  # ASSUMPTION
  kappa_model: cft             # CFT (eq. 4.10–4.13): the A.18 fit belongs to the CS-PTO chain

actuation:                     # only A's primary and B's secondary are actuated
  max_pressure: 70 bar         # ASSUMPTION: servo pumps rated 70 bar
  oil_density: 870 kg/m^3      # ASSUMPTION
  primary:                     # A's primary
    piston_geometry:           # ASSUMPTION
      outer_radius: 110 mm
      inner_radius: 30 mm
      feed_radius: 30 mm
  secondary:                   # B's secondary
    piston_geometry:           # ASSUMPTION
      outer_radius: 130 mm
      inner_radius: 35 mm
      feed_radius: 35 mm
    spring:                    # ASSUMPTION
      preload: 3000 N
      stiffness: 60 N/mm

requirements:
  coverage_margin: 0

servo_pumps:                   # section 4.2, fig. 4.2
  max_shift_rate: 0.5 1/s      # ASSUMPTION: overall ratio rate to size for
  leakage_flow: 0.3 L/min      # ASSUMPTION
  pressure_pump: {efficiency: 0.85, max_pressure: 70 bar}   # ASSUMPTION
  shift_pump: {efficiency: 0.85, max_pressure: 70 bar}      # ASSUMPTION
  valve_pump_efficiency: 0.9   # ASSUMPTION: the valve-based system compared against

shift_models:                  # section 4.3–4.4; the text gives no SCVT constants
  load_case: full load
  force_offset: 2 kN           # a shift: A's primary 2 kN above its equilibrium
  calibrate_at: {engine_speed: 1500 rpm, ratio: 1.0}   # the other models' constants are
                               # identified from Ide here (they agree at this point)
  evaluate_at:
    - {engine_speed: 800 rpm, ratio: 0.35}
    - {engine_speed: 1500 rpm, ratio: 1.0}
    - {engine_speed: 2200 rpm, ratio: 2.5}
  A: {sigma_ide: 3e-7}         # ASSUMPTION: the CS-PTO's σ_Ide order of magnitude (table 2.1)
  B: {sigma_ide: 3e-7}         # ASSUMPTION
