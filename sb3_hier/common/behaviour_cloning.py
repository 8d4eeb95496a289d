"""Behaviour cloning on the demonstrations in a model's buffers, with Nair et al.'s (2018) Q-filter, as an SB3 callback.

``model.learn(n, callback=BehaviourCloning(weight=1.0))`` after :func:`~sb3_hier.common.demo_buffers.
load_demonstrations`: before each training round the actor takes as many extra gradient steps as the round's
gradient steps (for a hierarchy's manager: as many as its updates of the round before), each on a batch of demo
transitions (the demo share of the algorithm's batch), on the loss

    L_BC = weight · mean_i 1[Q(s_i, a_i) > Q(s_i, π(s_i))] · ‖π(s_i) − a_i‖²

where π(s) is the deterministic action (SAC: tanh of the mean) and Q the minimum over the level's critics. The
Q-filter stops cloning a demo action once the critic rates the policy's own action higher, so imperfect
demonstrations are not imitated past what they are worth. Only the actor's mean is cloned: SAC's entropy keeps the
log-std. For a hierarchy, the worker clones the demo actions under the hindsight sub-goals, the manager the
hindsight sub-goals themselves (scaled to its [-1, 1] action box). A callback, not a subclass, so that it serves
SB3's SAC / TD3 / DDPG and the hierarchies alike.
"""

from __future__ import annotations

from typing import Any

import torch as th
from stable_baselines3.common.callbacks import BaseCallback

from sb3_hier.common.updates import frozen

__all__ = ["BehaviourCloning", "behaviour_cloning_step"]


def behaviour_cloning_step(
    policy: Any, observations: th.Tensor, actions: th.Tensor, weight: float, q_filter: bool = True
) -> dict[str, float]:
    """One Q-filtered behaviour-cloning step of ``policy``'s actor on demo ``(observations, actions)``.

    :param policy: an SB3 ``SACPolicy`` or ``TD3Policy`` (actor and critic with their optimizers).
    :param observations: demo observations as the level sees them, ``(n, obs_dim)``.
    :param actions: demo actions scaled to [-1, 1], ``(n, action_dim)``.
    :param weight: the loss weight.
    :param q_filter: clone only the rows where the critic prefers the demo action.
    :return: ``bc_loss`` and ``bc_filter`` (the share of rows cloned).
    """
    pi = policy._predict(observations, deterministic=True)
    if q_filter:
        with th.no_grad(), frozen(policy.critic):
            q_demo = th.min(th.cat(policy.critic(observations, actions), dim=1), dim=1).values
            q_pi = th.min(th.cat(policy.critic(observations, pi.detach()), dim=1), dim=1).values
        keep = (q_demo > q_pi).float()
    else:
        keep = th.ones(len(actions), device=actions.device)
    loss = weight * (keep * ((pi - actions) ** 2).sum(dim=1)).mean()
    policy.actor.optimizer.zero_grad()
    loss.backward()
    policy.actor.optimizer.step()
    return {"bc_loss": float(loss.detach()), "bc_filter": float(keep.mean())}


class BehaviourCloning(BaseCallback):
    """Q-filtered behaviour cloning on a model's demonstrations (see the module docstring).

    :param weight: weight of the loss, > 0.
    :param q_filter: apply Nair et al.'s Q-filter (False: clone every demo row).
    :param verbose: SB3 verbosity.
    """

    def __init__(self, weight: float = 1.0, q_filter: bool = True, verbose: int = 0) -> None:
        super().__init__(verbose)
        if isinstance(weight, bool) or not isinstance(weight, (int, float)) or not weight > 0:
            raise ValueError(f"weight={weight!r}: must be a number > 0 (the behaviour-cloning loss weight)")
        self.weight = float(weight)
        self.q_filter = bool(q_filter)
        self._manager_updates_seen: int | None = None

    def _init_callback(self) -> None:
        buffer = getattr(self.model, "replay_buffer", None)
        if getattr(buffer, "demos", None) is None:
            raise ValueError("BehaviourCloning: the model holds no demonstrations; call load_demonstrations(model, ...) first")

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        model: Any = self.model
        if model.num_timesteps <= model.learning_starts:
            return
        model.policy.set_training_mode(True)
        worker_config = getattr(model, "worker_config", None)
        if worker_config is None or worker_config.trainable:  # a kept worker (trainable=False) is not cloned either
            # as many steps as the training round that follows (gradient_steps=-1: one per env step collected)
            steps = model.gradient_steps if model.gradient_steps > 0 else model.train_freq.frequency * model.n_envs
            buffer = model.replay_buffer
            n = max(buffer.n_demo_rows(model.batch_size), 1)
            level = model.policy.worker if hasattr(model.policy, "worker") else model.policy
            logs = []
            for _ in range(steps):
                demo = buffer.demos.sample(n)
                logs.append(behaviour_cloning_step(level, demo.observations, demo.actions, self.weight, self.q_filter))
            self._record("bc", logs)
        if hasattr(model, "manager_buffer"):
            self._manager_step(model)

    def _manager_step(self, model: Any) -> None:
        # one step per manager update of the round before: the manager's own schedule (HIRO's or every round)
        done = int(model._n_manager_updates)
        seen = done if self._manager_updates_seen is None else self._manager_updates_seen
        self._manager_updates_seen = done
        demos = getattr(model.manager_buffer, "demos", None)
        if demos is None or done == seen:
            return
        n = max(model.manager_buffer.n_demo_rows(model.manager_config.batch_size), 1)
        logs = []
        for _ in range(done - seen):
            data = demos.sample(n)
            goals = (data.goals / model.policy.goal_range_t).clamp(-1.0, 1.0)
            logs.append(behaviour_cloning_step(model.policy.manager, data.observations, goals, self.weight, self.q_filter))
        self._record("manager_bc", logs)

    def _record(self, prefix: str, logs: list[dict[str, float]]) -> None:
        if logs:
            for key in logs[0]:
                self.logger.record(f"train/{prefix}_{key[3:]}", sum(log[key] for log in logs) / len(logs))
