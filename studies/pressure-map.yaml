# yaml-language-server: $schema=study.schema.json
# The pass/fail map of the CS-PTO over its load power and its largest pulley pressure
# (a 3 × 3 grid): which check decides each corner, and what the actuation power costs
# against the least safety factor (the Pareto figure).
spec: ../specs/cs-pto.yaml
method: grid
stages: static
vary:
  load.power: {values: [20 kW, 32 kW, 44 kW]}
  actuation.max_pressure: {range: [30 bar, 70 bar], n: 3}
map: [load.power, actuation.max_pressure]
pareto:
  - minimize: hydraulics.actuation_power_max
  - maximize: clamping.safety_min
