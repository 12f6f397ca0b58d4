# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4): the output mapping three times as
# sharp, actions drawn from softmax(3 * outputs) instead of softmax(outputs). The paper defers PIPE's
# mapping to its reference [22]. learner=pipe only.
reading: pipe_beta3
learner:
  inv_temp: 3.0
