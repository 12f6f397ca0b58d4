# @package _global_
# Fidelity study reading (docs/fidelity.md): goals twice as wide (mouth 1.0, half the end wall; the
# default 0.5 is ours, docs/reading.md §1.1: the paper gives no geometry). Random shots score more often,
# so the learner sees more of its own goals early.
reading: sim_goal_wide
sim:
  goal_width: 1.0
