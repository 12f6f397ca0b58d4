# @package _global_
# A DEPARTURE from the paper (docs/fidelity.md round 3), chosen without looking at the task: every pair of input
# components as two offset 2-D tilings (each component's first and second filter of the paper's
# design, 10 / 11 cells: the paper's Discussion reports 10/11 cells as "similar"), 240 filters
# for 1 player (16 components), 552 for 3 (24). Generic and expensive (about 8x / 11x the
# paper's filters per step): a study reading, not the preferred one.
reading: pairs
learner:
  filters:
    - design: pairs
      n_c: 10
