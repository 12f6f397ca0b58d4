# @package _global_
# Fidelity study reading (issue 9): the combination of `optimistic` and `polar`.
reading: optimistic_polar
learner:
  q_init: 1.0
  filters: polar
