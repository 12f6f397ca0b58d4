# @package _global_
# A DEPARTURE from the paper ("it lets all programs play one soccer game", section 3;
# docs/fidelity.md round 4): each program plays 3 training games, its fitness their mean goal
# difference; the budget of 1000 training games stays, so a trial has 33 generations of 10 instead of
# 100. learner=pipe only.
reading: pipe_fit3
learner:
  fitness_games: 3
