# Monte Carlo robustness of the paper's experiment to kinetic and heat-transfer uncertainty.
name: robustness
scenario: paper.yaml
variants: 32
seed: 2002
perturb:            # relative, uniform within +-X on the true plant (FMU start values)
  k: 0.3
  E: 0.1
  alpha: 0.2
workers: 2
