"""Training code: one module per algorithm, each with its `train(ctx, hp)` entry point, and their shared parts
(networks, replay buffer, SVGD, RealNVP, the off-policy loop). Imported only to run; the registry a claim names
them by is harness/spec/algorithms.py."""
