# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, sensitivity of pipe_beta10_eps100):
# softmax(10 * outputs), epsilon 10. learner=pipe only.
reading: pipe_beta10_eps10
learner:
  inv_temp: 10.0
  epsilon: 10.0
