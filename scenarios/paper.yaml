# The experiment of docs/method.md section 7 on the committed CSTR FMU.
name: paper
description: |
  Temperature step 303.15 K -> 306.15 K of the laboratory CSTR, three estimations of 10
  iterations of the modified dual-YK identification. Estimation 1 runs the a-priori LQ
  controller designed from the linearisation of the Modelica model with mismatched kinetics
  (k x 1.5, E = 10 kJ/mol instead of 40 kJ/mol); estimations 2 and 3 run controllers redesigned
  from the models identified on the previous record (rule model_aware, see pyid/redesign.py).
plant:
  fmu: ../fmus/CSTR.fmu
  input: {name: q_CH_cmd, scale: 1.0e-6, range: [0.0, 2.33], unit: cm3/s}   # user units cm^3/s
  output: {name: T, unit: K}                                     # K
  monitor:
    - {name: q_CH, scale: 1.0e-6}
    - {name: c_A}
    - {name: T_CH}
  tolerance: 1.0e-8
operating_point:
  y: 303.15            # u is found by a steady-state search on the FMU
sampling_time: 1.0
horizon: 3000.0
setpoint:
  - {time: 0.0, value: 303.15}
  - {time: 100.0, value: 306.15}
noise: {sigma: 0.02, seed: 20021}
nominal:
  linearise:
    start_values: {k: 1.785e-3, E: 10000.0}    # kinetic mismatch: k x 1.5, E = 10 kJ/mol
design:
  mu: 1.0
  phi: 1.0e6
  observer: -0.003
  redesign: {rule: model_aware, factor: 1.5, max_overshoot_pct: 0.5}
estimations: 3
identification: {iterations: 10, standard_order: 3}
