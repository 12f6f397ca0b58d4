# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4): actions drawn from softmax(10 *
# outputs), nearly the largest output. learner=pipe only.
reading: pipe_beta10
learner:
  inv_temp: 10.0
