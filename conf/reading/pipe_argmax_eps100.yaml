# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, stage 2): the action of the largest
# output (pipe_argmax) and epsilon 100, every generation learning at about the full rate
# (pipe_eps100). learner=pipe only.
reading: pipe_argmax_eps100
learner:
  action: argmax
  epsilon: 100.0
