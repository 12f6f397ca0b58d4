# The app's configuration (docs/reading.md §4, §5): what Hydra composes. Every key's default,
# allowed values and meaning are in its schema (orchestration/config.py: Config and its
# sections; sim: soccer/config.py; learner: each learner's module); conf/ holds the value files
# of the protocols, team sizes, opponents and readings.
defaults:
  - config_schema
  - sim: default
  - learner: cmac_model
  - opponent: default
  - team: "1"
  - protocol: paper
  - reading: default       # a named set of overrides (conf/reading/): the fidelity study's axis
  - _self_
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - override hydra/launcher: farm
  - override hydra/sweeper: farm

hydra:
  run:
    dir: .
  output_subdir: null
  sweep:                   # Hydra writes only its multirun.yaml here; results go to MLflow
    dir: ${oc.env:TMPDIR,/tmp}/soccer-farm-sweeps/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
