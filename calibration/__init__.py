"""Calibration, sweeps and uncertainty above the master: each model evaluation is a whole
`master run` of a scene with `--set` overrides, run as a task on Dask distributed (a local
cluster by default, a scheduler address for many machines). `python -m calibration --help`."""
