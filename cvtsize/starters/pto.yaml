# yaml-language-server: $schema={schema}
#
# cvtsize starter spec — layout `pto`: engine → belt drive → variator → belt drive → load.
# Edit the values, then run `cvtsize check {name}`.  `cvtsize schema` prints every key
# with its unit and range; a bare number is read in the unit the schema names, a string
# may carry its own unit ("3000 rpm", "40 bar").  Mark the values you did not take from
# a data sheet with `# ASSUMPTION: why` — the markdown report lists them for the reviewer.
name: my power take-off
layout: pto

engine:
  speeds:                      # the served band is idle … overspeed
    idle: 600 rpm
    overspeed: 2400 rpm
    peak: 2800 rpm             # optional bands above the served one are reported, not served
  max_acceleration: 1000 rpm/s

load:
  kind: generator
  speed: 3000 rpm              # the speed the load must turn at …
  tolerance: 5 %               # … within this band
  power: 20 kW                 # continuous power at the load shaft

load_cases:                    # each is sized up- and down-shifting over the served band
  - name: rated
    kind: continuous
    power: rated               # = load.power
  - name: start-up peak
    kind: peak
    torque: 90 N*m
    shaft: secondary

drive:                         # belt drives before and after the variator
  initial_belt:
    ratio: auto                # or a number; the rule for `auto` is printed in the report
  final_belt:
    ratio: auto

variator:
  type: chain
  half_sheave_angle: 11 deg    # ASSUMPTION: typical chain variator
  traction_coefficient: 0.09   # μ of eq. 2.27
  centre_distance: 140 mm
  radius_min: 27.7 mm          # running-radius limits; the belt length follows from them
  radius_max: 67.6 mm
  rated_power: 40 kW
  max_input_speed: 6000 rpm

clamping:
  c_s: 0.3                     # clamping strategy of eq. 2.27
  tau_max: 120 N*m
  required_safety_factor: 1.2  # ASSUMPTION: choose your own
  kappa_model: fit             # fit (A.18) | cft (4.12/4.13) | table
  speed_side_floor: true       # keep the non-torque side at F_min too (down-shifting)

actuation:
  max_pressure: 60 bar
  primary:
    piston_geometry:
      outer_radius: 64.2 mm
      inner_radius: 20 mm
      feed_radius: 20 mm
  secondary:
    piston_geometry:
      outer_radius: 64.2 mm
      inner_radius: 20 mm
      feed_radius: 20 mm
    spring:
      preload: 2000 N
      stiffness: 50 N/mm

requirements:
  coverage_margin: 0.1         # the variator must cover 10 % more than the band needs

# Optional: a `hydraulics:` section sizes the pump, line pressure and actuation
# power (`cvtsize init --example cs-pto` writes the complete reference design).

waive:                         # accepted findings, each with its reason (cvtsize check shows them)
  - check: clamping.kappa_range.*
    reason: eq. A.18's κ fit was measured at Ψ_s 0.2 … 0.5; a clamping design with s_f ≥ 1.2 runs at Ψ_s ≈ 0.7 … 0.83, so the fit is extrapolated until κ is measured on this variator
