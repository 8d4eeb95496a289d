"""Experiment tooling end to end on tiny budgets: train → evaluate → robustness → plot → package → load, resume,
sweep skipping finished runs, config errors. The point-mass env with 16×16 nets keeps each run to seconds."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
import yaml
from stable_baselines3.common.vec_env import SubprocVecEnv

from sb3_hier import HierarchicalSAC
from sb3_hier.__main__ import main
from sb3_hier.common.config import ManagerConfig
from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import mean_ci, write_text_atomic
from sb3_hier.experiments.package import load_packaged
from sb3_hier.experiments.plot import learning_curves
from sb3_hier.experiments.sweep import run_dir, sweep
from sb3_hier.experiments.train import read_evaluations, train

ENV = "sb3_hier/PointMassDense-v0"
REACH = "sb3_hier/PandaReach-v0"
LIFT = "sb3_hier/PandaLift-v0"
STACK = "sb3_hier/PandaStack-v0"
TINY = ["policy_kwargs=dict(net_arch=[16, 16])", "learning_starts=50", "batch_size=16"]
TINY_H = [*TINY, "manager_kwargs.batch_size=8", "manager_period=5"]
EVAL = {"eval_freq": 100, "eval_episodes": 2}
SHORT = {"horizon": 40}


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """hsac and ddpg (noise_type from the config) × seeds 0, 1 on 200 steps, through the sweep."""
    root = tmp_path_factory.mktemp("sweep")
    rows = sweep(["hsac", "ddpg"], [ENV], [0, 1], root, timesteps=200, hparams=[*TINY, "hsac:manager_kwargs.batch_size=8"],
                 env_kwargs=["horizon=40"], train_args=dict(EVAL), verbose=False)  # fmt: skip
    assert [r["status"] for r in rows] == ["finished"] * 4
    return root


# ---- configuration -------------------------------------------------------------------------------------------------


def test_lift_configs_share_the_measured_lift_settings():
    """Every algorithm gets the same Lift settings; the torque files keep the seed's controller."""
    for algo in sorted(cfg.ALGOS):
        model_kwargs, run = cfg.resolve(algo, cfg.load_config(algo, LIFT), action_dim=4)
        hand_goals = {"goal_blocks": (("eef_pos", 0.2),)} if algo.startswith("h") else {}  #
        lift_env = {"controller": "OSC_POSITION", "horizon": 100, "task_kwargs": {"lift_reward": 1.0}}
        assert run["env_kwargs"] == {**lift_env, **hand_goals}
        stack_kwargs, stack_run = cfg.resolve(algo, cfg.load_config(algo, STACK), action_dim=4)
        assert stack_run["env_kwargs"] == {"controller": "OSC_POSITION", "horizon": 150, **hand_goals}
        assert repr(stack_kwargs) == repr(model_kwargs)  # Stack runs at Lift's settings (repr: action-noise objects)
        lr = 1e-4 if algo == "ddpg" else 1e-3  # DDPG's actor saturated at 1e-3 on Lift
        assert (model_kwargs["learning_rate"], model_kwargs["gamma"], model_kwargs["tau"]) == (lr, 0.98, 0.05)
        assert model_kwargs["policy_kwargs"] == {"net_arch": [256, 256]} and model_kwargs["learning_starts"] == 5000
        if algo.startswith("h"):
            manager = model_kwargs["manager_kwargs"]
            assert (manager["learning_rate"], manager["gamma"], manager["tau"]) == (1e-3, 0.95, 0.05)
            assert manager["sliding_windows"] is True and manager["ent_coef_max"] == 0.1
            assert manager["gradient_steps"] == -1  # HIRO's schedule
            assert model_kwargs["worker_kwargs"] == {"bootstraps_through_termination": True, "env_reward_weight": 1.0}
        if algo == "hsac":
            assert model_kwargs["ent_coef"] == "auto_0.01"
        torque = cfg.resolve(algo, cfg.load_config(algo, LIFT, cfg.DEFAULT_CONFIG_DIR / "torque" / f"{algo}.yml"), 8)
        assert torque[1]["env_kwargs"] == {"controller": "JOINT_TORQUE"}


