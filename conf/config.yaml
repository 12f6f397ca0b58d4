# Top-level configuration (docs/reading.md §4, §5). Values here are the embedded defaults.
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

stage: run                 # run | report | replay | fidelity | export
seeds: ${protocol.seeds}   # trials per configuration (paper: 20)
seed_base: 0               # trial i of a configuration uses seed seed_base + i
mlflow:
  tracking_uri: sqlite:///mlflow.db
  experiment: soccer
  policies: final          # policy artifacts of each child run: final | every_phase | none
  flush_s: 5.0             # streamed test phases reach MLflow in batches at most this many seconds apart
report:                    # stage=report
  dir: report              # output folder (replaced as a whole when the report is rebuilt)
  seed: 0                  # seed of the bootstrap confidence bands
  bootstrap: 10000         # bootstrap resamples per interval of goals (points use closed-form Wilson intervals)
  replay: true             # replay the best trial into the report (replay.* settings)
  reading: default         # the reading (conf/reading/) whose trials the figures and tables show
  results: null            # a results CSV (stage=export's, e.g. docs/paper/results.csv): build from it, not MLflow
replay:                    # stage=replay: watch a trial's learned team
  run_id: null             # the trial's child run id (MLflow UI, or the report's best trial)
  phase: null              # null: the final policy; N: the policy after N training games (needs mlflow.policies=every_phase)
  games: 1                 # test games to play and animate
  seed: 0                  # seed of the replayed games
  frame_every: 10          # animate every 10th step (a 5000-step game -> 500 frames)
  fps: 25
  dir: replays             # output folder
export:                    # stage=export: the results as one CSV, a row per (trial, test phase)
  path: results.csv        # the file written (relative to the working folder)
ray:
  address: null            # null: a local Ray on all cores; auto or ray://host:port: a cluster
  num_cpus: null           # local Ray only: cores to use (null: all)
  object_store_mb: 256     # local Ray only: trials pass small records, not arrays
  max_retries: 3           # a trial whose worker or node dies is retried this often
  poll_s: 1.0              # the driver collects streamed test phases at least this often (one actor call each)

hydra:
  run:
    dir: .
  output_subdir: null
  sweep:                   # Hydra writes only its multirun.yaml here; results go to MLflow
    dir: ${oc.env:TMPDIR,/tmp}/soccer-farm-sweeps/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
