# Seconds per trial, for CI: short games, few of them. Checks plumbing, not learning.
name: smoke
seeds: 2
test_games: 2
t_end: 300
test_at_start: false
schedules:        # per schedule: training games and test interval (each learner's: learners/__init__.py)
  default: {train_games: 4, test_every: 2}   # cmac_model, random, and a learner without its own
  cmac_q: {train_games: 4, test_every: 2}
  pipe: {train_games: 20, test_every: 10}
  facts: {train_games: 4, test_every: 2}    # still, forward: scripted, never learn (simulator facts)