@pytest.mark.parametrize("folder", ["", "torque"])
def test_reach_configs_share_the_reaching_settings(folder):
    """Every algorithm gets the same Reach settings (a fair comparison), in both controllers."""
    controller = "JOINT_TORQUE" if folder else "OSC_POSITION"
    for algo in sorted(cfg.ALGOS):
        path = cfg.DEFAULT_CONFIG_DIR / folder / f"{algo}.yml"
        model_kwargs, run = cfg.resolve(algo, cfg.load_config(algo, REACH, path), action_dim=4)
        assert run["env_kwargs"] == {"controller": controller, "horizon": 50}
        assert (model_kwargs["learning_rate"], model_kwargs["gamma"], model_kwargs["tau"]) == (1e-3, 0.95, 0.05)
        assert model_kwargs["policy_kwargs"] == {"net_arch": [64, 64]} and model_kwargs["learning_starts"] == 1000
        if algo in ("sac", "hsac"):
            assert model_kwargs["ent_coef"] == ("auto_0.01" if algo == "hsac" else "auto")
        if algo == "hsac":  # hddpg keeps the env's 0.1 (0.2 measured slower on seed 0,
            assert model_kwargs["goal_range"] == 0.2
            # HIRO's manager schedule under OSC (no slower in steps, half the cost per step); torque: unmeasured
            assert model_kwargs["manager_kwargs"]["gradient_steps"] == (1 if folder else -1)
        if algo == "hddpg":
            assert "goal_range" not in model_kwargs
            manager = model_kwargs["manager_kwargs"]
            assert (manager["learning_rate"], manager["gamma"], manager["tau"]) == (1e-3, 0.95, 0.05)
            assert manager["sliding_windows"] is True
        if algo.startswith("h"):  # both controllers: the worker also gets the env reward, α bounded
            manager, worker = model_kwargs["manager_kwargs"], model_kwargs["worker_kwargs"]
            assert (worker.get("env_reward_weight"), manager.get("ent_coef_max")) == (1.0, 0.1)


def test_config_errors_list_the_valid_choices(tmp_path):
    with pytest.raises(cfg.ConfigError, match=r"--algo 'ppo'.*valid: ddpg, hddpg, hsac, sac"):
        cfg.check_algo("ppo")
    with pytest.raises(cfg.ConfigError, match=r"--env 'Nope-v0'.*sb3_hier/PandaLift-v0.*sb3_hier/PointMass-v0"):
        cfg.check_env_id("Nope-v0")
    with pytest.raises(cfg.ConfigError, match=r"unknown hyperparameter 'lr' for --algo sac; valid: .*learning_rate"):
        cfg.parse_overrides(["lr=1e-3"], "sac")
    with pytest.raises(cfg.ConfigError, match=r"'manager_period' for --algo sac"):
        cfg.parse_overrides(["manager_period=5"], "sac")
    with pytest.raises(cfg.ConfigError, match="expected key=value"):
        cfg.parse_overrides(["learning_rate"], "sac")
    # one option of a level's dict: the option is checked against the level's options
    with pytest.raises(cfg.ConfigError, match=r"'manager_kwargs\.gama': manager_kwargs has no option 'gama'; valid: .*gamma"):
        cfg.parse_overrides(["manager_kwargs.gama=0.9"], "hsac")
    with pytest.raises(cfg.ConfigError, match=r"'worker_kwargs\.gamma': worker_kwargs has no option 'gamma'; valid: .*hind"):
        cfg.parse_overrides(["worker_kwargs.gamma=0.9"], "hddpg")
    with pytest.raises(cfg.ConfigError, match=r"unknown hyperparameter 'manager_kwargs\.gamma' for --algo sac"):
        cfg.parse_overrides(["manager_kwargs.gamma=0.9"], "sac")
    with pytest.raises(cfg.ConfigError, match=r"unknown hyperparameter 'policy_kwargs\.net_arch'"):
        cfg.parse_overrides(["policy_kwargs.net_arch=[8]"], "hsac")
    entry = {"manager_kwargs": {"gamma": 0.95, "tau": 0.05}, "learning_rate": 1e-3}
    overrides = cfg.parse_overrides(["manager_kwargs.gradient_steps=-1", "worker_kwargs.env_reward_weight=1.0"], "hsac")
    assert cfg.merge_overrides(entry, overrides) == {
        "manager_kwargs": {"gamma": 0.95, "tau": 0.05, "gradient_steps": -1},
        "learning_rate": 1e-3,
        "worker_kwargs": {"env_reward_weight": 1.0},
    }
    assert entry == {"manager_kwargs": {"gamma": 0.95, "tau": 0.05}, "learning_rate": 1e-3}  # not modified
    # a whole dict replaces the entry's; a dotted option after it merges into the new one
    whole = cfg.parse_overrides(['manager_kwargs={"gamma": 0.9}', "manager_kwargs.tau=0.5"], "hsac")
    assert cfg.merge_overrides(entry, whole)["manager_kwargs"] == {"gamma": 0.9, "tau": 0.5}
    assert cfg.parse_overrides(["learning_rate=1e-4", "ent_coef=auto", "train_freq=(1, 'step')"], "sac") == {
        "learning_rate": 1e-4,
        "ent_coef": "auto",
        "train_freq": (1, "step"),
    }
    bad = tmp_path / "bad.yml"
    bad.write_text(yaml.safe_dump({"default": {"learning_rate": 1e-3, "batchsize": 3}}))
    with pytest.raises(cfg.ConfigError, match=r"bad.yml.*unknown hyperparameter 'batchsize'"):
        cfg.load_config("hsac", ENV, bad)
    only = tmp_path / "only.yml"
    only.write_text(yaml.safe_dump({"sb3_hier/PandaLift-v0": {}}))
    with pytest.raises(cfg.ConfigError, match=r"no entry for 'sb3_hier/PointMassDense-v0' and no 'default'"):
        cfg.load_config("hsac", ENV, only)
    with pytest.raises(cfg.ConfigError, match="private attributes"):
        cfg.resolve("sac", {"policy_kwargs": "dict(a=().__class__)"})
    with pytest.raises(cfg.ConfigError, match="no such file"):
        cfg.config_file("sac", tmp_path / "missing.yml")


