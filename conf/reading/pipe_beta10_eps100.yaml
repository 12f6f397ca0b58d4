# @package _global_
# The PIPE reading that the rule of docs/fidelity.md (round 4) chose, declared before its runs. A
# DEPARTURE from the project's PIPE (whose settings the paper leaves to its reference [22]):
# actions drawn from softmax(10 * outputs) instead of softmax(outputs) (pipe_beta10), and the
# fitness constant epsilon 100 instead of 1, so that every generation learns at about the full
# rate lr (pipe_eps100). Everything else is the default PIPE. learner=pipe only.
reading: pipe_beta10_eps100
learner:
  inv_temp: 10.0
  epsilon: 100.0
