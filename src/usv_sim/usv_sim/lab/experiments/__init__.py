"""Experiment machinery beyond single batches: parameter calibration and evaluation statistics."""
