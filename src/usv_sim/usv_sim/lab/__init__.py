"""The experiment lab: batches, Dask clusters, Optuna tuning, DNV encounters, studies."""
