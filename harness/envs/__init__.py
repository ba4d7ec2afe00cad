"""The harness's own environments, registered with gymnasium on import."""

from gymnasium.envs.registration import register, registry

_ENVIRONMENTS = {
    "MultiGoal-v0": ("harness.envs.multigoal:MultiGoalEnv", {"goals": "symmetric"}),
    "MultiGoalAsymmetric-v0": ("harness.envs.multigoal:MultiGoalEnv", {"goals": "asymmetric"}),
}

for _env_id, (_entry_point, _kwargs) in _ENVIRONMENTS.items():
    if _env_id not in registry:
        # 30 steps: the S2AC authors' Multi-goal episode length
        # (SafaMessaoud/S2AC-Energy-Based-RL-with-Stein-Soft-Actor-Critic@07b7e7c STAC/main.py:48, --max_steps 30).
        register(id=_env_id, entry_point=_entry_point, kwargs=_kwargs, max_episode_steps=30)

if "AntAnyDirection-v5" not in registry:
    # Ant-v5 inside keeps its own 1000-step time limit (harness/envs/ant_directions.py).
    register(id="AntAnyDirection-v5", entry_point="harness.envs.ant_directions:make_ant_any_direction")
