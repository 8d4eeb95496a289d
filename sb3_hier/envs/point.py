"""A fast 2-D point mass that must reach a far target: the long-horizon, sparse-reward task where sub-goals pay.

Pure numpy (no simulator), so tests, docs and quick learning benchmarks run in seconds.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_hier.common.goals import GoalSpec


def check_point_mass_options(reward_type: str, render_mode: str | None) -> None:
    """The options every point-mass env shares (this one and :class:`~sb3_hier.envs.maze.PointMazeEnv`).

    :param reward_type: ``"sparse"`` or ``"dense"``.
    :param render_mode: ``None`` or ``"rgb_array"``.
    """
    if reward_type not in ("sparse", "dense"):
        raise ValueError(f"reward_type={reward_type!r}: expected 'sparse' or 'dense'")
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode={render_mode!r}: expected None or 'rgb_array'")


def point_mass_velocity(velocity: np.ndarray, action: np.ndarray, damping: float, accel: float) -> np.ndarray:
    """The point mass's velocity after one step: ``damping·v + accel·clip(a, −1, 1)`` (walls are the caller's).

    :param velocity: the current velocity, ``(2,)``.
    :param action: the action, clipped to [-1, 1]².
    :param damping: velocity kept from one step to the next.
    :param accel: velocity change per step at full action.
    """
    a = np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
    return damping * velocity + accel * a


class PointMassEnv(gym.Env):
    """A damped point mass in a walled square arena; the target lies far from the start.

    Dynamics per step (``a`` in [-1, 1]²): ``v ← damping·v + accel·a`` then ``p ← clip(p + v, −arena, arena)``; the
    velocity component into a wall is zeroed. With the defaults the top speed is 0.33 per step, so the target
    (3.5 to 5 away, reached within 1.0) needs at least ~10 well-aimed steps, while random actions drift about 2.7
    per axis in a whole episode: flat exploration finds it in a few percent of episodes, directed sub-goals more
    often.

    Observation (float32): ``[x, y, vx, vy, target_x, target_y]``. The hierarchy's default goal space
    (:attr:`goal_spec`) is the position ``(x, y)`` with half-width 2 per manager period.

    :param reward_type: ``"sparse"`` (1 on reaching the target, else 0) or ``"dense"`` (−distance / arena each step,
        plus 1 on reaching it).
    :param horizon: steps before the episode is truncated.
    :param success_radius: distance to the target that counts as reached (the episode then terminates).
    :param target_distance: ``(min, max)`` distance of the target from the arena centre.
    :param arena: half-width of the square arena.
    :param damping: velocity kept from one step to the next.
    :param accel: velocity change per step at full action.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        reward_type: str = "sparse",
        horizon: int = 200,
        success_radius: float = 1.0,
        target_distance: tuple[float, float] = (3.5, 5.0),
        arena: float = 6.0,
        damping: float = 0.7,
        accel: float = 0.1,
        render_mode: str | None = None,
    ) -> None:
        super().__init__()
        check_point_mass_options(reward_type, render_mode)
        if horizon < 1:
            raise ValueError(f"horizon={horizon}: must be >= 1")
        if not 0 <= target_distance[0] <= target_distance[1] < arena:
            raise ValueError(f"target_distance={target_distance}: need 0 <= min <= max < arena={arena}")
        self.reward_type = reward_type
        self.horizon = int(horizon)
        self.success_radius = float(success_radius)
        self.target_distance = (float(target_distance[0]), float(target_distance[1]))
        self.arena = float(arena)
        self.damping = float(damping)
        self.accel = float(accel)
        self.render_mode = render_mode

        max_speed = self.accel / (1.0 - self.damping) if self.damping < 1 else np.inf
        high = np.array([self.arena, self.arena, max_speed, max_speed, self.arena, self.arena], dtype=np.float32)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        #: default sub-goal space: a relative change of (x, y) of at most 2 per manager period
        self.goal_spec = GoalSpec(dims=(0, 1), ranges=(2.0, 2.0), names=("x", "y"))

        self._pos = np.zeros(2)
        self._vel = np.zeros(2)
        self._target = np.zeros(2)
        self._steps = 0

    @property
    def goal(self) -> np.ndarray:
        """This episode's target ``(x, y)`` (also the observation's last two entries), e.g. for plots."""
        return self._target.copy()

    def _obs(self) -> np.ndarray:
        return np.concatenate([self._pos, self._vel, self._target]).astype(np.float32)

    def _distance(self) -> float:
        return float(np.hypot(*(self._pos - self._target)))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._pos = self.np_random.uniform(-0.5, 0.5, size=2)
        self._vel = np.zeros(2)
        angle = self.np_random.uniform(0.0, 2.0 * np.pi)
        dist = self.np_random.uniform(*self.target_distance)
        self._target = dist * np.array([np.cos(angle), np.sin(angle)])
        self._steps = 0
        return self._obs(), {"is_success": False, "distance": self._distance()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self._vel = point_mass_velocity(self._vel, action, self.damping, self.accel)
        pos = self._pos + self._vel
        hit = np.abs(pos) > self.arena
        self._pos = np.clip(pos, -self.arena, self.arena)
        self._vel[hit] = 0.0
        self._steps += 1

        distance = self._distance()
        success = distance <= self.success_radius
        reward = float(success)
        if self.reward_type == "dense":
            reward -= distance / self.arena
        truncated = (not success) and self._steps >= self.horizon
        return self._obs(), reward, bool(success), bool(truncated), {"is_success": bool(success), "distance": distance}

    def render(self) -> np.ndarray | None:  # a tiny top-down image, enough for a video of the sub-goals
        if self.render_mode != "rgb_array":
            return None
        size = 96
        img = np.full((size, size, 3), 255, dtype=np.uint8)

        def pix(p: np.ndarray) -> tuple[int, int]:
            ij = ((p / self.arena + 1.0) * 0.5 * (size - 1)).round().astype(int)
            return int(np.clip(size - 1 - ij[1], 0, size - 1)), int(np.clip(ij[0], 0, size - 1))

        for p, color in ((self._target, (0, 160, 0)), (self._pos, (200, 0, 0))):
            r, c = pix(p)
            img[max(r - 2, 0) : r + 3, max(c - 2, 0) : c + 3] = color
        return img
