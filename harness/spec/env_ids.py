"""The harness's own environment ids, registered with gymnasium by their `module:function` entry points, so that
knowing a task never imports the environments' code (harness/envs/)."""

from __future__ import annotations

_ENVIRONMENTS = {
    "MultiGoal-v0": ("harness.envs.multigoal:MultiGoalEnv", {"goals": "symmetric"}),
    "MultiGoalAsymmetric-v0": ("harness.envs.multigoal:MultiGoalEnv", {"goals": "asymmetric"}),
}


def register_harness_envs() -> None:
    """Register every id once (gymnasium refuses nothing, but re-registering warns)."""
    from gymnasium.envs.registration import register, registry

    for env_id, (entry_point, kwargs) in _ENVIRONMENTS.items():
        if env_id not in registry:
            # 30 steps: the S2AC authors' Multi-goal episode length
            # (SafaMessaoud/S2AC-Energy-Based-RL-with-Stein-Soft-Actor-Critic@07b7e7c STAC/main.py:48, --max_steps 30).
            register(id=env_id, entry_point=entry_point, kwargs=kwargs, max_episode_steps=30)
    if "AntAnyDirection-v5" not in registry:
        # Ant-v5 inside keeps its own 1000-step time limit (harness/envs/ant_directions.py).
        register(id="AntAnyDirection-v5", entry_point="harness.envs.ant_directions:make_ant_any_direction")


def env_kwargs(task: str) -> dict[str, object]:
    """The keyword arguments a harness env id is registered with, found by its id or its slug (lower case)."""
    for env_id, (_, kwargs) in _ENVIRONMENTS.items():
        if task in (env_id, env_id.lower()):
            return dict(kwargs)
    raise KeyError(f"{task!r} is not one of the harness's own environment ids ({', '.join(_ENVIRONMENTS)})")
