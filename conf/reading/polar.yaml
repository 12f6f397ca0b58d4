# @package _global_
# Fidelity study reading (docs/fidelity.md): each (distance, angle) pair of inputs shares two 2-D filters
# (n_c x n_c and the offset (n_c + 1) x n_c grid) instead of four 1-D ones: the paper's
# Discussion, "filters combining distance and angle input components".
reading: polar
learner:
  filters: polar
