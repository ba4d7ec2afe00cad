"""Studies that are not RL training runs (the entropy-estimation study, ...)."""
