# A short version of the paper scenario for tests and quick looks: one 1500 s record.
name: short
description: One estimation of 5 iterations on a 1500 s record of the CSTR FMU.
plant:
  fmu: ../fmus/CSTR.fmu
  input: {name: q_CH_cmd, scale: 1.0e-6, range: [0.0, 2.33], unit: cm3/s}
  output: {name: T, unit: K}
  monitor:
    - {name: q_CH, scale: 1.0e-6}
operating_point:
  y: 303.15
sampling_time: 1.0
horizon: 1500.0
setpoint:
  - {time: 0.0, value: 303.15}
  - {time: 50.0, value: 306.15}
noise: {sigma: 0.02, seed: 7}
nominal:
  linearise:
    start_values: {k: 1.785e-3, E: 10000.0}
design:
  mu: 1.0
  phi: 1.0e6
  observer: -0.003
estimations: 1
identification: {iterations: 5}
