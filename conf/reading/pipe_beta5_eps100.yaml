# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, sensitivity of pipe_beta10_eps100):
# softmax(5 * outputs), epsilon 100. learner=pipe only.
reading: pipe_beta5_eps100
learner:
  inv_temp: 5.0
  epsilon: 100.0
