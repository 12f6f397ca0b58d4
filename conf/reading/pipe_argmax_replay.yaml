# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, stage 2): the action of the largest
# output (pipe_argmax) and the elitist replayed in every generation (pipe_replay). learner=pipe only.
reading: pipe_argmax_replay
learner:
  action: argmax
  elitist_replay: true
