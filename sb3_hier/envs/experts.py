"""Scripted experts for the Panda tasks: a sanity check of each task's success signal and the "upper bound" in plots.

:class:`ScriptedExpert` drives an OSC controller (``OSC_POSITION`` or ``OSC_POSE``) through fixed phases, closing the
loop only on the positions it reads from the observation (so it works under the perturbation wrappers too):

* Reach:     move the grip site to the target.
* Lift:      approach above the cube → descend → close the gripper → lift 0.15 m and hold.
* PickPlace: as Lift, then carry the cube to the target and hold.
* Stack:     grasp cube A as in Lift → carry it above cube B → lower it onto B → open → retreat upwards.

OSC's delta input moves the controller's set-point by at most 0.05 m per step (``output_max``), so the position part
of the action is ``clip(gain · (target − eef) / 0.05, −1, 1)``. With ``OSC_POSE`` the rotation part holds the
orientation the hand had at the episode start. Under ``JOINT_TORQUE`` (the seed paper's control) the same target is
reached by a Cartesian PD force through the Jacobian transpose, τ = J_pᵀ (k_p (target − eef) − k_d J_p q̇), on top of
robosuite's gravity compensation, clipped to the env's torque range: the OSC law without the mass matrix. Only J_p
(the grip site's positional Jacobian at the current joint angles, a model property) comes from the simulator;
positions and joint velocities come from the observation.

It has an SB3-like ``predict(obs, state, episode_start, deterministic)`` so ``evaluate_policy`` can run it, and keeps
one phase machine per environment index of a batch.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["ScriptedExpert", "evaluate_expert"]

_OSC_STEP = 0.05  # metres per unit of delta-position action (robosuite's default OSC output_max)
_OSC_ROT_STEP = 0.5  # radians per unit of delta-rotation action (OSC_POSE output_max)
_CONTROLLERS = ("OSC_POSITION", "OSC_POSE", "JOINT_TORQUE")


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # Hamilton product of (x, y, z, w) quaternions.
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def _rotation_error(q_goal: np.ndarray, q_cur: np.ndarray) -> np.ndarray:
    """Axis-angle vector (world frame) rotating ``q_cur`` onto ``q_goal`` (both xyzw)."""
    q_cur_inv = np.array([-q_cur[0], -q_cur[1], -q_cur[2], q_cur[3]])
    q = _quat_mul(q_goal, q_cur_inv)
    if q[3] < 0:  # shortest way round
        q = -q
    sin_half = np.linalg.norm(q[:3])
    if sin_half < 1e-9:
        return np.zeros(3)
    angle = 2.0 * np.arctan2(sin_half, q[3])
    return q[:3] / sin_half * angle


class _Machine:
    """Phase state of one episode."""

    def __init__(self) -> None:
        self.phase = "start"
        self.steps = 0  # steps spent in the current phase
        self.anchor = np.zeros(3)  # a position remembered at a phase change (e.g. where the cube was grasped)
        self.quat0: np.ndarray | None = None

    def go(self, phase: str, anchor: np.ndarray | None = None) -> None:
        self.phase = phase
        self.steps = 0
        if anchor is not None:
            self.anchor = np.array(anchor, dtype=np.float64)


class ScriptedExpert:
    """Open-loop phases, closed-loop positions: a scripted policy for Reach, Lift, PickPlace and Stack.

    :param env: a PandaEnv (or wrapper chain over one) with controller ``"OSC_POSITION"``, ``"OSC_POSE"`` or
        ``"JOINT_TORQUE"``. Under OSC only its layout is read (observation indices, task, controller) and the expert
        acts on observations; under JOINT_TORQUE it also reads the grip site's Jacobian from this env's simulator, so
        it drives this one env (a batch of one).
    :param gain: OSC only: proportional gain on the position error (1: ask for the whole error, capped at 0.05 m per
        step). Under JOINT_TORQUE ``torque_gains`` sets the law's gains instead.
    :param torque_gains: JOINT_TORQUE only: (k_p in N/m, k_d in N·s/m) of the Cartesian PD force.
    :param hover: height above the object at which the approach ends, metres.
    :param lift_height: how far Lift raises the cube, metres.
    :param grasp_steps: steps the gripper is given to close before lifting.
    """

    def __init__(
        self,
        env: gym.Env,
        gain: float = 1.0,
        hover: float = 0.08,
        lift_height: float = 0.15,
        grasp_steps: int = 12,
        torque_gains: tuple[float, float] = (200.0, 20.0),
    ) -> None:
        u: Any = env.unwrapped
        if not hasattr(u, "obs_indices") or not hasattr(u, "task"):
            raise TypeError(f"ScriptedExpert needs a PandaEnv (got {type(u).__name__})")
        if u.controller not in _CONTROLLERS:
            raise ValueError(f"controller={u.controller!r}: the scripted expert drives {', '.join(_CONTROLLERS)}")
        if gain <= 0:
            raise ValueError(f"gain={gain!r}: must be > 0")
        if len(torque_gains) != 2 or min(torque_gains) < 0:
            raise ValueError(f"torque_gains={torque_gains!r}: must be (k_p, k_d), both >= 0")
        self.torque_gains = (float(torque_gains[0]), float(torque_gains[1]))
        self._panda: Any = u if u.controller == "JOINT_TORQUE" else None
        self.task: str = u.task
        self.controller: str = u.controller
        self.action_dim = int(u.action_space.shape[0])
        self.gain = float(gain)
        self.hover = float(hover)
        self.lift_height = float(lift_height)
        self.grasp_steps = int(grasp_steps)
        self._i = {name: u.obs_indices(name) for name in u.obs_names}
        self._machines: dict[int, _Machine] = {}

    # -- policy API ----------------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget all episode state (call at every env reset when using :meth:`act`)."""
        self._machines.clear()

    def act(self, obs: np.ndarray, env_index: int = 0) -> np.ndarray:
        """The action for one observation.

        :param obs: flat observation of the env.
        :param env_index: which episode's phase machine to use (for batched use).
        :return: float32 action in ``[-1, 1]``.
        """
        m = self._machines.setdefault(env_index, _Machine())
        obs = np.asarray(obs, dtype=np.float64)
        eef = obs[self._i["eef_pos"]]
        if m.quat0 is None:
            m.quat0 = obs[self._i["eef_quat"]].copy()
        target, grip = getattr(self, f"_{self.task.lower()}")(m, obs, eef)
        m.steps += 1
        action = np.zeros(self.action_dim)
        if self._panda is not None:
            action[:-1] = self._joint_torques(obs, target - eef)
        else:
            action[:3] = np.clip(self.gain * (target - eef) / _OSC_STEP, -1.0, 1.0)
        if self.controller == "OSC_POSE":
            rot = _rotation_error(m.quat0, obs[self._i["eef_quat"]])
            action[3:6] = np.clip(rot / _OSC_ROT_STEP, -1.0, 1.0)
        action[-1] = grip
        return action.astype(np.float32)

    def _joint_torques(self, obs: np.ndarray, error: np.ndarray) -> np.ndarray:
        """Scaled arm torques of the Cartesian PD law τ = J_pᵀ (k_p e − k_d J_p q̇) (JOINT_TORQUE).

        :param obs: flat observation (for the joint velocities).
        :param error: target − grip-site position, metres.
        """
        u = self._panda
        robot = u.robosuite_env.robots[0]
        sim = u.sim  # the current one: a hard reset replaces it
        site = sim.model.site_id2name(robot.eef_site_id["right"])
        # the arm joints' columns of the Jacobian: their dof addresses in MuJoCo's velocity vector
        dofs = [int(sim.model.jnt_dofadr[sim.model.joint_name2id(joint)]) for joint in robot.robot_joints]
        jacobian = sim.data.get_site_jacp(site).reshape(3, -1)[:, dofs]
        kp, kd = self.torque_gains
        force = kp * error - kd * (jacobian @ obs[self._i["joint_vel"]])
        torques = jacobian.T @ force
        # action ±1 is the controller's output range (torque_scale × the actuator limits), symmetric per joint
        low, high = u.action_space.low[:-1], u.action_space.high[:-1]
        limits = np.asarray(robot.part_controllers["right"].output_max, dtype=np.float64)
        return np.clip(torques / limits, low, high)

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """SB3-style ``predict`` for one observation or a batch; phase machines restart where ``episode_start``.

        :param observation: ``(obs_dim,)`` or ``(n_envs, obs_dim)``.
        :param state: unused (returned unchanged).
        :param episode_start: ``(n_envs,)`` booleans; True restarts that env's phase machine.
        :param deterministic: unused (the expert is deterministic).
        :return: ``(actions, state)``.
        """
        obs = np.asarray(observation)
        batch = obs.reshape(-1, obs.shape[-1])
        if self._panda is not None and len(batch) > 1:
            raise ValueError(
                f"a batch of {len(batch)} observations: under JOINT_TORQUE the expert reads one env's simulator, so it "
                "drives one env at a time"
            )
        if episode_start is not None:
            for k, start in enumerate(np.asarray(episode_start).reshape(-1)):
                if start:
                    self._machines.pop(k, None)
        actions = np.stack([self.act(o, k) for k, o in enumerate(batch)])
        return (actions[0] if obs.ndim == 1 else actions), state

    # -- task scripts: each returns (eef target position, gripper command) -----------------------------------------
    def _reach(self, m: _Machine, obs: np.ndarray, eef: np.ndarray) -> tuple[np.ndarray, float]:
        return obs[self._i["target_pos"]], -1.0

    def _grasp(self, m: _Machine, eef: np.ndarray, obj: np.ndarray) -> tuple[np.ndarray, float] | None:
        """Shared approach → descend → grasp phases; returns None once the object is held."""
        if m.phase == "start":
            m.go("approach")
        if m.phase == "approach":
            above = obj + np.array([0.0, 0.0, self.hover])
            if np.linalg.norm(above - eef) < 0.015 or m.steps > 60:
                m.go("descend")
            else:
                return above, -1.0
        if m.phase == "descend":
            if np.linalg.norm(obj - eef) < 0.008 or m.steps > 40:
                m.go("close", anchor=obj)
            else:
                return obj, -1.0
        if m.phase == "close":
            if m.steps >= self.grasp_steps:
                m.go("held", anchor=m.anchor)
            else:
                return m.anchor, 1.0
        return None

    def _lift(self, m: _Machine, obs: np.ndarray, eef: np.ndarray) -> tuple[np.ndarray, float]:
        step = self._grasp(m, eef, obs[self._i["cube_pos"]])
        if step is not None:
            return step
        return m.anchor + np.array([0.0, 0.0, self.lift_height]), 1.0

    def _pickplace(self, m: _Machine, obs: np.ndarray, eef: np.ndarray) -> tuple[np.ndarray, float]:
        cube = obs[self._i["cube_pos"]]
        step = self._grasp(m, eef, cube)
        if step is not None:
            return step
        if m.phase == "held":
            m.go("raise", anchor=m.anchor)
        if m.phase == "raise":  # lift clear of the table first, so the cube is not dragged along it
            if eef[2] > m.anchor[2] + 0.06 or m.steps > 30:
                m.go("carry")
            else:
                return m.anchor + np.array([0.0, 0.0, 0.08]), 1.0
        # Carry: steer the *cube* onto the target (the grasp offset between grip site and cube is kept).
        return eef + (obs[self._i["target_pos"]] - cube), 1.0

    def _stack(self, m: _Machine, obs: np.ndarray, eef: np.ndarray) -> tuple[np.ndarray, float]:
        cube_a, cube_b = obs[self._i["cubeA_pos"]], obs[self._i["cubeB_pos"]]
        step = self._grasp(m, eef, cube_a)
        if step is not None:
            return step
        # Cube A (half-size 0.02) resting on cube B (half-size 0.025): centres 0.045 apart, plus 5 mm of clearance.
        place = cube_b + np.array([0.0, 0.0, 0.05])
        if m.phase == "held":
            m.go("raise")
        if m.phase == "raise":
            high = np.array([eef[0], eef[1], max(cube_b[2] + 0.12, m.anchor[2] + 0.08)])
            if eef[2] > high[2] - 0.01 or m.steps > 30:
                m.go("over")
            else:
                return high, 1.0
        if m.phase == "over":
            above = place + np.array([0.0, 0.0, 0.06])
            if np.linalg.norm((above - cube_a)[:2]) < 0.006 or m.steps > 60:
                m.go("lower")
            else:
                return eef + (above - cube_a), 1.0
        if m.phase == "lower":
            if cube_a[2] - place[2] < 0.004 or m.steps > 40:
                m.go("release", anchor=eef)
            else:
                return eef + (place - cube_a) + np.array([0.0, 0.0, -0.002]), 1.0
        if m.phase == "release":
            if m.steps > 10:
                m.go("retreat", anchor=m.anchor)
            else:
                return m.anchor, -1.0
        return m.anchor + np.array([0.0, 0.0, 0.1]), -1.0


