# The paper scenario with a +6 K step: the a-priori controller drives the cooling valve into
# its lower limit (closed) for a good part of the first record, so the valve saturation and the
# anti-windup of the controller (pyid/controller.py, docs/method.md section 6) act on the FMU.
# A golden scenario (tests/golden/saturation/).
name: saturation
description: |
  Temperature step 303.15 K -> 309.15 K of the laboratory CSTR (twice the paper's step), two
  estimations of 10 iterations; the same a-priori mismatch and design as scenarios/paper.yaml.
  The first record closes the valve (q_CH_cmd = 0) for several hundred seconds.
plant:
  fmu: ../fmus/CSTR.fmu
  input: {name: q_CH_cmd, scale: 1.0e-6, range: [0.0, 2.33], unit: cm3/s}
  output: {name: T, unit: K}
  monitor:
    - {name: q_CH, scale: 1.0e-6}
  tolerance: 1.0e-8
operating_point:
  y: 303.15
sampling_time: 1.0
horizon: 3000.0
setpoint:
  - {time: 0.0, value: 303.15}
  - {time: 100.0, value: 309.15}
noise: {sigma: 0.02, seed: 20021}
nominal:
  linearise:
    start_values: {k: 1.785e-3, E: 10000.0}
design:
  mu: 1.0
  phi: 1.0e6
  observer: -0.003
  redesign: {rule: model_aware, factor: 1.5, max_overshoot_pct: 0.5}
estimations: 2
identification: {iterations: 10, standard_order: 3}
