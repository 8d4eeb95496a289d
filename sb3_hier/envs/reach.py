"""Reach and PickPlace: the two seed-paper tasks robosuite 1.5.2 lacks, written as robosuite environments.

Defining a subclass of a robosuite environment registers it (robosuite's ``EnvMeta`` metaclass), so after importing
this module ``robosuite.make("Reach", robots="Panda", ...)`` and ``robosuite.make("PickPlaceTarget", ...)`` work like
any built-in task. Both follow robosuite's own ``lift.py``: ``_load_model`` builds the arena, ``_setup_references``
caches ids (re-run after every hard reset, which rebuilds the ``MjSim``), ``_setup_observables`` adds the task's
sensors, ``_reset_internal`` samples the episode, ``reward`` and ``_check_success`` define the task.

* **Reach** – move the end effector (the grip site between the fingertips) to a random 3-D target above the table.
* **ShapedLift** – robosuite's Lift with an optional dense lifting term (``lift_reward``; 0 gives Lift's own reward).
* **PickPlaceTarget** – the seed's Pick-and-Place, "grasp a block from a table and lift it to a target position":
  robosuite's Lift scene plus a random target point *above* the table that the cube must be brought to.
  (robosuite's own ``PickPlace`` is a different, bin-sorting task, hence the name.)

The targets are drawn from the environment's ``self.rng``, the generator robosuite seeds from ``seed=`` and shares
with its placement samplers, so one seed fixes the whole episode.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any

import numpy as np

from sb3_hier.common.extras import require
from sb3_hier.envs._robosuite import robosuite_import

robosuite_import()  # first: quiet robosuite's import-time warnings

with require("robosuite", feature=__name__):
    from robosuite.environments.manipulation.lift import Lift
    from robosuite.environments.manipulation.manipulation_env import ManipulationEnv
    from robosuite.models.arenas import TableArena
    from robosuite.models.tasks import ManipulationTask
    from robosuite.utils.mjcf_utils import new_site
    from robosuite.utils.observables import Observable, sensor

__all__ = ["Reach", "PickPlaceTarget", "ShapedLift"]

#: Target box of Reach, relative to the table-top centre (x towards the far edge, y left, z up), in metres. The Panda
#: base sits at x ≈ -0.56, so the far corner (0.15, ±0.2, 0.35) is ≈ 0.8 m from the shoulder, inside its 0.855 m reach.
REACH_TARGET_LOW = (-0.20, -0.20, 0.05)
REACH_TARGET_HIGH = (0.15, 0.20, 0.35)
#: Target box of PickPlaceTarget, relative to the table-top centre. z ≥ 0.10 keeps every target ≥ 0.08 m above the
#: centre of a cube resting on the table, i.e. outside the 0.05 m success ball: pushing the cube cannot succeed.
PICKPLACE_TARGET_LOW = (-0.12, -0.12, 0.10)
PICKPLACE_TARGET_HIGH = (0.12, 0.12, 0.25)
#: Height of the cube centre above the table top from which robosuite's Lift counts a success, metres.
LIFT_SUCCESS_HEIGHT = 0.04


def _add_target_site(arena: TableArena, name: str, rgba: tuple[float, float, float, float]) -> None:
    # A site is visual only (no collision, no mass), so the target changes nothing in the physics.
    arena.worldbody.append(new_site(name=name, pos=(0.0, 0.0, 1.0), size=(0.015,), rgba=rgba))


class Reach(ManipulationEnv):
    """Single-arm reaching on robosuite's table: bring the grip site within ``success_threshold`` of a random target.

    Reward (before ``reward_scale``): 1 on success, else ``1 − tanh(10 d)`` with shaping or 0 without, where ``d`` is
    the grip-site-to-target distance; the maximum is therefore 1 per step and ``reward_scale`` is the max per step.

    :param robots: robot spec as in every robosuite env (a single arm, e.g. ``"Panda"``).
    :param target_low: lower corner of the target box relative to the table-top centre, metres.
    :param target_high: upper corner of the target box relative to the table-top centre, metres.
    :param success_threshold: success radius around the target, metres.
    :param reward_scale: scale of the reward (the maximum per-step reward); ``None`` leaves it unnormalised.
    :param reward_shaping: dense ``1 − tanh(k d)`` reward if True, sparse success reward if False.
    :param distance_scale: ``k`` of the shaped reward, 1/m: 10 (robosuite's reaching term) is nearly flat beyond
        0.2 m; a smaller ``k`` keeps a slope across the whole target box.
    :param kwargs: every other robosuite ``ManipulationEnv`` argument (controller, renderer, horizon, seed, …).
    """

    def __init__(
        self,
        robots: Any,
        table_full_size: tuple[float, float, float] = (0.8, 0.8, 0.05),
        table_friction: tuple[float, float, float] = (1.0, 5e-3, 1e-4),
        target_low: tuple[float, float, float] = REACH_TARGET_LOW,
        target_high: tuple[float, float, float] = REACH_TARGET_HIGH,
        success_threshold: float = 0.05,
        reward_scale: float | None = 1.0,
        reward_shaping: bool = False,
        distance_scale: float = 10.0,
        use_object_obs: bool = True,
        **kwargs: Any,
    ) -> None:
        self.table_full_size = table_full_size
        self.table_friction = table_friction
        self.table_offset = np.array((0.0, 0.0, 0.8))
        self.target_low = np.asarray(target_low, dtype=np.float64)
        self.target_high = np.asarray(target_high, dtype=np.float64)
        if self.target_low.shape != (3,) or self.target_high.shape != (3,) or np.any(self.target_low > self.target_high):
            raise ValueError(f"target_low={target_low}, target_high={target_high}: need two 3-vectors with low <= high")
        if success_threshold <= 0:
            raise ValueError(f"success_threshold={success_threshold}: must be > 0 (metres)")
        self.success_threshold = float(success_threshold)
        if isinstance(distance_scale, bool) or not isinstance(distance_scale, (int, float)) or not distance_scale > 0:
            raise ValueError(f"distance_scale={distance_scale!r}: must be a number > 0 (1/m)")
        self.distance_scale = float(distance_scale)
        self.reward_scale = reward_scale
        self.reward_shaping = reward_shaping
        self.use_object_obs = use_object_obs
        # Placeholder until the first _reset_internal draws a target (the base constructor calls it).
        self.target_pos = self.table_offset + 0.5 * (self.target_low + self.target_high)
        super().__init__(robots=robots, **kwargs)

    # -- model ---------------------------------------------------------------------------------------------------
    def _load_model(self) -> None:
        super()._load_model()
        xpos = self.robots[0].robot_model.base_xpos_offset["table"](self.table_full_size[0])
        self.robots[0].robot_model.set_base_xpos(xpos)
        arena = TableArena(
            table_full_size=self.table_full_size, table_friction=self.table_friction, table_offset=self.table_offset
        )
        arena.set_origin([0, 0, 0])
        _add_target_site(arena, "reach_target", (0.1, 0.9, 0.1, 0.5))
        self.model = ManipulationTask(mujoco_arena=arena, mujoco_robots=[robot.robot_model for robot in self.robots])

    def _setup_references(self) -> None:
        super()._setup_references()
        self.target_site_id = self.sim.model.site_name2id("reach_target")

    def _setup_observables(self) -> OrderedDict:
        observables = super()._setup_observables()
        if self.use_object_obs:
            modality = "object"
            eef_key = f"{self._get_arm_prefixes(self.robots[0])[0]}eef_pos"

            @sensor(modality=modality)
            def target_pos(obs_cache: dict) -> np.ndarray:
                return np.array(self.target_pos)

            @sensor(modality=modality)
            def gripper_to_target_pos(obs_cache: dict) -> np.ndarray:
                # Same sign convention as robosuite's gripper_to_cube_pos: target minus end effector.
                if "target_pos" in obs_cache and eef_key in obs_cache:
                    return obs_cache["target_pos"] - obs_cache[eef_key]
                return np.zeros(3)

            for s in (target_pos, gripper_to_target_pos):
                observables[s.__name__] = Observable(name=s.__name__, sensor=s, sampling_rate=self.control_freq)
        return observables

    def _reset_internal(self) -> None:
        super()._reset_internal()
        if not self.deterministic_reset:
            self.target_pos = self.table_offset + self.rng.uniform(self.target_low, self.target_high)
        self.sim.model.site_pos[self.target_site_id] = self.target_pos

    # -- task ----------------------------------------------------------------------------------------------------
    def _eef_pos(self) -> np.ndarray:
        return np.array(self.sim.data.site_xpos[self.robots[0].eef_site_id["right"]])

    def target_distance(self) -> float:
        """Distance from the grip site to the target, metres."""
        return float(np.linalg.norm(self._eef_pos() - self.target_pos))

    def reward(self, action: np.ndarray | None = None) -> float:
        """1 on success, else ``1 − tanh(k d)`` (``k = distance_scale``) when shaped (0 when sparse), times ``reward_scale``.

        :param action: unused.
        """
        d = self.target_distance()
        if d < self.success_threshold:
            reward = 1.0
        elif self.reward_shaping:
            reward = 1.0 - float(np.tanh(self.distance_scale * d))
        else:
            reward = 0.0
        if self.reward_scale is not None:
            reward *= self.reward_scale
        return reward

    def _check_success(self) -> bool:
        return self.target_distance() < self.success_threshold


class PickPlaceTarget(Lift):
    """robosuite's Lift scene with a random target point above the table: grasp the cube and bring it there.

    Success: cube centre within ``success_threshold`` of the target. Shaped reward (before normalisation), like
    robosuite's staged rewards: reaching ``1 − tanh(10 d_gripper,cube)`` ∈ [0, 1], grasping 0.25, and, while grasped,
    transporting ``1 − tanh(10 d_cube,target)`` ∈ [0, 1]; success gives 3, more than any unsuccessful state (≤ 2.25).
    The reward is divided by 3 and multiplied by ``reward_scale``, so ``reward_scale`` is the max per step.

    :param target_low: lower corner of the target box relative to the table-top centre, metres.
    :param target_high: upper corner of the target box relative to the table-top centre, metres.
    :param success_threshold: success radius around the target, metres.
    :param kwargs: every other argument of robosuite's ``Lift`` (robots, controller, reward_shaping, seed, …).
    """

    def __init__(
        self,
        robots: Any,
        target_low: tuple[float, float, float] = PICKPLACE_TARGET_LOW,
        target_high: tuple[float, float, float] = PICKPLACE_TARGET_HIGH,
        success_threshold: float = 0.05,
        **kwargs: Any,
    ) -> None:
        self.target_low = np.asarray(target_low, dtype=np.float64)
        self.target_high = np.asarray(target_high, dtype=np.float64)
        if self.target_low.shape != (3,) or self.target_high.shape != (3,) or np.any(self.target_low > self.target_high):
            raise ValueError(f"target_low={target_low}, target_high={target_high}: need two 3-vectors with low <= high")
        if success_threshold <= 0:
            raise ValueError(f"success_threshold={success_threshold}: must be > 0 (metres)")
        self.success_threshold = float(success_threshold)
        self.target_pos = np.array((0.0, 0.0, 0.8)) + 0.5 * (self.target_low + self.target_high)
        super().__init__(robots=robots, **kwargs)

    def _load_model(self) -> None:
        super()._load_model()
        # The arena was already merged into the task's worldbody, so the site goes there directly.
        self.model.worldbody.append(
            new_site(name="pickplace_target", pos=(0.0, 0.0, 1.0), size=(0.015,), rgba=(0.1, 0.3, 0.9, 0.5))
        )

    def _setup_references(self) -> None:
        super()._setup_references()
        self.target_site_id = self.sim.model.site_name2id("pickplace_target")

    def _setup_observables(self) -> OrderedDict:
        observables = super()._setup_observables()
        if self.use_object_obs:
            modality = "object"

            @sensor(modality=modality)
            def target_pos(obs_cache: dict) -> np.ndarray:
                return np.array(self.target_pos)

            @sensor(modality=modality)
            def cube_to_target_pos(obs_cache: dict) -> np.ndarray:
                if "target_pos" in obs_cache and "cube_pos" in obs_cache:
                    return obs_cache["target_pos"] - obs_cache["cube_pos"]
                return np.zeros(3)

            for s in (target_pos, cube_to_target_pos):
                observables[s.__name__] = Observable(name=s.__name__, sensor=s, sampling_rate=self.control_freq)
        return observables

    def _reset_internal(self) -> None:
        super()._reset_internal()
        if not self.deterministic_reset:
            self.target_pos = self.table_offset + self.rng.uniform(self.target_low, self.target_high)
        self.sim.model.site_pos[self.target_site_id] = self.target_pos

    def cube_target_distance(self) -> float:
        """Distance from the cube centre to the target, metres."""
        return float(np.linalg.norm(np.array(self.sim.data.body_xpos[self.cube_body_id]) - self.target_pos))

    def reward(self, action: np.ndarray | None = None) -> float:
        """Staged reward described in the class docstring, normalised so that ``reward_scale`` is the maximum.

        :param action: unused.
        """
        reward = 0.0
        if self._check_success():
            reward = 3.0
        elif self.reward_shaping:
            d_reach = self._gripper_to_target(
                gripper=self.robots[0].gripper, target=self.cube.root_body, target_type="body", return_distance=True
            )
            reward += 1.0 - float(np.tanh(10.0 * d_reach))
            if self._check_grasp(gripper=self.robots[0].gripper, object_geoms=self.cube):
                # Transport only counts while grasped, so sliding the cube on the table earns nothing extra.
                reward += 0.25 + 1.0 - float(np.tanh(10.0 * self.cube_target_distance()))
        if self.reward_scale is not None:
            reward *= self.reward_scale / 3.0
        return reward

    def _check_success(self) -> bool:
        return self.cube_target_distance() < self.success_threshold


class ShapedLift(Lift):
    """robosuite's Lift with an optional dense *lifting* term in its shaped reward (``lift_reward=0``: Lift exactly).

    robosuite's shaped Lift reward pays reaching ``1 − tanh(10 d)`` and grasping 0.25, then jumps to 2.25 once the
    cube centre is 4 cm above the table top: nothing tells a grasping policy that *up* is the way to the jump. Here,
    while the cube is grasped, ``lift_reward`` × the fraction already climbed from resting on the table (centre at
    half the cube's height) to that success height (:meth:`lift_fraction`) is added (robosuite's staged
    rewards of Stack/PickPlace have the same "while grasped" gate). With ``lift_reward ≤ 1`` no unsuccessful state earns
    more than success (1 + 0.25 + 1 = 2.25), and robosuite's normalisation by 2.25 is kept, so ``reward_scale`` stays
    the maximum per step. Success is robosuite's, unchanged.

    :param lift_reward: weight of the lifting term, in [0, 1] (before normalisation).
    :param kwargs: every other argument of robosuite's ``Lift`` (robots, controller, reward_shaping, seed, …).
    """

    def __init__(self, robots: Any, lift_reward: float = 0.0, **kwargs: Any) -> None:
        if isinstance(lift_reward, bool) or not isinstance(lift_reward, (int, float)):
            raise TypeError(f"lift_reward must be a number in [0, 1], got {type(lift_reward).__name__} {lift_reward!r}")
        if not 0.0 <= lift_reward <= 1.0:
            raise ValueError(
                f"lift_reward={lift_reward!r}: must be a number in [0, 1] (above 1, holding a grasped cube just below "
                "the success height would pay more than success)"
            )
        self.lift_reward = float(lift_reward)
        super().__init__(robots=robots, **kwargs)

    def lift_fraction(self) -> float:
        """How much of the climb from resting on the table to the success height the cube has done, in [0, 1]."""
        rest = float(self.cube.size[2])  # BoxObject sizes are half-extents: the cube's centre height at rest
        climbed = float(self.sim.data.body_xpos[self.cube_body_id][2]) - float(self.model.mujoco_arena.table_offset[2]) - rest
        return float(np.clip(climbed / (LIFT_SUCCESS_HEIGHT - rest), 0.0, 1.0))

    def reward(self, action: np.ndarray | None = None) -> float:
        """robosuite's Lift reward plus the lifting term of the class docstring, normalised by 2.25.

        :param action: unused.
        """
        reward = super().reward(action)
        if self.lift_reward and self.reward_shaping and not self._check_success():
            if self._check_grasp(gripper=self.robots[0].gripper, object_geoms=self.cube):
                scale = 1.0 if self.reward_scale is None else self.reward_scale / 2.25
                reward += self.lift_reward * self.lift_fraction() * scale
        return reward
