# Hydra's basic sweeper (a,b / choice / range / glob, the cross product), without composing every
# job a second time: the farm launcher composes and validates each job itself (one-line errors).
_target_: hydra_plugins.soccer_farm.sweeper.FarmSweeper
max_batch_size: null
params: null
