# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4): the action of the largest output
# (the first on ties), no draw. learner=pipe only.
reading: pipe_argmax
learner:
  action: argmax
