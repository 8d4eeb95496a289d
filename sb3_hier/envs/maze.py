"""Point-mass mazes with a deceptive dense reward: HIRO's classic test of whether sub-goals pay (pure numpy).

The U-maze (HIRO's AntMaze layout, Nachum et al. 2018; here with the point mass of :mod:`sb3_hier.envs.point`)::

    #####
    #G..#      G: the goal, S: the start. The reward is −(straight-line distance to G), which pulls the agent
    ###.#      into the wall between S and G: it must first move *away* from the goal (right, up, then left).
    #S..#
    #####

``scale`` multiplies the cell size (2 units at 1×): at 2× the path is twice as long for the same top speed, which is
where flat agents run out of exploration.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_hier.common.goals import GoalSpec
from sb3_hier.envs.point import check_point_mass_options, point_mass_velocity

#: HIRO's U-maze: 1 = wall, 0 = free; row 0 is the top of the picture (largest y)
U_MAZE = ("#####", "#G..#", "###.#", "#S..#", "#####")


class PointMazeEnv(gym.Env):
    """A damped point mass (same dynamics as :class:`~sb3_hier.envs.point.PointMassEnv`) in a walled grid maze.

    Per step (``a`` in [-1, 1]²): ``v ← damping·v + accel·a``, then ``p ← p + v``; a move into a wall is cut on the
    blocked axis (the point slides along walls) and that velocity component is zeroed. Top speed is
    ``accel / (1 − damping)`` = 0.33 per step, so the 1× U-maze path (≈ 12 units) needs ≥ 40 steps.

    Observation (float32): ``[x, y, vx, vy]``; the goal is fixed, as in HIRO's AntMaze. Default goal space
    (:attr:`goal_spec`): a change of ``(x, y)`` of at most ``goal_range_cells`` cells per manager period.

    :param layout: the maze as strings, ``#`` wall, ``.`` free, ``S`` start, ``G`` goal (row 0 at the top).
    :param scale: multiplies the cell size (1× = 2 units per cell).
    :param reward_type: ``"dense"`` (−distance to the goal in cells per step: deceptive) or ``"sparse"`` (0, and 1
        on reaching the goal).
    :param horizon: steps before truncation (default 300 at 1×, 500 at 2× and above).
    :param success_radius: distance to the goal centre that counts as reached, in cells (the episode terminates).
    :param start_noise: uniform noise on the start position, in cells.
    :param goal_range_cells: half-width of the default sub-goal box in cells (the manager's reach per period).
    :param damping: velocity kept from one step to the next.
    :param accel: velocity change per step at full action.
    :param render_mode: ``None`` or ``"rgb_array"`` (a small top-down image).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        layout: tuple[str, ...] | list[str] = U_MAZE,
        scale: float = 1.0,
        reward_type: str = "dense",
        horizon: int | None = None,
        success_radius: float = 0.5,
        start_noise: float = 0.1,
        goal_range_cells: float = 3.0,
        damping: float = 0.7,
        accel: float = 0.1,
        render_mode: str | None = None,
    ) -> None:
        super().__init__()
        check_point_mass_options(reward_type, render_mode)
        if not scale > 0:
            raise ValueError(f"scale={scale!r}: must be > 0")
        rows = [str(r) for r in layout]
        if len({len(r) for r in rows}) != 1:
            raise ValueError(f"layout={layout!r}: every row must have the same length")
        self.walls = np.array([[ch == "#" for ch in r] for r in rows], dtype=bool)
        starts = [(i, j) for i, r in enumerate(rows) for j, ch in enumerate(r) if ch == "S"]
        goals = [(i, j) for i, r in enumerate(rows) for j, ch in enumerate(r) if ch == "G"]
        if len(starts) != 1 or len(goals) != 1:
            raise ValueError(f"layout={layout!r}: needs exactly one 'S' and one 'G'")
        self.layout = tuple(rows)
        self.scale = float(scale)
        self.cell = 2.0 * self.scale
        self.reward_type = reward_type
        self.horizon = int(horizon if horizon is not None else (300 if scale <= 1 else 500))
        if self.horizon < 1:
            raise ValueError(f"horizon={horizon}: must be >= 1")
        self.success_radius = float(success_radius)
        self.start_noise = float(start_noise)
        self.damping = float(damping)
        self.accel = float(accel)
        self.render_mode = render_mode
        self.start = self.cell_center(*starts[0])
        self.goal = self.cell_center(*goals[0])

        n_rows, n_cols = self.walls.shape
        max_speed = self.accel / (1.0 - self.damping)
        high = np.array([n_cols * self.cell, n_rows * self.cell, max_speed, max_speed], dtype=np.float32)
        low = np.array([0.0, 0.0, -max_speed, -max_speed], dtype=np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        reach = float(goal_range_cells) * self.cell
        #: default sub-goal space: a relative change of (x, y)
        self.goal_spec = GoalSpec(dims=(0, 1), ranges=(reach, reach), names=("x", "y"))
        self._pos = self.start.copy()
        self._vel = np.zeros(2)
        self._steps = 0

    # ------------------------------------------------------------------ geometry
    def cell_center(self, row: int, col: int) -> np.ndarray:
        """World coordinates of a cell's centre (x to the right, y up; row 0 is the top row).

        :param row: the cell's row in ``layout``.
        :param col: the cell's column.
        """
        n_rows = self.walls.shape[0]
        return np.array([(col + 0.5) * self.cell, (n_rows - row - 0.5) * self.cell])

    def is_wall(self, pos: np.ndarray) -> bool:
        """Whether a world position lies inside a wall cell (or outside the maze).

        :param pos: ``(x, y)``.
        """
        n_rows, n_cols = self.walls.shape
        col = int(np.floor(pos[0] / self.cell))
        row = n_rows - 1 - int(np.floor(pos[1] / self.cell))
        if not (0 <= row < n_rows and 0 <= col < n_cols):
            return True
        return bool(self.walls[row, col])

    def wall_rectangles(self) -> list[tuple[float, float, float, float]]:
        """Every wall cell as ``(x_min, y_min, width, height)`` in world units (for plots)."""
        n_rows = self.walls.shape[0]
        return [
            (col * self.cell, (n_rows - 1 - row) * self.cell, self.cell, self.cell)
            for row, col in zip(*np.nonzero(self.walls))
        ]

    def _distance(self) -> float:
        return float(np.hypot(*(self._pos - self.goal)))

    def _obs(self) -> np.ndarray:
        return np.concatenate([self._pos, self._vel]).astype(np.float32)

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._pos = self.start + self.np_random.uniform(-self.start_noise, self.start_noise, size=2) * self.cell
        self._vel = np.zeros(2)
        self._steps = 0
        return self._obs(), {"is_success": False, "distance": self._distance() / self.cell}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self._vel = point_mass_velocity(self._vel, action, self.damping, self.accel)
        pos = self._pos + self._vel
        if self.is_wall(pos):
            # slide along the wall: keep the axis whose move alone is free, stop the other
            moved_x = np.array([pos[0], self._pos[1]])
            moved_y = np.array([self._pos[0], pos[1]])
            if not self.is_wall(moved_x):
                pos, self._vel[1] = moved_x, 0.0
            elif not self.is_wall(moved_y):
                pos, self._vel[0] = moved_y, 0.0
            else:
                pos, self._vel[:] = self._pos.copy(), 0.0
        self._pos = pos
        self._steps += 1

        distance = self._distance() / self.cell
        success = distance <= self.success_radius
        reward = float(success) if self.reward_type == "sparse" else -distance
        truncated = (not success) and self._steps >= self.horizon
        return self._obs(), reward, bool(success), bool(truncated), {"is_success": bool(success), "distance": distance}

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        px = 16
        img = np.repeat(np.repeat(np.where(self.walls[..., None], 60, 255), px, 0), px, 1).astype(np.uint8)
        img = np.repeat(img, 3, axis=2) if img.shape[2] == 1 else img
        n_rows = self.walls.shape[0]
        for p, color in ((self.goal, (0, 160, 0)), (self._pos, (200, 0, 0))):
            c = int(p[0] / self.cell * px)
            r = int((n_rows - p[1] / self.cell) * px)
            img[max(r - 3, 0) : r + 3, max(c - 3, 0) : c + 3] = color
        return img
