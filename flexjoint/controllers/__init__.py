"""Controllers of the paper: motion stages, torque stages, their composition and baselines."""
