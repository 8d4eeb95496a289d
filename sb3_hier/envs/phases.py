"""The phase a Panda task is in, read from the simulator: approach, grasp, lift, then the task's end state.

These are the stages robosuite's own staged rewards name (``Stack.staged_rewards``: reaching and grasping, lifting
and aligning, stacking), so a picture of an episode can show which stage the policy was in when the manager emitted
each sub-goal::

    from sb3_hier.envs.phases import task_phase, phase_names

    env = gym.make("sb3_hier/PandaStack-v0")
    env.reset(seed=0)
    print(phase_names(env)[task_phase(env)])  # 'approach'

Definitions, on the current simulator state (robosuite's own checks):

* **grasping**: robosuite's ``_check_grasp`` of the gripper on the manipulated object (Lift/PickPlace: the cube;
  Stack: cube A), i.e. both fingers' pads touch it;
* **lifted**: the object's centre more than :data:`LIFT_MARGIN` above the table top (robosuite's Lift success and
  Stack's "lifted" margin);
* Reach: ``reach`` until the task's success check holds, then ``at target``;
* Lift: ``approach`` (not grasping, not lifted), ``grasp`` (grasping, not lifted), ``lift`` (lifted);
* PickPlace: as Lift, then ``at target`` (the task's success: the cube within its radius of the target);
* Stack: as Lift, then ``stacked`` (the task's success: cube A on cube B, released).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

#: metres above the table top at which an object counts as lifted (robosuite's Lift success, Stack's staged reward)
LIFT_MARGIN = 0.04

#: the phases of each task, in the order a successful episode passes through them
PHASES: dict[str, tuple[str, ...]] = {
    "Reach": ("reach", "at target"),
    "Lift": ("approach", "grasp", "lift"),
    "PickPlace": ("approach", "grasp", "lift", "at target"),
    "Stack": ("approach", "grasp", "lift", "stacked"),
}


def _panda(env: gym.Env) -> Any:
    """The PandaEnv under ``env``'s wrappers."""
    from sb3_hier.envs.panda import PandaEnv

    inner = env.unwrapped
    if not isinstance(inner, PandaEnv):
        raise TypeError(f"task phases need a Panda env (sb3_hier/Panda*-v0), got {type(inner).__name__}")
    return inner


def phase_names(env: gym.Env) -> tuple[str, ...]:
    """The phases of ``env``'s task, in order (:data:`PHASES`).

    :param env: a Panda env, wrapped or not.
    :raises TypeError: for an env that is not a Panda env.
    """
    return PHASES[_panda(env).task]


def task_phase(env: gym.Env) -> int:
    """The index into :func:`phase_names` of the phase the simulator is in now.

    :param env: a Panda env, wrapped or not, after ``reset``.
    :raises TypeError: for an env that is not a Panda env.
    """
    panda = _panda(env)
    rs = panda.robosuite_env
    phases = PHASES[panda.task]
    success = bool(rs._check_success())
    if panda.task == "Reach":
        return 1 if success else 0
    if success and phases[-1] != "lift":
        return len(phases) - 1
    geoms, body = (rs.cubeA, rs.cubeA_body_id) if panda.task == "Stack" else (rs.cube, rs.cube_body_id)
    lifted = float(rs.sim.data.body_xpos[body][2]) > float(rs.table_offset[2]) + LIFT_MARGIN
    if lifted:
        return phases.index("lift")
    grasping = bool(rs._check_grasp(gripper=rs.robots[0].gripper, object_geoms=geoms))
    return phases.index("grasp") if grasping else phases.index("approach")


__all__ = ["LIFT_MARGIN", "PHASES", "phase_names", "task_phase"]
