# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, sensitivity of pipe_beta10): actions
# drawn from softmax(5 * outputs). learner=pipe only.
reading: pipe_beta5
learner:
  inv_temp: 5.0
