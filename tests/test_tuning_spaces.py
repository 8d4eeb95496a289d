"""Search spaces of the tuner: sampler = converter(trial.params), valid keys, fixed keys skipped, rl-zoo3 registration,
storage parsing and argument errors. No training here (fast)."""

from __future__ import annotations

import optuna
import pytest

from sb3_hier.experiments import config as cfg
from sb3_hier.tuning.spaces import SEARCH_SPACES, register_with_rl_zoo3, search_space
from sb3_hier.tuning.storage import parse_storage

optuna.logging.set_verbosity(optuna.logging.WARNING)
GOALS = {"goal_ranges": [2.0, 2.0]}


@pytest.mark.parametrize("algo", sorted(SEARCH_SPACES))
def test_sampler_equals_converter_and_keys_are_valid(algo):
    space = search_space(algo)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0), direction="maximize")
    seen = set()
    for _ in range(25):
        trial = study.ask()
        hp = space.sample(trial, 2, 1, GOALS)
        assert hp == space.convert(trial.params, GOALS)  # a stored trial rebuilds exactly what was trained
        cfg.check_keys(algo, hp, source="sampler")
        seen.update(hp)
        study.tell(trial, 0.0)
    assert {"learning_rate", "batch_size", "gamma", "policy_kwargs"} <= seen
    if algo.startswith("h"):
        # a level's options come dotted, to be merged into the config entry's manager_kwargs / worker_kwargs
        assert {"manager_period", "manager_kwargs.learning_rate", "manager_kwargs.batch_size", "goal_range",
                "worker_kwargs.intrinsic_reward_scale", "manager_kwargs.reward_scale",
                "manager_kwargs.relabel_threshold"} <= seen  # fmt: skip
    if algo in ("hsac", "sac"):
        ents = {type(t.params.get("ent_coef_value")) for t in study.trials}
        assert float in ents and type(None) in ents  # both fixed and "auto" entropy are explored


def test_fixed_keys_are_not_searched_and_goal_range_needs_the_env():
    study = optuna.create_study()
    trial = study.ask()
    hp = search_space("hsac").sample(trial, 2, 1, {"fixed": {"policy_kwargs", "gamma", "ent_coef"}})
    assert not {"net_arch", "one_minus_gamma", "ent_coef_mode", "ent_coef_value", "goal_range_scale"} & set(trial.params)
    assert not {"policy_kwargs", "gamma", "ent_coef", "goal_range"} & set(hp)
    trial = study.ask()
    hp = search_space("hsac").sample(trial, 2, 1, {"goal_ranges": [2.0, 1.0]})
    scale = trial.params["goal_range_scale"]
    assert hp["goal_range"] == pytest.approx([2.0 * scale, 1.0 * scale], rel=1e-5)


def test_hyperparameters_construct_each_algorithm():
    """One sample per algorithm goes through the real config resolution and constructor."""
    import gymnasium as gym

    import sb3_hier  # noqa: F401

    env = gym.make("sb3_hier/PointMass-v0")
    for algo in sorted(SEARCH_SPACES):
        trial = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1)).ask()
        hp = search_space(algo).sample(trial, 2, 1, GOALS)
        kwargs, _ = cfg.resolve(algo, hp, action_dim=2)
        model = cfg.ALGOS[algo]("MlpPolicy", env, buffer_size=1000, **{k: v for k, v in kwargs.items()})
        assert model.batch_size == hp["batch_size"]
    env.close()


def test_register_with_rl_zoo3():
    import rl_zoo3.exp_manager
    import rl_zoo3.hyperparams_opt as hpo

    sac_before = hpo.HYPERPARAMS_SAMPLER["sac"]
    samplers = register_with_rl_zoo3()
    assert set(samplers) == {"hsac", "hddpg"}
    assert rl_zoo3.exp_manager.HYPERPARAMS_SAMPLER["hsac"] is samplers["hsac"]
    assert hpo.HYPERPARAMS_SAMPLER["sac"] is sac_before  # rl-zoo3's own SAC space is left alone
    trial = optuna.create_study().ask()
    hp = hpo.HYPERPARAMS_SAMPLER["hddpg"](trial, 2, 1, {"using_her_replay_buffer": False, "her_kwargs": {}})
    assert hpo.HYPERPARAMS_CONVERTER["hddpg"](trial.params) == hp  # rl-zoo3's --trial-id path
    # rl-zoo3 hands the sample to the constructor as it is: the level options come nested, as the constructor takes them
    assert not any("." in key for key in hp) and set(hp["manager_kwargs"]) >= {"learning_rate", "batch_size"}
    assert "goal_range" not in hp  # rl-zoo3 passes no env: the goal range stays "auto"


