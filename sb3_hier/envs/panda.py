"""robosuite Panda tasks (Reach, Lift, PickPlace, Stack) as gymnasium environments fit for Stable-Baselines3.

robosuite's own ``GymWrapper`` is not used: it returns float64 observations in a float32 ``Box``, reports the horizon
as ``terminated``, never fills ``info`` and does not seed robosuite on ``reset(seed=)`` (see docs/envs.md).
:class:`PandaEnv` talks to the robosuite environment directly:

* observation: one flat float32 vector, concatenated from robosuite's observables in the fixed order of
  :data:`ROBOT_BLOCKS` + ``TASK_BLOCKS[task]``; :meth:`PandaEnv.obs_indices` gives the indices of a block by name;
* ``goal_spec``: the default sub-goal dims and ranges of the task (:data:`GOAL_BLOCKS`), plain data for the algorithm;
* the horizon ends an episode with ``truncated=True``; ``terminated`` is True only with ``terminate_on_success``;
* ``info["is_success"]`` on every step (robosuite's ``_check_success``);
* ``reset(seed=s)`` reseeds robosuite's generator *and* rebuilds the model once, so object sizes, robot start noise
  and object/target placement all follow from ``s`` (same seed → same episode, across instances too); unseeded
  resets are soft (``hard_reset=False``: the simulation is reset without rebuilding the model; reset costs in
  docs/benchmarks_envs.md).

Actions are in ``[-1, 1]`` for every controller. The default ``JOINT_TORQUE`` controller maps them to joint torques of
``torque_scale`` × the Panda's actuator limits, on top of robosuite's gravity compensation, plus one gripper command
(−1 open, +1 close).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_hier.common.extras import require
from sb3_hier.common.goals import GoalSpec
from sb3_hier.envs._robosuite import robosuite_import

__all__ = [
    "PandaEnv",
    "TASKS",
    "CONTROLLERS",
    "ROBOT_BLOCKS",
    "TASK_BLOCKS",
    "GOAL_BLOCKS",
    "GOAL_PRESETS",
    "PANDA_TORQUE_LIMITS",
    "HAND_BODY",
    "OBJECT_ATTRIBUTES",
    "make_controller_config",
    "CACHED_LIMITS_CONTROLLER",
    "cached_limits_controller_class",
]

#: gymnasium task name -> robosuite environment name (Reach, PickPlaceTarget and ShapedLift, which is robosuite's Lift
#: unless ``task_kwargs={"lift_reward": w}``, live in sb3_hier.envs.reach).
TASKS: dict[str, str] = {"Reach": "Reach", "Lift": "ShapedLift", "PickPlace": "PickPlaceTarget", "Stack": "Stack"}
#: Supported arm controllers and their action size (arm dims + 1 gripper dim).
CONTROLLERS: dict[str, int] = {"JOINT_TORQUE": 8, "OSC_POSE": 7, "OSC_POSITION": 4}
#: ``ctrlrange`` of the seven arm actuators of robosuite's Panda model, N·m (what robosuite clips torques to).
PANDA_TORQUE_LIMITS: tuple[float, ...] = (80.0, 80.0, 80.0, 80.0, 80.0, 12.0, 12.0)
#: The body the force disturbance pushes (the hand, parent of both fingers).
HAND_BODY = "robot0_right_hand"
#: The attribute of the robosuite task holding the manipulated object, whose ``root_body`` is the MuJoCo body that
#: ``ForceDisturbance(body="object")`` pushes (Lift, PickPlace: ``cube_main``; Stack: cube A, ``cubeA_main``). Reach
#: has no object.
OBJECT_ATTRIBUTES: dict[str, str] = {"Lift": "cube", "PickPlace": "cube", "Stack": "cubeA"}

#: Observation blocks every task starts with: (block name, robosuite observable, size). Quaternions are (x, y, z, w).
ROBOT_BLOCKS: tuple[tuple[str, str, int], ...] = (
    ("joint_pos_cos", "robot0_joint_pos_cos", 7),
    ("joint_pos_sin", "robot0_joint_pos_sin", 7),
    ("joint_vel", "robot0_joint_vel", 7),
    ("eef_pos", "robot0_eef_pos", 3),
    ("eef_quat", "robot0_eef_quat", 4),
    ("gripper_qpos", "robot0_gripper_qpos", 2),
    ("gripper_qvel", "robot0_gripper_qvel", 2),
)
_CUBE_BLOCKS: tuple[tuple[str, str, int], ...] = (
    ("cube_pos", "cube_pos", 3),
    ("cube_quat", "cube_quat", 4),
    ("eef_to_cube", "gripper_to_cube_pos", 3),
)
#: Task-specific blocks appended after :data:`ROBOT_BLOCKS`. Relative vectors are "other minus eef/cube".
TASK_BLOCKS: dict[str, tuple[tuple[str, str, int], ...]] = {
    "Reach": (("target_pos", "target_pos", 3), ("eef_to_target", "gripper_to_target_pos", 3)),
    "Lift": _CUBE_BLOCKS,
    "PickPlace": _CUBE_BLOCKS + (("target_pos", "target_pos", 3), ("cube_to_target", "cube_to_target_pos", 3)),
    "Stack": (
        ("cubeA_pos", "cubeA_pos", 3),
        ("cubeA_quat", "cubeA_quat", 4),
        ("cubeB_pos", "cubeB_pos", 3),
        ("cubeB_quat", "cubeB_quat", 4),
        ("eef_to_cubeA", "gripper_to_cubeA", 3),
        ("eef_to_cubeB", "gripper_to_cubeB", 3),
        ("cubeA_to_cubeB", "cubeA_to_cubeB", 3),
    ),
}
#: Default sub-goal blocks and half-range (metres) per task. 0.1 m: at 20 Hz a manager period of c = 10 steps is
#: 0.5 s, and the hand moves ~0.1–0.15 m in 0.5 s under the default torque scale or OSC's 0.05 m/step limit. The
#: object dims let the manager ask for "move the cube", which the eef dims alone cannot express.
GOAL_BLOCKS: dict[str, tuple[tuple[str, float], ...]] = {
    "Reach": (("eef_pos", 0.1),),
    "Lift": (("eef_pos", 0.1), ("cube_pos", 0.1)),
    "PickPlace": (("eef_pos", 0.1), ("cube_pos", 0.1)),
    "Stack": (("eef_pos", 0.1), ("cubeA_pos", 0.1)),
}
#: Named sub-goal spaces for ``goal_blocks="<name>"``, per task. ``"hand"``: the hand's displacement, ±0.2 m per
#: c = 10 steps (what the Lift and Stack zoo entries use). ``"object_centric"``: relations to the objects, so that a
#: sub-goal reads "approach the cube", "move the cube towards the target / onto cube B", "close the gripper": the
#: hand-to-object vector, the object-to-target (or cube A-to-cube B) vector, ±0.2 m, and the two finger positions,
#: ±0.04 m (a finger's whole travel). A relative sub-goal asks for a change of these vectors.
GOAL_PRESETS: dict[str, dict[str, tuple[tuple[str, float], ...]]] = {
    "hand": {task: (("eef_pos", 0.2),) for task in ("Reach", "Lift", "PickPlace", "Stack")},
    "object_centric": {
        "Reach": (("eef_to_target", 0.2),),
        "Lift": (("eef_to_cube", 0.2), ("cube_pos", 0.2), ("gripper_qpos", 0.04)),
        "PickPlace": (("eef_to_cube", 0.2), ("cube_to_target", 0.2), ("gripper_qpos", 0.04)),
        "Stack": (("eef_to_cubeA", 0.2), ("cubeA_to_cubeB", 0.2), ("gripper_qpos", 0.04)),
    },
}
_AXES = ("x", "y", "z")

#: robosuite composite controller type (the config's ``"type"``) of :func:`cached_limits_controller_class`: robosuite's
#: BASIC composite controller with its action limits computed once per controller load.
CACHED_LIMITS_CONTROLLER = "SB3_HIER_BASIC_CACHED_LIMITS"

_CACHED_LIMITS_CLASS: type | None = None


def cached_limits_controller_class() -> type:
    """robosuite's BASIC composite controller, computing ``action_limits`` once per controller load instead of on
    every read; registered with robosuite (``register_composite_controller``) as :data:`CACHED_LIMITS_CONTROLLER`.

    robosuite 1.5.2 rebuilds the (constant) action limits whenever they are read: ``action_dim`` is derived from them
    and asserted three times per physics substep (75 times per control step; the profile is in
    docs/benchmarks_envs.md). A config whose ``"type"`` is :data:`CACHED_LIMITS_CONTROLLER` makes robosuite's own
    factory (``composite_controller_factory``, called by every robot's ``_load_controller``) build this class, on
    ``make`` and on every reset, soft or hard, as it builds ``CompositeController`` for ``"BASIC"``.

    The limits are robosuite's own property's value: they depend only on the part controllers (their
    ``control_limits``, ``control_dim`` and the grippers' dofs), which are created in ``load_controller_config`` and
    fixed afterwards; the cache is cleared there, so a reload recomputes them. Every number the simulation computes is
    unchanged (tested bit for bit against ``"BASIC"``).

    Defined on first use (robosuite is an optional extra), once per process.
    """
    global _CACHED_LIMITS_CLASS
    if _CACHED_LIMITS_CLASS is not None:
        return _CACHED_LIMITS_CLASS
    robosuite_import()
    with require("robosuite", feature="the Panda envs, sb3_hier/Panda*-v0"):
        from robosuite.controllers.composite.composite_controller import (
            CompositeController,
            register_composite_controller,
        )

    class CachedLimitsCompositeController(CompositeController):
        """robosuite's BASIC composite controller with its action limits cached (see
        :func:`cached_limits_controller_class`)."""

        name = CACHED_LIMITS_CONTROLLER

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            self._cached_action_limits: tuple[np.ndarray, np.ndarray] | None = None
            super().__init__(*args, **kwargs)

        def load_controller_config(self, *args: Any, **kwargs: Any) -> None:
            self._cached_action_limits = None
            super().load_controller_config(*args, **kwargs)
            self._cached_action_limits = None  # new part controllers: the next read computes the limits again

        @property
        def action_limits(self) -> tuple[np.ndarray, np.ndarray]:
            if self._cached_action_limits is None:
                self._cached_action_limits = super().action_limits  # robosuite's own property, once
            return self._cached_action_limits

    # pickled by reference as sb3_hier.envs.panda.CachedLimitsCompositeController (the module's __getattr__)
    CachedLimitsCompositeController.__qualname__ = CachedLimitsCompositeController.__name__
    _CACHED_LIMITS_CLASS = register_composite_controller(CachedLimitsCompositeController)
    return _CACHED_LIMITS_CLASS


def __getattr__(name: str) -> Any:  # the class exists only once robosuite is imported
    if name == "CachedLimitsCompositeController":
        return cached_limits_controller_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make_controller_config(
    controller: str = "JOINT_TORQUE", torque_scale: float = 0.05, cache_action_limits: bool = True
) -> dict[str, Any]:
    """Build a robosuite 1.5 composite controller config for the Panda's single arm plus its gripper.

    robosuite 1.5 only accepts composite configs; the BASIC composite for the Panda is loaded and its ``right`` part
    replaced, the unused parts (left arm, torso, head, base, legs) are dropped.

    :param controller: ``"JOINT_TORQUE"`` (7 joint torques + gripper), ``"OSC_POSE"`` (Δpos 3, Δaxis-angle 3 +
        gripper) or ``"OSC_POSITION"`` (Δpos 3 + gripper, orientation held).
    :param torque_scale: for JOINT_TORQUE, action ±1 maps to ±``torque_scale`` × :data:`PANDA_TORQUE_LIMITS`.
        robosuite's stock joint_torque.json uses ±0.1 N·m, with which the hand moves 0.1 mm in 2.5 s: unusable.
    :param cache_action_limits: composite type :data:`CACHED_LIMITS_CONTROLLER` (registered with robosuite here)
        instead of ``"BASIC"``: the same controller, its action limits computed once per load
        (:func:`cached_limits_controller_class`).
    :return: the config dict for ``robosuite.make(..., controller_configs=...)``.
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller={controller!r}: expected one of {sorted(CONTROLLERS)}")
    if not isinstance(torque_scale, (int, float)) or not 0.0 < float(torque_scale) <= 1.0:
        raise ValueError(f"torque_scale={torque_scale!r}: must be a float in (0, 1] (fraction of the actuator limits)")
    robosuite_import()
    with require("robosuite", feature="the Panda envs, sb3_hier/Panda*-v0"):
        from robosuite.controllers import load_composite_controller_config, load_part_controller_config

    cfg = load_composite_controller_config(controller="BASIC", robot="Panda")
    if controller == "JOINT_TORQUE":
        limits = [float(torque_scale) * lim for lim in PANDA_TORQUE_LIMITS]
        part: dict[str, Any] = {
            "type": "JOINT_TORQUE",
            "input_max": 1,
            "input_min": -1,
            "output_max": limits,
            "output_min": [-lim for lim in limits],
            "torque_limits": None,
            "interpolation": None,
            "ramp_ratio": 0.2,
        }
    elif controller == "OSC_POSE":
        part = copy.deepcopy(cfg["body_parts"]["right"])
    else:
        part = load_part_controller_config(default_controller="OSC_POSITION")
    part["gripper"] = {"type": "GRIP"}
    cfg["body_parts"] = {"right": part}
    if cache_action_limits:
        cached_limits_controller_class()  # registers the type with robosuite
        cfg["type"] = CACHED_LIMITS_CONTROLLER
    return cfg


class PandaEnv(gym.Env):
    """A robosuite Panda task as a gymnasium env with a flat float32 observation (see the module docstring).

    :param task: ``"Reach"``, ``"Lift"``, ``"PickPlace"`` or ``"Stack"``.
    :param controller: ``"JOINT_TORQUE"`` (default, 8-D action), ``"OSC_POSE"`` (7-D) or ``"OSC_POSITION"`` (4-D).
    :param reward_shaping: dense shaped reward (default) or sparse success reward.
    :param horizon: episode length in control steps; reaching it sets ``truncated=True``.
    :param control_freq: control steps per second (the physics runs at 500 Hz, i.e. 500 / control_freq substeps).
    :param render_mode: ``None`` or ``"rgb_array"`` (needs an offscreen OpenGL backend, see ``MUJOCO_GL``).
    :param torque_scale: JOINT_TORQUE only: fraction of the actuator limits that action ±1 commands.
    :param reward_scale: the maximum per-step reward (robosuite's normalisation); ``None`` leaves it raw.
    :param lite_physics: robosuite's ``lite_physics``: per substep ``mj_step1 → controller → mj_step2`` instead of
        ``mj_forward → controller → mj_step``, which skips one redundant forward pass (same positions/velocities
        reach the controller). False reproduces robosuite ≤ 1.4.1 numerics. Throughput of both:
        docs/benchmarks_envs.md.
    :param hard_reset: rebuild the MjSim on every reset (robosuite's default; resamples object sizes; reset costs in
        docs/benchmarks_envs.md). False (default) rebuilds only on ``reset(seed=...)``.
    :param initialization_noise: robosuite's joint start noise: ``"default"`` (Panda: N(0, 0.02²) rad per joint),
        ``None`` (none) or a dict ``{"magnitude": float, "type": "gaussian" | "uniform"}``.
    :param terminate_on_success: end the episode with ``terminated=True`` on the first success (off by default:
        robosuite tasks run to the horizon, and holding the success is part of the task).
    :param camera: camera for ``render()``.
    :param render_size: ``(width, height)`` of ``render()`` images.
    :param task_kwargs: extra keyword arguments for the robosuite environment (e.g. ``target_low``/``target_high``/
        ``success_threshold`` for Reach and PickPlace, ``lift_reward`` for Lift's dense lifting term (see
        :class:`sb3_hier.envs.reach.ShapedLift`), ``table_friction``, ``placement_initializer``).
    :param cache_action_limits: compute the controller's action limits once per reset instead of three times per
        physics substep (robosuite builds :func:`cached_limits_controller_class` from the config's ``"type"``);
        bit-identical results.
    :param goal_blocks: the sub-goal's observation blocks and their half-ranges in metres, e.g.
        ``(("eef_pos", 0.2),)``, or the name of a preset of :data:`GOAL_PRESETS` (``"hand"``,
        ``"object_centric"``): what ``goal_dims="auto"``/``goal_range="auto"`` of the hierarchies read from
        :attr:`goal_spec`. ``None`` (default): the task's :data:`GOAL_BLOCKS`.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        task: str = "Lift",
        controller: str = "JOINT_TORQUE",
        reward_shaping: bool = True,
        horizon: int = 500,
        control_freq: int = 20,
        render_mode: str | None = None,
        torque_scale: float = 0.05,
        reward_scale: float | None = 1.0,
        lite_physics: bool = True,
        hard_reset: bool = False,
        initialization_noise: str | dict | None = "default",
        terminate_on_success: bool = False,
        camera: str = "frontview",
        render_size: tuple[int, int] = (256, 256),
        task_kwargs: dict[str, Any] | None = None,
        cache_action_limits: bool = True,
        goal_blocks: str | Sequence[tuple[str, float]] | None = None,
    ) -> None:
        if task not in TASKS:
            raise ValueError(f"task={task!r}: expected one of {list(TASKS)}")
        if controller not in CONTROLLERS:
            raise ValueError(f"controller={controller!r}: expected one of {list(CONTROLLERS)}")
        if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
            raise ValueError(f"horizon={horizon!r}: must be a positive int (control steps per episode)")
        if isinstance(control_freq, bool) or not isinstance(control_freq, (int, float)) or not 0 < control_freq <= 500:
            raise ValueError(f"control_freq={control_freq!r}: must be a number in (0, 500] Hz (physics runs at 500 Hz)")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: expected None or one of {self.metadata['render_modes']}")
        if task_kwargs is not None and not isinstance(task_kwargs, dict):
            raise TypeError(f"task_kwargs must be a dict or None, got {type(task_kwargs).__name__}")
        suite = robosuite_import()
        import sb3_hier.envs.reach  # noqa: F401  (registers Reach and PickPlaceTarget with robosuite)

        self.task = task
        self.controller = controller
        self.horizon = int(horizon)
        self.render_mode = render_mode
        self.terminate_on_success = bool(terminate_on_success)
        self.camera = camera
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self._hard_reset = bool(hard_reset)
        self._cache_limits = bool(cache_action_limits)
        self.metadata = {**self.metadata, "render_fps": control_freq}

        make_kwargs: dict[str, Any] = dict(
            robots="Panda",
            controller_configs=make_controller_config(controller, torque_scale, cache_action_limits=self._cache_limits),
            has_renderer=False,
            has_offscreen_renderer=render_mode == "rgb_array",
            use_camera_obs=False,
            use_object_obs=True,
            reward_shaping=bool(reward_shaping),
            reward_scale=reward_scale,
            control_freq=control_freq,
            lite_physics=bool(lite_physics),
            horizon=self.horizon,
            # We count steps ourselves and truncate; robosuite's own `done` would raise on the next step.
            ignore_done=True,
            hard_reset=self._hard_reset,
            initialization_noise=initialization_noise,
        )
        make_kwargs.update(task_kwargs or {})
        try:
            self._env = suite.make(TASKS[task], **make_kwargs)
            if render_mode == "rgb_array":
                # Probe once so a missing GL backend (or a wrong camera name) fails here, not at the first render().
                self._env.sim.render(width=8, height=8, camera_name=camera)
        except Exception as e:
            if render_mode == "rgb_array" and _looks_like_gl_error(e):
                raise RuntimeError(
                    "render_mode='rgb_array' needs an offscreen OpenGL backend, and creating one failed "
                    f"({type(e).__name__}: {e}). Set MUJOCO_GL=egl (GPU or Mesa EGL) or MUJOCO_GL=osmesa (software; "
                    "apt install libosmesa6) before importing mujoco, or use render_mode=None."
                ) from e
            raise

        blocks = ROBOT_BLOCKS + TASK_BLOCKS[task]
        self._obs_keys = tuple(key for _, key, _ in blocks)
        self.obs_layout: dict[str, tuple[int, int]] = {}
        start = 0
        for name, _, size in blocks:
            self.obs_layout[name] = (start, start + size)
            start += size
        self._obs_dim = start
        obs = self._env._get_observations(force_update=True)
        for name, key, size in blocks:  # the layout must match what robosuite really returns
            got = np.shape(obs[key])
            if got != (size,):
                raise RuntimeError(f"robosuite observable {key!r} has shape {got}, expected ({size},) for block {name!r}")

        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(self._obs_dim,), dtype=np.float32)
        low, high = self._env.action_spec
        if low.shape != (CONTROLLERS[controller],):
            n = CONTROLLERS[controller]
            raise RuntimeError(f"robosuite built a {low.shape} action space for {controller}, expected ({n},)")
        self.action_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)

        dims: list[int] = []
        ranges: list[float] = []
        names: list[str] = []
        if isinstance(goal_blocks, str):
            if goal_blocks not in GOAL_PRESETS:
                raise ValueError(
                    f"goal_blocks={goal_blocks!r}: unknown preset; expected one of {list(GOAL_PRESETS)} or "
                    "(block, half_range) pairs"
                )
            goal_blocks = GOAL_PRESETS[goal_blocks][task]
        for block, half_range in self._check_goal_blocks(goal_blocks) if goal_blocks is not None else GOAL_BLOCKS[task]:
            b0, b1 = self.obs_layout[block]
            dims += list(range(b0, b1))
            ranges += [half_range] * (b1 - b0)
            names += [f"{block}_{_AXES[i] if b1 - b0 == 3 else i}" for i in range(b1 - b0)]
        self.goal_spec = GoalSpec(dims=tuple(dims), ranges=tuple(ranges), names=tuple(names))
        self._t = 0

    def _check_goal_blocks(self, goal_blocks: Any) -> list[tuple[str, float]]:
        """Validate ``goal_blocks`` against this task's layout; the error names the argument and what is allowed."""
        allowed = f"(block, half_range) pairs with block one of {list(self.obs_layout)} and half_range > 0"
        if isinstance(goal_blocks, (str, bytes)) or not isinstance(goal_blocks, Sequence) or len(goal_blocks) == 0:
            raise TypeError(f"goal_blocks={goal_blocks!r}: expected a non-empty sequence of {allowed}")
        checked: list[tuple[str, float]] = []
        for item in goal_blocks:
            if isinstance(item, (str, bytes)) or not isinstance(item, Sequence) or len(item) != 2:
                raise TypeError(f"goal_blocks entry {item!r}: expected {allowed}")
            block, half_range = item
            if block not in self.obs_layout:
                raise ValueError(f"goal_blocks entry {item!r}: unknown block for task {self.task!r}; expected {allowed}")
            if isinstance(half_range, bool) or not isinstance(half_range, (int, float)) or not float(half_range) > 0:
                raise ValueError(f"goal_blocks entry {item!r}: half_range must be a number > 0 (metres)")
            if any(block == b for b, _ in checked):
                raise ValueError(f"goal_blocks={goal_blocks!r}: block {block!r} is listed twice")
            checked.append((str(block), float(half_range)))
        return checked

    # -- introspection -----------------------------------------------------------------------------------------------
    @property
    def robosuite_env(self) -> Any:
        """The underlying robosuite environment."""
        return self._env

    @property
    def sim(self) -> Any:
        """The *current* robosuite ``MjSim`` (a hard reset replaces it: do not cache it across resets)."""
        return self._env.sim

    @property
    def object_body(self) -> str:
        """The MuJoCo body of the task's manipulated object (Lift, PickPlace: the cube; Stack: cube A).

        Read from the robosuite object (its ``root_body``), so it is the name the model really uses.

        :raises ValueError: for a task without an object (Reach).
        """
        attribute = OBJECT_ATTRIBUTES.get(self.task)
        if attribute is None:
            with_object = ", ".join(OBJECT_ATTRIBUTES)
            raise ValueError(f"task {self.task!r} has no manipulated object (tasks with one: {with_object})")
        return str(getattr(self._env, attribute).root_body)

    @property
    def observable_keys(self) -> tuple[str, ...]:
        """The robosuite observables the observation concatenates, in layout order (one per block of :attr:`obs_names`)."""
        return self._obs_keys

    @property
    def robosuite_name(self) -> str:
        """The robosuite environment behind this task (what ``suite.make`` built)."""
        return TASKS[self.task]

    @property
    def obs_names(self) -> tuple[str, ...]:
        """Names of the observation blocks, in layout order."""
        return tuple(self.obs_layout)

    def obs_indices(self, *names: str) -> np.ndarray:
        """Indices into the observation vector of one or more blocks, e.g. ``env.obs_indices("eef_pos")``.

        :param names: block names (see :attr:`obs_names`).
        :return: int64 array of indices, in the order the names are given.
        """
        if not names:
            raise ValueError("obs_indices() needs at least one block name; available: " + ", ".join(self.obs_layout))
        out: list[int] = []
        for name in names:
            if name not in self.obs_layout:
                raise ValueError(
                    f"unknown observation block {name!r} for task {self.task}; available: {list(self.obs_layout)}"
                )
            start, stop = self.obs_layout[name]
            out += range(start, stop)
        return np.asarray(out, dtype=np.int64)

    def is_success(self) -> bool:
        """Whether the current simulator state satisfies the task (robosuite's ``_check_success``)."""
        return bool(self._env._check_success())

    # -- gymnasium API -----------------------------------------------------------------------------------------------
    def _flat_obs(self, obs: dict[str, Any]) -> np.ndarray:
        return np.concatenate([np.asarray(obs[k], dtype=np.float32).ravel() for k in self._obs_keys])

    def get_obs(self) -> np.ndarray:
        """The observation of the current simulator state (recomputed; use after editing the sim state).

        :return: flat float32 observation.
        """
        return self._flat_obs(self._env._get_observations(force_update=True))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode.

        :param seed: reseeds robosuite's generator (robot start noise, object sizes and placement, targets) and
            rebuilds the model once, so the episode is a function of the seed alone.
        :param options: unused.
        :return: ``(observation, {"is_success": bool})``.
        """
        super().reset(seed=seed)
        env = self._env
        if seed is not None:
            # robosuite's placement samplers and objects hold a reference to env.rng, so its state is replaced in
            # place rather than the generator swapped.
            env.rng.bit_generator.state = np.random.default_rng(seed).bit_generator.state
            env.hard_reset = True
        try:
            obs = env.reset()
        finally:
            env.hard_reset = self._hard_reset
        self._t = 0
        return self._flat_obs(obs), {"is_success": self.is_success()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply one control step (``500 / control_freq`` physics substeps).

        :param action: array of the action space's shape, in ``[-1, 1]`` (robosuite clips out-of-range values).
        :return: ``(observation, reward, terminated, truncated, info)`` with ``info["is_success"]``.
        """
        act = np.asarray(action, dtype=np.float64)
        if act.shape != self.action_space.shape:
            raise ValueError(
                f"action has shape {act.shape}, expected {self.action_space.shape} for controller {self.controller}"
            )
        obs, reward, _, _ = self._env.step(act)
        self._t += 1
        success = self.is_success()
        terminated = success and self.terminate_on_success
        truncated = self._t >= self.horizon
        return self._flat_obs(obs), float(reward), terminated, truncated, {"is_success": success}

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """Return an RGB image of shape ``(height, width, 3)`` from :attr:`camera` when ``render_mode="rgb_array"``."""
        if self.render_mode is None:
            gym.logger.warn("PandaEnv.render() called with render_mode=None; pass render_mode='rgb_array' to make()")
            return None
        width, height = self.render_size
        img = self._env.sim.render(width=width, height=height, camera_name=self.camera)
        return np.ascontiguousarray(img[::-1])  # MuJoCo's image origin is bottom-left

    def close(self) -> None:
        """Release the simulator and any render context."""
        if getattr(self, "_env", None) is not None:
            self._env.close()
            self._env = None


def _looks_like_gl_error(e: BaseException) -> bool:
    text = f"{type(e).__name__} {e}".lower()
    return any(s in text for s in ("gl", "egl", "osmesa", "display", "render", "context"))


def goal_block_names(task: str) -> Sequence[str]:
    """Names of the observation blocks of ``task``'s default goal spec.

    :param task: a key of :data:`TASKS`.
    """
    if task not in GOAL_BLOCKS:
        raise ValueError(f"task={task!r}: expected one of {list(GOAL_BLOCKS)}")
    return tuple(name for name, _ in GOAL_BLOCKS[task])
