# @package _global_
# Fidelity study reading (docs/fidelity.md): the 2-D (distance, angle) filters of `polar` with n_c = 10
# (the paper's Discussion reports both variations, combined filters and 10 / 11 cells).
reading: polar_nc10
learner:
  filters: polar
  n_c: 10
