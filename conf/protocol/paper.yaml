# The paper's protocol (section 4; docs/reading.md §3.1).
name: paper
seeds: 20          # paper: 20 simulations per configuration
test_games: 20     # paper: 20 test games per test phase
t_end: null        # null: the simulator's t_end (5000)
test_at_start: false   # also test the untrained team at 0 training games
schedules:        # per schedule: training games and test interval (each learner's: learners/__init__.py)
  default: {train_games: 200, test_every: 10}   # paper: the CMAC model's; also the random baseline
  cmac_q: {train_games: 200, test_every: 20}    # paper
  pipe: {train_games: 1000, test_every: 50}     # paper: 100 generations of 10
  facts: {train_games: 200, test_every: 10}    # still, forward: scripted, never learn (simulator facts)
