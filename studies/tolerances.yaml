# yaml-language-server: $schema=study.schema.json
# Tolerances of a built CS-PTO: the traction coefficient μ (eq. 2.27's 0.09 as a normal),
# the safety constant c_s, both pistons' outer radius (one linked value) and the pump's
# volumetric efficiency, drawn by a Latin hypercube; which checks fail and which input
# moves them (Spearman's rank correlation of each check's margin).
spec: ../specs/cs-pto.yaml
method: lhs
samples: 16
seed: 7
stages: static
vary:
  variator.traction_coefficient: {normal: {mean: 0.09, sd: 0.004}}
  clamping.c_s: {uniform: [0.2, 0.4]}
  piston_radius:
    paths: [actuation.primary.piston_geometry.outer_radius,
            actuation.secondary.piston_geometry.outer_radius]
    triangular: {lo: 60 mm, mode: 64.2 mm, hi: 66 mm}
  hydraulics.pump.volumetric_efficiency: {truncnormal: {mean: 0.9, sd: 0.03, lo: 0.8, hi: 0.97}}
