"""usv-tune: guidance parameters searched with Optuna on training trials, reported on others."""
