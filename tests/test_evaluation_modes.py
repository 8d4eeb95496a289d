"""Evaluation modes, the extra evaluation column, and the maze benchmark's statistics."""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3 import SAC

from sb3_hier import HierarchicalSAC
from sb3_hier.common.evaluation import evaluate_success

ROOT = Path(__file__).resolve().parents[1]
MAZE = "sb3_hier/PointUMaze-v0"


def _tiny_hsac(**kwargs):
    return HierarchicalSAC(
        "MlpPolicy", MAZE, policy_kwargs={"net_arch": [16]}, learning_starts=50, batch_size=16, seed=0, **kwargs
    )


def test_evaluate_success_forwards_the_manager_mode_and_refuses_it_for_flat_models(monkeypatch):
    model = _tiny_hsac().learn(120)
    seen = []
    predict = model.predict

    def recording_predict(*args, **kwargs):
        seen.append((kwargs.get("deterministic"), kwargs.get("manager_deterministic", "absent")))
        return predict(*args, **kwargs)

    monkeypatch.setattr(model, "predict", recording_predict)
    evaluate_success(model, MAZE, n_episodes=1, manager_deterministic=False)
    assert seen and set(seen) == {(True, False)}
    seen.clear()
    evaluate_success(model, MAZE, n_episodes=1)
    assert set(seen) == {(True, "absent")}  # flat-model compatible call when the mode is not asked for
    flat = SAC("MlpPolicy", MAZE, policy_kwargs={"net_arch": [16]}, seed=0)
    with pytest.raises(TypeError, match="manager_deterministic"):
        evaluate_success(flat, MAZE, n_episodes=1, manager_deterministic=False)


def test_sampled_subgoals_differ_from_the_manager_mean():
    model = _tiny_hsac().learn(120)
    obs = np.zeros((1, 4), dtype=np.float32) + np.array([3.0, 3.0, 0.0, 0.0], dtype=np.float32)
    start = np.array([True])
    _, mean_state = model.predict(obs, episode_start=start, deterministic=True)
    sampled = [model.predict(obs, episode_start=start, deterministic=True, manager_deterministic=False)[1] for _ in range(5)]
    goals = np.stack([s.goal[0] for s in sampled])
    assert not np.allclose(goals, mean_state.goal[0])
    assert len({tuple(g) for g in goals.round(6)}) > 1


def test_evaluation_csv_keeps_the_extra_column(tmp_path):
    from sb3_hier.experiments.train import EVAL_COLUMNS, _write_evaluations, read_evaluations

    base = {c: 1.0 for c in EVAL_COLUMNS}
    rows = [{**base, "timesteps": 10.0}, {**base, "timesteps": 20.0, "success_rate_stochastic_manager": 0.5}]
    _write_evaluations(tmp_path / "evaluations.csv", rows)
    back = read_evaluations(tmp_path / "evaluations.csv")
    assert back[1]["success_rate_stochastic_manager"] == 0.5
    assert math.isnan(back[0]["success_rate_stochastic_manager"])  # a row written before the column existed
    assert [r["timesteps"] for r in back] == [10.0, 20.0]


