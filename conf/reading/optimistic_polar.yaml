# @package _global_
# Fidelity study reading (docs/fidelity.md): the combination of `optimistic` and `polar`.
reading: optimistic_polar
learner:
  q_init: 1.0
  filters: polar
