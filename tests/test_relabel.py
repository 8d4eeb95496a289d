"""Off-policy correction: with a worker whose actions are a known function of the goal, relabeling recovers the goal."""

import numpy as np
import pytest
import torch as th

from sb3_hier.common.buffers import ManagerSamples
from sb3_hier.common.config import ManagerConfig
from sb3_hier.common.goals import GoalBox, goal_transition
from sb3_hier.common.relabel import relabel_goals, relabel_samples, segment_log_likelihoods
from sb3_hier.envs.point import PointMassEnv
from sb3_hier.hddpg.policies import HierarchicalDDPGPolicy
from sb3_hier.hsac.policies import HierarchicalSACPolicy

C = 10
GOAL_RANGE = np.array([2.0, 2.0], dtype=np.float32)


def _linear_worker(policy_class=HierarchicalSACPolicy, gain=0.8, log_std=-2.3):
    """A real SB3 actor with no hidden layer whose mean action is gain · g / range (obs weights zero)."""
    env = PointMassEnv()
    policy = policy_class(
        env.observation_space,
        env.action_space,
        lambda _: 1e-3,
        goal_box=GoalBox([0, 1], GOAL_RANGE),
        manager_period=C,
        net_arch=[],
    )
    actor = policy.worker.actor
    with th.no_grad():
        mu = actor.mu if isinstance(actor.mu, th.nn.Linear) else actor.mu[0]  # TD3: Sequential(Linear, Tanh)
        mu.weight.zero_()
        mu.bias.zero_()
        mu.weight[0, 6] = gain / GOAL_RANGE[0]
        mu.weight[1, 7] = gain / GOAL_RANGE[1]
        if hasattr(actor, "log_std"):
            actor.log_std.weight.zero_()
            actor.log_std.bias.fill_(float(log_std))
    return env, policy


def _record_segment(env, policy, true_goal, seed=0):
    """Run the worker for c steps under true_goal with the goal rolled forward, as during training."""
    obs, _ = env.reset(seed=seed)
    goal = np.array(true_goal, dtype=np.float32)
    observations, actions = [], []
    rng = np.random.default_rng(seed)
    for _ in range(C):
        with th.no_grad():
            mean = policy.worker_action(th.as_tensor(obs)[None], th.as_tensor(goal)[None], deterministic=True)[0].numpy()
        # a stochastic worker: a little noise on top of the mean, kept inside (-1, 1)
        action = np.clip(mean + rng.normal(0, 0.02, size=2), -0.999, 0.999).astype(np.float32)
        observations.append(obs)
        actions.append(action)
        next_obs, *_ = env.step(action)
        goal = goal_transition(obs, goal, next_obs, np.array([0, 1])).astype(np.float32)
        obs = next_obs
    return np.stack(observations), np.stack(actions), obs


def _tensors(observations, actions, final_obs, stored_goal):
    seg_obs = th.as_tensor(observations)[None]
    seg_act = th.as_tensor(actions)[None]
    mask = th.ones(1, C)
    start = seg_obs[:, 0, :2]
    end = th.as_tensor(final_obs)[None, :2]
    return th.as_tensor(np.array([stored_goal], dtype=np.float32)), start, end, seg_obs, seg_act, mask


@pytest.mark.parametrize("policy_class", [HierarchicalSACPolicy, HierarchicalDDPGPolicy])
def test_true_goal_has_the_highest_likelihood(policy_class):
    env, policy = _linear_worker(policy_class)
    true_goal = np.array([1.5, -1.0])
    observations, actions, final_obs = _record_segment(env, policy, true_goal)
    candidates = th.tensor([[[-1.5, 1.0], [1.5, -1.0], [0.0, 0.0], [1.0, -1.0], [1.9, -0.5]]])
    scores = segment_log_likelihoods(
        candidates,
        th.as_tensor(observations)[None],
        th.as_tensor(actions)[None],
        th.ones(1, C),
        th.tensor([0, 1]),
        policy.worker_log_likelihood,
    )
    assert scores.shape == (1, 5)
    assert scores.argmax().item() == 1


