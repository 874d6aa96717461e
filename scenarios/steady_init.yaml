# The reactor compiled by our Modelica pipeline in the form another exporter would ship it
# (CSTRLab.ReactorSteadyInit): other names and units (l/min, degC), and initial equations that
# put it at the steady state of the coolant command it sees during initialisation; the input's
# start value (1 cm^3/s) is not the operating point. The toolchain finds u_op, sets it before and
# during initialisation, and every record starts at 303.15 K.
name: steady_init
description: |
  CSTR FMU fmus/ReactorSteadyInit.fmu (rumoca, FMI 2.0; initial equations der(x) = 0 at the input
  it is given). Rough first-order nominal model K = -2.5 K/(cm^3/s), tau = 250 s; u_op found by
  the steady-state search.
plant:
  fmu: ../fmus/ReactorSteadyInit.fmu
  input: {name: F_cool, scale: 0.06, range: [0.0, 2.33], unit: cm3/s}    # cm^3/s -> l/min
  output: {name: theta, offset: -273.15, unit: K}               # K -> degC
  monitor:
    - {name: F_applied, scale: 0.06}
operating_point:
  y: 303.15
sampling_time: 1.0
horizon: 3000.0
setpoint:
  - {time: 0.0, value: 303.15}
  - {time: 100.0, value: 306.15}
noise: {sigma: 0.02, seed: 13}
nominal:
  polynomials: {num: [-0.01], den: [1.0, 0.004]}
design:
  mu: 1.0
  phi: 1.0e6
  observer: -0.003
estimations: 3
identification: {iterations: 10}
