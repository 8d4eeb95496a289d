"""HIRO's off-policy correction of manager transitions (Nachum et al. 2018; seed paper).

A stored manager transition (s_t, g_t, R, s_{t+c}) was produced by an older worker. To keep the high-level
transition meaningful for the *current* worker, replace g_t by the candidate goal g̃ that maximises the current
worker's log-likelihood of the recorded low-level actions:

    g̃* = argmax_g̃  Σ_{i=t}^{t+c−1} log π_w(a_i | s_i, g̃_i),     g̃_i = g̃ + s_t − s_i   (goal rollout)

over HIRO's 10 candidates (see :func:`sb3_hier.common.goals.candidate_goals`). The seed paper's variant relabels only
when the stored goal explains the actions badly: when its mean per-step log-likelihood is below ``threshold``.
All candidates × all c steps × the whole batch go through the worker in one forward pass.

HAC's hindsight action transitions (Levy et al. 2019; ``manager_kwargs["relabel"] = "hac"``,
:func:`hindsight_action_goals`) instead replace g_t by the change the worker did reach,
clip(s_{t+k}[dims] − s_t[dims], ±goal_range): no worker pass, and the goal is right by construction for the
transition's own next state, whatever the worker was.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import torch as th

from sb3_hier.common.buffers import ManagerSamples
from sb3_hier.common.config import ManagerConfig
from sb3_hier.common.goals import GoalBox, candidate_goals, rollout_goals

#: (worker observations (N, obs_dim + goal_dim), recorded scaled actions (N, act_dim)) -> log-likelihoods (N,)
LogLikelihoodFn = Callable[[th.Tensor, th.Tensor], th.Tensor]


class RelabelResult(NamedTuple):
    """Outcome of relabeling one batch.

    :param goals: the goal chosen for every transition, ``(batch, goal_dim)``.
    :param chosen: index of the chosen candidate (0 = the stored goal, 1 = the achieved change), ``(batch,)``.
    :param relabeled: whether the chosen goal differs from the stored one, ``(batch,)`` bool.
    :param log_likelihoods: summed log-likelihood of every candidate, ``(batch, n_candidates)``.
    """

    goals: th.Tensor
    chosen: th.Tensor
    relabeled: th.Tensor
    log_likelihoods: th.Tensor


def segment_log_likelihoods(
    candidates: th.Tensor,
    segment_observations: th.Tensor,
    segment_actions: th.Tensor,
    segment_mask: th.Tensor,
    goal_dims: th.Tensor,
    log_likelihood_fn: LogLikelihoodFn,
) -> th.Tensor:
    """Σ_i log π_w(a_i | s_i, g̃_i) of the recorded segment for every candidate goal, in one worker forward pass.

    :param candidates: candidate goals at the segment start, ``(batch, K, goal_dim)``.
    :param segment_observations: s_t … s_{t+c−1}, ``(batch, c, obs_dim)``.
    :param segment_actions: recorded scaled worker actions, ``(batch, c, act_dim)``.
    :param segment_mask: 1 for the steps inside the segment, ``(batch, c)``.
    :param goal_dims: indices of the goal dims into the observation.
    :param log_likelihood_fn: the current worker's log π_w(a | s ⊕ g) for flat batches.
    :return: ``(batch, K)`` summed log-likelihoods (padding steps contribute 0).
    """
    batch, n_cand, _ = candidates.shape
    c, obs_dim = segment_observations.shape[1], segment_observations.shape[2]
    goals_seq = rollout_goals(candidates, segment_observations[:, :, goal_dims])  # (B, K, c, gd)
    obs = segment_observations.unsqueeze(1).expand(batch, n_cand, c, obs_dim)
    worker_obs = th.cat([obs, goals_seq], dim=-1).reshape(batch * n_cand * c, -1)
    actions = segment_actions.unsqueeze(1).expand(batch, n_cand, c, segment_actions.shape[-1])
    logp = log_likelihood_fn(worker_obs, actions.reshape(batch * n_cand * c, -1)).reshape(batch, n_cand, c)
    return (logp * segment_mask.unsqueeze(1)).sum(dim=-1)


def relabel_goals(
    stored_goals: th.Tensor,
    start_goal_obs: th.Tensor,
    end_goal_obs: th.Tensor,
    segment_observations: th.Tensor,
    segment_actions: th.Tensor,
    segment_mask: th.Tensor,
    goal_dims: th.Tensor,
    goal_range: th.Tensor,
    log_likelihood_fn: LogLikelihoodFn,
    n_samples: int = 8,
    threshold: float | None = None,
    generator: th.Generator | None = None,
) -> RelabelResult:
    """Pick, for each sampled manager transition, the goal the current worker most plausibly pursued.

    :param stored_goals: the goals the manager emitted, ``(batch, goal_dim)`` in goal units.
    :param start_goal_obs: s_t[dims], ``(batch, goal_dim)``.
    :param end_goal_obs: s_{t+k}[dims] (the state where the segment ended), ``(batch, goal_dim)``.
    :param segment_observations: s_t … s_{t+c−1}, ``(batch, c, obs_dim)``.
    :param segment_actions: recorded scaled worker actions, ``(batch, c, act_dim)``.
    :param segment_mask: 1 for the steps inside the segment, ``(batch, c)``.
    :param goal_dims: goal dims into the observation.
    :param goal_range: half-widths of the goal box, ``(goal_dim,)``.
    :param log_likelihood_fn: the current worker's log π_w(a | s ⊕ g).
    :param n_samples: Gaussian candidates around the achieved change (HIRO: 8).
    :param threshold: relabel only transitions whose stored goal has a mean per-step log-likelihood below this
        (``None``: always take the argmax, as HIRO).
    :param generator: torch generator for the Gaussian candidates.
    """
    with th.no_grad():
        candidates = candidate_goals(stored_goals, end_goal_obs - start_goal_obs, goal_range, n_samples, generator=generator)
        scores = segment_log_likelihoods(
            candidates, segment_observations, segment_actions, segment_mask, goal_dims, log_likelihood_fn
        )
        chosen = scores.argmax(dim=1)
        if threshold is not None:
            steps = segment_mask.sum(dim=1).clamp(min=1.0)
            keep = scores[:, 0] / steps >= threshold
            chosen = th.where(keep, th.zeros_like(chosen), chosen)
        goals = candidates[th.arange(len(chosen), device=chosen.device), chosen]
        # A Gaussian candidate can coincide with the stored goal after clipping; count only real changes
        relabeled = (goals != stored_goals).any(dim=1)
    return RelabelResult(goals, chosen, relabeled, scores)


def relabel_samples(
    data: ManagerSamples, goal_box: GoalBox, log_likelihood_fn: LogLikelihoodFn, config: ManagerConfig
) -> th.Tensor:
    """The goals of sampled manager transitions after the off-policy correction (:func:`relabel_goals`).

    :param data: the sampled manager transitions.
    :param goal_box: the goal box (dims and half-widths).
    :param log_likelihood_fn: the current worker's log π_w(a | s ⊕ g) on its own input.
    :param config: the manager's options (``relabel_samples``, ``relabel_threshold``).
    :return: ``(batch, goal_dim)`` goals in goal units.
    """
    dims, goal_range = goal_box.tensors(data.goals.device)
    return relabel_goals(
        data.goals,
        data.observations[:, dims],
        data.next_observations[:, dims],
        data.segment_observations,
        data.segment_actions,
        data.segment_mask,
        dims,
        goal_range,
        log_likelihood_fn,
        n_samples=config.relabel_samples,
        threshold=config.relabel_threshold,
    ).goals


def hindsight_action_goals(data: ManagerSamples, goal_box: GoalBox) -> th.Tensor:
    """HAC's hindsight action: the sub-goal of each sampled manager transition replaced by the change the worker
    reached over it, clip(s_{t+k}[dims] − s_t[dims], ±goal_range) (in goal units, like the stored goals).

    :param data: the sampled manager transitions (stored segments or sliding windows).
    :param goal_box: the goal box (dims and half-widths).
    :return: ``(batch, goal_dim)`` goals.
    """
    dims, goal_range = goal_box.tensors(data.goals.device)
    change = data.next_observations[:, dims] - data.observations[:, dims]
    return th.maximum(th.minimum(change, goal_range), -goal_range)