def test_relabeling_recovers_the_true_goal_from_a_corrupted_one():
    env, policy = _linear_worker()
    true_goal = np.array([1.5, -1.0])
    observations, actions, final_obs = _record_segment(env, policy, true_goal)
    corrupted = -true_goal
    tensors = _tensors(observations, actions, final_obs, corrupted)
    result = relabel_goals(
        *tensors,
        goal_dims=th.tensor([0, 1]),
        goal_range=th.as_tensor(GOAL_RANGE),
        log_likelihood_fn=policy.worker_log_likelihood,
        n_samples=64,
        generator=th.Generator().manual_seed(0),
    )
    chosen = result.goals[0].numpy()
    assert result.relabeled.item() and result.chosen.item() != 0
    # the chosen goal is near g* and much nearer than the stored one
    assert np.linalg.norm(chosen - true_goal) < 0.4, chosen
    assert np.linalg.norm(chosen - true_goal) < 0.2 * np.linalg.norm(chosen - corrupted), chosen
    # candidate 0 is the stored goal: its score is that goal's own segment log-likelihood ...
    stored_goal, _, _, seg_obs, seg_act, mask = tensors
    log_likelihood = policy.worker_log_likelihood
    stored = segment_log_likelihoods(stored_goal[:, None], seg_obs, seg_act, mask, th.tensor([0, 1]), log_likelihood)
    th.testing.assert_close(result.log_likelihoods[:, :1], stored)
    # ... and the chosen goal's score beats it by a wide margin
    assert result.log_likelihoods[0, result.chosen[0]] > result.log_likelihoods[0, 0] + 100


def test_the_correct_stored_goal_is_kept():
    env, policy = _linear_worker()
    true_goal = np.array([0.7, 1.2])
    observations, actions, final_obs = _record_segment(env, policy, true_goal)
    result = relabel_goals(
        *_tensors(observations, actions, final_obs, true_goal),
        goal_dims=th.tensor([0, 1]),
        goal_range=th.as_tensor(GOAL_RANGE),
        log_likelihood_fn=policy.worker_log_likelihood,
        n_samples=8,
        generator=th.Generator().manual_seed(1),
    )
    assert result.chosen.item() == 0 and not result.relabeled.item()


def test_threshold_relabels_only_badly_explained_goals():
    env, policy = _linear_worker()
    true_goal = np.array([1.5, -1.0])
    observations, actions, final_obs = _record_segment(env, policy, true_goal)
    # batch of two: a correct stored goal and a corrupted one
    good = _tensors(observations, actions, final_obs, true_goal)
    bad = _tensors(observations, actions, final_obs, -true_goal)
    batch = tuple(th.cat([a, b]) for a, b in zip(good, bad))
    kwargs = dict(
        goal_dims=th.tensor([0, 1]),
        goal_range=th.as_tensor(GOAL_RANGE),
        log_likelihood_fn=policy.worker_log_likelihood,
        n_samples=16,
    )
    always = relabel_goals(*batch, threshold=None, generator=th.Generator().manual_seed(0), **kwargs)
    per_step = always.log_likelihoods[:, 0] / C
    good_ll, bad_ll = per_step.tolist()
    assert good_ll > bad_ll
    # a threshold between the two: only the corrupted transition is relabeled
    mid = relabel_goals(*batch, threshold=(good_ll + bad_ll) / 2, generator=th.Generator().manual_seed(0), **kwargs)
    assert mid.chosen[0].item() == 0 and mid.chosen[1].item() != 0
    # a threshold below both: nothing is relabeled; above both: both take the argmax
    low = relabel_goals(*batch, threshold=bad_ll - 1.0, generator=th.Generator().manual_seed(0), **kwargs)
    assert low.chosen.tolist() == [0, 0] and not low.relabeled.any()
    high = relabel_goals(*batch, threshold=good_ll + 1.0, generator=th.Generator().manual_seed(0), **kwargs)
    assert high.chosen.tolist() == always.chosen.tolist()


def test_padding_steps_do_not_count():
    env, policy = _linear_worker()
    observations, actions, final_obs = _record_segment(env, policy, np.array([1.0, 1.0]))
    seg_obs = th.as_tensor(observations)[None]
    seg_act = th.as_tensor(actions)[None]
    mask = th.zeros(1, C)
    mask[0, :4] = 1.0
    cands = th.tensor([[[1.0, 1.0], [-1.0, 0.5]]])
    full = segment_log_likelihoods(
        cands, seg_obs[:, :4], seg_act[:, :4], th.ones(1, 4), th.tensor([0, 1]), policy.worker_log_likelihood
    )
    # garbage after the 4 valid steps must not change the scores
    seg_obs[:, 4:] = 99.0
    seg_act[:, 4:] = -0.9
    masked = segment_log_likelihoods(cands, seg_obs, seg_act, mask, th.tensor([0, 1]), policy.worker_log_likelihood)
    th.testing.assert_close(full, masked)