def test_env_kwargs_take_yaml_and_json_constants_as_well_as_python_literals() -> None:
    # `--env-kwarg continuing_task=true` used to reach the env as the string "true" (and be refused there)
    got = cfg.parse_key_values(
        ["continuing_task=true", "a=False", "b=null", "c=NONE", "d=[true, null]", 'e={"x": false}', "f=auto", "g=3"],
        "--env-kwarg",
    )
    assert got == {"continuing_task": True, "a": False, "b": None, "c": None, "d": [True, None], "e": {"x": False},
                   "f": "auto", "g": 3}  # fmt: skip
    assert got["continuing_task"] is True and got["g"] == 3 and isinstance(got["g"], int)


def test_cli_reports_config_errors(capsys, tmp_path):
    for argv, expected in [
        (["train", "--algo", "ppo", "--env", ENV, "--out", str(tmp_path)], "valid: ddpg, hddpg, hsac, sac"),
        (["train", "--algo", "sac", "--env", "X-v9", "--out", str(tmp_path)], "ids: sb3_hier/AntMaze_UMaze-v5, sb3"),
        (["train", "--algo", "sac", "--env", ENV, "--hparam", "gama=0.9", "--out", str(tmp_path)], "'gama'"),
    ]:
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
        assert expected in capsys.readouterr().err
    assert not (tmp_path / "model.zip").exists()


def test_mean_ci():
    m, h = mean_ci([0.2, 0.4, 0.6])
    assert m == pytest.approx(0.4)
    assert h == pytest.approx(4.302653 * 0.2 / np.sqrt(3), rel=1e-5)  # t_{0.975, 2} * s / sqrt(n)
    assert mean_ci([0.5]) == (0.5, 0.0)


# ---- train → evaluate → robustness → plot → package → load ---------------------------------------------------------


def test_write_text_atomic_keeps_the_old_file_when_the_write_fails(tmp_path, monkeypatch):
    path = write_text_atomic(tmp_path / "robustness.json", '{"old": 1}')
    assert path.read_text() == '{"old": 1}'

    def killed(src, dst):  # the process dies between writing the temp file and the rename
        raise KeyboardInterrupt

    monkeypatch.setattr("os.replace", killed)
    with pytest.raises(KeyboardInterrupt):
        write_text_atomic(path, '{"new": 2}')
    assert path.read_text() == '{"old": 1}' and [p.name for p in tmp_path.iterdir()] == ["robustness.json"]
    monkeypatch.undo()
    assert write_text_atomic(path, '{"new": 2}').read_text() == '{"new": 2}'


