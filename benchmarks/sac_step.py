"""One SAC gradient step and one relabel scoring pass, in isolation: SB3 vs the autograd reference vs the closed form.

Times, on one fixed batch and the same networks (256×256 by default):

* ``SB3 SAC.train``: SB3's own step (``SAC.train(gradient_steps=1)``, which also samples its buffer);
* ``sac_update``: :func:`sb3_hier.common.updates.sac_update`, the autograd reference (SB3's math, fused Adam);
* ``fused_sac_update``: the closed-form step HierarchicalSAC uses by default;
* the relabel log-likelihood of ``--relabel-rows`` rows: SB3's distribution objects vs ``fused_log_likelihood``.

All three steps use the fused Adam kernel, so the comparison isolates how the gradients are computed. Medians of
``--repeats`` blocks of ``--iters`` calls, all in one process::

    python benchmarks/sac_step.py --threads 2                      # Pendulum-size worker (obs 3 + goal 3, 1 action)
    python benchmarks/sac_step.py --threads 2 --obs-dim 48 --act-dim 8   # Panda Lift worker (42 + 3 goal dims, 8 torques)
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.logger import configure

from sb3_hier.common.fused_sac import fused_log_likelihood, fused_sac_update
from sb3_hier.common.updates import EntropyCoefficient, TransitionBatch, sac_update


def _median_ms(fn: Callable[[], object], iters: int, repeats: int) -> float:
    for _ in range(max(3, iters // 5)):
        fn()
    blocks = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(iters):
            fn()
        blocks.append(1000 * (time.perf_counter() - start) / iters)
    return statistics.median(blocks)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--obs-dim", type=int, default=6)
    parser.add_argument("--act-dim", type=int, default=1)
    parser.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--relabel-rows", type=int, default=12_800, help="HIRO: 10 candidates x c=10 x batch 128")
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--iters", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    if args.threads:
        th.set_num_threads(args.threads)

    env = gym.make("Pendulum-v1")
    env.observation_space = gym.spaces.Box(-5, 5, (args.obs_dim,), np.float32)
    env.action_space = gym.spaces.Box(-1, 1, (args.act_dim,), np.float32)
    policy_kwargs = {"net_arch": args.net_arch, "optimizer_kwargs": {"fused": True}}
    sb3 = SAC("MlpPolicy", env, ent_coef=0.2, batch_size=args.batch_size, policy_kwargs=policy_kwargs, seed=0)
    sb3.set_logger(configure(None, []))
    rng = np.random.default_rng(0)
    for _ in range(2 * args.batch_size):
        sb3.replay_buffer.add(
            rng.normal(size=(1, args.obs_dim)).astype(np.float32),
            rng.normal(size=(1, args.obs_dim)).astype(np.float32),
            rng.uniform(-1, 1, size=(1, args.act_dim)).astype(np.float32),
            rng.normal(size=1).astype(np.float32),
            np.zeros(1, dtype=bool),
            [{}],
        )
    reference, fused = copy.deepcopy(sb3.policy), copy.deepcopy(sb3.policy)
    alpha = EntropyCoefficient(0.2, target_entropy=-float(args.act_dim), learning_rate=3e-4)
    s = sb3.replay_buffer.sample(args.batch_size)
    batch = TransitionBatch(s.observations, s.actions, s.next_observations, s.dones, s.rewards)

    n = args.relabel_rows
    obs = th.randn(n, args.obs_dim)
    actions = th.rand(n, args.act_dim) * 2 - 1

    def sb3_log_likelihood() -> th.Tensor:
        with th.no_grad():
            mean, log_std, _ = reference.actor.get_action_dist_params(obs)
            return reference.actor.action_dist.proba_distribution(mean, log_std).log_prob(actions)

    def train_sb3() -> None:
        sb3.train(gradient_steps=1, batch_size=args.batch_size)

    def timed(fn: Callable[[], object], iters: int = args.iters) -> float:
        return _median_ms(fn, iters, args.repeats)

    relabel_iters = max(5, args.iters // 10)
    timings = {
        "SB3 SAC.train (1 step)": timed(train_sb3),
        "sac_update (autograd)": timed(lambda: sac_update(reference, alpha, batch, 0.99, 0.005)),
        "fused_sac_update": timed(lambda: fused_sac_update(fused, alpha, batch, 0.99, 0.005)),
        f"relabel log-likelihood, SB3 ({n} rows)": timed(sb3_log_likelihood, relabel_iters),
        f"relabel log-likelihood, fused ({n} rows)": timed(
            lambda: fused_log_likelihood(reference, obs, actions), relabel_iters
        ),
    }
    print(
        f"obs_dim={args.obs_dim} act_dim={args.act_dim} net={args.net_arch} batch={args.batch_size} "
        f"torch_threads={th.get_num_threads()}  (ms, median of {args.repeats} x {args.iters} calls)"
    )
    for name, ms in timings.items():
        print(f"  {name:45s} {ms:8.2f}")
    step = timings["fused_sac_update"]
    print(
        f"  fused step / SB3 SAC.train: {step / timings['SB3 SAC.train (1 step)']:.2f}x, "
        f"/ autograd reference: {step / timings['sac_update (autograd)']:.2f}x"
    )


if __name__ == "__main__":
    main()
