"""One SAC gradient step and one relabel scoring pass, in isolation: SB3's step vs the project's, and optionally
``torch.compile`` of the whole step.

Times per gradient step (critic, actor, α and target update), on one fixed batch and the same networks (256×256 by
default):

* ``SB3 SAC.train``: SB3's own step (``SAC.train(gradient_steps=--steps)``, which also samples its buffer);
* ``sac_update``: :func:`sb3_hier.common.updates.sac_update`, the step both levels of HierarchicalSAC take (SB3's
  math, autograd);
* with ``--compile``: ``sac_update`` with the actor, critic and target critic each compiled by ``torch.compile(mode=
  MODE)``, for each mode given (default: ``default`` and ``max-autotune-no-cudagraphs``). Compilation and warm-up are
  not timed; a variant whose compilation fails (no C compiler, an unsupported op, …) prints the reason in its row and
  the others go on. (A compiled graph may draw its random numbers with inductor's own generator: the same algorithm,
  possibly other draws than eager mode's.)
* the relabel log-likelihood of ``--relabel-rows`` rows: SB3's distribution objects vs
  :func:`sb3_hier.common.log_likelihood.squashed_gaussian_log_prob`, the closed form the off-policy correction uses.

The networks are an SB3 ``SACPolicy`` on ``--obs-dim``/``--act-dim`` Box spaces, or on the spaces of ``--env``;
``--policies hsac-worker`` times the worker of a ``HierarchicalSAC`` on ``--env`` (its input: observation and
sub-goal), with SB3's ``SAC.train`` on the same spaces as the baseline. Every optimizer is torch's fused Adam, so the
comparison isolates the step itself from the optimizer kernel. Medians of ``--repeats`` blocks of ``--steps`` steps,
all in one process. ``--clock cpu`` times this process's CPU time (``time.process_time``, which adds up all threads:
use it with ``--threads 1``); ``--clock wall`` (default) the wall time::

    python benchmarks/sac_step.py --threads 2                      # Pendulum-size worker (obs 3 + goal 3, 1 action)
    python benchmarks/sac_step.py --threads 2 --obs-dim 48 --act-dim 8   # Panda Lift worker (42 + 3 goal dims, 8 torques)
    # point mass, flat SAC and the HSAC worker, one thread, CPU clock, with torch.compile (docs/benchmarks.md)
    OMP_NUM_THREADS=1 python benchmarks/sac_step.py --threads 1 --clock cpu --env sb3_hier/PointMass-v0 \\
        --policies sac hsac-worker --compile --steps 50 --repeats 5
"""

from __future__ import annotations

import argparse
import copy
import functools
import statistics
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import SAC
from stable_baselines3.common.logger import configure
from stable_baselines3.sac.policies import SACPolicy

import sb3_hier  # noqa: F401  (registers env ids)
from sb3_hier import HierarchicalSAC
from sb3_hier.common.log_likelihood import squashed_gaussian_log_prob
from sb3_hier.common.updates import EntropyCoefficient, TransitionBatch, sac_update

#: the modes ``--compile`` accepts, and the ones it times when given none
COMPILE_MODES = ["default", "reduce-overhead", "max-autotune", "max-autotune-no-cudagraphs"]
DEFAULT_COMPILE_MODES = ["default", "max-autotune-no-cudagraphs"]
GAMMA, TAU = 0.99, 0.005


