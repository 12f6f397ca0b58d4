# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, stage 2): actions from softmax(10 *
# outputs) (pipe_beta10) and epsilon 100, every generation learning at about the full rate
# (pipe_eps100). learner=pipe only.
reading: pipe_beta10_eps100
learner:
  inv_temp: 10.0
  epsilon: 100.0