def evaluate_expert(env: gym.Env, n_episodes: int = 50, seed: int = 0) -> dict[str, float]:
    """Run the scripted expert for ``n_episodes`` seeded episodes and report its success.

    An episode counts as a success if ``info["is_success"]`` is True at its last step (the task's state is held at
    the end), and as ever-successful if it was True at any step.

    :param env: a PandaEnv (or wrapper chain) with an OSC controller.
    :param n_episodes: number of episodes; episode ``k`` is reset with ``seed + k``.
    :param seed: base seed.
    :return: ``{"success_rate", "ever_success_rate", "mean_return", "episodes"}``.
    """
    if n_episodes < 1:
        raise ValueError(f"n_episodes={n_episodes!r}: must be >= 1")
    expert = ScriptedExpert(env)
    final, ever, returns = [], [], []
    for k in range(n_episodes):
        obs, info = env.reset(seed=seed + k)
        expert.reset()
        done, total, any_success = False, 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(expert.act(obs))
            total += float(reward)
            any_success |= bool(info["is_success"])
            done = terminated or truncated
        final.append(bool(info["is_success"]))
        ever.append(any_success)
        returns.append(total)
    return {
        "success_rate": float(np.mean(final)),
        "ever_success_rate": float(np.mean(ever)),
        "mean_return": float(np.mean(returns)),
        "episodes": float(n_episodes),
    }
