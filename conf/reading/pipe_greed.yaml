# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4): a fifth evolved tree G, the
# greediness; actions drawn from softmax(|G(x)| * outputs), so evolution sets how sharp the policy is
# in each state. learner=pipe only.
reading: pipe_greed
learner:
  greediness: true
