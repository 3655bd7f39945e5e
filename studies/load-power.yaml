# yaml-language-server: $schema=study.schema.json
# How likely is the CS-PTO to fail when the load it is asked to carry is uncertain?
# load.power uniform on 25 … 45 kW against the variator's rated 40 kW: the check
# clamping.rated_power fails with probability (45 − 40)/(45 − 25) = 0.25 exactly
# (tests/test_study.py compares the sweep's interval with it).
spec: ../specs/cs-pto.yaml
method: montecarlo
samples: 16
seed: 1
stages: static
vary:
  load.power: {uniform: [25 kW, 45 kW]}
