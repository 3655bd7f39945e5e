# yaml-language-server: $schema=study.schema.json
# The smallest pistons of the CS-PTO (both outer radii, one value) whose pressures every
# check accepts: `cvtsize size studies/size-pistons.yaml -o sized.yaml`.  The static stages
# judge it (stages: static): run `cvtsize check sized.yaml` for the control loops and the
# drive cycle too.
spec: ../specs/cs-pto.yaml
stages: static
design:
  piston_radius:
    paths: [actuation.primary.piston_geometry.outer_radius,
            actuation.secondary.piston_geometry.outer_radius]
    bounds: [45 mm, 75 mm]
minimize: clamping.piston_area_primary_cm2
tolerance: 0.001
