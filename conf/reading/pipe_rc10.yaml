# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4): the random constant R uniform in
# [0, 10) instead of [0, 1), so that small programs can scale their outputs. learner=pipe only.
reading: pipe_rc10
learner:
  random_constant: {high: 10.0}