def test_train_writes_the_run_folder(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["train", "--algo", "hsac", "--env", ENV, "--timesteps", "200", "--seed", "3", "--out", str(out),
            "--eval-freq", "100", "--eval-episodes", "2", "--env-kwarg", "horizon=40", "--no-progress-bar"]  # fmt: skip
    for h in TINY_H:
        argv += ["--hparam", h]
    assert main(argv) == 0
    files = {p.name for p in out.iterdir()}
    assert {"model.zip", "0.monitor.csv", "evaluations.csv", "evaluations.npz", "config.yml", "command.txt", "run.json",
            "tb", "checkpoint"} <= files  # fmt: skip
    monitor = (out / "0.monitor.csv").read_text().splitlines()
    assert monitor[1] == "r,l,t,is_success" and len(monitor) == 2 + 200 // 40
    evals = read_evaluations(out / "evaluations.csv")
    assert [r["timesteps"] for r in evals] == [100.0, 200.0]
    assert np.load(out / "evaluations.npz")["timesteps"].tolist() == [100, 200]
    resolved = yaml.safe_load((out / "config.yml").read_text())
    assert resolved["hyperparams"]["policy_kwargs"] == {"net_arch": [16, 16]}
    assert resolved["hyperparams"]["manager_kwargs"]["learning_rate"] == 3e-4  # from zoo_configs/hsac.yml
    assert resolved["hyperparams"]["manager_kwargs"]["batch_size"] == 8  # the --hparam, merged into it
    assert resolved["env_kwargs"] == {"horizon": 40} and resolved["seed"] == 3
    assert "--timesteps 200" in (out / "command.txt").read_text()
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "finished" and run["num_timesteps"] == 200 and run["final_eval"] == evals[-1]
    assert list((out / "tb").rglob("events.out.tfevents.*"))
    model = HierarchicalSAC.load(out / "model.zip")
    assert model.policy.net_arch == [16, 16] and model.manager_period == 5
    # the final evaluation is reproducible from the saved model
    again = evaluate_success(model, __import__("gymnasium").make(ENV, horizon=40), 2, seed=10_000)
    assert again["mean_return"] == pytest.approx(evals[-1]["mean_return"])
    # the stochastic figure is recorded beside the deterministic one, from sampled actions
    sampled = evaluate_success(model, __import__("gymnasium").make(ENV, horizon=40), 2, seed=10_000, deterministic=False)
    assert 0.0 <= evals[-1]["success_rate_stochastic"] <= 1.0 and "success_rate_stochastic_manager" in evals[-1]
    assert sampled["mean_return"] != pytest.approx(again["mean_return"])
    curves = learning_curves([out])
    assert curves[-1]["stochastic_success_mean"] == evals[-1]["success_rate_stochastic"]
    # a second identical call skips
    capsys.readouterr()
    assert main(argv) == 0
    assert "already finished" in capsys.readouterr().out


def test_train_merges_a_dotted_manager_option_into_the_zoo_entry(tmp_path):
    """``--hparam manager_kwargs.gradient_steps=-1`` changes that one option and keeps the entry's other manager
    options; the model trains with HIRO's schedule (one manager update per manager transition)."""
    out = tmp_path / "run"
    res = train("hsac", ENV, out, timesteps=200, hparams=[*TINY, "manager_period=5", "manager_kwargs.gradient_steps=-1"],
                env_kwargs=SHORT, eval_freq=0, eval_episodes=1)  # fmt: skip
    zoo_manager = cfg.load_config("hsac", ENV)["manager_kwargs"]
    assert zoo_manager["gradient_steps"] == 1 and len(zoo_manager) > 3  # the entry sets it, and others
    # the entry's options, gradient_steps overridden, buffer_size capped at the run's steps (train's cap_buffers)
    expected = {**zoo_manager, "gradient_steps": -1, "buffer_size": 1000}
    resolved = yaml.safe_load((out / "config.yml").read_text())
    assert resolved["hyperparams"]["manager_kwargs"] == expected
    assert resolved["hyperparams"]["worker_kwargs"] == cfg.load_config("hsac", ENV)["worker_kwargs"]
    assert resolved["overrides"]["manager_kwargs.gradient_steps"] == -1
    model = HierarchicalSAC.load(out / "model.zip")
    assert model.manager_kwargs == expected
    assert model.manager_config == ManagerConfig.from_kwargs(expected) and model.manager_config.gradient_steps == -1
    assert (model.manager_config.learning_rate, model.manager_config.ent_coef_learning_rate) == (3e-4, 3e-3)
    # HIRO's schedule: every one of the 200 / 5 = 40 manager transitions got one update (with the entry's 1 it would
    # be one per worker training round, 200 - learning_starts = 150)
    assert res.model.manager_buffer.size() == 40 and res.model._n_manager_updates == 40
    assert model._n_manager_updates == 40


def test_overlap_trains_one_env_in_its_own_process_and_refuses_an_in_process_env(tmp_path):
    """``--vec-env subproc`` is honoured with one env (the overlap needs the env's process); without it the overlap
    would silently save nothing, so ``train`` refuses, naming the fix."""
    hparams = [*TINY_H, "overlap_updates_with_env=True"]
    with pytest.raises(cfg.ConfigError, match=r"overlap_updates_with_env=True with --vec-env 'dummy'.*--vec-env subproc"):
        train("hsac", ENV, tmp_path / "dummy", timesteps=100, hparams=hparams, env_kwargs=SHORT, eval_freq=0,
              eval_episodes=1)  # fmt: skip
    result = train("hsac", ENV, tmp_path / "subproc", timesteps=100, hparams=hparams, env_kwargs=SHORT, eval_freq=0,
                   eval_episodes=1, vec_env="subproc")  # fmt: skip
    assert isinstance(result.model.get_env(), SubprocVecEnv) and result.model.num_timesteps == 100
    result.model.get_env().close()


def test_resume_after_a_crash_continues_with_the_buffers(tmp_path):
    out = tmp_path / "run"

    def crash(row):
        if row["timesteps"] == 200:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train("hsac", ENV, out, timesteps=400, hparams=TINY_H, env_kwargs=SHORT, eval_freq=100, eval_episodes=1,
              on_evaluation=crash)  # fmt: skip
    assert json.loads((out / "run.json").read_text())["status"] == "running"
    assert json.loads((out / "checkpoint" / "state.json").read_text()) == {"num_timesteps": 200}
    res = train("hsac", ENV, out, timesteps=400, hparams=TINY_H, env_kwargs=SHORT, eval_freq=100, eval_episodes=1)
    assert not res.skipped and res.model is not None
    assert res.model.num_timesteps == 400
    # 199 from the checkpoint (SB3 stores a step's transition after the callbacks, so the checkpoint step's own
    # transition is not in it, as with CheckpointCallback) + 200 new; without the loaded buffer it would be 200
    assert res.model.replay_buffer.size() == 399
    assert res.model.manager_buffer.size() > 200 // 5
    assert [r["timesteps"] for r in res.evaluations] == [100.0, 200.0, 300.0, 400.0]
    assert (out / "resume1_0.monitor.csv").is_file()
    run = json.loads((out / "run.json").read_text())
    assert run["segments"] == 2 and run["status"] == "finished"
    # resuming a finished run trains nothing
    assert train("hsac", ENV, out, timesteps=400, hparams=TINY_H, env_kwargs=SHORT).skipped


def test_resume_grows_the_buffers_to_the_new_budget_and_refuses_changed_settings(tmp_path):
    out = tmp_path / "run"
    args = {"env_kwargs": SHORT, "eval_freq": 100, "eval_episodes": 1}
    first = [*TINY_H, "buffer_size=150", "manager_kwargs.buffer_size=30"]
    train("hsac", ENV, out, timesteps=200, hparams=first, **args)
    config = (out / "config.yml").read_text()
    # the checkpoint keeps its own hyperparameters and env: a resume that asks for others would silently ignore them
    with pytest.raises(cfg.ConfigError, match=r"learning_rate: 0\.0003 -> 0\.001\..*its config\.yml"):
        train("hsac", ENV, out, timesteps=400, hparams=[*first, "learning_rate=1e-3"], **args)
    with pytest.raises(cfg.ConfigError, match=r"env_kwargs: \{'horizon': 40\} -> \{'horizon': 30\}"):
        train("hsac", ENV, out, timesteps=400, hparams=first, **{**args, "env_kwargs": {"horizon": 30}})
    assert (out / "config.yml").read_text() == config  # a refused resume rewrites nothing
    # more steps, larger buffers (as train's cap at the run's steps gives): they grow instead of overwriting the oldest
    larger = [*TINY_H, "buffer_size=390", "manager_kwargs.buffer_size=100"]
    res = train("hsac", ENV, out, timesteps=400, hparams=larger, **args)
    worker, manager = res.model.replay_buffer, res.model.manager_buffer
    assert (worker.buffer_size, manager.buffer_size) == (390, 100)
    assert worker.size() == 150 + 200  # kept at the old 150 it would hold 150
    assert manager.size() > 60  # the old ring's 30 rows + the new segments (30 without growing)
    assert yaml.safe_load((out / "config.yml").read_text())["hyperparams"]["buffer_size"] == 390


def test_sweep_skips_finished_runs(swept, capsys):
    stamp = {p: p.stat().st_mtime_ns for p in swept.rglob("model.zip") if p.parent.name != "checkpoint"}
    assert len(stamp) == 4
    rows = sweep(["hsac", "ddpg"], [ENV], [0, 1], swept, timesteps=200, hparams=TINY, env_kwargs=["horizon=40"])
    assert [r["status"] for r in rows] == ["skipped"] * 4
    assert {p: p.stat().st_mtime_ns for p in stamp} == stamp
    assert "skip" in capsys.readouterr().out
    ddpg = yaml.safe_load((run_dir(swept, "ddpg", ENV, 0) / "config.yml").read_text())
    assert "NormalActionNoise" in ddpg["hyperparams"]["action_noise"]
    with pytest.raises(cfg.ConfigError, match="'ppo' is not one of the sweep's algorithms"):
        sweep(["sac"], [ENV], [0], swept, timesteps=10, hparams=["ppo:learning_rate=1"])


@pytest.mark.slow
def test_sweep_in_processes(tmp_path):
    rows = sweep(["sac", "hddpg"], [ENV], [0], tmp_path, timesteps=60, jobs=2, hparams=TINY, env_kwargs=["horizon=30"],
                 train_args={"eval_freq": 0, "eval_episodes": 1}, verbose=False)  # fmt: skip
    assert [r["status"] for r in rows] == ["finished", "finished"], rows
    for algo in ("sac", "hddpg"):
        run = json.loads((run_dir(tmp_path, algo, ENV, 0) / "run.json").read_text())
        assert run["num_timesteps"] == 60 and run["algo"] == algo
        assert (run_dir(tmp_path, algo, ENV, 0) / "train.log").is_file()


def test_evaluate_robustness_plot_package_load(swept, tmp_path, capsys):
    run0 = run_dir(swept, "hsac", ENV, 0)
    out_csv = tmp_path / "eval.csv"
    assert main(["evaluate", str(run0), "--episodes", "3", "--out", str(out_csv)]) == 0
    row = _csv(out_csv)[0]
    model = HierarchicalSAC.load(run0 / "model.zip")
    ref = evaluate_success(model, __import__("gymnasium").make(ENV, horizon=40), 3, seed=10_000)
    assert float(row["mean_return"]) == pytest.approx(ref["mean_return"])
    assert float(row["success_rate"]) == ref["success_rate"]
    # stochastic actions give other returns than deterministic ones
    assert main(["evaluate", str(run0), "--episodes", "3", "--stochastic", "--out", str(tmp_path / "s.json")]) == 0
    assert json.loads((tmp_path / "s.json").read_text())[0]["mean_return"] != pytest.approx(ref["mean_return"])
    # no simulator to push on the point mass: a clear error
    with pytest.raises(SystemExit):
        main(["evaluate", str(run0), "--force", "5"])
    assert "exposes no `sim`" in capsys.readouterr().err

    # robustness: Table 2 across the two seeds
    rob = tmp_path / "rob"
    assert main(["robustness", str(swept), "--force", "0", "--episodes", "2", "--out", str(rob)]) == 0
    per_run = _csv(rob / "robustness_runs.csv")
    agg = _csv(rob / "robustness.csv")
    assert len(per_run) == 4 and {r["algo"] for r in agg} == {"hsac", "ddpg"}
    for a in agg:
        vals = [float(r["mean_return"]) for r in per_run if r["algo"] == a["algo"]]
        m, h = mean_ci(vals)
        assert float(a["return_mean"]) == pytest.approx(m) and float(a["return_ci95"]) == pytest.approx(h)
        assert int(a["n_seeds"]) == 2
    md = (rob / "robustness.md").read_text()
    assert "| algorithm | 0 N |" in md and "| hsac |" in md and "| ddpg |" in md
    assert json.loads((run0 / "robustness.json").read_text())  # cached per run

    # plot: curves over both seeds, mean as computed by hand
    fig = tmp_path / "fig"
    assert main(["plot", str(swept), "--out", str(fig), "--robustness", str(rob / "robustness.csv")]) == 0
    assert (fig / "learning_curves.png").stat().st_size > 10_000 and (fig / "robustness.png").stat().st_size > 5_000
    curves = _csv(fig / "learning_curves.csv")
    h100 = next(r for r in curves if r["algo"] == "hsac" and r["timesteps"] == "100")
    by_hand = [read_evaluations(run_dir(swept, "hsac", ENV, s) / "evaluations.csv")[0]["mean_return"] for s in (0, 1)]
    assert float(h100["return_mean"]) == pytest.approx(np.mean(by_hand)) and h100["n_seeds"] == "2"
    # steps to 90 % deterministic success per run: the first evaluation at the threshold, or empty when never reached
    steps = {(r["algo"], r["seed"]): r for r in _csv(fig / "steps_to_success.csv")}
    assert len(steps) == 4
    for (algo, seed), r in steps.items():
        evals = read_evaluations(run_dir(swept, algo, ENV, int(seed)) / "evaluations.csv")
        hit = next((e for e in evals if e["success_rate"] >= 0.9), None)
        assert r["timesteps"] == ("" if hit is None else str(int(hit["timesteps"])))
        assert float(r["final_success"]) == evals[-1]["success_rate"] and r["final_timesteps"] == "200"
    fake = [{"timesteps": 100.0, "success_rate": 0.5, "wall_seconds": 1.0}, {"timesteps": 200.0, "success_rate": 0.95,
            "wall_seconds": 2.5}]  # fmt: skip
    from sb3_hier.experiments.plot import steps_to_success
    from sb3_hier.experiments.train import _write_evaluations

    copy = tmp_path / "run_copy"
    import shutil

    shutil.copytree(run0, copy)
    _write_evaluations(
        copy / "evaluations.csv", [{**e, "mean_return": 0.0, "mean_length": 1.0, "episodes": 1.0} for e in fake]
    )
    (hit,) = steps_to_success([copy])
    assert (hit["timesteps"], hit["wall_seconds"]) == (200, 2.5)
    # plot --threshold: counted to another success rate, written in the CSV's threshold column
    assert main(["plot", str(copy), "--out", str(tmp_path / "half"), "--threshold", "0.5"]) == 0
    (half,) = _csv(tmp_path / "half" / "steps_to_success.csv")
    assert (half["threshold"], half["timesteps"], half["wall_seconds"]) == ("0.5", "100", "1.0")
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["plot", str(copy), "--out", str(tmp_path / "bad"), "--threshold", "1.5"])
    assert "threshold=1.5: must be a success rate in (0, 1]" in capsys.readouterr().err

    # package (offline) and load back
    pkg = tmp_path / "pkg"
    assert main(["package", str(run0), "--out", str(pkg), "--episodes", "3", "--repo-id", "me/hsac-point"]) == 0
    assert {p.name for p in pkg.iterdir()} >= {"model.zip", "config.json", "results.json", "README.md"}
    results = json.loads((pkg / "results.json").read_text())
    assert results["per_force"]["0.0"]["mean_return"] == pytest.approx(ref["mean_return"])
    config = json.loads((pkg / "config.json").read_text())
    assert config["algo"] == "hsac" and config["env"] == ENV and config["env_kwargs"] == {"horizon": 40}
    from huggingface_hub import ModelCard

    card = ModelCard.load(pkg / "README.md")
    metrics = card.data.eval_results
    assert {m.metric_type for m in metrics} == {"success_rate", "mean_reward"}
    assert next(m for m in metrics if m.metric_type == "mean_reward").metric_value == pytest.approx(
        round(ref["mean_return"], 4)
    )
    assert card.data.library_name == "stable-baselines3" and 'download("me/hsac-point")' in card.text
    loaded = load_packaged(pkg)
    assert isinstance(loaded, HierarchicalSAC)
    obs = np.zeros(6, dtype=np.float32) + 0.3
    a1, _ = loaded.predict(obs, episode_start=np.array([True]), deterministic=True)
    a2, _ = model.predict(obs, episode_start=np.array([True]), deterministic=True)
    np.testing.assert_array_equal(a1, a2)


