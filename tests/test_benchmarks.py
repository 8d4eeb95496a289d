"""The benchmark and reproduction scripts run end to end on a tiny budget, report what they were asked for, use the
constructor API as it is, and keep model binaries out of results/."""

import ast
import importlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import sb3_hier  # noqa: F401  (registers the env ids)

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "benchmarks"
REPRODUCE = BENCHMARKS / "reproduce"
MAZE = "sb3_hier/PointUMaze-v0"
TINY = ["--steps", "20", "--warmup", "5", "--learning-starts", "20", "--repeats", "1", "--batch-size", "8", "--net-arch", "8"]


def _load(path: Path):
    """A benchmark script as a module, its folder on ``sys.path`` as when it runs (reach_time.py imports maze.py)."""
    if str(path.parent) not in sys.path:
        sys.path.append(str(path.parent))
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _load_benchmark(name: str):
    return _load(BENCHMARKS / f"{name}.py")


# ---------------------------------------------------------------------------------------------- throughput.py
def _run(tmp_path: Path, *args: str) -> dict:
    out = tmp_path / "throughput.json"
    cmd = [sys.executable, str(BENCHMARKS / "throughput.py"), *TINY, *args, "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(out.read_text())


def test_throughput_benchmark_reports_each_algorithm_and_profile(tmp_path):
    algos = ["sac", "hsac", "hsac-overlap", "hsac-unfused"] + (["sbx"] if importlib.util.find_spec("sbx") else [])
    result = _run(tmp_path, "--algos", *algos, "--profile", "--threads", "1")
    assert set(result["median_steps_per_s"]) == set(algos)
    assert all(v > 0 for v in result["median_steps_per_s"].values())
    for algo in ("hsac", "hsac-overlap"):
        profile = result["profile_ms_per_step"][algo]
        assert profile["relabeling"] > 0 and profile["SAC updates (both levels)"] > 0 and profile["env step"] > 0
        # the phases are parts of the profiled run (relabeling happens outside the SAC step)
        assert profile["relabeling"] + profile["SAC updates (both levels)"] < profile["total"]
    assert result["profile_ms_per_step"]["sac"]["SAC updates"] > 0
    assert "relabeling" not in result["profile_ms_per_step"]["sac"]
    assert result["vec_env"] == {algo: "SubprocVecEnv" if algo == "hsac-overlap" else "DummyVecEnv" for algo in algos}


def test_throughput_benchmark_refuses_the_removed_closed_form_variant():
    cmd = [sys.executable, str(BENCHMARKS / "throughput.py"), *TINY, "--algos", "hsac-closed-form"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 2 and "invalid choice: 'hsac-closed-form'" in proc.stderr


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
        [sys.executable, str(BENCHMARKS / "throughput.py"), *TINY, "--subproc", "--clock", "cpu"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert proc.returncode == 2 and "--clock wall" in proc.stderr


@pytest.mark.skipif(importlib.util.find_spec("sbx") is not None, reason="sbx installed: it is in the default set")
def test_default_algorithms_without_sbx(tmp_path):
    assert set(_run(tmp_path)["median_steps_per_s"]) == {"sac", "hsac"}


# ---------------------------------------------------------------------------------------------- sac_step.py
def test_sac_step_benchmark_times_sb3_against_sac_update():
    cmd = [sys.executable, str(BENCHMARKS / "sac_step.py"), "--net-arch", "8", "--batch-size", "8"]
    cmd += ["--relabel-rows", "300", "--iters", "2", "--repeats", "1", "--obs-dim", "4", "--act-dim", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = {line.split("  ")[1].strip(): line for line in proc.stdout.splitlines() if line.startswith("  ")}
    for name in ("SB3 SAC.train", "sac_update", "relabel log-likelihood, SB3", "relabel log-likelihood, closed form"):
        row = next(line for label, line in rows.items() if label.startswith(name))
        assert float(row.split()[-2]) > 0, row  # ms, then the ratio to the table's first row
    assert "SAC: obs_dim=4 act_dim=2 net=[8] batch=8" in proc.stdout and "fused_sac_update" not in proc.stdout


@pytest.mark.slow
def test_sac_step_benchmark_times_the_hsac_worker_and_compiled_networks():
    """``--compile`` rows come back with a time or with the compiler's failure, never as a crash of the script."""
    cmd = [sys.executable, str(BENCHMARKS / "sac_step.py"), "--net-arch", "8", "--batch-size", "8"]
    cmd += ["--relabel-rows", "300", "--steps", "2", "--repeats", "1", "--threads", "1", "--clock", "cpu"]
    cmd += ["--env", "sb3_hier/PointMass-v0", "--policies", "sac", "hsac-worker", "--compile", "default"]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "TORCHINDUCTOR_COMPILE_THREADS": "1"}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "sb3_hier/PointMass-v0, SAC: obs_dim=6 act_dim=2" in proc.stdout
    assert "sb3_hier/PointMass-v0, HierarchicalSAC worker: obs_dim=8 act_dim=2" in proc.stdout
    label = "sac_update, torch.compile(networks, mode=default)"
    cells = [line.split(label)[1].split() for line in proc.stdout.splitlines() if label in line]
    assert len(cells) == 2
    for cell in cells:
        assert cell[0] == "failed:" or float(cell[0]) > 0, cell


# ---------------------------------------------------------------------------------------------- reach_oracle.py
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
    cmd = [sys.executable, str(BENCHMARKS / "reach_oracle.py"), str(tmp_path), "--horizon", "20", "--episodes", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["run"] == str(tmp_path) and set(result) == {"run", "oracle", "learned"}
    assert all(0.0 <= result[mode]["success_rate"] <= 1.0 for mode in ("oracle", "learned"))


# ---------------------------------------------------------------------------------------------- reach_time.py
def test_reach_time_runs_a_named_variant_with_its_overrides(tmp_path):
    """``NAME=ALGO:JSON`` in ``--algos`` trains ALGO's zoo settings with the JSON on top and reports it as NAME, with
    the values the model really took; the overlap variant steps its env in a ``SubprocVecEnv`` (the only env where
    the overlap saves time)."""
    variant = 'hsac-hiro=hsac:{"manager_kwargs": {"gradient_steps": -1}, "learning_starts": 40}'
    overlap = 'hsac-ov=hsac:{"overlap_updates_with_env": true, "learning_starts": 40}'
    cmd = [sys.executable, str(BENCHMARKS / "reach_time.py"), "--algos", "sac", variant, overlap, "--timesteps",
           "60", "--eval-freq", "60", "--eval-episodes", "1", "--out", str(tmp_path)]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    results = json.loads((tmp_path / "reach_time.json").read_text())["results"]
    assert [r["algo"] for r in results] == ["sac", "hsac-hiro", "hsac-ov"]
    assert results[0]["overrides"] == {}
    assert results[1]["overrides"] == {"manager_kwargs": {"gradient_steps": -1}, "learning_starts": 40}
    assert results[2]["overrides"] == {"overlap_updates_with_env": True, "learning_starts": 40}
    assert [r["train_env"] for r in results] == ["DummyVecEnv", "DummyVecEnv", "SubprocVecEnv"]
    assert all(r["evaluations"][-1]["timesteps"] == 60 for r in results)


def test_reach_time_sets_single_level_options_over_the_zoo_entry(monkeypatch):
    """A ``manager_kwargs`` override sets its options in the zoo entry's ``manager_kwargs`` and keeps the others (as
    ``sb3-hier train --hparam manager_kwargs.OPTION=...``); other keys replace; an unknown option is refused."""
    from sb3_hier.experiments import config as cfg

    reach_time = _load_benchmark("reach_time")
    zoo = {"learning_rate": 1e-3, "manager_kwargs": {"gamma": 0.95, "batch_size": 128}, "policy_kwargs": "dict()"}
    monkeypatch.setattr(cfg, "load_config", lambda algo, env, config=None: dict(zoo))
    settings = reach_time.zoo_settings("hsac", {"manager_kwargs": {"batch_size": 7}, "learning_rate": 3e-4})
    assert settings["manager_kwargs"] == {"gamma": 0.95, "batch_size": 7}
    assert settings["learning_rate"] == 3e-4 and settings["policy_kwargs"] == "dict()"
    assert zoo["manager_kwargs"] == {"gamma": 0.95, "batch_size": 128}  # the loaded entry is not modified
    with pytest.raises(cfg.ConfigError, match="relabel_max_age"):
        reach_time.zoo_settings("hsac", {"manager_kwargs": {"relabel_max_age": 100}})
    with pytest.raises(cfg.ConfigError, match="manager_kwargs"):
        reach_time.zoo_settings("sac", {"manager_kwargs": {"gradient_steps": -1}})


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


# ---------------------------------------------------------------------------------------------- maze.py, maze_cost.py
def test_maze_run_keeps_its_checkpoint_in_the_checkpoint_dir(tmp_path):
    """``checkpoint_dir`` gets the model zip and the replay buffer, the results folder only the evaluation log; a
    finished run is found again by its log and not retrained."""
    maze = _load_benchmark("maze")
    out, checkpoints = tmp_path / "results", tmp_path / "runs"
    config = {"env": MAZE, "out": str(out), "checkpoint_dir": str(checkpoints), "timesteps": 100, "eval_freq": 100,
              "eval_episodes": 1, "learning_starts": 50, "net_arch": [8], "keep_buffers": True}  # fmt: skip
    rows = maze.run_one("sac", "sac", {"ent_coef": "auto"}, 0, config)
    assert [r["timesteps"] for r in rows] == [100]
    assert sorted(p.name for p in checkpoints.iterdir()) == ["sac_0.pkl", "sac_0.zip"]
    assert [str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()] == ["runs/sac_0.jsonl"]
    stamp = (checkpoints / "sac_0.zip").stat().st_mtime_ns
    assert maze.run_one("sac", "sac", {"ent_coef": "auto"}, 0, config) == rows
    assert (checkpoints / "sac_0.zip").stat().st_mtime_ns == stamp  # skipped: not trained or saved again


@pytest.mark.slow
def test_maze_benchmark_keeps_checkpoints_out_of_its_results_folder(tmp_path):
    """With ``--checkpoint-dir`` the model zip and replay buffer go there and the results folder gets data only; a
    second call finds the finished run and skips it."""
    out, checkpoints = tmp_path / "results" / "maze", tmp_path / "runs" / "maze"
    cmd = [sys.executable, str(BENCHMARKS / "maze.py"), "--env", MAZE, "--variants", "sac", "--seeds", "0",
           "--timesteps", "100", "--eval-freq", "100", "--eval-episodes", "1", "--learning-starts", "50",
           "--net-arch", "8", "--out", str(out), "--checkpoint-dir", str(checkpoints), "--keep-buffers"]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert sorted(p.name for p in checkpoints.iterdir()) == ["sac_0.pkl", "sac_0.zip"]
    written = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert written == ["curves.png", "runs/sac_0.jsonl", "summary.json", "summary.md"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["config"]["checkpoint_dir"] == str(checkpoints) and summary["results"]["sac"]["final_timesteps"] == 100
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert len((out / "runs" / "sac_0.jsonl").read_text().splitlines()) == 1  # skipped: nothing appended


def test_manager_schedule_cost_rows_use_their_own_manager_options():
    cmd = [sys.executable, str(BENCHMARKS / "maze_cost.py"), "--env", MAZE, "--net-arch", "8", "--steps", "5"]
    cmd += ["--repeats", "1", "--settle", "5", "--manager-batch-sizes", "16", "8"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.splitlines()[0])
    rows = {"sac", "hsac-table1-schedule", "hsac", "hsac-manager-batch-16", "hsac-manager-batch-8"}
    assert set(result["ms_cpu_per_step"]) == rows and all(v > 0 for v in result["ms_cpu_per_step"].values())
    assert "1.00x SB3 SAC" in proc.stdout and result["settle"] == 5
    # each extra row's model really ran with its own manager batch (not the last size, not the default)
    sizes = result["manager_batch_size"]
    assert (sizes["hsac-manager-batch-16"], sizes["hsac-manager-batch-8"], sizes["sac"]) == (16, 8, None)
    assert sizes["hsac"] == sizes["hsac-table1-schedule"] not in (16, 8)


def test_maze_probe_restores_the_ball_and_probes_both_levels():
    """``_restore`` rebuilds the maze's own observation from the ball's state (no private env call), and one probed
    episode has a decision every c steps and the worker's moves at its end."""
    from sb3_hier import HierarchicalSAC

    probe = _load_benchmark("maze_probe")
    env = gym.make("sb3_hier/PointMaze_UMaze-v3")
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        obs = env.step(env.action_space.sample())[0]
    data = env.unwrapped.point_env.data
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    env.step(env.action_space.sample())
    restored = probe._restore(env, qpos, qvel)
    assert set(restored) == set(obs) and all(np.allclose(restored[k], obs[k]) for k in obs)
    model = HierarchicalSAC("MultiInputPolicy", env, goal_range=1.0, policy_kwargs={"net_arch": [8]}, learning_starts=10)
    result = probe.probe_episode(model, env, seed=10_000, grid_points=5)
    assert len(result["decisions"]) == -(-result["steps"] // result["manager_period"])
    assert len(result["worker_at_end"]) == 16 and len(result["full_force_at_end"]) == 4
    assert result["goal_range"] == [1.0, 1.0]
    assert all(-1.0 <= d["argmax_cos_to_goal"] <= 1.0 for d in result["decisions"])
    env.close()


# ---------------------------------------------------------------------------------------------- benchmarks/reproduce
def _scripts(suffix: str) -> list[Path]:
    return sorted(REPRODUCE.glob(f"*{suffix}"))


#: arguments a script needs (the others take none or have defaults)
SCRIPT_ARGS = {
    "collect_runs.sh": ["runs_in", "results/out", "hsac"],
    "lift_ddpg_hddpg.sh": ["ddpg"],
    "manipulation_demos.sh": ["stack"],
    "manipulation_robustness.sh": ["pickplace"],
}
#: the programs the scripts call, replaced by a stub that records its arguments
STUBBED = ("python", "sb3-hier", "git", "cp", "mv")


def _dry_run(script: Path, tmp_path: Path, extra_env: dict[str, str] | None = None,
             args: list[str] | None = None) -> tuple[list[list[str]], Path]:  # fmt: skip
    """Run ``script`` (with ``args``, default its :data:`SCRIPT_ARGS`) from a copy of ``benchmarks/reproduce`` in an
    empty tree with training, copying and git replaced by stubs (``extra_env`` added to its environment); every
    stubbed call comes back as ``[program, *args]``, in order."""
    tree, run_root, log = tmp_path / "tree", tmp_path / "run_root", tmp_path / "calls.log"
    shutil.copytree(REPRODUCE, tree / "benchmarks" / "reproduce")
    shutil.copytree(ROOT / "zoo_configs", tree / "zoo_configs")  # the scripts check the config files they name
    for folder in (ROOT / "results").rglob("*"):  # the results folders exist in a checkout (redirects write there)
        if folder.is_dir():
            (tree / folder.relative_to(ROOT)).mkdir(parents=True, exist_ok=True)
    stubs = tmp_path / "stubs"
    stubs.mkdir()
    for name in STUBBED:
        stub = stubs / name
        # one write per call: scripts start programs in parallel (`&`), and two writes could interleave
        stub.write_text(
            '#!/usr/bin/env bash\nrec="$(basename "$0")"\nfor a in "$@"; do rec+=$\'\\x1f\'"$a"; done\n'
            'printf \'%s\\037\\036\' "$rec" >> "$CALLS"\n'
        )
        stub.chmod(0o755)
    env = {**os.environ, "PATH": f"{stubs}{os.pathsep}{os.environ['PATH']}", "CALLS": str(log), "RUN_ROOT": str(run_root)}
    env.update(extra_env or {})
    env.pop("PYTHON", None)
    target = tree / "benchmarks" / "reproduce" / script.name
    args = SCRIPT_ARGS.get(script.name, []) if args is None else args
    proc = subprocess.run(["bash", str(target), *args], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path, env=env)  # fmt: skip
    assert proc.returncode == 0, (script.name, proc.stderr[-2000:])
    records = log.read_text().split("\x1e")[:-1] if log.exists() else []
    return [record.split("\x1f")[:-1] for record in records], run_root


def _option(args: list[str], flag: str) -> list[str]:
    """The values after ``flag`` up to the next option (``--variants a b``), or [] when absent."""
    if flag not in args:
        return []
    values = []
    for arg in args[args.index(flag) + 1 :]:
        if arg.startswith("--"):
            break
        values.append(arg)
    return values


def _every(args: list[str], flag: str) -> list[str]:
    """The values of every occurrence of ``flag`` (``--hparam a=1 --hparam b=2``)."""
    return [value for i, arg in enumerate(args) if arg == flag for value in _option(args[i:], flag)]


def test_reproduce_scripts_are_named_commented_and_located_relative_to_the_repository():
    scripts = _scripts(".sh") + _scripts(".py")
    assert len(scripts) >= 20
    for script in scripts:
        text = script.read_text()
        assert not re.search(r"session|issue|\u00a7", script.name + text, re.IGNORECASE), script.name  # \u00a7: section sign
        assert "/work/" not in text and str(ROOT) not in text, script.name
        if script.suffix == ".sh":
            assert text.startswith("#!/usr/bin/env bash\n# ") and "set -euo pipefail" in text, script.name
            assert "Usage: bash benchmarks/reproduce/" + script.name in text, script.name
            subprocess.run(["bash", "-n", str(script)], check=True)
    assert not list((ROOT / "results").rglob("*.sh")) and not list((ROOT / "results").rglob("*.py"))


@pytest.mark.parametrize("script", _scripts(".sh"), ids=lambda p: p.name)
def test_reproduce_script_trains_under_run_root_and_writes_only_data_to_results(script, tmp_path):
    """Each script, run with its programs stubbed: run folders and checkpoints go under ``RUN_ROOT``, results/ gets
    outputs only, no absolute path is written into a command, and every variant and override is one the library's
    constructors take today (removed or renamed options fail here)."""
    from sb3_hier.experiments import config as cfg

    calls, run_root = _dry_run(script, tmp_path)
    maze, reach_time = _load_benchmark("maze"), _load_benchmark("reach_time")
    trains = 0
    for program, *args in calls:
        for arg in args:
            paths = [part for part in re.split(r"[\s=:,'\"]", arg) if part.startswith("/")]
            assert all(p.startswith(str(run_root)) for p in paths), (script.name, program, arg)
        if program == "python" and args and args[0] == "benchmarks/maze.py":
            out = _option(args, "--out")[0]
            if "--summarise-only" not in args:
                trains += 1
                checkpoints = _option(args, "--checkpoint-dir")
                assert checkpoints and checkpoints[0].startswith(str(run_root)), (script.name, args)
            assert out.startswith(("results/", str(run_root))), (script.name, out)
            for text in _option(args, "--variants"):
                name, algo, kwargs = maze.parse_variant(text)
                _construct(algo, kwargs)
        elif program == "python" and args and args[0] == "benchmarks/reach_time.py":
            for text in _option(args, "--algos"):
                name, algo, overrides = reach_time.parse_algo(text)
                reach_time.zoo_settings("sac" if algo == "sbx" else algo, overrides)  # checks every key
                if overrides:
                    _construct(algo, overrides)
        elif program == "sb3-hier" and args[0] in ("train", "sweep") or args[:2] == ["-m", "sb3_hier.tune"]:
            trains += 1
            assert _option(args, "--out")[0].startswith(str(run_root)), (script.name, args)
            algos = _option(args, "--algo") or _option(args, "--algos")
            for item in _every(args, "--hparam"):
                cfg.check_keys(algos[0], cfg.parse_overrides([item], algos[0]), source=script.name)
        elif program in ("cp", "mv"):
            assert not any(a.endswith((".zip", ".pkl")) for a in args), (script.name, args)
        if program == "sb3-hier" and args and not args[0].startswith("-"):
            _check_cli_call(script.name, args)
    if script.name == "manipulation_robustness.sh":  # evaluates the models manipulation_demos.sh trained
        assert trains == 0 and sum(args[:1] == ["robustness"] for program, *args in calls) == 5, calls
    elif script.name != "collect_runs.sh":
        assert trains > 0 or script.name == "reach_time_overlap.sh", f"{script.name}: ran nothing"
    if script.name in ("lift.sh", "reach.sh", "reach_torque.sh", "stack.sh", "reach_hiro_schedule.sh"):
        assert any(program == "git" for program, *_ in calls), "collect_runs.sh records the commit"


def _check_cli_call(script: str, args: list[str]) -> None:
    """An ``sb3-hier`` command of a script parses with the real parser (a renamed or removed flag fails here), and a
    robustness sweep's options are ones ``sb3-hier robustness`` accepts."""
    from sb3_hier.__main__ import build_parser
    from sb3_hier.experiments.robustness_curves import check_sweeps

    try:
        parsed = build_parser().parse_args(args)
    except SystemExit as e:  # argparse exits on an unknown flag or a bad value
        raise AssertionError(f"{script}: sb3-hier {' '.join(args)} does not parse") from e
    if args[0] == "robustness":
        check_sweeps(parsed.until_below, parsed.force_step, parsed.max_force, parsed.noise_step, parsed.max_noise)


def _construct(algo: str, kwargs: dict) -> None:
    """Build ``algo`` with ``kwargs`` on the point-mass U-maze (tiny networks): a kwarg the constructor does not take
    raises here, as it would at the start of the real run."""
    maze = _load_benchmark("maze")
    common = {"policy_kwargs": {"net_arch": [8]}, "learning_starts": 10, "buffer_size": 100}
    model = maze.make_model(algo, MAZE, 0, kwargs, common)
    for level in ("manager", "worker"):
        for key, value in kwargs.get(f"{level}_kwargs", {}).items():
            assert getattr(getattr(model, f"{level}_config"), key) == value, (level, key)


def test_collect_runs_copies_the_shareable_files_and_no_model(tmp_path):
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: collect_runs.sh records the commit with git")
    run = tmp_path / "runs" / "hsac" / "sb3_hier-PointMass-v0_3"
    (run / "checkpoint").mkdir(parents=True)
    for name in ("model.zip", "config.yml", "evaluations.csv", "run.json", "command.txt", "0.monitor.csv"):
        (run / name).write_text(name)
    (run / "checkpoint" / "replay_buffer.pkl").write_text("buffer")
    out = tmp_path / "results"
    script = str(REPRODUCE / "collect_runs.sh")
    subprocess.run(["bash", script, str(tmp_path / "runs"), str(out)], check=True, cwd=ROOT, capture_output=True)
    copied = sorted(p.name for p in (out / "runs" / "hsac_seed3").iterdir())
    assert copied == ["0.monitor.csv", "command.txt", "config.yml", "evaluations.csv", "run.json"]
    assert len((out / "commit.txt").read_text().strip()) == 40
    env = {**os.environ, "DEST_SUBDIR": "."}
    subprocess.run(["bash", script, str(tmp_path / "runs"), str(out), "hsac"], check=True, cwd=ROOT, env=env)
    assert (out / "hsac_seed3" / "run.json").is_file() and not (out / "hsac_seed3" / "model.zip").exists()


def test_critic_argmax_manager_picks_the_best_goal_of_the_grid_and_the_mean():
    from sb3_hier import HierarchicalSAC

    probe = _load(REPRODUCE / "critic_argmax_probe.py")
    model = HierarchicalSAC("MlpPolicy", MAZE, goal_range=2.0, policy_kwargs={"net_arch": [8]}, learning_starts=10)
    policy = model.policy
    target = th.tensor([0.3, -0.7])  # in the manager's [-1, 1] units: a grid point of 21 per axis

    class Critic(th.nn.Module):
        def forward(self, obs, goals):
            q = -(goals - target).norm(dim=-1, keepdim=True)
            return q, q + 1.0  # min(Q1, Q2) = Q1

    policy.manager.critic = Critic()
    stochastic = policy.manager_goal
    policy.manager_goal = probe.critic_argmax_manager(policy)
    obs = th.zeros(3, policy.flat_observation.dim)
    chosen = policy.manager_goal(obs, deterministic=True)
    assert th.allclose(chosen, (target * 2.0).expand(3, -1), atol=1e-5)
    th.manual_seed(0)
    sampled = policy.manager_goal(obs, deterministic=False)
    th.manual_seed(0)
    assert th.equal(sampled, stochastic(obs, deterministic=False))  # the stochastic manager is left as it was


def test_reach_hiro_schedule_plot_relabels_both_hsac_sets(tmp_path, monkeypatch):
    plot = _load(REPRODUCE / "reach_hiro_schedule_plot.py")
    seen, written = [], {}
    monkeypatch.setattr(plot, "learning_curves", lambda runs: seen.append(runs) or [{"algo": "hsac", "timesteps": 1}])
    monkeypatch.setattr(plot, "write_rows", lambda rows, path, columns: written.update(csv=(rows, path)))
    monkeypatch.setattr(plot, "plot_learning_curves", lambda rows, path, title: written.update(png=path))
    args = ["--hiro", "h", "--every-step", "e", "--sac", "s", "--out", str(tmp_path / "out")]
    monkeypatch.setattr(sys, "argv", ["plot", *args])
    plot.main()
    assert seen == [[Path("h")], [Path("e")], [Path("s")]]
    rows, path = written["csv"]
    assert [r["algo"] for r in rows] == ["hsac, HIRO's schedule", "hsac, every env step", "sac"]
    assert path == tmp_path / "out" / "learning_curves.csv" and written["png"] == tmp_path / "out" / "learning_curves.png"


@pytest.mark.slow
def test_action_saturation_reports_every_action_dim(tmp_path):
    from stable_baselines3 import DDPG

    env = gym.make("sb3_hier/PandaLift-v0", controller="OSC_POSITION", horizon=100, task_kwargs={"lift_reward": 1.0})
    DDPG("MlpPolicy", env, policy_kwargs={"net_arch": [8]}, learning_starts=10).save(tmp_path / "ddpg.zip")
    env.close()
    cmd = [sys.executable, str(REPRODUCE / "action_saturation.py"), str(tmp_path / "ddpg.zip"), "ddpg", "--episodes", "1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert len(result["saturated_fraction_per_dim"]) == 4 and len(result["returns"]) == 1
    assert all(0.0 <= f <= 1.0 for f in result["saturated_fraction_per_dim"])


# ---------------------------------------------------------------------------------------------- public API only
#: private names of third-party objects that have no public equivalent, with the reason
ALLOWED_PRIVATE = {
    ("env_throughput.py", "_model"): "robosuite 1.5's MjSim wrapper exposes the raw mujoco.MjModel only as _model",
    ("env_throughput.py", "_data"): "robosuite 1.5's MjSim wrapper exposes the raw mujoco.MjData only as _data",
}


@pytest.mark.parametrize("script", sorted(BENCHMARKS.rglob("*.py")), ids=lambda p: str(p.relative_to(BENCHMARKS)))
def test_benchmarks_use_public_names_that_exist(script):
    """No ``obj._private`` attribute and no underscore name imported from sb3_hier; every ``from sb3_hier... import``
    names something the package has (a module moved or removed in the library fails here, not in a long run)."""
    tree = ast.parse(script.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            assert (script.name, node.attr) in ALLOWED_PRIVATE, f"{script.name}:{node.lineno}: .{node.attr}"
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "sb3_hier":
            module = importlib.import_module(node.module)
            for alias in node.names:
                assert not alias.name.startswith("_"), f"{script.name}:{node.lineno}: {alias.name}"
                assert hasattr(module, alias.name) or importlib.util.find_spec(f"{node.module}.{alias.name}"), (
                    f"{script.name}:{node.lineno}: {node.module} has no {alias.name}"
                )


def _run_without_the_venv(name: str, args: list[str], run_root: Path, **env_vars: str) -> subprocess.CompletedProcess:
    """Run a reproduce script with PATH stripped of the venv: were its input check gone, no real training or
    evaluation could start, and its error message would be a missing ``sb3-hier`` instead."""
    env = {**os.environ, "RUN_ROOT": str(run_root), "PATH": "/usr/bin:/bin", **env_vars}
    return subprocess.run(["/bin/bash", str(REPRODUCE / name), *args], env=env, capture_output=True, text=True, timeout=60)


def test_goalenv_her_refuses_an_unknown_task_before_anything_runs(tmp_path):
    # a misspelt ENVS entry must stop the script before any run (or its folders) starts, not after hours of the others
    result = _run_without_the_venv("goalenv_her.sh", [], tmp_path / "runs", ENVS="UMaze Fetchpush")
    assert result.returncode == 2
    assert "unknown task 'Fetchpush' (UMaze, Medium or FetchPush)" in result.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("task, env_id, controller", [("stack", "sb3_hier/PandaStack-v0", "OSC_POSITION"),
                                                      ("pickplace", "sb3_hier/PandaPickPlace-v0", "OSC_POSITION"),
                                                      ("lift_torque", "sb3_hier/PandaLift-v0", "JOINT_TORQUE")])  # fmt: skip
def test_manipulation_demos_trains_each_task_from_its_own_demos_entry(tmp_path, task, env_id, controller):
    import yaml

    from sb3_hier.experiments import config as cfg

    calls, run_root = _dry_run(REPRODUCE / "manipulation_demos.sh", tmp_path, {"SEEDS": "0"}, args=[task])
    trains = [args for program, *args in calls if program == "sb3-hier" and args[0] == "train"]
    assert sorted(_option(args, "--algo")[0] for args in trains) == ["hsac", "sac"]
    for args in trains:
        algo, config = _option(args, "--algo")[0], _option(args, "--config")[0]
        assert _option(args, "--env") == [env_id], args
        assert _option(args, "--out")[0].startswith(str(run_root / f"{task}_demos" / algo)), args
        with open(ROOT / config) as f:
            table = yaml.safe_load(f)
        assert env_id in table, (config, env_id)  # its own entry: `default` has no controller and no demo settings
        entry = cfg.load_config(algo, env_id, ROOT / config)
        assert f"controller='{controller}'" in entry["env_kwargs"] and "episodes=100" in entry["demonstrations"], entry


def test_manipulation_demos_trains_the_algorithms_named_by_algos(tmp_path):
    calls, run_root = _dry_run(REPRODUCE / "manipulation_demos.sh", tmp_path, {"SEEDS": "0", "ALGOS": "hddpg ddpg"},
                               args=["lift_torque"])  # fmt: skip
    trains = [args for program, *args in calls if program == "sb3-hier" and args[0] == "train"]
    assert sorted(_option(args, "--algo")[0] for args in trains) == ["ddpg", "hddpg"]
    for args in trains:
        algo = _option(args, "--algo")[0]
        assert _option(args, "--config") == [f"zoo_configs/demos/{algo}.yml"], args
        assert (ROOT / "zoo_configs" / "demos" / f"{algo}.yml").is_file()
    ablations = [args for program, *args in calls if program == "sb3-hier" and "--manager-ablation" in args]
    assert [_option(a, "--out") for a in ablations] == [["results/lift_torque_demos/manager_ablation_hddpg_seed0.csv"]]
    assert not [args for program, *args in calls if program == "sb3-hier" and args[0] == "plot-subgoals"]  # no hsac run
    result = _run_without_the_venv("manipulation_demos.sh", ["lift_torque"], tmp_path / "runs2", ALGOS="hddpg dpg")
    assert result.returncode == 2 and "ALGOS: unknown 'dpg' (hsac, sac, hddpg or ddpg)" in result.stderr
    assert not (tmp_path / "runs2").exists()


def test_manipulation_demos_trains_from_the_config_folder_named_by_configs(tmp_path):
    calls, run_root = _dry_run(REPRODUCE / "manipulation_demos.sh", tmp_path,
                               {"SEEDS": "0", "ALGOS": "hsac", "CONFIGS": "demos_subgoals"}, args=["pickplace"])  # fmt: skip
    trains = [args for program, *args in calls if program == "sb3-hier" and args[0] == "train"]
    assert len(trains) == 1 and _option(trains[0], "--config") == ["zoo_configs/demos_subgoals/hsac.yml"], trains
    run = run_root / "pickplace_demos_subgoals" / "hsac" / "sb3_hier-PandaPickPlace-v0_0"
    assert _option(trains[0], "--out") == [str(run)], trains
    ablations = [args for program, *args in calls if program == "sb3-hier" and "--manager-ablation" in args]
    assert [_option(a, "--out") for a in ablations] == [["results/pickplace_demos_subgoals/manager_ablation_seed0.csv"]]
    plots = [args for program, *args in calls if program == "sb3-hier" and args[0] == "plot"]
    assert plots[0][1] == str(run_root / "pickplace_demos_subgoals") and "zoo_configs/demos_subgoals" in plots[0][-1]
    # the folder has no flat SAC: asking for it stops the script before anything runs
    result = _run_without_the_venv("manipulation_demos.sh", ["pickplace"], tmp_path / "runs2", CONFIGS="demos_subgoals")
    assert result.returncode == 2
    assert "CONFIGS=demos_subgoals: zoo_configs/demos_subgoals/sac.yml does not exist (ALGOS has 'sac')" in result.stderr
    assert not (tmp_path / "runs2").exists()


def test_stack_reuse_trains_the_skill_then_stack_over_it_and_collects_both_stages(tmp_path):
    run_root = tmp_path / "run_root"
    skill, stack = run_root / "reuse/hsac/sb3_hier-PandaLift-v0_0", run_root / "reuse/stack/hsac/sb3_hier-PandaStack-v0_0"
    for run in (skill, stack):  # the run folders the (stubbed) training would have written
        run.mkdir(parents=True)
        (run / "config.yml").write_text("seed: 0\n")
    calls, _ = _dry_run(REPRODUCE / "stack_reuse.sh", tmp_path, {"SEEDS": "0"})
    trains = [args for program, *args in calls if program == "sb3-hier" and args[0] == "train"]
    assert [_option(a, "--env")[0] for a in trains] == ["sb3_hier/PandaLift-v0", "sb3_hier/PandaStack-v0"]
    assert _option(trains[0], "--out") == [str(skill)] and _every(trains[1], "--hparam") == [f"worker_from={skill}"]
    copies = {(a[0], a[1]) for program, *a in calls if program == "cp"}
    assert (str(stack / "config.yml"), "results/stack_reuse/runs/hsac_seed0/") in copies, copies
    assert (str(skill / "config.yml"), "results/stack_reuse/skill/hsac_seed0/") in copies, copies  # the skill's own data
    assert len(copies) == 2, copies  # nothing of the skill lands in runs/, nothing of Stack in skill/


def test_reach_torque_sweeps_sensor_noise_on_every_run_with_the_expert(tmp_path):
    calls, run_root = _dry_run(REPRODUCE / "reach_torque.sh", tmp_path)
    noise = [args for program, *args in calls if program == "sb3-hier" and args[0] == "robustness" and "--noise" in args]
    assert len(noise) == 1, calls
    args = noise[0]
    assert args[1] == str(run_root / "reach_torque") and "--expert" in args, args  # all four algorithms, one table
    assert _option(args, "--force") == ["0"] and _option(args, "--max-noise") == ["0.1"], args
    assert _option(args, "--out") == ["results/reach_torque/noise"], args


def test_manipulation_robustness_refuses_a_misspelt_perturbation_before_evaluating(tmp_path):
    # a misspelt name must stop the script before any (hours-long) sweep starts, not after the others
    result = _run_without_the_venv("manipulation_robustness.sh", ["pickplace"], tmp_path / "runs",
                                   PERTURBATIONS="hand frictoin")  # fmt: skip
    assert result.returncode == 2
    assert "PERTURBATIONS: unknown 'frictoin'" in result.stderr


#: what each perturbation of manipulation_robustness.sh must evaluate: the runs it reads (below RUN_ROOT) and the
#: options that make it that perturbation
ROBUSTNESS_PERTURBATIONS = {
    "hand": ("pickplace_demos", {"--push-body": ["hand"], "--max-force": ["120"],
                                 "--modes": ["deterministic", "stochastic", "stochastic-worker"]}),
    "hand_manager_frozen": ("pickplace_demos/hsac", {"--push-body": ["hand"], "--manager": ["replan", "frozen"]}),
    "object": ("pickplace_demos", {"--push-body": ["object"], "--push-directions": ["horizontal"], "--max-force": ["2"]}),
    "noise": ("pickplace_demos", {"--force": ["0"], "--max-noise": ["0.1"]}),
    "friction": ("pickplace_demos", {"--force": ["0"], "--friction": ["0.02-0.02", "0.05-0.05", "0.1-0.1", "0.5-0.5",
                                                                      "2-2", "0.5-1.5"]}),
}  # fmt: skip


@pytest.mark.parametrize("subset", [["friction"], ["hand", "noise"], list(ROBUSTNESS_PERTURBATIONS)], ids=" ".join)
def test_manipulation_robustness_runs_the_chosen_perturbations_each_into_its_own_folder(tmp_path, subset):
    calls, run_root = _dry_run(REPRODUCE / "manipulation_robustness.sh", tmp_path,
                               {"PERTURBATIONS": " ".join(subset), "EPISODES": "7"})  # fmt: skip
    robustness = [args for program, *args in calls if program == "sb3-hier" and args[0] == "robustness"]
    assert [_option(args, "--out") for args in robustness] == [
        [f"results/pickplace_demos/robustness/{name}"] for name in ROBUSTNESS_PERTURBATIONS if name in subset
    ]
    for args in robustness:
        name = Path(_option(args, "--out")[0]).name
        runs, options = ROBUSTNESS_PERTURBATIONS[name]
        assert args[1] == str(run_root / runs), (name, args)
        for flag, values in options.items():
            assert _option(args, flag) == values, (name, flag, args)
        assert _option(args, "--episodes") == ["7"], (name, args)
        assert ("--expert" in args) == (name != "hand_manager_frozen"), (name, args)


def test_manipulation_robustness_evaluates_the_runs_of_the_configs_folder_it_is_given(tmp_path):
    # CONFIGS=demos_subgoals must read the runs manipulation_demos.sh trained with that CONFIGS and write beside its
    # results, not into (and over) the demos entry's tables
    calls, run_root = _dry_run(REPRODUCE / "manipulation_robustness.sh", tmp_path,
                               {"PERTURBATIONS": "hand hand_manager_frozen", "CONFIGS": "demos_subgoals"})  # fmt: skip
    robustness = [args for program, *args in calls if program == "sb3-hier" and args[0] == "robustness"]
    assert [(args[1], _option(args, "--out")) for args in robustness] == [
        (str(run_root / "pickplace_demos_subgoals"), ["results/pickplace_demos_subgoals/robustness/hand"]),
        (str(run_root / "pickplace_demos_subgoals/hsac"), ["results/pickplace_demos_subgoals/robustness/hand_manager_frozen"]),
    ]


def test_manipulation_robustness_refuses_a_configs_folder_that_does_not_exist(tmp_path):
    result = _run_without_the_venv("manipulation_robustness.sh", ["pickplace"], tmp_path / "runs", CONFIGS="demo_subgoals")
    assert result.returncode == 2
    assert "CONFIGS=demo_subgoals: zoo_configs/demo_subgoals does not exist" in result.stderr
