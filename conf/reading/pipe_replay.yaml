# @package _global_
# A DEPARTURE from the project's PIPE (docs/fidelity.md round 4): the elitist re-evaluated; it plays
# again in the first of the 10 slots of every generation after the first, its fitness the mean of all
# its games, so a lucky one-game elitist regresses and is replaced. learner=pipe only.
reading: pipe_replay
learner:
  elitist_replay: true
