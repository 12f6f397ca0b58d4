# The fidelity study's reduced protocol (docs/fidelity.md; our default, not the paper's): sized so
# that a sweep over every reading runs in hours on 2 cores.
name: study
seeds: 10
test_games: 10
t_end: null
test_at_start: false
schedules:        # per schedule: training games and test interval (each learner's: learners/__init__.py)
  default: {train_games: 60, test_every: 10}   # cmac_model, random, and a learner without its own
  cmac_q: {train_games: 60, test_every: 10}
  pipe: {train_games: 300, test_every: 50}
  facts: {train_games: 10, test_every: 10}    # still, forward: scripted, never learn (simulator facts)
