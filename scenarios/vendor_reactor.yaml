# The identification on a vendor FMU of the reactor: other variable names and units (l/min,
# degC), another exporter (C sources built with fmpy.build), no Model Exchange interface.
# Only this file changes: the mapping converts the FMU's units to the toolchain's K and cm^3/s.
name: vendor_reactor
description: |
  CSTR vendor FMU (fmus/vendor/ReactorVendor.fmu). The operating point is found by a
  steady-state search on the Co-Simulation FMU; the nominal model is an engineer's rough
  first-order step-test model (K = -2.5 K/(cm^3/s), tau = 250 s).
plant:
  fmu: ../fmus/vendor/ReactorVendor.fmu
  input: {name: Fc_set, scale: 0.06, range: [0.0, 2.33], unit: cm3/s}   # cm^3/s -> l/min
  output: {name: TR, offset: -273.15, unit: K}                 # K -> degC
  monitor:
    - {name: Fc, scale: 0.06}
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
estimations: 2
identification: {iterations: 10}