def test_unknown_algorithm_and_storage_forms(tmp_path):
    with pytest.raises(ValueError, match=r"--algo 'td3'.*valid: ddpg, hddpg, hsac, sac"):
        search_space("td3")
    assert parse_storage(None, tmp_path).url == f"sqlite:///{tmp_path.resolve()}/study.db"
    assert parse_storage("postgresql://u@127.0.0.1:5/db", tmp_path).heartbeat
    j = parse_storage(str(tmp_path / "s.log"), tmp_path)
    assert j.kind == "journal" and j.multi_process and not j.heartbeat
    assert not parse_storage(None, tmp_path).multi_process
    with pytest.raises(ValueError, match=r"--storage 'study'.*journal"):
        parse_storage("study", tmp_path)


def test_cli_errors_name_argument_and_choices(tmp_path, capsys):
    from sb3_hier.tuning.cli import main

    base = ["--env", "sb3_hier/PointMass-v0", "--trials", "2", "--timesteps", "100", "--out", str(tmp_path)]
    with pytest.raises(SystemExit) as e:
        main(["--algo", "td3", *base])
    assert e.value.code == 2 and "--algo 'td3'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--algo", "hsac", *base, "--jobs", "2"])
    err = capsys.readouterr().err
    assert "--jobs 2" in err and "SQLite" in err and "postgresql://" in err
    with pytest.raises(SystemExit):
        main(["--algo", "hsac", *base, "--hparam", "manager_periodd=3"])
    assert "manager_periodd" in capsys.readouterr().err


def test_pruners_samplers_and_setting_errors(tmp_path):
    from sb3_hier.tuning.study import TuneSettings, check_settings, make_pruner, make_sampler

    assert isinstance(make_pruner("median", 1000, 4, 5), optuna.pruners.MedianPruner)
    assert isinstance(make_pruner("hyperband", 1000, 4, 5), optuna.pruners.HyperbandPruner)
    assert isinstance(make_pruner("none", 1000, 4, 5), optuna.pruners.NopPruner)
    assert isinstance(make_sampler("tpe", 0, 5), optuna.samplers.TPESampler)
    assert isinstance(make_sampler("random", 0, 5), optuna.samplers.RandomSampler)
    with pytest.raises(ValueError, match=r"--pruner 'asha': valid: median, hyperband, none"):
        make_pruner("asha", 1000, 4, 5)
    base = dict(algo="hsac", env="sb3_hier/PointMass-v0", n_trials=2, timesteps=100, out=str(tmp_path))
    for bad, match in [
        ({"n_trials": 0}, r"--trials 0: must be an integer >= 1"),
        ({"n_evaluations": 101}, r"--n-evaluations 101: must be an integer in 1..--timesteps \(100\)"),
        ({"sampler": "cmaes"}, r"--sampler 'cmaes': valid: tpe, random"),
        ({"env": "Nope-v0"}, r"--env 'Nope-v0'"),
        ({"fixed": {"ent_coeff": 0.1}}, r"unknown hyperparameter 'ent_coeff'"),
    ]:
        with pytest.raises(ValueError, match=match):
            check_settings(TuneSettings(**{**base, **bad}))  # type: ignore[arg-type]


def test_sb3_hier_tune_subcommand(capsys):
    from sb3_hier.__main__ import main

    with pytest.raises(SystemExit) as e:
        main(["tune", "--algo", "td3", "--env", "sb3_hier/PointMass-v0", "--trials", "1", "--timesteps", "10"])
    assert e.value.code == 2 and "--algo 'td3'" in capsys.readouterr().err


def test_median_pruner_never_prunes_at_the_first_evaluation():
    """With 3000 steps and 3 evaluations, reports come at 1000, 2000, 3000: a trial far below the median of the
    startup trials survives its first report (everything may still be 0 there) and is pruned at the second."""
    from sb3_hier.tuning.study import make_pruner

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="maximize", pruner=make_pruner("median", 3000, 3, 2))
    for _ in range(2):
        trial = study.ask()
        for step in (1000, 2000, 3000):
            trial.report(1.0, step)
        study.tell(trial, 1.0)
    bad = study.ask()
    bad.report(0.0, 1000)
    assert not bad.should_prune()
    bad.report(0.0, 2000)
    assert bad.should_prune()
