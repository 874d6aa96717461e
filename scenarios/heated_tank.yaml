# Another plant entirely: an electrically heated tank with a sensor lag (positive gain, kW in).
name: heated_tank
description: |
  Heated stirred tank vendor FMU (fmus/vendor/HeatedTank.fmu): heater power in kW, sensor
  temperature in K. Operating point by steady-state search; rough nominal K = 18 K/kW, tau = 700 s.
plant:
  fmu: ../fmus/vendor/HeatedTank.fmu
  input: {name: Q_set, range: [0.0, 5.0]}
  output: {name: T_s}
  monitor:
    - {name: Q}
operating_point:
  y: 313.15
sampling_time: 1.0
horizon: 4000.0
setpoint:
  - {time: 0.0, value: 313.15}
  - {time: 100.0, value: 316.15}
noise: {sigma: 0.02, seed: 5}
nominal:
  polynomials: {num: [0.0257], den: [1.0, 0.00142857]}
design:
  mu: 1.0
  phi: 6.0e6
  observer: -0.003
estimations: 2
identification: {iterations: 10}
