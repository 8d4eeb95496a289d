"""Robustness curves of ``sb3-hier robustness``: half-success magnitudes, sweeps to the breaking point, pushes on the
task's object, the frozen manager, action modes, argument errors and the written files. Tiny models, short episodes."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from sb3_hier.__main__ import main
from sb3_hier.common.ablation import manager_ablation
from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.envs.panda import HAND_BODY, PandaEnv
from sb3_hier.envs.wrappers import ForceDisturbance, resolve_push_body
from sb3_hier.experiments import robustness as rob
from sb3_hier.experiments.common import mean_ci
from sb3_hier.experiments.evaluate import load_model
from sb3_hier.experiments.plot import plot_robustness
from sb3_hier.experiments.robustness_curves import (
    ACTION_MODES,
    MANAGER_SETTINGS,
    SUMMARY_COLUMNS,
    action_flags,
    best_success,
    half_success,
    half_success_runs,
    run_sweep,
    summarize,
)
from sb3_hier.experiments.train import train

UMAZE = "sb3_hier/PointUMaze-v0"
HORIZON, C = 30, 5
TINY = ["policy_kwargs=dict(net_arch=[16, 16])", "learning_starts=50", "batch_size=16"]
OLD_RUN_COLUMNS = ["env", "algo", "seed", "run", "perturbation", "force", "noise", "friction", "success_rate",
                   "mean_return", "mean_length", "episodes"]  # fmt: skip


def _csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# ---- half-success magnitude on hand-made rows ------------------------------------------------------------------------


def test_half_success_interpolates_censors_and_summarizes():
    assert half_success([(10, 0.6), (20, 0.2)], 0.8) == (pytest.approx(15.0), "reached")  # 0.4 between 0.6 and 0.2
    assert half_success([(5, 0.5)], 1.0) == (5.0, "reached")  # exactly half counts as fallen to half
    assert half_success([(20, 0.2), (5, 0.9), (10, 0.6)], 1.0) == (pytest.approx(10 + 10 * 0.1 / 0.4), "reached")
    assert half_success([(5, 0.9), (10, 0.7)], 1.0) == (10.0, "censored")  # never half: > max measured
    value, status = half_success([(5, 0.0)], 0.0)
    assert math.isnan(value) and status == "undefined"  # nothing to halve

    def row(seed, dim, magnitude, success, algo="sac"):
        return {"env": "e", "algo": algo, "seed": seed, "run": f"r{seed}", "dimension": dim, "magnitude": magnitude,
                "success_rate": success}  # fmt: skip

    rows = [row(s, "none", 0.0, 1.0) for s in (0, 1, 2)] + [row(3, "none", 0.0, 0.0)]
    rows += [row(0, "noise", 0.1, 0.6), row(0, "noise", 0.2, 0.2)]  # half at 0.1 + 0.1 * 0.1 / 0.4 = 0.125
    rows += [row(1, "noise", 0.1, 0.4), row(1, "noise", 0.2, 0.0)]  # half at 0.1 * 0.5 / 0.6
    rows += [row(2, "noise", 0.1, 0.9), row(2, "noise", 0.2, 0.8)]  # censored at 0.2
    rows += [row(3, "noise", 0.1, 0.0), row(3, "noise", 0.2, 0.0)]  # no success unperturbed: undefined
    half = half_success_runs(rows)
    by_seed = {r["seed"]: r for r in half}
    assert [by_seed[s]["status"] for s in "0123"] == ["reached", "reached", "censored", "undefined"]
    assert by_seed["0"]["half_magnitude"] == pytest.approx(0.125) and by_seed["1"]["half_magnitude"] == pytest.approx(1 / 12)
    (summary,) = summarize(half)
    mean, ci = mean_ci([0.125, 1 / 12, 0.2])  # the censored seed at its bound, the undefined one left out
    assert (summary["n_seeds"], summary["n_censored"], summary["n_undefined"], summary["lower_bound"]) == (3, 1, 1, True)
    assert summary["half_mean"] == pytest.approx(mean) and summary["half_ci95"] == pytest.approx(ci)
    assert summary["max_measured"] == 0.2 and summary["unperturbed_mean"] == pytest.approx(0.75)


def test_best_success_and_the_stop_of_a_sweep():
    rows = [{"algo": "hsac", "mode": "deterministic", "manager": m, "success_rate": 0.4} for m in ("frozen", "replan")]
    rows += [{"algo": "expert", "success_rate": 1.0}, {"algo": "sac", "success_rate": 0.2}]
    assert best_success(rows) == (0.4, "hsac")  # the expert is no candidate; a tie goes to the default setting
    levels = []

    def level(m):
        levels.append(m)
        return [{"algo": "sac", "success_rate": 0.3}]

    _, stop = run_sweep("e", "noise", [0.0, 0.1, 0.2], level, 0.5)
    assert levels == [0.0] and stop.note() == "e, sensor-noise std: nothing swept, already below 50 % unperturbed: " \
        "best mean success 30.0 % (sac)."  # fmt: skip


# ---- sweeps to the breaking point (evaluation monkeypatched, the rest real) ------------------------------------------

#: success of the fake evaluation: noise breaks sac at 0.3 and hsac at 0.5 (seed 0) / 0.4 (seed 1); force barely hurts
BREAK = {("sac", 0): 0.3, ("sac", 1): 0.3, ("hsac", 0): 0.5, ("hsac", 1): 0.4}


@pytest.fixture()
def fake_runs(tmp_path, monkeypatch):
    root = tmp_path / "runs"
    for algo, seed in BREAK:
        run = root / f"{algo}_{seed}"
        run.mkdir(parents=True)
        (run / "run.json").write_text(json.dumps({"algo": algo, "env": "sb3_hier/PointMass-v0", "seed": seed,
                                                  "num_timesteps": 100}))  # fmt: skip
        (run / "model.zip").write_bytes(b"")
    calls = []

    def fake_evaluate(run_dir, episodes, forces, noise, friction, seed, deterministic, env_kwargs, model, force_kwargs,
                      manager, manager_deterministic):  # fmt: skip
        meta = json.loads((Path(run_dir) / "run.json").read_text())
        calls.append((Path(run_dir).name, noise, tuple(forces)))
        success = [max(0.0, 1 - noise / BREAK[(meta["algo"], meta["seed"])]) * (1 - f / 100) for f in forces]
        # success at the last step: half of it, so that a column copied from the other would show
        return [{"force": f, "noise": noise, "friction": "", "deterministic": deterministic, "success_rate": s,
                 "final_success_rate": s / 2, "mean_return": s, "mean_length": 10.0, "episodes": episodes}
                for f, s in zip(forces, success)]  # fmt: skip

    monkeypatch.setattr(rob, "evaluate", fake_evaluate)
    monkeypatch.setattr(rob, "load_model", lambda run_dir: (object(), {}))
    return root, calls


def test_final_success_is_aggregated_beside_success_and_blank_where_no_cell_has_it():
    def row(algo, seed, success, final=None):
        r = {"env": "e", "algo": algo, "seed": seed, "force": 10.0, "noise": 0.0, "friction": "", "success_rate": success,
             "mean_return": success, "mode": "deterministic", "manager": "replan"}  # fmt: skip
        return r if final is None else {**r, "final_success_rate": final}

    agg = {a["algo"]: a for a in rob.aggregate([row("sac", 0, 0.5, 0.1), row("sac", 1, 0.7, 0.3), row("ddpg", 0, 0.4)])}
    mean, ci = mean_ci([0.1, 0.3])
    assert agg["sac"]["final_success_mean"] == pytest.approx(mean) and agg["sac"]["final_success_ci95"] == pytest.approx(ci)
    assert agg["sac"]["success_mean"] == pytest.approx(0.6)
    assert agg["ddpg"]["final_success_mean"] == "" and agg["ddpg"]["final_success_ci95"] == ""  # a cache from before
    # a seed without it is left out of the mean, not counted as 0
    mixed = rob.aggregate([row("sac", 0, 0.5, 0.2), row("sac", 1, 0.7)])
    assert mixed[0]["final_success_mean"] == pytest.approx(0.2)


def test_sweep_stops_where_the_best_algorithm_falls_below(fake_runs, tmp_path):
    root, calls = fake_runs
    res = rob.robustness([root], tmp_path / "out", until_below=0.5, noise_step=0.1, max_noise=1.0, force_step=5,
                         max_force=10, episodes=4)  # fmt: skip
    # hsac's mean success: 0.55 at 0.2, 0.325 at 0.3 < 0.5 -> stop there; nothing beyond is evaluated
    assert sorted({n for _, n, _ in calls}) == [0.0, 0.1, 0.2, 0.3]
    noise_stop, force_stop = sorted(res["stops"], key=lambda s: s.dimension != "noise")
    assert (noise_stop.level, noise_stop.below, noise_stop.best[1]) == (0.3, True, "hsac")
    assert noise_stop.best[0] == pytest.approx((0.4 + 0.25) / 2)
    assert (force_stop.level, force_stop.below) == (10.0, False)  # 90 % at the maximum: reached it
    md = (tmp_path / "out" / "robustness.md").read_text()
    assert "sensor-noise std: stopped at 0.3 std: best mean success 32.5 % (hsac) < 50 %" in md
    assert "force on the hand: reached the maximum 10 N without falling below 50 %" in md
    # the default force list gives way to the sweep: columns 0, 5, 10 N (and no 15 N)
    assert sorted({r["force"] for r in res["rows"]}) == [0.0, 5.0, 10.0]

    # half-success magnitudes: hsac 0.25 / 0.2 (interpolated), sac 0.15; force censored above 10 N
    summary = {(s["algo"], s["dimension"]): s for s in _csv(tmp_path / "out" / "robustness_summary.csv")}
    assert list(_csv(tmp_path / "out" / "robustness_summary.csv")[0]) == SUMMARY_COLUMNS
    mean, ci = mean_ci([0.25, 0.2])
    assert float(summary[("hsac", "noise")]["half_mean"]) == pytest.approx(mean)
    assert float(summary[("hsac", "noise")]["half_ci95"]) == pytest.approx(ci)
    assert float(summary[("sac", "noise")]["half_mean"]) == pytest.approx(0.15)
    assert summary[("sac", "force-hand")]["n_censored"] == "2" and summary[("sac", "force-hand")]["lower_bound"] == "True"
    assert "> 10 (2/2 censored)" in md and "| algorithm | force on the hand (N) | sensor-noise std |" in md

    # the files: the old columns first and unchanged, the new ones after; a figure per dimension, linked in the md
    header = list(_csv(tmp_path / "out" / "robustness_runs.csv")[0])
    assert header == OLD_RUN_COLUMNS + ["body", "mode", "manager", "dimension", "magnitude", "final_success_rate",
                                        "directions"]  # fmt: skip
    for r in _csv(tmp_path / "out" / "robustness_runs.csv"):
        assert float(r["final_success_rate"]) == pytest.approx(float(r["success_rate"]) / 2)
    for a in _csv(tmp_path / "out" / "robustness.csv"):
        assert float(a["final_success_mean"]) == pytest.approx(float(a["success_mean"]) / 2)
        assert float(a["final_success_ci95"]) == pytest.approx(float(a["success_ci95"]) / 2)
    noise_rows = [r for r in _csv(tmp_path / "out" / "robustness_runs.csv") if r["dimension"] == "noise"]
    assert {r["magnitude"] for r in noise_rows} == {"0.1", "0.2", "0.3"} and {r["body"] for r in noise_rows} == {"hand"}
    for dim in ("noise", "force-hand"):
        assert (tmp_path / "out" / f"robustness_{dim}.png").stat().st_size > 5_000 and f"(robustness_{dim}.png)" in md

    # a lower fraction sweeps on; the levels measured before come from each run's robustness.json
    calls.clear()
    res = rob.robustness([root], tmp_path / "out2", forces=[0], until_below=0.2, noise_step=0.1, max_noise=0.5, episodes=4)
    assert sorted({n for _, n, _ in calls}) == [0.4]  # hsac: 0.325 at 0.3, 0.1 at 0.4 < 0.2
    assert "|noise=0.4" in "".join(json.loads((root / "hsac_0" / "robustness.json").read_text()))
    # without --until-below the grid is swept to its end
    calls.clear()
    res = rob.robustness([root], tmp_path / "out3", noise_step=0.25, max_noise=0.5, forces=[0], episodes=4)
    assert sorted({n for _, n, _ in calls}) == [0.25, 0.5] and "swept 0–0.5 std (no --until-below)" in res["markdown"]


def test_a_perturbation_checks_its_directions_and_has_one_unperturbed_column():
    from sb3_hier.experiments.perturbations import Perturbation, columns

    with pytest.raises(ValueError, match="--push-directions 'up': expected any and/or horizontal"):
        Perturbation(force=5.0, directions="up")
    assert Perturbation(force=0.0, directions="horizontal") == Perturbation()  # nothing pushed: no direction to draw
    cells = columns([0, 5], push_bodies=["hand", "object"], push_directions=["any", "horizontal"])
    assert [c.label for c in cells] == ["0 N", "5 N", "5 N (horizontal)", "5 N (object)", "5 N (object, horizontal)"]
    assert [c.force_kwargs() for c in cells[1:]] == [None, {"directions": "horizontal"}, {"body": "object"},
                                                      {"body": "object", "directions": "horizontal"}]  # fmt: skip
    assert all(Perturbation.from_row(c.fields()) == c for c in cells)  # the CSV row reads back as its column


def test_horizontal_pushes_are_their_own_columns_sweep_and_cache_keys(fake_runs, tmp_path, monkeypatch):
    root, _ = fake_runs
    seen = []

    def fake_evaluate(run_dir, episodes, forces, noise, friction, seed, deterministic, env_kwargs, model, force_kwargs,
                      manager, manager_deterministic):  # fmt: skip
        seen.append(force_kwargs)
        harm = 40.0 if (force_kwargs or {}).get("directions") == "horizontal" else 10.0  # in-plane pushes hurt less
        return [{"force": f, "noise": noise, "friction": "", "deterministic": deterministic, "episodes": episodes,
                 "success_rate": max(0, 1 - f / harm), "final_success_rate": 0.0, "mean_return": 1 - f / harm,
                 "mean_length": 10.0} for f in forces]  # fmt: skip

    monkeypatch.setattr(rob, "evaluate", fake_evaluate)
    out = tmp_path / "out"
    res = rob.robustness([root], out, force_step=5, max_force=10, push_directions=["any", "horizontal"], episodes=2)
    assert {None if k is None else tuple(k.items()) for k in seen} == {None, (("directions", "horizontal"),)}
    labels = {r["perturbation"]: r for r in res["rows"] if r["algo"] == "sac" and r["seed"] == 0}
    assert list(labels) == ["0 N", "5 N", "10 N", "5 N (horizontal)", "10 N (horizontal)"]
    assert labels["10 N (horizontal)"]["dimension"] == "force-hand|horizontal" and labels["10 N"]["dimension"] == "force-hand"
    assert labels["10 N (horizontal)"]["success_rate"] == pytest.approx(0.75) and labels["10 N"]["success_rate"] == 0.0
    keys = set(json.loads((root / "sac_0" / "robustness.json").read_text()))
    assert {"force=10.0|episodes=2|seed=10000|deterministic=True|directions=horizontal",
            "force=10.0|episodes=2|seed=10000|deterministic=True"} <= keys  # fmt: skip
    summary = {(s["algo"], s["dimension"]): s for s in _csv(out / "robustness_summary.csv")}
    assert float(summary[("sac", "force-hand")]["half_mean"]) == pytest.approx(5.0)  # 0.5 at 5 N: half reached
    assert summary[("sac", "force-hand|horizontal")]["lower_bound"] == "True"  # 0.75 at 10 N: censored
    assert {r["directions"] for r in _csv(out / "robustness_runs.csv") if r["dimension"] == "force-hand|horizontal"} == {
        "horizontal"
    }
    assert "horizontal force on the hand (N)" in res["markdown"] and "F N (horizontal)" in res["markdown"]
    assert (out / "robustness_force-hand_horizontal.png").stat().st_size > 5_000
    # a second call measures nothing: every horizontal cell comes from the runs' robustness.json
    seen.clear()
    rob.robustness([root], tmp_path / "again", force_step=5, max_force=10, push_directions=["horizontal"], episodes=2)
    assert seen == []
    with pytest.raises(ValueError, match=r"--push-directions '\(none\)': expected any and/or horizontal"):
        rob.robustness([root], tmp_path / "none", push_directions=[], episodes=2)
    assert not (tmp_path / "none").exists()


def test_cli_argument_errors_name_the_argument(fake_runs, tmp_path, capsys):
    root, calls = fake_runs
    for extra, message in [
        (["--modes", "greedy"], "--modes 'greedy': expected deterministic and/or stochastic"),
        (["--manager", "replan", "hold"], "--manager 'hold': expected replan and/or frozen"),
        (["--stochastic", "--modes", "deterministic"], "--stochastic is short for --modes stochastic"),
        (["--until-below", "1.5", "--noise-step", "1", "--max-noise", "2"], "--until-below 1.5: must be a success fraction"),
        (["--until-below", "0"], "--until-below 0.0: must be a success fraction in (0, 1)"),
        (["--until-below", "0.5"], "--until-below 0.5: needs a sweep to stop"),
        (["--force-step", "0", "--max-force", "10"], "--force-step 0.0: must be a finite number > 0 (N)"),
        (["--noise-step", "-0.1", "--max-noise", "1"], "--noise-step -0.1: must be a finite number > 0 (std)"),
        (["--force-step", "5", "--max-force", "2"], "--max-force 2: must be >= --force-step 5"),
        (["--force-step", "5"], "--force-step needs --max-force"),
        (["--push-body", "a|b"], "--push-body 'a|b': expected hand, object or a MuJoCo body name"),
        (["--push-directions", "up"], "--push-directions 'up': expected any and/or horizontal"),
        (["--push-body", "object"], "--push-body 'object': sb3_hier/PointMass-v0: PointMassEnv exposes no `sim`"),
    ]:  # fmt: skip
        with pytest.raises(SystemExit) as e:
            main(["robustness", str(root), "--out", str(tmp_path / "bad"), *extra])
        assert e.value.code == 2
        assert message in capsys.readouterr().err, extra
    assert not calls and not (tmp_path / "bad").exists()  # refused before anything was evaluated or written


def test_plot_robustness_reads_an_old_csv_and_draws_every_dimension(tmp_path):
    old = [{"env": "e", "algo": a, "perturbation": f"{f:g} N", "force": f, "n_seeds": 2, "success_mean": s,
            "success_ci95": 0.1, "return_mean": 0.0, "return_ci95": 0.0}
           for a in ("sac", "expert") for f, s in ((0.0, 1.0), (5.0, 0.6), (10.0, 0.2))]  # fmt: skip
    assert plot_robustness(old, tmp_path / "old.png").stat().st_size > 5_000
    with pytest.raises(ValueError, match=r"dimensions=\['noise'\]: none in the rows; they have \['force-hand'\]"):
        plot_robustness(old, tmp_path / "none.png", ["noise"])


def test_friction_half_success_follows_the_reduction_only():
    def row(friction, success):
        low, high = (float(x) for x in friction.split("-"))
        dim = "none" if friction == "1-1" else "friction"
        return {"env": "e", "algo": "sac", "seed": 0, "run": "r0", "dimension": dim, "friction": friction,
                "magnitude": max(1 - low, high - 1, 0.0), "success_rate": success}  # fmt: skip

    # x 2 (deviation 1.0) fails, the reductions hold above half down to x 0.02 (deviation 0.98)
    rows = [row("1-1", 1.0), row("0.5-0.5", 0.9), row("0.1-0.1", 0.8), row("0.02-0.02", 0.6), row("2-2", 0.3),
            row("0.5-1.5", 0.1)]  # fmt: skip
    (half,) = half_success_runs(rows)
    assert (half["half_magnitude"], half["status"], half["unit"]) == (pytest.approx(0.98), "censored", "1 - scale")
    rows[3] = row("0.02-0.02", 0.3)  # now x 0.02 halves it: between 0.9 (0.8) and 0.98 (0.3)
    assert half_success_runs(rows)[0]["half_magnitude"] == pytest.approx(0.9 + 0.08 * 0.3 / 0.5)
    assert half_success_runs([row("1-1", 1.0), row("2-2", 0.1)]) == []  # only raised: nothing to report


def test_plot_robustness_puts_friction_on_its_scale_and_a_range_over_its_span(tmp_path):
    from sb3_hier.experiments.plot import _robustness_curves

    rows = [{"env": "e", "algo": a, "force": 0.0, "noise": 0.0, "friction": f, "n_seeds": 3, "success_mean": s,
             "success_ci95": 0.05} for a in ("sac", "expert")
            for f, s in (("", 0.9), ("0.02-0.02", 0.5), ("2.0-2.0", 0.8), ("0.5-1.5", 0.85))]  # fmt: skip
    curves = _robustness_curves(rows)
    assert list(curves) == [("e", "friction")]
    sac = sorted(curves[("e", "friction")][("sac", "deterministic", "replan")])
    # x 0.02 and x 2 lie at opposite ends, not next to each other as their deviations from 1 (0.98, 1.0) would put them
    middle = pytest.approx(np.sqrt(0.75))
    assert [(x, m, span) for x, m, _, _, span in sac] == [
        (0.02, 50.0, None), (middle, 85.0, (0.5, 1.5)), (1.0, 90.0, None), (2.0, 80.0, None)]  # fmt: skip
    assert plot_robustness(rows, tmp_path / "friction.png").stat().st_size > 5_000


# ---- a push on the task's object, on the real robosuite Lift ---------------------------------------------------------


def test_push_body_object_pushes_the_cube_and_not_the_hand():
    env = PandaEnv("Lift", horizon=20)
    try:
        pushed = ForceDisturbance(env, 5.0, probability=1.0, duration=3, body="object")
        assert pushed.body == "cube_main" == env.object_body
        pushed.reset(seed=0)
        cube, hand = (env.sim.model.body_name2id(b) for b in ("cube_main", HAND_BODY))
        start = np.array(env.sim.data.xpos[cube])
        for step in range(3):
            _, _, _, _, info = pushed.step(np.zeros(8, dtype=np.float32))
            assert np.linalg.norm(info["applied_force"]) == pytest.approx(5.0)
            if step < 2:  # still pushing: the force sits on the cube's body, none on the hand's
                np.testing.assert_allclose(env.sim.data.xfrc_applied[cube, :3], info["applied_force"])
                assert not env.sim.data.xfrc_applied[hand].any()
        assert not env.sim.data.xfrc_applied.any()  # cleared after the push's last step
        assert np.linalg.norm(np.array(env.sim.data.xpos[cube]) - start) > 1e-3  # 5 N on a small cube moves it
    finally:
        env.close()


def test_robustness_pushes_the_object_on_a_lift_run(tmp_path):
    run = tmp_path / "sac"
    train("sac", "sb3_hier/PandaLift-v0", run, timesteps=20, hparams=["policy_kwargs=dict(net_arch=[16])",
          "learning_starts=10", "batch_size=8"], env_kwargs={"controller": "OSC_POSITION", "horizon": 30}, eval_freq=0,
          eval_episodes=1)  # fmt: skip
    res = rob.robustness([run], tmp_path / "rob", forces=[0, 10], push_bodies=["hand", "object"], episodes=1)
    cells = {r["perturbation"]: r for r in res["rows"]}
    assert list(cells) == ["0 N", "10 N", "10 N (object)"] and cells["10 N (object)"]["body"] == "object"
    assert cells["10 N (object)"]["dimension"] == "force-object" and cells["10 N"]["dimension"] == "force-hand"
    # the object is pushed, not the hand: another episode than with the hand pushed, and than without a push
    returns = [cells[k]["mean_return"] for k in cells]
    assert len({round(r, 9) for r in returns}) == 3, returns
    keys = set(json.loads((run / "robustness.json").read_text()))
    assert "force=10.0|episodes=1|seed=10000|deterministic=True|body=object" in keys
    assert "force=10.0|episodes=1|seed=10000|deterministic=True" in keys  # the hand's key as before
    assert "| algorithm | 0 N | 10 N | 10 N (object) |" in res["markdown"]
    assert {r["body"] for r in _csv(tmp_path / "rob" / "robustness.csv")} == {"hand", "object"}
    with pytest.raises(ValueError, match=r"--push-body 'nose': no such body.*'hand', 'object'.*cube_main"):
        rob.robustness([run], tmp_path / "bad", push_bodies=["nose"], episodes=1)


def test_push_body_resolution_and_its_errors():
    reach = PandaEnv("Reach", horizon=5)
    try:
        assert resolve_push_body(reach, "hand") == HAND_BODY and resolve_push_body(reach, "table") == "table"
        with pytest.raises(ValueError, match=r"--push-body 'object': task 'Reach' has no manipulated object.*'hand'"):
            resolve_push_body(reach, "object", argument="--push-body")
        with pytest.raises(ValueError, match=r"body='nose': no such body.*'hand', 'object'.*robot0_right_hand"):
            ForceDisturbance(reach, 5.0, body="nose")
    finally:
        reach.close()


# ---- the frozen manager and the action modes, on a tiny HierarchicalSAC -----------------------------------------------


@pytest.fixture(scope="module")
def umaze_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("umaze")
    hparams = [*TINY, "manager_kwargs.batch_size=8", f"manager_period={C}"]
    train("hsac", UMAZE, root / "hsac_0", timesteps=300, hparams=hparams, env_kwargs={"horizon": HORIZON}, eval_freq=0,
          eval_episodes=1)  # fmt: skip
    train("sac", UMAZE, root / "sac_0", timesteps=60, hparams=TINY, env_kwargs={"horizon": HORIZON}, eval_freq=0,
          eval_episodes=1)  # fmt: skip
    train("ddpg", UMAZE, root / "ddpg_0", timesteps=60, hparams=TINY, env_kwargs={"horizon": HORIZON}, eval_freq=0,
          eval_episodes=1)  # fmt: skip
    return root


def _model_with_spied_manager(run, monkeypatch):
    """The run's model, and the list each of its manager's decisions appends ``(batch size, deterministic)`` to."""
    model, _ = load_model(run)
    decisions = []
    own = model.policy.manager_goal

    def spy(obs, deterministic=False):
        decisions.append((obs.shape[0], deterministic))
        return own(obs, deterministic)

    monkeypatch.setattr(model.policy, "manager_goal", spy)
    return model, decisions


def test_frozen_manager_keeps_the_first_goal_as_the_ablation_does(umaze_runs, monkeypatch):
    run = umaze_runs / "hsac_0"
    model, decisions = _model_with_spied_manager(run, monkeypatch)
    episodes = 2
    rows = rob.evaluate_runs([run], forces=[0], episodes=episodes, managers=("replan", "frozen"), models={run: model},
                             use_cache=False)  # fmt: skip
    by_manager = {r["manager"]: r for r in rows}
    # replan: a manager decision every C steps; frozen: the manager is asked once per episode, then its target is held
    assert len(decisions) == episodes * (HORIZON // C) + episodes
    env = gym.make(UMAZE, horizon=HORIZON)
    ablation = {r["mode"]: r for r in manager_ablation(model, env, episodes, modes=("manager", "held"))}
    env.close()
    assert by_manager["frozen"]["mean_return"] == pytest.approx(ablation["held"]["mean_return"])
    assert by_manager["replan"]["mean_return"] == pytest.approx(ablation["manager"]["mean_return"])
    assert by_manager["frozen"]["mean_return"] != pytest.approx(by_manager["replan"]["mean_return"])


def test_stochastic_worker_mode_samples_the_worker_under_deterministic_subgoals(umaze_runs, monkeypatch):
    # the paper's compliance argument is about the worker: its sampling must be measured apart from sampled sub-goals
    run = umaze_runs / "hsac_0"
    model, decisions = _model_with_spied_manager(run, monkeypatch)
    rows = {}
    for mode in ("stochastic-worker", "deterministic", "stochastic"):
        decisions.clear()
        (rows[mode],) = rob.evaluate_runs([run], forces=[0], episodes=2, modes=(mode,), models={run: model}, use_cache=False)
        rows[mode]["manager_modes"] = {deterministic for _, deterministic in decisions}
    assert rows["stochastic-worker"]["manager_modes"] == {True} == rows["deterministic"]["manager_modes"]
    assert rows["stochastic"]["manager_modes"] == {False}
    # the same deterministic sub-goal policy, a sampling worker: the episodes differ from the deterministic ones
    assert rows["stochastic-worker"]["mean_return"] != pytest.approx(rows["deterministic"]["mean_return"])
    assert rows["stochastic-worker"]["mode"] == "stochastic-worker"


def test_every_action_mode_and_manager_setting_has_a_line_style_of_its_own():
    # a setting without one would fall back to the deterministic line and read as it in the figure
    from sb3_hier.experiments.plot import _SETTING_STYLES

    settings = [(m, g) for m in ACTION_MODES for g in MANAGER_SETTINGS]
    assert set(_SETTING_STYLES) == set(settings)
    assert len({str(_SETTING_STYLES[s]) for s in settings}) == len(settings)


def test_a_flat_run_refuses_a_deterministic_manager_by_name(umaze_runs):
    from sb3_hier.experiments.evaluate import evaluate

    with pytest.raises(TypeError, match=r"manager_deterministic=True: SAC has no manager"):
        evaluate(umaze_runs / "sac_0", episodes=1, forces=[0], deterministic=False, manager_deterministic=True)


@pytest.mark.parametrize("algo, evaluated", [
    ("hsac", ("deterministic", "stochastic", "stochastic-worker")),
    ("hddpg", ("deterministic", "stochastic", "deterministic")),  # its manager samples, its DDPG worker does not
    ("sac", ("deterministic", "stochastic", "stochastic")),  # a flat policy is its own worker
    ("ddpg", ("deterministic", "deterministic", "deterministic")),
])  # fmt: skip
def test_each_algorithm_is_evaluated_in_the_modes_its_policy_has(algo, evaluated):
    from sb3_hier.experiments.robustness import _own_setting

    asked = ("deterministic", "stochastic", "stochastic-worker")
    assert tuple(_own_setting((m, "replan"), algo)[0] for m in asked) == evaluated


def test_stochastic_worker_mode_is_stochastic_for_flat_runs_and_cached_apart(umaze_runs, tmp_path):
    argv = ["robustness", str(umaze_runs), "--force", "0", "--episodes", "2", "--modes", "stochastic", "stochastic-worker",
            "--expert", "--out", str(tmp_path / "rob")]  # fmt: skip
    assert main(argv) == 0
    rows = _csv(tmp_path / "rob" / "robustness_runs.csv")
    settings = {(r["algo"], r["mode"]) for r in rows if r["algo"] != "expert"}
    # SAC's policy is its worker: one sampled row, not a duplicate labelled by a manager it does not have
    assert settings == {("hsac", "stochastic"), ("hsac", "stochastic-worker"), ("sac", "stochastic"),
                        ("ddpg", "deterministic")}  # fmt: skip
    keys = set(json.loads((umaze_runs / "hsac_0" / "robustness.json").read_text()))
    assert "force=0.0|episodes=2|seed=10000|deterministic=False|manager_deterministic=True" in keys
    assert "force=0.0|episodes=2|seed=10000|deterministic=False" in keys
    md = (tmp_path / "rob" / "robustness.md").read_text()
    assert "| hsac (stochastic worker) |" in md and "| sac (stochastic) |" in md
    assert "the (stochastic) and (stochastic worker) rows sample their actions" in md


def test_modes_and_managers_give_rows_flat_runs_only_replan_ddpg_only_deterministic(umaze_runs, tmp_path, capsys):
    argv = ["robustness", str(umaze_runs), "--force", "0", "--episodes", "2", "--modes", "deterministic", "stochastic",
            "--manager", "replan", "frozen", "--out", str(tmp_path / "rob")]  # fmt: skip
    assert main(argv) == 0
    rows = _csv(tmp_path / "rob" / "robustness_runs.csv")
    settings = {(r["algo"], r["mode"], r["manager"]) for r in rows}
    # DDPG's policy does not sample: its stochastic cell would repeat the deterministic one, so it has none
    assert settings == {("hsac", m, g) for m in ("deterministic", "stochastic") for g in ("replan", "frozen")} | {
        ("sac", "deterministic", "replan"), ("sac", "stochastic", "replan"), ("ddpg", "deterministic", "replan")}  # fmt: skip
    agg = _csv(tmp_path / "rob" / "robustness.csv")
    assert len(agg) == 7 and all(a["n_seeds"] == "1" for a in agg)
    hsac = {(r["mode"], r["manager"]): float(r["mean_return"]) for r in rows if r["algo"] == "hsac"}
    model, _ = load_model(umaze_runs / "hsac_0")
    env = gym.make(UMAZE, horizon=HORIZON)
    direct = evaluate_success(model, env, 2)
    env.close()
    assert hsac[("deterministic", "replan")] == pytest.approx(direct["mean_return"])
    det = next(r for r in rows if (r["algo"], r["mode"], r["manager"]) == ("hsac", "deterministic", "replan"))
    assert float(det["final_success_rate"]) == pytest.approx(direct["final_success_rate"])
    assert hsac[("stochastic", "replan")] != pytest.approx(hsac[("deterministic", "replan")])
    md = (tmp_path / "rob" / "robustness.md").read_text()
    for label in ("hsac", "hsac (frozen manager)", "hsac (stochastic)", "hsac (stochastic, frozen manager)", "sac"):
        assert f"| {label} |" in md
    keys = set(json.loads((umaze_runs / "hsac_0" / "robustness.json").read_text()))
    assert "force=0.0|episodes=2|seed=10000|deterministic=False|manager=frozen" in keys
    assert "force=0.0|episodes=2|seed=10000|deterministic=True" in keys
    assert not any("manager" in k for k in json.loads((umaze_runs / "sac_0" / "robustness.json").read_text()))


def test_evaluate_mode_reaches_the_evaluation_and_names_its_rows(umaze_runs, tmp_path, monkeypatch, capsys):
    import sb3_hier.experiments.evaluate as ev
    from sb3_hier.__main__ import build_parser

    asked = []

    def spy(model, env, n_episodes, seed, deterministic, manager_deterministic=None):
        asked.append((deterministic, manager_deterministic))
        return evaluate_success(model, env, n_episodes, seed=seed, deterministic=deterministic,
                                manager_deterministic=manager_deterministic)  # fmt: skip

    monkeypatch.setattr(ev, "evaluate_success", spy)
    run = str(umaze_runs / "hsac_0")
    expected = {"deterministic": (True, None), "stochastic": (False, None), "stochastic-worker": (False, True)}
    for mode, flags in expected.items():
        asked.clear()
        out = tmp_path / f"{mode}.csv"
        assert main(["evaluate", run, "--episodes", "1", "--mode", mode, "--out", str(out)]) == 0
        assert asked == [flags]
        assert _csv(out)[0]["mode"] == mode
    asked.clear()
    assert main(["evaluate", run, "--episodes", "1", "--stochastic"]) == 0
    assert asked == [expected["stochastic"]]
    # the parser offers exactly the sweeps' action modes
    (verbs,) = [a for a in build_parser()._actions if isinstance(a.choices, dict) and "evaluate" in a.choices]
    evaluate_parser = verbs.choices["evaluate"]
    (mode_action,) = [a for a in evaluate_parser._actions if a.dest == "mode"]
    assert tuple(mode_action.choices) == ev.ACTION_MODES


@pytest.mark.parametrize("argv, message", [
    (["hsac_0", "--stochastic", "--mode", "stochastic-worker"], "--stochastic is short for --mode stochastic"),
    (["sac_0", "--mode", "stochastic-worker"], "a flat policy is its own worker: use --mode stochastic"),
    (["hsac_0", "--manager-ablation", "--mode", "stochastic-worker"], "drop --mode or pick one of those"),
])  # fmt: skip
def test_evaluate_mode_refuses_what_it_cannot_run_by_name(umaze_runs, capsys, argv, message):
    with pytest.raises(SystemExit):
        main(["evaluate", str(umaze_runs / argv[0]), "--episodes", "1", *argv[1:]])
    assert message in capsys.readouterr().err


def test_action_mode_names_the_flags_action_flags_gives():
    from sb3_hier.experiments.evaluate import action_mode

    for mode in ACTION_MODES:
        assert action_mode(*action_flags(mode)) == mode
    assert action_mode(True, False) == "stochastic-manager"
    assert (action_mode(True, True), action_mode(False, False)) == ("deterministic", "stochastic")
    with pytest.raises(ValueError, match="mode='sampled': expected one of deterministic, stochastic, stochastic-worker"):
        action_flags("sampled")


def test_manager_ablation_takes_its_action_mode_from_mode_or_stochastic(umaze_runs, monkeypatch):
    import sb3_hier.experiments.evaluate as ev

    asked = []
    own = ev.evaluate_manager_ablation

    def spy(*args, deterministic=True, **kwargs):
        asked.append(deterministic)
        return own(*args, deterministic=deterministic, **kwargs)

    monkeypatch.setattr(ev, "evaluate_manager_ablation", spy)
    run = str(umaze_runs / "hsac_0")
    for flags in (["--mode", "deterministic"], ["--mode", "stochastic"], ["--stochastic"], []):
        assert main(["evaluate", run, "--manager-ablation", "--episodes", "1", *flags]) == 0
    assert asked == [True, False, False, True]
