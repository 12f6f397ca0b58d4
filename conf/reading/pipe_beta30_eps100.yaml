# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, sensitivity of pipe_beta10_eps100):
# softmax(30 * outputs), epsilon 100. learner=pipe only.
reading: pipe_beta30_eps100
learner:
  inv_temp: 30.0
  epsilon: 100.0
