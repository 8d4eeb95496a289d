"""Perturbation wrappers for the robosuite Panda envs (seed paper): external force, sensor noise, friction.

Each is a plain :class:`gymnasium.Wrapper` around a :class:`~sb3_hier.envs.panda.PandaEnv` (or a wrapper chain over
one), so they compose in any order, e.g. ``SensorNoise(ForceDisturbance(env, 10.0), 0.01)``. Each owns a numpy
generator; ``reset(seed=s)`` reseeds it from ``s`` through a :class:`numpy.random.SeedSequence` with a per-wrapper
spawn key, so the perturbation is reproducible and independent of the env's own randomness (and of the other
wrappers'), and a wrapper never draws from the env's generator: with its perturbation switched off a wrapper leaves
the episode bit-for-bit unchanged.

robosuite's hard reset (always on ``reset(seed=...)``, every reset with ``hard_reset=True``) builds a new ``MjSim``:
the wrappers therefore look the simulator up through ``env.unwrapped.sim`` and re-resolve body/geom ids whenever
it has changed, never keeping a stale one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from sb3_hier.envs.panda import HAND_BODY

__all__ = [
    "ForceDisturbance",
    "SensorNoise",
    "FrictionRandomization",
    "PUSH_BODY_ALIASES",
    "PUSH_DIRECTIONS",
    "resolve_push_body",
]

#: the names ``ForceDisturbance(body=...)`` takes besides a MuJoCo body name: the Panda hand and the task's object
PUSH_BODY_ALIASES: tuple[str, ...] = ("hand", "object")

# Distinct SeedSequence spawn keys, so reset(seed=s) gives each wrapper its own stream, unrelated to the env's
# default_rng(s) and to each other.
_FORCE_KEY, _NOISE_KEY, _FRICTION_KEY = 0xF0, 0x5E, 0xF1


def _rng(seed: int | None, key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(key,)))


def _sim_of(env: gym.Env) -> Any:
    sim = getattr(env.unwrapped, "sim", None)
    if sim is None:
        raise TypeError(
            f"{type(env.unwrapped).__name__} exposes no `sim`: the perturbation wrappers need a robosuite-backed env "
            "such as sb3_hier.envs.panda.PandaEnv"
        )
    return sim


def resolve_push_body(env: gym.Env, body: str, argument: str = "body") -> str:
    """The MuJoCo body a push named ``body`` acts on: ``"hand"`` (:data:`~sb3_hier.envs.panda.HAND_BODY`),
    ``"object"`` (the task's manipulated object, :attr:`PandaEnv.object_body <sb3_hier.envs.panda.PandaEnv.object_body>`)
    or a body name of the env's MuJoCo model.

    :param env: a PandaEnv or a wrapper chain over one.
    :param body: ``"hand"``, ``"object"`` or a MuJoCo body name.
    :param argument: how the caller names the argument in errors (``"--push-body"`` on the command line).
    :return: the MuJoCo body name.
    :raises ValueError: for ``"object"`` on a task without an object (Reach), or a name the model does not have; the
        message lists the allowed values.
    """
    # "--push-body 'x'" on the command line, "body='x'" in Python, as the other errors of each
    given = f"{argument} {body!r}" if argument.startswith("--") else f"{argument}={body!r}"
    if not isinstance(body, str) or not body:
        raise ValueError(f"{given}: expected one of {', '.join(PUSH_BODY_ALIASES)} or a MuJoCo body name")
    sim = _sim_of(env)
    names = [str(sim.model.body_id2name(i)) for i in range(int(sim.model.nbody))]
    if body == "hand":
        return HAND_BODY
    if body == "object":
        try:
            return str(env.unwrapped.object_body)  # type: ignore[attr-defined]
        except (AttributeError, ValueError) as e:
            why = str(e) if isinstance(e, ValueError) else f"{type(env.unwrapped).__name__} has no manipulated object"
            raise ValueError(f"{given}: {why}; allowed here: 'hand' or a body of the model: {', '.join(names)}") from None
    if body not in names:
        raise ValueError(
            f"{given}: no such body in the MuJoCo model; expected 'hand', 'object' (the task's manipulated object) or a "
            f"body of the model: {', '.join(names)}"
        )
    return body


#: the direction sets ``ForceDisturbance(directions=...)`` draws from: ``"any"`` (uniform on the sphere) or
#: ``"horizontal"`` (uniform on the circle in the world's x-y plane: a push that slides an object on the table
#: instead of lifting it or pressing it down)
PUSH_DIRECTIONS = ("any", "horizontal")


def _check_probability(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= float(value) <= 1.0:
        raise ValueError(f"{name}={value!r}: must be a probability in [0, 1]")
    return float(value)


def _check_int(name: str, value: int, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name}={value!r}: must be an int >= {minimum}")
    return int(value)


class ForceDisturbance(gym.Wrapper):
    """Push a body (default: the Panda hand; ``body="object"``: the task's object) with a force of fixed magnitude in
    a random direction.

    Pushes are applied through ``sim.data.xfrc_applied`` (world frame, at the body's centre of mass), which MuJoCo
    keeps through all physics substeps of a control step. At each step with no push active and the cool-down over,
    a push starts with probability ``probability``; it lasts ``duration`` control steps with one direction drawn
    uniformly on the sphere (``directions="horizontal"``: on the circle in the world's x-y plane), then the force is
    cleared and the next push can start ``interval`` steps later.
    ``probability=1, interval=k`` gives periodic pushes. ``info["applied_force"]`` is the force (N, world xyz) that
    acted during the step just taken, zeros when none.

    :param env: a PandaEnv or a wrapper over one.
    :param magnitude: force magnitude in newtons (the seed's 0, 5, 10, 15 N). 0 leaves the env untouched.
    :param probability: chance per eligible step that a push starts.
    :param duration: control steps a push lasts (1 step = 1 / control_freq s).
    :param interval: minimum steps between the end of one push and the start of the next.
    :param body: MuJoCo body to push, or ``"hand"`` / ``"object"`` (the task's manipulated object: the cube of Lift
        and PickPlace, cube A of Stack), see :func:`resolve_push_body`.
    :param directions: ``"any"`` (uniform on the sphere) or ``"horizontal"`` (uniform in the world's x-y plane). An
        upward push of a newton lifts a light object by itself (Lift's 0.07 kg cube weighs 0.69 N); a horizontal
        one slides it on the table, so the task stays the task.
    :param seed: seed of the wrapper's generator until the next ``reset(seed=...)``.
    """

    def __init__(
        self,
        env: gym.Env,
        magnitude: float,
        probability: float = 0.1,
        duration: int = 5,
        interval: int = 0,
        body: str = HAND_BODY,
        seed: int | None = None,
        directions: str = PUSH_DIRECTIONS[0],
    ) -> None:
        super().__init__(env)
        if isinstance(magnitude, bool) or not isinstance(magnitude, (int, float)) or not np.isfinite(magnitude):
            raise TypeError(f"magnitude={magnitude!r}: must be a finite float (newtons)")
        if magnitude < 0:
            raise ValueError(f"magnitude={magnitude!r}: must be >= 0 N (the direction is random)")
        self.magnitude = float(magnitude)
        self.probability = _check_probability("probability", probability)
        self.duration = _check_int("duration", duration, 1)
        self.interval = _check_int("interval", interval, 0)
        if directions not in PUSH_DIRECTIONS:
            raise ValueError(f"directions={directions!r}: expected one of {', '.join(map(repr, PUSH_DIRECTIONS))}")
        self.directions = directions
        self.body = resolve_push_body(env, body)  # "hand" / "object" become the MuJoCo body names
        self._rng = _rng(seed, _FORCE_KEY)
        self._sim: Any = None
        self._body_id = -1
        self._force = np.zeros(3)
        self._remaining = 0
        self._cooldown = 0

    def _refresh(self) -> Any:
        sim = _sim_of(self.env)
        if sim is not self._sim:  # hard reset: new MjSim, new ids
            self._sim = sim
            self._body_id = int(sim.model.body_name2id(self.body))
        return sim

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the env and the push schedule (reseeding the wrapper's generator when ``seed`` is given)."""
        if seed is not None:
            self._rng = _rng(seed, _FORCE_KEY)
        obs, info = self.env.reset(seed=seed, options=options)
        self._remaining = 0
        self._cooldown = 0
        self._force = np.zeros(3)
        if self.magnitude > 0:
            # A soft reset (mj_resetData) zeroes xfrc_applied and a hard reset makes new data; clear anyway so a
            # push can never leak into the next episode whatever the reset path.
            sim = self._refresh()
            sim.data.xfrc_applied[self._body_id, :] = 0.0
        info["applied_force"] = np.zeros(3)
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply (or continue) a push, step the env, clear the push once it has lasted ``duration`` steps."""
        if self.magnitude == 0:
            # Exactly the unwrapped env: no draw, no write to the simulator.
            obs, reward, terminated, truncated, info = self.env.step(action)
            info["applied_force"] = np.zeros(3)
            return obs, reward, terminated, truncated, info
        sim = self._refresh()
        if self._remaining == 0:
            if self._cooldown > 0:
                self._cooldown -= 1
            elif self._rng.random() < self.probability:
                direction = self._rng.standard_normal(3)
                if self.directions == "horizontal":
                    direction[2] = 0.0  # an isotropic Gaussian in x-y: uniform on the circle once normalised
                self._force = self.magnitude * direction / np.linalg.norm(direction)
                self._remaining = self.duration
        applied = self._force.copy() if self._remaining > 0 else np.zeros(3)
        sim.data.xfrc_applied[self._body_id, :3] = applied
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self._remaining > 0:
            self._remaining -= 1
            if self._remaining == 0:
                self._sim.data.xfrc_applied[self._body_id, :] = 0.0
                self._force = np.zeros(3)
                self._cooldown = self.interval
        info["applied_force"] = applied
        return obs, reward, terminated, truncated, info


class SensorNoise(gym.Wrapper):
    """Add zero-mean Gaussian noise to selected entries of the (flat) observation, at reset and every step.

    Select entries by block name (``blocks``, see ``PandaEnv.obs_names``), by index (``indices``), or both; neither
    selects the whole vector. ``std`` is one standard deviation for every selected entry, or a mapping block name →
    std (then ``blocks`` defaults to the mapping's keys). The reward and ``is_success`` are computed by the simulator
    from the true state and stay noise-free; only what the agent sees is corrupted.

    :param env: an env with a 1-D Box observation (``obs_indices`` needed for block names).
    :param std: noise standard deviation(s), in observation units (metres, radians, …).
    :param blocks: observation block names to corrupt.
    :param indices: observation indices to corrupt.
    :param seed: seed of the wrapper's generator until the next ``reset(seed=...)``.
    """

    def __init__(
        self,
        env: gym.Env,
        std: float | Mapping[str, float],
        blocks: Sequence[str] | None = None,
        indices: Sequence[int] | None = None,
        seed: int | None = None,
    ) -> None:
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise TypeError(f"SensorNoise needs a 1-D Box observation space, got {space}")
        dim = int(space.shape[0])
        std_vec = np.zeros(dim, dtype=np.float64)
        obs_indices = getattr(env.unwrapped, "obs_indices", None)
        if isinstance(std, Mapping):
            if blocks is not None and set(blocks) != set(std):
                raise ValueError(f"blocks={list(blocks)} differs from the keys of std={dict(std)}; give one of them")
            blocks = list(std)
        elif isinstance(std, bool) or not isinstance(std, (int, float)):
            raise TypeError(f"std={std!r}: must be a float or a mapping block name -> float")
        if blocks is None and indices is None:
            idx_all = np.arange(dim)
            std_vec[idx_all] = self._check_std("std", std)
        if blocks is not None:
            if obs_indices is None:
                raise TypeError(f"blocks={list(blocks)} needs an env with obs_indices(); pass indices=[...] instead")
            for name in blocks:
                value = std[name] if isinstance(std, Mapping) else std
                std_vec[obs_indices(name)] = self._check_std(f"std[{name!r}]", value)
        if indices is not None:
            if isinstance(std, Mapping):
                raise ValueError("indices=... takes a single float std; use blocks with a mapping std")
            idx = np.asarray(indices)
            if idx.ndim != 1 or idx.size == 0 or not np.issubdtype(idx.dtype, np.integer):
                raise ValueError(f"indices={indices!r}: must be a non-empty 1-D sequence of ints")
            if idx.min() < 0 or idx.max() >= dim:
                raise ValueError(f"indices={idx.tolist()}: each must lie in [0, {dim - 1}]")
            std_vec[idx] = self._check_std("std", std)
        self.std = std_vec.astype(space.dtype)
        self._mask = self.std > 0
        self._rng = _rng(seed, _NOISE_KEY)

    @staticmethod
    def _check_std(name: str, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
            raise ValueError(f"{name}={value!r}: must be a finite float >= 0")
        return float(value)

    def _noisy(self, obs: np.ndarray) -> np.ndarray:
        out = np.array(obs, copy=True)
        n = int(self._mask.sum())
        if n:
            out[self._mask] += (self._rng.standard_normal(n) * self.std[self._mask]).astype(out.dtype)
        return out

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the env and return a noisy first observation (reseeding the noise when ``seed`` is given)."""
        if seed is not None:
            self._rng = _rng(seed, _NOISE_KEY)
        obs, info = self.env.reset(seed=seed, options=options)
        return self._noisy(obs), info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the env and return a noisy observation."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._noisy(obs), reward, terminated, truncated, info


class FrictionRandomization(gym.Wrapper):
    """Scale the friction of the objects and the fingers at every reset, optionally also during the episode.

    One scale ``k ~ U(scale_range)`` multiplies the nominal ``geom_friction`` (default: the sliding component only)
    of every selected geom. MuJoCo combines the friction of two touching geoms by taking the larger one, so a grasp
    only gets more slippery if both the fingers and the object are scaled: both are by default. The table is not
    (``include_table=True`` adds it), so objects still rest on it as before unless asked. Nominal values are read
    from each freshly built model, so scales never compound across episodes. ``info["friction_scale"]`` is the
    scale in force during the step.

    :param env: a PandaEnv or a wrapper over one.
    :param scale_range: ``(low, high)`` of the uniform scale, both > 0.
    :param change_probability: chance per step of drawing a new scale mid-episode (the seed's dynamic friction).
    :param change_interval: if set, draw a new scale every ``change_interval`` steps instead (deterministic timing).
    :param components: which of MuJoCo's (sliding, torsional, rolling) friction components to scale.
    :param include_table: also scale the table top's friction.
    :param geoms: explicit geom names to scale instead of objects + fingers.
    :param seed: seed of the wrapper's generator until the next ``reset(seed=...)``.
    """

    def __init__(
        self,
        env: gym.Env,
        scale_range: tuple[float, float] = (0.5, 1.5),
        change_probability: float = 0.0,
        change_interval: int | None = None,
        components: Sequence[int] = (0,),
        include_table: bool = False,
        geoms: Sequence[str] | None = None,
        seed: int | None = None,
    ) -> None:
        super().__init__(env)
        try:
            low, high = (float(v) for v in scale_range)
        except (TypeError, ValueError) as e:
            raise TypeError(f"scale_range={scale_range!r}: must be a pair of floats (low, high)") from e
        if not (0 < low <= high and np.isfinite(high)):
            raise ValueError(f"scale_range={scale_range!r}: need 0 < low <= high < inf")
        self.scale_range = (low, high)
        self.change_probability = _check_probability("change_probability", change_probability)
        self.change_interval = None if change_interval is None else _check_int("change_interval", change_interval, 1)
        comps = tuple(int(c) for c in components)
        if not comps or any(c not in (0, 1, 2) for c in comps) or len(set(comps)) != len(comps):
            raise ValueError(f"components={components!r}: distinct entries of 0 (sliding), 1 (torsional), 2 (rolling)")
        self.components = np.asarray(comps, dtype=np.int64)
        self.include_table = bool(include_table)
        self._explicit_geoms = None if geoms is None else [str(g) for g in geoms]
        self._rng = _rng(seed, _FRICTION_KEY)
        self._sim: Any = None
        self._geom_ids = np.zeros(0, dtype=np.int64)
        self._nominal = np.zeros((0, len(comps)))
        self.scale = 1.0
        self._t = 0
        self._refresh()  # validates the geom names now rather than at the first reset

    def geom_names(self) -> list[str]:
        """Names of the geoms whose friction is scaled."""
        if self._explicit_geoms is not None:
            return list(self._explicit_geoms)
        unwrapped: Any = self.env.unwrapped
        rs = unwrapped.robosuite_env
        names: list[str] = []
        for obj in getattr(rs.model, "mujoco_objects", None) or []:
            names += list(obj.contact_geoms)
        grippers = rs.robots[0].gripper
        for gripper in grippers.values() if isinstance(grippers, dict) else [grippers]:
            for key in ("left_finger", "right_finger", "left_fingerpad", "right_fingerpad"):
                names += list(gripper.important_geoms.get(key, []))
        if self.include_table:
            names.append("table_collision")
        return list(dict.fromkeys(names))  # unique, order kept

    def _refresh(self) -> Any:
        sim = _sim_of(self.env)
        if sim is not self._sim:  # new model (first call or hard reset): re-resolve ids, re-read nominal values
            ids = []
            for name in self.geom_names():
                try:
                    ids.append(int(sim.model.geom_name2id(name)))
                except Exception as e:
                    raise ValueError(f"geom {name!r}: no such geom in the MuJoCo model") from e
            self._sim = sim
            self._geom_ids = np.asarray(ids, dtype=np.int64)
            self._nominal = np.array(sim.model.geom_friction[np.ix_(self._geom_ids, self.components)])
        return sim

    def _apply(self, scale: float) -> None:
        sim = self._refresh()
        self.scale = float(scale)
        # Contact friction is recomputed from geom_friction at every collision pass: the change acts immediately.
        sim.model.geom_friction[np.ix_(self._geom_ids, self.components)] = self._nominal * self.scale

    def _draw(self) -> float:
        return float(self._rng.uniform(*self.scale_range))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the env, then draw and apply a new friction scale."""
        if seed is not None:
            self._rng = _rng(seed, _FRICTION_KEY)
        obs, info = self.env.reset(seed=seed, options=options)
        # The reset ran with the previous episode's friction, but a reset does not simulate contacts over time
        # (robosuite places objects and calls mj_forward only), so nothing of it carries into the new episode.
        self._apply(self._draw())
        self._t = 0
        info["friction_scale"] = self.scale
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        """Possibly change the friction scale, then step the env."""
        self._t += 1
        if self.change_interval is not None:
            if self._t > 1 and (self._t - 1) % self.change_interval == 0:
                self._apply(self._draw())
        elif self.change_probability > 0 and self._rng.random() < self.change_probability:
            self._apply(self._draw())
        elif _sim_of(self.env) is not self._sim:
            self._apply(self.scale)  # the sim was rebuilt behind our back: carry the current scale over
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["friction_scale"] = self.scale
        return obs, reward, terminated, truncated, info
