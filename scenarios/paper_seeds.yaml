# The paper's shape over 20 noise seeds (issue 13): the default scenario with noise seeds
# 20021 + i, i = 0..19, and no plant perturbation. `make sweep S=scenarios/paper_seeds.yaml`;
# report.md counts the variants with the paper's shape (pyid.sweep.paper_shape).
name: paper_seeds
scenario: paper.yaml
variants: 20
seed: 0
perturb: {}
workers: 2
