"""Making one seeded run: the runner, the context a training loop or study writes through, seeding, checkpoints,
evaluation, diagnostics and provenance. The algorithms, envs and studies it runs sit beside it
(harness/algorithms/, harness/envs/, harness/experiments/) in the same layer."""
