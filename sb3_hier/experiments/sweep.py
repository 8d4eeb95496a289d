"""``sb3-hier sweep``: a grid of algorithms × seeds × envs, one ``train`` run folder each, resumable.

Layout: ``ROOT/<algo>/<env-slug>_<seed>/`` (rl-zoo3's ``<log folder>/<algo>/<env>_<id>`` shape, so
``rl_zoo3.plots.plot_train -f ROOT -a hsac -e <env-slug> -y success`` reads the Monitor CSVs too). A finished run
(``run.json`` status ``finished`` with at least the requested steps) is skipped; an interrupted one resumes from its
checkpoint. ``jobs > 1`` runs that many ``python -m sb3_hier train`` processes at once (one torch thread each),
each logging to ``<run>/train.log``. ``storage`` (``--storage``) makes this call one worker of a sweep shared through an
Optuna storage by any number of workers on any machines (:mod:`sb3_hier.experiments.distributed`).
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import env_slug
from sb3_hier.experiments.train import TrainResult, is_finished, train


def run_dir(root: str | Path, algo: str, env: str, seed: int) -> Path:
    """The folder of one sweep run."""
    return Path(root) / algo / f"{env_slug(env)}_{seed}"


def split_overrides(items: Sequence[str], algos: Sequence[str]) -> dict[str, list[str]]:
    """``key=value`` (every algorithm) and ``algo:key=value`` (that one) items, per algorithm; keys are checked.

    :param items: the ``--hparam`` strings.
    :param algos: the sweep's algorithms.
    :raises ConfigError: on an unknown algorithm prefix or key.
    """
    per: dict[str, list[str]] = {a: [] for a in algos}
    for item in items:
        head, sep, rest = item.partition(":")
        if sep and "=" not in head:
            if head not in per:
                raise cfg.ConfigError(f"--hparam {item!r}: {head!r} is not one of the sweep's algorithms {sorted(per)}")
            per[head].append(rest)
        else:
            for a in per:
                per[a].append(item)
    for a, its in per.items():
        cfg.parse_overrides(its, a)
    return per


def sweep(
    algos: Sequence[str],
    envs: Sequence[str],
    seeds: Sequence[int],
    root: str | Path,
    timesteps: int | None = None,
    jobs: int = 1,
    config_dir: str | Path | None = None,
    hparams: Sequence[str] = (),
    env_kwargs: Sequence[str] = (),
    train_args: dict[str, Any] | None = None,
    verbose: bool = True,
    storage: str | None = None,
    study_name: str | None = None,
    heartbeat_interval: int = 60,
    grace_period: int | None = None,
) -> list[dict[str, Any]]:
    """Run (or skip) every combination; return one status row per run.

    :param algos: algorithm names.
    :param envs: env ids.
    :param seeds: seeds.
    :param root: sweep folder.
    :param timesteps: env steps per run (default: each config's ``n_timesteps``).
    :param jobs: parallel processes (1: in this process, one after another).
    :param config_dir: folder holding ``<algo>.yml`` (default ``zoo_configs/``).
    :param hparams: ``key=value`` / ``algo:key=value`` overrides.
    :param env_kwargs: ``key=value`` env kwargs for every run.
    :param train_args: extra :func:`~sb3_hier.experiments.train.train` keyword arguments (``eval_freq``,
        ``eval_episodes``, ``n_envs``, ...), passed as CLI flags to the processes when ``jobs > 1``.
    :param verbose: print one line per run.
    :param storage: ``--storage`` (PostgreSQL URL or journal file): be one worker of the sweep shared there, training
        one cell at a time in this process until the grid is done (see :mod:`sb3_hier.experiments.distributed`).
    :param study_name: the sweep's study on ``storage`` (default ``sweep-<root's folder name>``).
    :param heartbeat_interval: seconds between heartbeats (PostgreSQL).
    :param grace_period: seconds without heartbeat before a dead worker's cell is queued again.
    :return: rows ``algo``, ``env``, ``seed``, ``out``, ``status`` (``skipped``, ``finished`` or ``failed: ...``); with
        ``storage`` the cells this worker ran.
    :raises ConfigError: on a bad algorithm, env, ``--hparam``, ``--jobs`` (> 1 with ``storage``) or ``storage``.
    """
    for a in algos:
        cfg.check_algo(a)
    for e in envs:
        cfg.check_env_id(e)
    if jobs < 1:
        raise cfg.ConfigError(f"--jobs {jobs}: must be >= 1")
    if storage is not None and jobs != 1:
        raise cfg.ConfigError(
            f"--jobs {jobs} with --storage {storage!r}: a --storage worker trains one run at a time in its own process; "
            "start the same command once per worker (on any machines) instead"
        )
    if storage is None and study_name is not None:
        raise cfg.ConfigError(f"--study-name {study_name!r} needs --storage (a local sweep has no study)")
    per_algo = split_overrides(hparams, algos)
    env_kw = {k: cfg.parse_value(v) for k, _, v in (item.partition("=") for item in env_kwargs)}
    extra = dict(train_args or {})
    # seed-major order: a sweep cut short still has every algorithm at the first seeds
    grid = [(a, e, s) for e in envs for s in seeds for a in algos]
    results: list[dict[str, Any]] = []

    def config_of(algo: str) -> Path | None:
        return None if config_dir is None else Path(config_dir) / f"{algo}.yml"

    def train_cell(a: str, e: str, s: int, out: Path) -> TrainResult:
        return train(a, e, out, timesteps=timesteps, seed=s, config=config_of(a), hparams=per_algo[a], env_kwargs=env_kw,
                     **extra)  # fmt: skip

    if storage is not None:
        from sb3_hier.experiments.distributed import run_worker

        settings = {"timesteps": timesteps, "hparams": {a: cfg.parse_overrides(per_algo[a], a) for a in algos},
                    "env_kwargs": env_kw, "train_args": extra}  # fmt: skip
        return run_worker(grid, root, storage, train_cell, settings, timesteps, study_name, heartbeat_interval, grace_period,
                          verbose)  # fmt: skip

    todo = []
    for a, e, s in grid:
        out = run_dir(root, a, e, s)
        if timesteps is not None and is_finished(out, timesteps) or timesteps is None and is_finished(out):
            results.append({"algo": a, "env": e, "seed": s, "out": str(out), "status": "skipped"})
            if verbose:
                print(f"skip   {a} {e} seed {s} (finished in {out})", flush=True)
        else:
            todo.append((a, e, s, out))

    def run_inline(a: str, e: str, s: int, out: Path) -> str:
        if verbose:
            print(f"train  {a} {e} seed {s} -> {out}", flush=True)
        train_cell(a, e, s, out)
        return "finished"

    def run_process(a: str, e: str, s: int, out: Path) -> str:
        cmd = [sys.executable, "-m", "sb3_hier", "train", "--algo", a, "--env", e, "--seed", str(s), "--out", str(out)]
        cmd += ["--no-progress-bar", "--threads", "1"]
        if timesteps is not None:
            cmd += ["--timesteps", str(timesteps)]
        if config_of(a) is not None:
            cmd += ["--config", str(config_of(a))]
        for h in per_algo[a]:
            cmd += ["--hparam", h]
        for kv in env_kwargs:
            cmd += ["--env-kwarg", kv]
        for k, v in extra.items():
            flag = "--" + k.replace("_", "-")
            if isinstance(v, bool):
                cmd += [flag] if v else ["--no-" + k.replace("_", "-")]
            else:
                cmd += [flag, str(v)]
        out.mkdir(parents=True, exist_ok=True)
        if verbose:
            print(f"start  {shlex.join(cmd)}", flush=True)
        with open(out / "train.log", "a") as log:
            rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
        return "finished" if rc == 0 else f"failed: exit {rc}, see {out / 'train.log'}"

    def one(item: tuple[str, str, int, Path]) -> dict[str, Any]:
        a, e, s, out = item
        try:
            status = run_inline(*item) if jobs == 1 else run_process(*item)
        except cfg.ConfigError:
            raise
        except Exception as ex:  # one failed run must not stop the sweep
            status = f"failed: {type(ex).__name__}: {ex}"
        if verbose:
            print(f"{status.split(':')[0]:<8} {a} {e} seed {s}", flush=True)
        return {"algo": a, "env": e, "seed": s, "out": str(out), "status": status}

    if jobs == 1:
        results += [one(item) for item in todo]
    else:
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            results += list(pool.map(one, todo))
    return results