def test_batched_scores_equal_a_loop_of_goal_transitions_and_single_log_likelihoods():
    """The one-pass scoring (all candidates x all steps x the batch) equals the straightforward double loop that rolls
    each candidate forward with goal_transition and asks the worker for one log-likelihood at a time."""
    th.manual_seed(0)
    env = PointMassEnv()
    policy = HierarchicalSACPolicy(
        env.observation_space, env.action_space, lambda _: 1e-3, goal_box=GoalBox([0, 1], GOAL_RANGE), manager_period=C
    )
    batch, n_cand = 3, 4
    seg_obs = th.randn(batch, C, 6)
    seg_act = th.rand(batch, C, 2) * 1.8 - 0.9
    mask = th.ones(batch, C)
    mask[2, 6:] = 0.0  # a segment cut short by the episode end
    cands = th.randn(batch, n_cand, 2)
    dims = th.tensor([0, 1])
    with th.no_grad():
        batched = segment_log_likelihoods(cands, seg_obs, seg_act, mask, dims, policy.worker_log_likelihood)
        loop = th.zeros(batch, n_cand)
        for b in range(batch):
            for k in range(n_cand):
                goal = cands[b, k].numpy()
                for i in range(C):
                    if mask[b, i] == 0:
                        break
                    worker_obs = th.cat([seg_obs[b, i], th.as_tensor(goal)])[None]
                    loop[b, k] += policy.worker_log_likelihood(worker_obs, seg_act[b, i][None])[0]
                    if i + 1 < C:
                        goal = goal_transition(seg_obs[b, i].numpy(), goal, seg_obs[b, i + 1].numpy(), dims.numpy())
    th.testing.assert_close(batched, loop, rtol=1e-4, atol=1e-4)


def test_relabel_samples_reads_the_goal_box_and_the_managers_options():
    """The algorithm's entry point: dims and range from the GoalBox, candidates and threshold from manager_kwargs."""
    env, policy = _linear_worker()
    true_goal = np.array([1.5, -1.0])
    observations, actions, final_obs = _record_segment(env, policy, true_goal)
    stored = th.as_tensor(np.stack([true_goal, -true_goal]), dtype=th.float32)  # a correct stored goal and a corrupted one
    seg_obs = th.as_tensor(observations)[None].repeat(2, 1, 1)
    data = ManagerSamples(
        observations=seg_obs[:, 0],
        goals=stored,
        next_observations=th.as_tensor(final_obs)[None].repeat(2, 1),
        dones=th.zeros(2, 1),
        rewards=th.zeros(2, 1),
        segment_observations=seg_obs,
        segment_actions=th.as_tensor(actions)[None].repeat(2, 1, 1),
        segment_mask=th.ones(2, C),
    )
    box = GoalBox([0, 1], GOAL_RANGE)

    def relabel(box, **options):
        th.manual_seed(0)
        return relabel_samples(data, box, policy.worker_log_likelihood, ManagerConfig.from_kwargs(options))

    goals = relabel(box, relabel_samples=64)
    assert goals.shape == (2, 2)
    assert np.linalg.norm(goals[1].numpy() - true_goal) < 0.4  # the corrupted goal is replaced by one near g*
    assert np.linalg.norm(goals[0].numpy() - true_goal) < 0.4
    # relabel_threshold below every per-step log-likelihood: both stored goals are kept
    th.testing.assert_close(relabel(box, relabel_samples=64, relabel_threshold=-1e9), stored)
    # relabel_samples=0: only the stored goal and the achieved change compete (no random candidate)
    achieved = th.as_tensor(final_obs[:2] - observations[0, :2]).clamp(-2.0, 2.0)
    only_two = relabel(box, relabel_samples=0)
    th.testing.assert_close(only_two[1], achieved)  # the corrupted goal loses to the achieved change
    assert th.equal(only_two[0], stored[0]) or th.equal(only_two[0], achieved)
    # the box's half-widths clip every candidate, the stored goal too
    narrow = relabel(GoalBox([0, 1], [0.5, 0.5]), relabel_samples=64)
    assert narrow.abs().max() <= 0.5
