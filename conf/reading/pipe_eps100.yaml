# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4): the fitness constant epsilon 100
# instead of 1, so P_TARGET's ratio (eps + FIT(el)) / (eps + FIT(b)) stays near 1 and every
# generation learns at about the full rate lr (with eps 1 a generation worse than a lucky elitist
# learns at a small fraction of it). learner=pipe only.
reading: pipe_eps100
learner:
  epsilon: 100.0
