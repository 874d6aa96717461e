# A reactor FMU "from another exporter" that initialises at the steady state of its own
# calibration flow (1 cm^3/s), not at the operating point, and whose reset fails: the toolchain
# finds u_op by its steady-state search, sees y(0) off the operating point, holds u_op until the
# reactor settles, and re-instantiates the FMU before every record.
name: reactor_init
description: |
  CSTR vendor FMU fmus/vendor/ReactorInit.fmu (l/h, degC; Co-Simulation only; initialises at its
  own calibration point; fmi2Reset fails). Rough first-order nominal model K = -2.5, tau = 250 s.
plant:
  fmu: ../fmus/vendor/ReactorInit.fmu
  input: {name: Fc_cmd, scale: 3.6, range: [0.0, 2.33]}     # cm^3/s -> l/h
  output: {name: T_reactor, offset: -273.15}                  # K -> degC
  monitor:
    - {name: Fc, scale: 3.6}
operating_point:
  y: 303.15
sampling_time: 1.0
horizon: 3000.0
setpoint:
  - {time: 0.0, value: 303.15}
  - {time: 100.0, value: 306.15}
noise: {sigma: 0.02, seed: 11}
nominal:
  polynomials: {num: [-0.01], den: [1.0, 0.004]}
design:
  mu: 1.0
  phi: 1.0e6
  observer: -0.003
estimations: 3
identification: {iterations: 10}