def _maze_benchmark():
    spec = importlib.util.spec_from_file_location("maze_benchmark", ROOT / "benchmarks" / "maze.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_maze_benchmark_gives_every_seed_of_a_dotted_variant_its_own_checkpoint(tmp_path):
    # Path.with_suffix turned "range0.3_0" and "range0.3_1" into the same "range0.zip"
    bench = _maze_benchmark()
    paths = [bench.run_paths(tmp_path, "hsac-range0.3", seed) for seed in (0, 1)]
    assert [p.name for p in paths[0]] == ["hsac-range0.3_0.jsonl", "hsac-range0.3_0.zip", "hsac-range0.3_0.pkl"]
    assert len({p for run in paths for p in run}) == 6


def test_maze_benchmark_statistics():
    bench = _maze_benchmark()
    mean, half = bench.ci95([0.0, 0.5, 1.0])
    assert mean == pytest.approx(0.5)
    assert half == pytest.approx(4.302652729911275 * 0.5 / math.sqrt(3))  # t(0.975, 2) · s / √n
    assert bench.ci95([0.7]) == (0.7, 0.0)
    rows = [
        {"variant": "v", "algo": "hsac", "seed": s, "timesteps": t, "det_success": d, "stoch_success": d, "wall_s": 1.0}
        for s, curve in ((0, [0.0, 0.9, 1.0]), (1, [0.0, 0.0, 0.8]))
        for t, d in zip((100, 200, 300), curve)
    ]
    result = bench.summarise(rows)["v"]
    assert result["steps_to_90_det"] == {0: 200, 1: None}
    assert result["final_timesteps"] == 300 and result["final_det_success"][0] == pytest.approx(0.9)
    assert bench.parse_variant('x=hsac:{"goal_range": 2.0}') == ("x", "hsac", {"goal_range": 2.0})
    with pytest.raises(ValueError, match="not a preset"):
        bench.parse_variant("nope")
    table = bench.markdown_table(json.loads(json.dumps(bench.summarise(rows))))
    assert "| v | 2 | 300 | 0.90 ± " in table and "0.2k, —" in table


@pytest.mark.slow
def test_maze_benchmark_runs_resumes_and_skips_finished_runs(tmp_path):
    import subprocess
    import sys

    cmd = [
        sys.executable, str(ROOT / "benchmarks" / "maze.py"), "--env", MAZE, "--variants", "hsac", "sac",
        "--seeds", "0", "--timesteps", "200", "--eval-freq", "100", "--eval-episodes", "1",
        "--learning-starts", "50", "--net-arch", "8", "--out", str(tmp_path),
    ]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = [json.loads(line) for line in (tmp_path / "runs" / "hsac_0.jsonl").read_text().splitlines()]
    assert [r["timesteps"] for r in rows] == [100, 200] and {"det_success", "stoch_success", "smgr_success"} <= set(rows[0])
    assert "smgr_success" not in json.loads((tmp_path / "runs" / "sac_0.jsonl").read_text().splitlines()[0])
    assert not (tmp_path / "runs" / "hsac_0.pkl").exists()  # finished: the resume buffer is dropped
    # a finished run is skipped: a second call appends nothing
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0
    assert len((tmp_path / "runs" / "hsac_0.jsonl").read_text().splitlines()) == 2
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary["results"]) == {"hsac", "sac"} and (tmp_path / "curves.png").exists()
    # --keep-buffers: a finished run keeps its buffer, and a larger --timesteps continues it instead of starting again
    longer = [*cmd[: cmd.index("--timesteps") + 1], "300", *cmd[cmd.index("--timesteps") + 2 :]]
    longer[longer.index("--variants") + 1 : longer.index("--seeds")] = ["sac"]
    proc = subprocess.run([*longer, "--keep-buffers"], capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "runs" / "sac_0.pkl").exists()  # kept
    first = (tmp_path / "runs" / "sac_0.jsonl").read_text().splitlines()
    assert [json.loads(line)["timesteps"] for line in first] == [100, 200, 300]  # restarted: 200 had no buffer
    proc = subprocess.run([*longer[: longer.index("300")], "400", *longer[longer.index("300") + 1 :], "--keep-buffers"],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = [json.loads(line) for line in (tmp_path / "runs" / "sac_0.jsonl").read_text().splitlines()]
    assert [r["timesteps"] for r in rows] == [100, 200, 300, 400]
    assert rows[:3] == [json.loads(line) for line in first]  # continued from 300, not started again
    from stable_baselines3.common.save_util import load_from_pkl

    buffer = load_from_pkl(tmp_path / "runs" / "sac_0.pkl")
    assert buffer.buffer_size == 300 and buffer.full  # the size it was made with (--help says so); 400 steps went in


def test_repository_config_names_resolve_outside_a_clone(tmp_path, monkeypatch):
    from sb3_hier.experiments import config as cfg

    monkeypatch.chdir(tmp_path)  # no zoo_configs/ here: the shipped copy must answer
    path = cfg.config_file("hsac", "zoo_configs/table1/hsac.yml")
    assert path == cfg.DEFAULT_CONFIG_DIR / "table1" / "hsac.yml" and path.is_file()
    with pytest.raises(cfg.ConfigError, match="no such file"):
        cfg.config_file("hsac", "zoo_configs/table1/nope.yml")
    with pytest.raises(cfg.ConfigError, match="no such file"):
        cfg.config_file("hsac", "elsewhere/hsac.yml")


def test_per_step_regression_benchmark_times_both_trees_and_rejects_a_bad_variant(tmp_path):
    import shutil
    import subprocess
    import sys

    script = str(ROOT / "benchmarks" / "per_step_regression.py")
    baseline = tmp_path / "baseline_tree"  # a second source tree: its rows must import its own sb3_hier
    shutil.copytree(ROOT / "sb3_hier", baseline / "sb3_hier", ignore=shutil.ignore_patterns("__pycache__"))
    tiny = [
        "--env",
        MAZE,
        "--net-arch",
        "8",
        "--steps",
        "5",
        "--repeats",
        "1",
        "--rounds",
        "1",
        "--settle",
        "5",
        "--warmup",
        "50",
    ]
    variants = ["--variant", 'cur=current:{"manager_kwargs":{"gradient_steps":-1}}', "--variant", "base=baseline:{}"]
    proc = subprocess.run(
        [sys.executable, script, "--baseline-tree", str(baseline), *tiny, *variants],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.splitlines()[0])
    assert set(result["ms_cpu_per_step"]) == {"sac", "cur", "base"} and "1.00x cur" in proc.stdout
    files = result["sb3_hier_file"]
    assert files["base"].startswith(str(baseline)) and files["cur"].startswith(str(ROOT / "sb3_hier"))
    ms = result["ms_cpu_per_step"]
    # the printed ratio is the medians' ratio; the JSON's medians are rounded to 0.01 ms, so allow for that rounding
    base_line = next(line for line in proc.stdout.splitlines() if line.startswith("base "))
    printed = float(base_line.split("ms CPU / env step")[1].split("x SB3 SAC")[0])
    assert abs(printed - ms["base"] / ms["sac"]) < 0.015
    bad = subprocess.run(
        [sys.executable, script, "--baseline-tree", str(ROOT), "--variant", "x=elsewhere:{}"], capture_output=True, text=True
    )
    assert bad.returncode != 0 and "expected NAME=current" in bad.stderr
    no_tree = subprocess.run(
        [sys.executable, script, "--baseline-tree", "/nonexistent", "--variant", "x=current:{}"],
        capture_output=True,
        text=True,
    )
    assert no_tree.returncode != 0 and "no sb3_hier/__init__.py" in no_tree.stderr


class _Toggling:
    """A stand-in env whose success holds only at the steps listed for each reset seed (5 steps per episode)."""

    def __init__(self, success_steps: dict[int, set[int]]) -> None:
        self.success_steps, self.seed, self.t = success_steps, 0, 0

    def reset(self, seed: int = 0):
        self.seed, self.t = seed, 0
        return np.zeros(2, dtype=np.float32), {}

    def step(self, action):
        self.t += 1
        info = {"is_success": self.t in self.success_steps[self.seed]}
        return np.zeros(2, dtype=np.float32), 1.0, False, self.t == 5, info


class _Still:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(1, dtype=np.float32), state


def test_success_counts_any_step_and_final_success_only_the_last_one():
    # episode 0: success at step 2 only (stacked, then knocked off); 1: from step 3 to the end; 2: never
    env = _Toggling({100: {2}, 101: {3, 4, 5}, 102: set()})
    res = evaluate_success(_Still(), env, n_episodes=3, seed=100)
    assert res["success_rate"] == pytest.approx(2 / 3)
    assert res["final_success_rate"] == pytest.approx(1 / 3)
    assert res["mean_length"] == 5 and res["mean_return"] == 5
