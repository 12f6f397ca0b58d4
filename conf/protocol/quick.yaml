# A first run in minutes on 2 cores (1 player: about 4, docs/speed.md): the paper's rules and
# 5000-step games, fewer training games and seeds (our default, not the paper's).
name: quick
seeds: 5
test_games: 10
t_end: null
test_at_start: false
schedules:        # per schedule: training games and test interval (each learner's: learners/__init__.py)
  default: {train_games: 50, test_every: 10}   # cmac_model, random, and a learner without its own
  cmac_q: {train_games: 50, test_every: 10}
  pipe: {train_games: 250, test_every: 50}
  facts: {train_games: 50, test_every: 10}    # still, forward: scripted, never learn (simulator facts)
