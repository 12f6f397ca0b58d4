# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4, stage 2): actions from softmax(10 *
# outputs) (pipe_beta10) and the elitist replayed in every generation (pipe_replay). learner=pipe
# only.
reading: pipe_beta10_replay
learner:
  inv_temp: 10.0
  elitist_replay: true
