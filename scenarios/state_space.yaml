# An FMI 3.0 plant with array variables: a linear state-space FMU configured by start values as a
# first-order plant K/(tau s + 1), K = -3.6, tau = 300 s (y = x, operating point 0). Its sizes are
# structural parameters (set in configuration mode), its matrices whole-array parameters; the
# mapped signals are elements of the arrays u and y. It integrates with forward Euler at a fixed
# internal step of 1 s and cannot change its communication step.
name: state_space
description: |
  Linear state-space FMU (fmus/vendor/StateSpace.fmu, FMI 3.0 Co-Simulation, arrays), configured as
  K = -3.6, tau = 300 s. Noise-free; rough nominal model K = -3, tau = 250 s.
plant:
  fmu: ../fmus/vendor/StateSpace.fmu
  input: {name: "u[1]", range: [-2.0, 2.0]}
  output: {name: "y[1]"}
  start_values:
    m: 1
    n: 1
    r: 1
    A: [[-0.0033333333333333335]]
    B: [[-0.012]]
    C: [[1.0]]
    D: [[0.0]]
    x0: [0.0]
operating_point:
  y: 0.0
sampling_time: 1.0
horizon: 3000.0
setpoint:
  - {time: 0.0, value: 0.0}
  - {time: 100.0, value: 1.0}
nominal:
  polynomials: {num: [-0.012], den: [1.0, 0.004]}
design:
  mu: 1.0
  phi: 1.0e6
  observer: -0.003
estimations: 2
identification: {iterations: 10, standard_order: 0}