def _median_ms(run: Callable[[int], object], steps: int, repeats: int, clock: Callable[[], float]) -> float:
    """Median over ``repeats`` blocks of the milliseconds per step of ``run(steps)``, after an untimed warm-up.

    :param run: ``run(n)`` performs ``n`` steps.
    :param steps: steps per timed block.
    :param repeats: timed blocks.
    :param clock: ``time.perf_counter`` or ``time.process_time``.
    """
    run(max(3, steps // 5))
    blocks = []
    for _ in range(repeats):
        start = clock()
        run(steps)
        blocks.append(1000 * (clock() - start) / steps)
    return statistics.median(blocks)


def _repeat(fn: Callable[[], object]) -> Callable[[int], None]:
    def run(n: int) -> None:
        for _ in range(n):
            fn()

    return run


def _sb3_sac(observation_space: gym.spaces.Box, action_space: gym.spaces.Box, args: argparse.Namespace) -> SAC:
    """SB3's SAC on these spaces (fused Adam, α = 0.2), its buffer filled with two batches of random transitions."""
    env = gym.make("Pendulum-v1")  # only its spaces are used, and they are replaced
    env.observation_space, env.action_space = observation_space, action_space
    policy_kwargs = {"net_arch": args.net_arch, "optimizer_kwargs": {"fused": True}}
    sb3 = SAC("MlpPolicy", env, ent_coef=0.2, batch_size=args.batch_size, policy_kwargs=policy_kwargs, seed=0)
    sb3.set_logger(configure(None, []))
    rng = np.random.default_rng(0)
    obs_dim, act_dim = observation_space.shape[0], action_space.shape[0]
    assert sb3.replay_buffer is not None
    for _ in range(2 * args.batch_size):
        sb3.replay_buffer.add(
            rng.normal(size=(1, obs_dim)).astype(np.float32),
            rng.normal(size=(1, obs_dim)).astype(np.float32),
            rng.uniform(-1, 1, size=(1, act_dim)).astype(np.float32),
            rng.normal(size=1).astype(np.float32),
            np.zeros(1, dtype=bool),
            [{}],
        )
    return sb3


def _setup(name: str, args: argparse.Namespace) -> tuple[str, SAC, SACPolicy, EntropyCoefficient]:
    """The title, SB3's SAC (the baseline) and the policy and α under test for ``--policies`` entry ``name``."""
    if name == "hsac-worker":
        policy_kwargs = {"net_arch": args.net_arch}
        model = HierarchicalSAC("MlpPolicy", args.env, batch_size=args.batch_size, policy_kwargs=policy_kwargs, seed=0)
        worker, alpha = model.policy.worker, model.policy.worker_ent_coef
        assert isinstance(worker, SACPolicy) and alpha is not None and isinstance(model.action_space, gym.spaces.Box)
        space = model.policy.worker_observation_space
        return f"{args.env}, HierarchicalSAC worker", _sb3_sac(space, model.action_space, args), worker, alpha
    if args.env is not None:
        env = gym.make(args.env)
        observation_space, action_space = env.observation_space, env.action_space
        env.close()
        if not isinstance(observation_space, gym.spaces.Box) or not isinstance(action_space, gym.spaces.Box):
            raise SystemExit(f"--env {args.env}: needs Box observation and action spaces")
        title = f"{args.env}, SAC"
    else:
        observation_space = gym.spaces.Box(-5, 5, (args.obs_dim,), np.float32)
        action_space = gym.spaces.Box(-1, 1, (args.act_dim,), np.float32)
        title = "SAC"
    sb3 = _sb3_sac(observation_space, action_space, args)
    alpha = EntropyCoefficient(0.2, target_entropy=-float(action_space.shape[0]), learning_rate=3e-4)
    return title, sb3, sb3.policy, alpha


def _compiled_update(policy: SACPolicy, alpha: EntropyCoefficient, batch: Any, mode: str) -> Callable[[], Any]:
    """``sac_update`` on ``batch`` with the policy's networks (actor, critic, target critic) each compiled by
    ``torch.compile`` (``nn.Module.compile``), compiled by the first call (here, untimed).

    Each network, not the whole step: one compiled graph holding the critic loss and the actor's forward pass has one
    backward, which the critic's ``backward()`` frees before the actor's ("Trying to backward through the graph a
    second time", the GAN case of pytorch/pytorch#91542).
    """
    th.compiler.reset()  # each variant compiles from scratch
    for network in (policy.actor, policy.critic, policy.critic_target):
        network.compile(mode=mode)
    update = functools.partial(sac_update, policy, alpha, batch, GAMMA, TAU)
    update()
    return update


def _failure(e: BaseException) -> str:
    lines = [line for line in str(e).strip().splitlines() if line.strip()]
    return f"failed: {type(e).__name__}: {lines[-1] if lines else ''}"[:150]


def measure(name: str, args: argparse.Namespace) -> None:
    """Time every variant for ``--policies`` entry ``name`` and print its table."""
    title, sb3, policy, alpha = _setup(name, args)
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    assert sb3.replay_buffer is not None
    s = sb3.replay_buffer.sample(args.batch_size)
    batch = TransitionBatch(s.observations, s.actions, s.next_observations, s.dones, s.rewards)

    def timed(run: Callable[[int], object], steps: int = args.steps) -> float:
        return _median_ms(run, steps, args.repeats, clock)

    def copies() -> tuple[SACPolicy, EntropyCoefficient]:
        return copy.deepcopy(policy), copy.deepcopy(alpha)

    rows: dict[str, float | str] = {
        "SB3 SAC.train": timed(lambda n: sb3.train(gradient_steps=n, batch_size=args.batch_size)),
    }
    p, a = copies()
    rows["sac_update"] = timed(_repeat(functools.partial(sac_update, p, a, batch, GAMMA, TAU)))
    for mode in (args.compile or DEFAULT_COMPILE_MODES) if args.compile is not None else []:
        label = f"sac_update, torch.compile(networks, mode={mode})"
        try:
            rows[label] = timed(_repeat(_compiled_update(*copies(), batch, mode)))
        except Exception as e:  # a compiler error is a result of this benchmark, not a crash
            rows[label] = _failure(e)

    n = args.relabel_rows
    obs_dim, act_dim = policy.observation_space.shape[0], policy.action_space.shape[0]  # type: ignore[index]
    obs, actions = th.randn(n, obs_dim), th.rand(n, act_dim) * 2 - 1

    def sb3_log_likelihood() -> th.Tensor:
        with th.no_grad():
            mean, log_std, _ = policy.actor.get_action_dist_params(obs)
            # SACPolicy without gSDE: a SquashedDiagGaussianDistribution (the union type also allows gSDE's)
            return policy.actor.action_dist.proba_distribution(mean, log_std).log_prob(actions)  # type: ignore[call-arg]

    relabel_passes = max(5, args.steps // 10)
    relabel = {
        f"relabel log-likelihood, SB3 ({n} rows)": timed(_repeat(sb3_log_likelihood), relabel_passes),
        f"relabel log-likelihood, closed form ({n} rows)": timed(
            _repeat(lambda: squashed_gaussian_log_prob(policy.actor, obs, actions)), relabel_passes
        ),
    }

    print(
        f"{title}: obs_dim={obs_dim} act_dim={act_dim} net={args.net_arch} batch={args.batch_size} "
        f"torch_threads={th.get_num_threads()} clock={args.clock} torch={th.__version__} "
        f"(median of {args.repeats} blocks x {args.steps} steps)"
    )
    _print_table("ms / update", rows, "vs SB3 SAC.train")
    _print_table("ms / pass", relabel, "vs SB3 distribution")


def _print_table(unit: str, rows: dict[str, Any], versus: str) -> None:
    baseline = next(iter(rows.values()))
    width = max(len(name) for name in rows) + 2
    print(f"  {'variant':{width}s} {unit:>12s}  {versus}")
    for name, value in rows.items():
        if isinstance(value, str):
            print(f"  {name:{width}s} {value}")
        else:
            print(f"  {name:{width}s} {value:12.2f}  {value / baseline:.2f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default=None, help="take the spaces from this env id (Box spaces) instead of the dims")
    parser.add_argument("--policies", nargs="+", choices=["sac", "hsac-worker"], default=["sac"])
    parser.add_argument("--obs-dim", type=int, default=6)
    parser.add_argument("--act-dim", type=int, default=1)
    parser.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--relabel-rows", type=int, default=12_800, help="HIRO: 10 candidates x c=10 x batch 128")
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--clock", choices=["wall", "cpu"], default="wall")
    parser.add_argument("--steps", "--iters", dest="steps", type=int, default=50, help="gradient steps per timed block")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--compile",
        nargs="*",
        choices=COMPILE_MODES,
        default=None,
        help=f"torch.compile modes (none given: {DEFAULT_COMPILE_MODES})",
    )
    args = parser.parse_args()
    if "hsac-worker" in args.policies and args.env is None:
        parser.error("--policies hsac-worker needs --env (the HierarchicalSAC's env, e.g. sb3_hier/PointMass-v0)")
    if args.threads:
        th.set_num_threads(args.threads)
    for name in args.policies:
        measure(name, args)


if __name__ == "__main__":
    main()
