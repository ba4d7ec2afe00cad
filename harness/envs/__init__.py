"""The harness's own environments; importing the package registers their ids with gymnasium
(harness/spec/env_ids.py lists them)."""

from harness.spec.env_ids import register_harness_envs

register_harness_envs()
