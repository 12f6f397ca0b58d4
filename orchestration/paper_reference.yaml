# Reference data: the paper's own numbers, printed beside ours by the report stage.
# Wiering, Salustowicz & Schmidhuber (1999), "Reinforcement Learning Soccer Teams with
# Incomplete World Models", Autonomous Robots 7(1).
# Table 1 (1 player) and Table 2 (3 players): "Best average score differences for different
# learning methods against opponents of varying strengths" (goals for - goals against, summed
# over the 20 test games of the best test phase, averaged over 20 simulations).
# Keys: team size -> learner -> opponent Pr -> [goals for, goals against].
source: "Wiering, Salustowicz & Schmidhuber 1999, Tables 1 and 2"
# what one test phase of the tables is: 20 test games of 5000 steps (section 4). The report
# compares the size of a score only with phases of the same shape.
test_phase: {test_games: 20, game_steps: 5000}
tables:
  1:
    cmac_model: {1.0: [85, 2], 0.75: [68, 3], 0.5: [27, 1], 0.25: [6, 15], 0.0: [1, 146]}
    cmac_q:     {1.0: [92, 6], 0.75: [52, 23], 0.5: [10, 7], 0.25: [1, 4], 0.0: [0, 13]}
    pipe:       {1.0: [225, 18], 0.75: [127, 35], 0.5: [19, 13], 0.25: [0, 3], 0.0: [0, 10]}
  3:
    cmac_model: {1.0: [161, 31], 0.75: [236, 100], 0.5: [84, 70], 0.25: [6, 20], 0.0: [0.3, 0]}
    cmac_q:     {1.0: [111, 26], 0.75: [36, 73], 0.5: [13, 58], 0.25: [3, 23], 0.0: [0, 24]}
    pipe:       {1.0: [297, 18], 0.75: [163, 64], 0.5: [30, 31], 0.25: [0, 11], 0.0: [0, 21]}
notes:
  "1/cmac_model/0.0": "Although CMAC-models were sometimes able to score 7 goals, they also sometimes lost 0-760."