def test_robustness_noise_column_reuses_old_force_cache_and_skips_the_expert(swept, tmp_path, capsys):
    import shutil

    from sb3_hier.experiments.evaluate import evaluate

    run = tmp_path / "run"
    shutil.copytree(run_dir(swept, "hsac", ENV, 0), run)
    (run / "robustness.json").unlink(missing_ok=True)
    # a cache written before the noise/friction columns: its force-only key must still be read (not re-evaluated)
    old_key = "force=0.0|episodes=3|seed=10000|deterministic=True"
    sentinel = {"force": 0.0, "success_rate": 0.5, "mean_return": 123.0, "mean_length": 7.0, "episodes": 3}
    (run / "robustness.json").write_text(json.dumps({old_key: sentinel}))
    rob = tmp_path / "rob"
    argv = ["robustness", str(run), "--force", "0", "--noise", "5", "--episodes", "3", "--expert", "--out", str(rob)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    rows = {r["perturbation"]: r for r in _csv(rob / "robustness_runs.csv")}
    assert list(rows) == ["0 N", "noise 5"]
    assert float(rows["0 N"]["mean_return"]) == 123.0 and rows["0 N"]["noise"] == "0.0" and rows["0 N"]["friction"] == ""
    # the noise cell is SensorNoise(5) at 0 N: the same as `evaluate --noise 5`, other than without noise
    noisy = evaluate(run, episodes=3, noise=5.0)[0]["mean_return"]
    assert float(rows["noise 5"]["mean_return"]) == pytest.approx(noisy) and float(rows["noise 5"]["noise"]) == 5.0
    assert noisy != pytest.approx(evaluate(run, episodes=3)[0]["mean_return"])
    cache = json.loads((run / "robustness.json").read_text())
    assert cache[old_key] == sentinel and set(cache) == {old_key, old_key + "|noise=5.0", "model"}
    assert cache["model"] == {"num_timesteps": 200}
    # the cells belong to that model: once the run has trained further (resumed, extended) they are measured again
    meta = json.loads((run / "run.json").read_text())
    (run / "run.json").write_text(json.dumps({**meta, "num_timesteps": 400}))
    assert main(["robustness", str(run), "--force", "0", "--episodes", "3", "--out", str(tmp_path / "rob2")]) == 0
    again = json.loads((run / "robustness.json").read_text())
    assert again["model"] == {"num_timesteps": 400} and again[old_key] != sentinel and old_key + "|noise=5.0" not in again
    agg = _csv(rob / "robustness.csv")
    assert [a["perturbation"] for a in agg] == ["0 N", "noise 5"] and agg[1]["noise"] == "5.0"
    md = (rob / "robustness.md").read_text()
    assert "| algorithm | 0 N | noise 5 |" in md and "| hsac |" in md and "| expert |" not in md
    # the point mass is no Panda env: no expert row, and the reason is printed and kept under the table
    assert f"no expert row for {ENV}: ScriptedExpert needs a PandaEnv" in out and "Note: no expert row" in md
    # a reversed friction range is refused before anything is evaluated, naming the argument
    with pytest.raises(SystemExit):
        main(["robustness", str(run), "--friction", "1.5-0.5", "--out", str(tmp_path / "bad")])
    assert "--friction '1.5-0.5': expected LOW-HIGH with 0 < LOW <= HIGH" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


def test_robustness_markdown_gives_no_interval_for_one_seed():
    from sb3_hier.experiments.robustness import markdown_table

    row = {"env": "e", "algo": "hsac", "force": 0.0, "success_mean": 0.5, "success_ci95": 0.0}
    one = markdown_table([{**row, "n_seeds": 1}])
    assert "50.0 (1 seed)" in one and "±" not in one.splitlines()[-1]
    two = markdown_table([{**row, "n_seeds": 2, "success_ci95": 0.1}])
    assert "50.0 ± 10.0" in two


WORKER_NOTE = " (a stochastic worker: the worker's actions only, under the manager's deterministic sub-goals)"


@pytest.mark.parametrize("modes, note", [
    (["deterministic"], None),
    (["stochastic"], "runs act stochastically, the expert row is deterministic"),
    (["deterministic", "stochastic"], "the (stochastic) rows sample their actions; the other rows and the expert row act "
                                      "deterministically"),
    (["deterministic", "stochastic-worker"], f"the (stochastic worker) rows sample their actions{WORKER_NOTE}; the other "
                                             "rows and the expert row act deterministically"),
    (["stochastic-worker", "stochastic"], f"runs act stochastically{WORKER_NOTE}, the expert row is deterministic"),
])  # fmt: skip
def test_robustness_note_says_which_rows_sample_their_actions(modes, note):
    # with deterministic rows beside the sampled ones, "runs act stochastically" would misdescribe the unmarked rows
    from sb3_hier.experiments.robustness import action_mode_note

    assert action_mode_note([m for m in modes for _ in ("replan", "frozen")]) == note


def test_robustness_markdown_orders_columns_and_puts_the_expert_last():
    from sb3_hier.experiments.robustness import aggregate, markdown_table

    base = {"env": "e", "seed": 0, "run": "r", "mean_return": 1.0, "mean_length": 1.0, "episodes": 1}
    cells = [{"force": 5.0}, {"force": 0.0, "friction": "0.5-1.5"}, {"force": 0.0, "noise": 0.01}, {"force": 0.0}]
    rows = [{**base, "algo": algo, "success_rate": 0.5, **c} for algo in ("sac", "expert", "ddpg") for c in cells]
    md = markdown_table(aggregate(rows))
    assert "| algorithm | 0 N | 5 N | noise 0.01 | friction 0.5-1.5 |" in md
    assert [line.split("|")[1].strip() for line in md.splitlines() if line.startswith("| ") and "---" not in line][1:] == [
        "ddpg",
        "sac",
        "expert",
    ]
    assert "(1 seed)" in md and "expert: the scripted policy" in md and "SensorNoise std" in md


def _assert_same_worker(model, other):
    for name, tensor in other.policy.worker.state_dict().items():
        np.testing.assert_array_equal(model.policy.worker.state_dict()[name].numpy(), tensor.numpy(), err_msg=name)


def test_train_starts_from_another_runs_worker_and_keeps_it(tmp_path):
    # the point mass's own 6 entries; a Dense/sparse pair stands in for two tasks with the same robot
    seen = ["worker_kwargs.observation_dims=[0, 1, 2, 3, 4, 5]"]
    source = train("hsac", ENV, tmp_path / "source", timesteps=150, hparams=[*TINY_H, *seen], env_kwargs=SHORT, eval_freq=0)
    kept = [*TINY_H, *seen, f"worker_from={tmp_path / 'source'}", "worker_kwargs.trainable=False"]

    def train_target(steps: int):
        return train(
            "hsac",
            "sb3_hier/PointMass-v0",
            tmp_path / "target",
            timesteps=steps,
            hparams=kept,
            env_kwargs=SHORT,
            eval_freq=100,
            eval_episodes=1,
        )

    target = train_target(150)
    _assert_same_worker(target.model, source.model)
    meta = json.loads((tmp_path / "target" / "run.json").read_text())
    assert meta["worker_from"] == {"source": str(tmp_path / "source"), "ent_coef_copied": False}  # zoo: fixed α 0.2
    assert yaml.safe_load((tmp_path / "target" / "config.yml").read_text())["worker_from"] == str(tmp_path / "source")
    # a resume keeps the checkpoint's worker; another worker_from would not apply, so it is refused
    resumed = train_target(250)
    assert json.loads((tmp_path / "target" / "run.json").read_text())["worker_from"] == meta["worker_from"]
    _assert_same_worker(resumed.model, source.model)
    elsewhere = [*TINY_H, *seen, f"worker_from={tmp_path}", "worker_kwargs.trainable=False"]
    with pytest.raises(cfg.ConfigError, match="worker_from.*->"):
        train("hsac", "sb3_hier/PointMass-v0", tmp_path / "target", timesteps=300, hparams=elsewhere, env_kwargs=SHORT)
    with pytest.raises(cfg.ConfigError, match="neither model.zip nor checkpoint"):
        train("hsac", ENV, tmp_path / "other", timesteps=50, hparams=elsewhere, env_kwargs=SHORT, eval_freq=0)
    with pytest.raises(cfg.ConfigError, match="only the hierarchies.*not sac"):
        train("sac", ENV, tmp_path / "flat", timesteps=50, hparams=[*TINY, f"worker_from={tmp_path / 'source'}"])
