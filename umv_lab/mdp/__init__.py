"""The term library: functions and classes that managers refer to by name in task configs."""

from umv_lab.mdp import (  # noqa: F401  (importing registers the terms)
    actions,
    commands,
    curriculum,
    events,
    guideline_command,
    guideline_rewards,
    guideline_terminations,
    observations,
    pose,
    rewards,
    terminations,
    terrain,
    terrain_curriculum,
    waypoint,
)
