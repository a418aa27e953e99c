"""Batches past one process pool: runs as data, executed locally or on Dask, journalled."""
