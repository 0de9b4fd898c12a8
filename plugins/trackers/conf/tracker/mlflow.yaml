# tracker=mlflow: one MLflow run per morphdev run, a sweep's jobs in one experiment; by
# default in the store mlruns/ of the sweep directory (a single run's: of its run directory).
defaults:
  - /schema/tracker/mlflow@_here_
  - _self_
