"""The benchmark scripts run end to end on a tiny budget and report what they were asked for."""

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import sb3_hier  # noqa: F401  (registers the env ids)

ROOT = Path(__file__).resolve().parents[1]
TINY = ["--steps", "20", "--warmup", "5", "--learning-starts", "20", "--repeats", "1", "--batch-size", "8", "--net-arch", "8"]


def _run(tmp_path: Path, *args: str) -> dict:
    out = tmp_path / "throughput.json"
    cmd = [sys.executable, str(ROOT / "benchmarks" / "throughput.py"), *TINY, *args, "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(out.read_text())


def test_throughput_benchmark_reports_each_algorithm_and_profile(tmp_path):
    algos = ["sac", "hsac", "hsac-closed-form", "hsac-overlap", "hsac-unfused"] + (
        ["sbx"] if importlib.util.find_spec("sbx") else []
    )
    result = _run(tmp_path, "--algos", *algos, "--profile", "--threads", "1")
    assert set(result["median_steps_per_s"]) == set(algos)
    assert all(v > 0 for v in result["median_steps_per_s"].values())
    for algo in ("hsac", "hsac-overlap"):
        profile = result["profile_ms_per_step"][algo]
        assert profile["relabeling"] > 0 and profile["worker update"] > 0 and profile["env step"] > 0
    assert result["vec_env"] == {algo: "SubprocVecEnv" if algo == "hsac-overlap" else "DummyVecEnv" for algo in algos}


@pytest.mark.slow
def test_throughput_benchmark_with_subprocess_env_and_env_kwargs(tmp_path):
    result = _run(tmp_path, "--algos", "hsac", "hsac-overlap", "--subproc", "--env-kwarg", "horizon=50")
    assert result["vec_env"] == {"hsac": "SubprocVecEnv", "hsac-overlap": "SubprocVecEnv"}
    # the OpenMP spin settings of the run are recorded (the subprocess inherits this process's environment)
    assert result["openmp_env"] == {k: os.environ[k] for k in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY") if k in os.environ}
    assert result["env_kwargs"] == {"horizon": 50}
    assert result["median_steps_per_s"]["hsac-overlap"] > 0


def test_subprocess_env_refuses_the_cpu_clock(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "throughput.py"), *TINY, "--subproc", "--clock", "cpu"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert proc.returncode == 2 and "--clock wall" in proc.stderr


@pytest.mark.skipif(importlib.util.find_spec("sbx") is not None, reason="sbx installed: it is in the default set")
def test_default_algorithms_without_sbx(tmp_path):
    assert set(_run(tmp_path)["median_steps_per_s"]) == {"sac", "hsac"}


def test_sac_step_benchmark_prints_every_timing():
    cmd = [sys.executable, str(ROOT / "benchmarks" / "sac_step.py"), "--net-arch", "8", "--batch-size", "8"]
    cmd += ["--relabel-rows", "300", "--iters", "2", "--repeats", "1", "--obs-dim", "4", "--act-dim", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for name in ("SB3 SAC.train", "sac_update (autograd)", "fused_sac_update", "relabel log-likelihood, fused"):
        assert name in proc.stdout


@pytest.mark.slow
def test_sac_step_benchmark_times_the_hsac_worker_and_compiled_updates():
    """``--compile`` rows come back with a time or with the compiler's failure, never as a crash of the script."""
    cmd = [sys.executable, str(ROOT / "benchmarks" / "sac_step.py"), "--net-arch", "8", "--batch-size", "8"]
    cmd += ["--relabel-rows", "300", "--steps", "2", "--repeats", "1", "--threads", "1", "--clock", "cpu"]
    cmd += ["--env", "sb3_hier/PointMass-v0", "--policies", "sac", "hsac-worker"]
    cmd += ["--compile", "default", "--compile-updates", "sac_update"]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "TORCHINDUCTOR_COMPILE_THREADS": "1"}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "sb3_hier/PointMass-v0, SAC: obs_dim=6 act_dim=2" in proc.stdout
    assert "sb3_hier/PointMass-v0, HierarchicalSAC worker: obs_dim=8 act_dim=2" in proc.stdout
    label = "torch.compile(sac_update, mode=default)"
    cells = [line.split(label)[1].split() for line in proc.stdout.splitlines() if label in line]
    assert len(cells) == 2
    for cell in cells:
        assert cell[0] == "failed:" or float(cell[0]) > 0, cell


def _load_benchmark(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_reach_oracle_aims_the_worker_at_the_target(tmp_path):
    """Under OSC_POSITION a worker that moves by its goal (Δxyz / 0.05 m per unit of action) is a perfect follower:
    with the oracle's goals it must reach every target, and a zero manager must reach none."""
    from sb3_hier import HierarchicalSAC

    reach_oracle = _load_benchmark("reach_oracle")
    env = gym.make("sb3_hier/PandaReach-v0", controller="OSC_POSITION", horizon=30)
    model = HierarchicalSAC("MlpPolicy", env, goal_range=0.2, policy_kwargs={"net_arch": [8]}, learning_starts=10)

    def follow(obs, goal, deterministic=False):
        action = th.full((len(goal), 4), -1.0)
        action[:, :3] = (goal / 0.05).clamp(-1.0, 1.0)
        return action

    model.policy.worker_action = follow
    model.policy.manager_goal = lambda obs, deterministic=False: th.zeros(len(obs), 3)
    oracle = reach_oracle.evaluate(model, env, oracle=True, episodes=3, seed=10_000)
    learned = reach_oracle.evaluate(model, env, oracle=False, episodes=3, seed=10_000)
    env.close()
    assert oracle["success_rate"] == 1.0 and oracle["subgoal_remaining"] < 0.5
    assert learned["success_rate"] == 0.0 and np.isnan(learned["subgoal_remaining"])  # zero goals are not counted


def test_reach_oracle_command_prints_both_modes(tmp_path):
    from sb3_hier import HierarchicalSAC

    env = gym.make("sb3_hier/PandaReach-v0", controller="OSC_POSITION", horizon=20)
    HierarchicalSAC("MlpPolicy", env, policy_kwargs={"net_arch": [8]}, learning_starts=10).save(tmp_path / "model.zip")
    cmd = [sys.executable, str(ROOT / "benchmarks" / "reach_oracle.py"), str(tmp_path), "--horizon", "20", "--episodes", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["run"] == str(tmp_path) and set(result) == {"run", "oracle", "learned"}
    assert all(0.0 <= result[mode]["success_rate"] <= 1.0 for mode in ("oracle", "learned"))


def test_reach_time_runs_a_named_variant_with_its_overrides(tmp_path):
    """``NAME=ALGO:JSON`` in ``--algos`` trains ALGO's zoo settings with the JSON on top and reports it as NAME; the
    overlap variant steps its env in a ``SubprocVecEnv`` (the only env where the overlap saves time)."""
    variant = 'hsac-hiro=hsac:{"manager_gradient_steps": -1, "learning_starts": 40}'
    overlap = 'hsac-ov=hsac:{"overlap_updates_with_env": true, "learning_starts": 40}'
    cmd = [sys.executable, str(ROOT / "benchmarks" / "reach_time.py"), "--algos", "sac", variant, overlap, "--timesteps",
           "60", "--eval-freq", "60", "--eval-episodes", "1", "--out", str(tmp_path)]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = json.loads((tmp_path / "reach_time.json").read_text())["results"]
    assert [r["algo"] for r in results] == ["sac", "hsac-hiro", "hsac-ov"]
    assert results[0]["overrides"] == {}
    assert results[1]["overrides"] == {"manager_gradient_steps": -1, "learning_starts": 40}
    assert results[2]["overrides"] == {"overlap_updates_with_env": True, "learning_starts": 40}
    assert [r["train_env"] for r in results] == ["DummyVecEnv", "DummyVecEnv", "SubprocVecEnv"]
    assert all(r["evaluations"][-1]["timesteps"] == 60 for r in results)


def test_reach_time_summary_averages_the_seeds_that_reached_the_threshold():
    """Means ± CI over the seeds that got there; a seed that never did is counted, not averaged as 0 or as the budget."""
    summarise = _load_benchmark("reach_time").summarise
    run = {"steps_per_s": 60.0}
    results = [
        {**run, "algo": "a", "seed": 0, "steps_to_threshold": 5000, "train_s_to_threshold": 50.0},
        {**run, "algo": "b", "seed": 0, "steps_to_threshold": None, "train_s_to_threshold": None, "steps_per_s": 80.0},
        {**run, "algo": "a", "seed": 1, "steps_to_threshold": 10000, "train_s_to_threshold": 100.0, "steps_per_s": 70.0},
        {**run, "algo": "b", "seed": 1, "steps_to_threshold": 7500, "train_s_to_threshold": 90.0},
    ]
    a, b = summarise(results)
    assert (a["algo"], a["seeds"], a["not_reached"]) == ("a", 2, 0)
    assert a["steps_to_threshold"][0] == 7500 and a["train_s_to_threshold"][0] == 75.0
    assert a["steps_to_threshold"][1] == pytest.approx(12.706 * 2500, rel=1e-3)  # t(0.975, 1) * s / sqrt(2)
    assert a["median_steps_per_s"] == 65.0
    assert (b["seeds"], b["not_reached"], b["steps_to_threshold"], b["train_s_to_threshold"]) == (2, 1, [7500, 0], [90, 0])
