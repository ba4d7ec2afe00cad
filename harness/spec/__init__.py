"""What a claim says, checked before anything runs: its file's schema and lint, the tasks, algorithms,
hyperparameters and experiment kinds it may name, the rule language, and the runs and run files it implies."""
