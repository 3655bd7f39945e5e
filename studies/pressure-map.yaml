# yaml-language-server: $schema=study.schema.json
# The pass/fail map of the CS-PTO over its load power and the size of its pistons (both
# outer radii, one value; a 4 × 4 grid): which check decides each design, how much margin
# the others keep (the contours), and what a smaller piston saves in pump displacement
# against the line pressure it needs (the Pareto figure).
spec: ../specs/cs-pto.yaml
method: grid
stages: static
vary:
  load.power: {values: [20 kW, 30 kW, 38 kW, 44 kW]}
  piston_radius:
    paths: [actuation.primary.piston_geometry.outer_radius,
            actuation.secondary.piston_geometry.outer_radius]
    range: [54 mm, 66 mm]
    n: 4
map: [load.power, piston_radius]
pareto:
  - minimize: hydraulics.displacement_cm3
  - minimize: hydraulics.line_pressure_max_bar
