"""``sb3-hier robustness``: the seed's Table 2 — success % per algorithm and perturbation, mean and 95 % CI over seeds —
and robustness curves to the breaking point (docs/experiments.md).

Columns (:class:`~sb3_hier.experiments.perturbations.Perturbation`): each force level (``ForceDisturbance``, N) on
each push body (the hand, the task's object, a named MuJoCo body) and direction set (any, horizontal), then each
sensor-noise std (``SensorNoise`` on every observation entry) and friction scale range (``FrictionRandomization``),
the last two at 0 N. Rows: each algorithm per action mode and, for hierarchical runs, manager setting (``replan``, or
``frozen``: the episode's first target s + g held, :class:`~sb3_hier.common.ablation.AblatedManager`); with
``expert=True`` also the scripted policy (:class:`~sb3_hier.envs.experts.ScriptedExpert`) on the env kwargs of each
env's first run. Every cell uses the same seeded episodes. Per-run results are cached in the run folder
(``robustness.json``; a force-only column on the hand with a re-planning manager keeps the key
``force=F|episodes=E|seed=S|deterministic=D``), the expert's in the output folder (``robustness_expert.json``), so
re-running only evaluates what is missing. Sweeps, half-success magnitudes, their files and the figures:
:mod:`sb3_hier.experiments.robustness_curves`.

Outputs: ``robustness_runs.csv`` (:data:`RUN_COLUMNS`), ``robustness.csv`` (:data:`AGG_COLUMNS`),
``robustness_summary_runs.csv``, ``robustness_summary.csv``, ``robustness_<dimension>.png`` and ``robustness.md``.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sb3_hier.common.evaluation import evaluate_success
from sb3_hier.envs.wrappers import PUSH_DIRECTIONS
from sb3_hier.experiments import config as cfg
from sb3_hier.experiments.common import find_runs, make_env, mean_ci, read_run, write_text_atomic
from sb3_hier.experiments.evaluate import evaluate, load_model, run_info, write_rows
from sb3_hier.experiments.perturbations import (
    HAND,
    Perturbation,
    check_body,
    check_directions,
    check_managers,
    check_modes,
    columns,
    parse_friction,
)
from sb3_hier.experiments.robustness_curves import (
    ACTION_MODES,
    EXPERT,
    MANAGER_SETTINGS,
    SweepStop,
    action_flags,
    check_sweeps,
    parse_force_dimension,
    setting_label,
    setting_order,
    sweep_all,
    write_curves,
)

CACHE_FILE = "robustness.json"
#: the scripted expert's cells, in the output folder
EXPERT_CACHE_FILE = "robustness_expert.json"
#: entry of ``robustness.json`` naming the model its cells were measured on
MODEL_KEY = "model"
#: new columns are appended, so that readers of the older files keep working
_SETTING_COLUMNS = ["body", "mode", "manager", "dimension", "magnitude"]
# success at the last step ("final"), then the push directions come last, so that files written before them read the same
AGG_COLUMNS = ["env", "algo", "perturbation", "force", "noise", "friction", "n_seeds",
               "success_mean", "success_ci95", "return_mean", "return_ci95", *_SETTING_COLUMNS,
               "final_success_mean", "final_success_ci95", "directions"]  # fmt: skip
RUN_COLUMNS = ["env", "algo", "seed", "run", "perturbation", "force", "noise", "friction",
               "success_rate", "mean_return", "mean_length", "episodes", *_SETTING_COLUMNS,
               "final_success_rate", "directions"]  # fmt: skip

#: how a run acts in an evaluation: (action mode, manager setting)
Setting = tuple[str, str]


def _is_hierarchical(algo: str) -> bool:
    from sb3_hier.common.hierarchy import HierarchicalOffPolicyAlgorithm

    return issubclass(cfg.ALGOS.get(algo, object), HierarchicalOffPolicyAlgorithm)


def _acts_deterministically(algo: str) -> bool:
    """Whether the algorithm's policy ignores ``deterministic=False`` (SB3's DDPG/TD3 act without sampling), so a
    stochastic cell would repeat the deterministic one."""
    from stable_baselines3 import TD3

    return issubclass(cfg.ALGOS.get(algo, object), TD3)


class _Evaluator:
    """Per-run cells, read from and added to each run's ``robustness.json``; loaded models and results are kept
    across calls, so that a sweep evaluating level by level loads each model once (and, with env kwargs, when the
    cache is neither read nor written, measures no cell twice)."""

    def __init__(self, episodes: int, seed: int, env_kwargs: dict[str, Any] | None, use_cache: bool, verbose: bool,
                 models: Mapping[str | Path, Any] | None = None) -> None:  # fmt: skip
        self.episodes, self.seed, self.env_kwargs = episodes, seed, env_kwargs
        self.use_cache, self.verbose = use_cache and not env_kwargs, verbose
        self.models = {Path(k): v for k, v in (models or {}).items()}
        self.caches: dict[Path, dict[str, Any]] = {}
        self.stale: set[Path] = set()  # caches whose model entry changed: written even when nothing is missing

    def _cache(self, run_dir: Path, meta: dict[str, Any]) -> dict[str, Any]:
        if run_dir not in self.caches:
            path = run_dir / CACHE_FILE
            loaded: dict[str, Any] = json.loads(path.read_text()) if self.use_cache and path.is_file() else {}
            cache = dict(loaded)
            # The cells hold for one model: a run trained further since (a resumed or extended run) starts afresh.
            # Caches written before this field existed carry no step count and are kept.
            trained = meta.get("num_timesteps")
            if cache.get(MODEL_KEY, {}).get("num_timesteps", trained) != trained:
                cache = {}
            cache[MODEL_KEY] = {"num_timesteps": trained}
            if loaded.get(MODEL_KEY) != cache[MODEL_KEY]:
                self.stale.add(run_dir)
            self.caches[run_dir] = cache
        return self.caches[run_dir]

    def _measure(self, run_dir: Path, missing: list[tuple[Perturbation, Setting]], cache: dict[str, Any]) -> None:
        if run_dir not in self.models:
            self.models[run_dir] = load_model(run_dir)[0]
        groups: dict[tuple[Any, ...], list[Perturbation]] = defaultdict(list)
        for c, (mode, manager) in missing:  # one env per wrapper set and setting, every force level on it
            groups[(c.noise, c.friction, c.body, c.directions, mode, manager)].append(c)
        for (noise, friction, _, _, mode, manager), group in groups.items():
            deterministic, manager_deterministic = action_flags(mode)
            new = evaluate(run_dir, episodes=self.episodes, forces=[c.force for c in group], noise=noise, friction=friction,
                           seed=self.seed, deterministic=deterministic, env_kwargs=self.env_kwargs,
                           model=self.models[run_dir], force_kwargs=group[0].force_kwargs(),
                           manager=manager, manager_deterministic=manager_deterministic)  # fmt: skip
            for c, r in zip(group, new):
                cache[self._key(c, (mode, manager))] = r

    def _key(self, cell: Perturbation, setting: Setting) -> str:
        """The cache key of ``cell`` evaluated in ``setting``, the one key :meth:`rows` looks up and :meth:`_measure`
        writes."""
        deterministic, manager_deterministic = action_flags(setting[0])
        return cell.key(self.episodes, self.seed, deterministic, setting[1], manager_deterministic)

    def rows(self, runs: Sequence[str | Path], cells: Sequence[Perturbation], settings: Sequence[Setting]) -> list[dict]:
        """Rows with :data:`RUN_COLUMNS` of every run under ``runs``, in every cell and setting (flat runs: only the
        ``replan`` settings, they have no manager to freeze, and ``stochastic`` for ``stochastic-worker``, their
        policy is the worker; DDPG/TD3 runs: only the deterministic ones, their policy does not sample; HDDPG:
        ``deterministic`` for ``stochastic-worker``, its worker does not sample)."""
        out = []
        for run_dir in find_runs(runs):
            meta = read_run(run_dir)
            cache = self._cache(run_dir, meta)
            own = list(dict.fromkeys(_own_setting(s, meta["algo"]) for s in settings))
            keys = {(c, s): self._key(c, s) for s in own for c in cells}
            missing = [cs for cs, k in keys.items() if k not in cache]
            if missing:
                self._measure(run_dir, missing, cache)
            if self.use_cache and (missing or run_dir in self.stale):
                write_text_atomic(run_dir / CACHE_FILE, json.dumps(cache, indent=2))
                self.stale.discard(run_dir)
            for (c, (mode, manager)), k in keys.items():
                r = cache[k]
                out.append({"env": meta["env"], "algo": meta["algo"], "seed": meta["seed"], "run": str(run_dir), **r,
                            **c.fields(), "mode": mode, "manager": manager})  # fmt: skip
                if self.verbose:
                    name = setting_label(meta["algo"], mode, manager)
                    print(f"{name:>6} seed {meta['seed']} {c.label:>16}: success {r['success_rate']:.2f}", flush=True)
        return out


def _own_setting(setting: Setting, algo: str) -> Setting:
    """The setting a run of ``algo`` is evaluated in when a table asks for ``setting`` (see :meth:`_Evaluator.rows`)."""
    from sb3_hier.hddpg import HierarchicalDDPG

    mode, manager = setting
    hierarchical, deterministic_worker = _is_hierarchical(algo), issubclass(cfg.ALGOS.get(algo, object), HierarchicalDDPG)
    if _acts_deterministically(algo) or (mode == "stochastic-worker" and deterministic_worker):
        mode = ACTION_MODES[0]  # nothing samples: DDPG, and HDDPG's worker under a deterministic manager
    elif not hierarchical and mode == "stochastic-worker":
        mode = "stochastic"  # a flat policy is its own worker
    return mode, manager if hierarchical else MANAGER_SETTINGS[0]


def action_mode_note(modes: Sequence[str]) -> str | None:
    """How the rows act, for a table that has an expert row, from the action modes of its runs' rows: None when every
    run acts deterministically, as the expert does; otherwise which rows sample their actions (all of them, or those
    marked ``(stochastic)`` / ``(stochastic worker)`` beside deterministic ones)."""
    present = set(modes)
    worker = "stochastic-worker" in present
    if present <= {ACTION_MODES[0]}:
        return None
    how = " (a stochastic worker: the worker's actions only, under the manager's deterministic sub-goals)" if worker else ""
    if ACTION_MODES[0] not in present:
        return f"runs act stochastically{how}, the {EXPERT} row is deterministic"
    marks = " and ".join(f"({setting_label('', m).strip(' ()')})" for m in ACTION_MODES[1:] if m in present)
    return f"the {marks} rows sample their actions{how}; the other rows and the {EXPERT} row act deterministically"


def _settings(modes: Sequence[str], managers: Sequence[str]) -> list[Setting]:
    return [(m, g) for m in modes for g in managers]


def evaluate_runs(
    runs: Sequence[str | Path],
    forces: Sequence[float] = (0, 5, 10, 15),
    episodes: int = 10,
    seed: int = 10_000,
    deterministic: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    use_cache: bool = True,
    verbose: bool = False,
    noises: Sequence[float] = (),
    frictions: Sequence[str | Sequence[float]] = (),
    push_bodies: Sequence[str] = (HAND,),
    modes: Sequence[str] | None = None,
    managers: Sequence[str] = (MANAGER_SETTINGS[0],),
    models: Mapping[str | Path, Any] | None = None,
) -> list[dict[str, Any]]:
    """Per-run success in every column (cached in each run folder).

    :param runs: run folders or sweep roots.
    :param forces: ForceDisturbance magnitudes (N).
    :param episodes: episodes per run and column.
    :param seed: seed of the first episode.
    :param deterministic: deterministic actions (when ``modes`` is None).
    :param env_kwargs: env kwargs merged over each run's (the cache is then neither read nor written).
    :param use_cache: reuse and extend ``robustness.json``.
    :param verbose: print progress.
    :param noises: SensorNoise stds, one column each (at 0 N).
    :param frictions: FrictionRandomization scale ranges (``"0.5-1.5"`` or pairs), one column each (at 0 N).
    :param push_bodies: what the forces push: ``"hand"``, ``"object"`` (the task's object) or MuJoCo body names.
    :param modes: action modes, ``"deterministic"`` and/or ``"stochastic"`` (None: as ``deterministic`` says).
    :param managers: ``"replan"`` and/or ``"frozen"`` (hierarchical runs; flat runs are evaluated as ``replan``).
    :param models: already loaded models by run folder (not loaded again).
    :return: rows with ``RUN_COLUMNS``.
    :raises ValueError: on a negative force or std, a malformed friction range, an unknown mode or manager setting.
    """
    cells = columns(forces, noises, frictions, push_bodies)
    settings = _settings(check_modes(modes, deterministic), check_managers(managers))
    return _Evaluator(episodes, seed, env_kwargs, use_cache, verbose, models).rows(runs, cells, settings)


def evaluate_expert_rows(
    env_id: str,
    env_kwargs: dict[str, Any] | None,
    cells: Sequence[Perturbation],
    episodes: int = 10,
    seed: int = 10_000,
    verbose: bool = False,
) -> tuple[list[dict[str, Any]], str | None]:
    """The scripted expert's row: :class:`~sb3_hier.envs.experts.ScriptedExpert` in every column, on the episodes the
    runs see (:func:`~sb3_hier.common.evaluation.evaluate_success`: success at any step, ``seed + k`` for episode k).

    :param env_id: registered env id.
    :param env_kwargs: its constructor kwargs (those of the runs).
    :param cells: the columns.
    :param episodes: episodes per column.
    :param seed: seed of the first episode.
    :param verbose: print progress.
    :return: ``(rows, None)``, or ``([], reason)`` when the expert cannot drive this env (not a Panda env).
    """
    from sb3_hier.envs.experts import ScriptedExpert

    rows = []
    for c in cells:
        env = make_env(env_id, env_kwargs, force=c.force, noise=c.noise, friction=c.friction, force_kwargs=c.force_kwargs())
        try:
            try:
                expert = ScriptedExpert(env)
            except (TypeError, ValueError) as e:
                return [], f"no {EXPERT} row for {env_id}: {e}"
            res = evaluate_success(expert, env, episodes, seed=seed, deterministic=True)
        finally:
            env.close()
        rows.append({"env": env_id, "algo": EXPERT, "seed": "", "run": "ScriptedExpert", **res, **c.fields(),
                     "mode": ACTION_MODES[0], "manager": MANAGER_SETTINGS[0]})  # fmt: skip
        if verbose:
            print(f"{EXPERT:>6} {'':>6} {c.label:>16}: success {res['success_rate']:.2f}", flush=True)
    return rows, None


class _ExpertCache:
    """The scripted expert's cells, kept in the output folder (:data:`EXPERT_CACHE_FILE`, it has no run folder) under
    the env id, its kwargs and the cell's key, so that re-running a sweep measures only what is missing there too.
    Delete the file to measure the expert again (e.g. after changing :mod:`sb3_hier.envs.experts`)."""

    def __init__(self, path: Path, episodes: int, seed: int) -> None:
        self.path, self.episodes, self.seed = path, episodes, seed
        self.cells: dict[str, Any] = json.loads(path.read_text()) if path.is_file() else {}

    def _key(self, env_id: str, env_kwargs: dict[str, Any] | None, cell: Perturbation) -> str:
        kwargs = json.dumps(env_kwargs or {}, sort_keys=True, default=str)
        return f"env={env_id}|kwargs={kwargs}|{cell.key(self.episodes, self.seed, True)}"

    def get(self, env_id: str, env_kwargs: dict[str, Any] | None, cell: Perturbation) -> dict[str, Any] | None:
        return self.cells.get(self._key(env_id, env_kwargs, cell))

    def put(self, env_id: str, env_kwargs: dict[str, Any] | None, cell: Perturbation, row: dict[str, Any]) -> None:
        self.cells[self._key(env_id, env_kwargs, cell)] = row
        self.path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(self.path, json.dumps(self.cells, indent=2))


def _row_setting(row: Mapping[str, Any]) -> Setting:
    return str(row.get("mode") or ACTION_MODES[0]), str(row.get("manager") or MANAGER_SETTINGS[0])


def aggregate(rows: Sequence[dict[str, Any]], confidence: float = 0.95) -> list[dict[str, Any]]:
    """Mean and CI half-width across seeds per (env, algorithm, action mode, manager, column).

    :param rows: per-run rows from :func:`evaluate_runs` (and :func:`evaluate_expert_rows`).
    :param confidence: CI level.
    """
    groups: dict[tuple[str, str, str, str, Perturbation], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["env"], r["algo"], *_row_setting(r), Perturbation.from_row(r))].append(r)
    out = []
    ordered = sorted(groups.items(), key=lambda g: (g[0][0], setting_order(*g[0][1:4]), g[0][4].order))
    for (env, algo, mode, manager, cell), rs in ordered:
        s_mean, s_ci = mean_ci([r["success_rate"] for r in rs], confidence)
        r_mean, r_ci = mean_ci([r["mean_return"] for r in rs], confidence)
        # cells cached before final success was recorded have none: NaN, left out of the mean (blank if all are)
        f_mean, f_ci = mean_ci([r.get("final_success_rate", math.nan) for r in rs], confidence)
        out.append({"env": env, "algo": algo, **cell.fields(), "n_seeds": len(rs), "success_mean": s_mean,
                    "success_ci95": s_ci, "return_mean": r_mean, "return_ci95": r_ci, "mode": mode,
                    "manager": manager, "final_success_mean": "" if math.isnan(f_mean) else f_mean,
                    "final_success_ci95": "" if math.isnan(f_ci) else f_ci})  # fmt: skip
    return out


def markdown_table(agg: Sequence[dict[str, Any]], notes: Sequence[str] = ()) -> str:
    """Table 2 as Markdown: one table per env, a row per algorithm and setting (the expert last), a column per
    perturbation, cells ``mean ± CI`` in % (one seed: no interval).

    :param agg: rows from :func:`aggregate` (force-only rows may lack ``noise``/``friction``/``body``/``mode``).
    :param notes: lines added under the tables (e.g. why there is no expert row).
    """
    parts = []
    for env in sorted({a["env"] for a in agg}):
        rows = [a for a in agg if a["env"] == env]
        cells = sorted({Perturbation.from_row(a) for a in rows}, key=lambda c: c.order)
        settings = sorted({(a["algo"], *_row_setting(a)) for a in rows}, key=lambda k: setting_order(*k))
        n = sorted({a["n_seeds"] for a in rows if a["algo"] != EXPERT})
        over = f"over {'/'.join(map(str, n))} seed{'' if n == [1] else 's'}" if n else "one run"
        lines = [f"**{env}** — success % (mean ± 95 % CI {over})"]
        if any(c.noise or c.friction is not None for c in cells):
            lines += ["", "noise σ: SensorNoise std on every observation entry; friction a-b: FrictionRandomization "
                      "scale range; both at 0 N."]  # fmt: skip
        if any(c.body != HAND for c in cells):
            lines += ["", "F N (object): the force pushes the task's object (Lift, PickPlace: the cube; Stack: cube A) "
                      "instead of the hand; F N (name): that MuJoCo body."]  # fmt: skip
        if any(c.directions != PUSH_DIRECTIONS[0] for c in cells):
            lines += ["", "F N (horizontal): each push's direction is drawn in the world's x-y plane (otherwise: "
                      "uniformly on the sphere)."]  # fmt: skip
        if any(s[2] != MANAGER_SETTINGS[0] for s in settings):
            lines += ["", "frozen manager: the manager decides once, at the episode start; the worker pursues that "
                      "target s + g to the end instead of a new sub-goal every manager period."]  # fmt: skip
        if any(s[0] == EXPERT for s in settings):
            lines += ["", f"{EXPERT}: the scripted policy (ScriptedExpert), deterministic, one run of the same episodes "
                      "(an upper-bound reference, not a trained model)."]  # fmt: skip
        lines += ["", "| algorithm | " + " | ".join(c.label for c in cells) + " |", "|---|" + "---:|" * len(cells)]
        for algo, mode, manager in settings:
            out = []
            for c in cells:
                a = next((a for a in rows if (a["algo"], *_row_setting(a)) == (algo, mode, manager)
                          and Perturbation.from_row(a) == c), None)  # fmt: skip
                if a is None:
                    out.append("–")
                elif a["n_seeds"] < 2:  # one seed gives no interval: a "± 0.0" would claim a certainty there is not
                    out.append(f"{100 * a['success_mean']:.1f} (1 seed)")
                else:
                    out.append(f"{100 * a['success_mean']:.1f} ± {100 * a['success_ci95']:.1f}")
            lines.append(f"| {setting_label(algo, mode, manager)} | " + " | ".join(out) + " |")
        parts.append("\n".join(lines))
    text = "\n\n".join(parts) + "\n"
    if notes:
        text += "\n" + "\n".join(f"Note: {n}" for n in notes) + "\n"
    return text


def _envs_of(run_dirs: Sequence[Path], env_kwargs: dict[str, Any] | None) -> tuple[dict[str, Any], list[str]]:
    """Per env id: the env kwargs of its first run (what the expert and the body check use) and its runs."""
    envs: dict[str, Any] = {}
    notes = []
    for run_dir in run_dirs:
        info = run_info(run_dir)
        kwargs = {**info["env_kwargs"], **(env_kwargs or {})}
        if info["env"] not in envs:
            envs[info["env"]] = (kwargs, [run_dir])
            continue
        envs[info["env"]][1].append(run_dir)
        if kwargs != envs[info["env"]][0]:
            notes.append(f"{info['env']}: {run_dir} has env kwargs {kwargs}, the {EXPERT} row uses "
                         f"{envs[info['env']][0]} (those of the first run)")  # fmt: skip
    return envs, notes


def _check_bodies(envs: Mapping[str, Any], bodies: Sequence[str]) -> None:
    """Resolve every push body on each env before anything is evaluated (a typo fails in seconds, not hours)."""
    from sb3_hier.envs.wrappers import resolve_push_body

    for env_id, (kwargs, _) in envs.items():
        for body in [b for b in bodies if b != HAND]:
            env = make_env(env_id, kwargs)
            try:
                resolve_push_body(env, body, argument="--push-body")
            except TypeError as e:  # no MuJoCo model at all
                raise ValueError(f"--push-body {body!r}: {env_id}: {e}") from None
            finally:
                env.close()


def _unique(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows without repeats (a sweep revisits the 0 N column and the fixed columns on its grid)."""
    seen: dict[tuple[Any, ...], dict[str, Any]] = {}
    for r in rows:
        seen.setdefault((r["env"], r["algo"], r["run"], *_row_setting(r), Perturbation.from_row(r)), r)
    return list(seen.values())


def robustness(
    runs: Sequence[str | Path],
    out: str | Path,
    forces: Sequence[float] | None = None,
    episodes: int = 10,
    seed: int = 10_000,
    deterministic: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    verbose: bool = False,
    noises: Sequence[float] = (),
    frictions: Sequence[str | Sequence[float]] = (),
    expert: bool = False,
    push_bodies: Sequence[str] = (HAND,),
    modes: Sequence[str] | None = None,
    managers: Sequence[str] = (MANAGER_SETTINGS[0],),
    until_below: float | None = None,
    force_step: float | None = None,
    max_force: float | None = None,
    noise_step: float | None = None,
    max_noise: float | None = None,
    models: Mapping[str | Path, Any] | None = None,
    push_directions: Sequence[str] = PUSH_DIRECTIONS[:1],
) -> dict[str, Any]:
    """Evaluate ``runs`` in every column (and sweep), write the CSVs, the figures and ``robustness.md``.

    :param runs: run folders or sweep roots.
    :param out: output folder.
    :param forces: force magnitudes (N), one column each (default: 0 5 10 15, only 0 with a force sweep).
    :param episodes: episodes per run and column.
    :param seed: seed of the first episode.
    :param deterministic: deterministic actions when ``modes`` is None (the expert is deterministic either way).
    :param env_kwargs: env kwargs merged over each run's (e.g. a shorter horizon).
    :param verbose: print progress.
    :param noises: SensorNoise stds, one column each (at 0 N).
    :param frictions: FrictionRandomization scale ranges (``"0.5-1.5"`` or pairs), one column each (at 0 N).
    :param expert: add the scripted expert's row per env (skipped, with a printed note, where it cannot drive the
        env: a non-Panda env; OSC and ``JOINT_TORQUE`` controllers are both driven).
    :param push_bodies: what the forces push: ``"hand"``, ``"object"`` (the task's object) or MuJoCo body names.
    :param modes: ``"deterministic"`` and/or ``"stochastic"`` (None: as ``deterministic`` says).
    :param managers: ``"replan"`` and/or ``"frozen"`` for hierarchical runs (flat runs: ``replan`` only).
    :param until_below: stop each sweep at the first level where the best configuration's mean success (the expert
        excluded) is below this fraction, in (0, 1); None: sweep to the maximum.
    :param force_step: force sweep increment (N), with ``max_force``: levels 0, step, 2 step, … on every push body.
    :param max_force: the force sweep's last level (N).
    :param noise_step: noise sweep increment (std), with ``max_noise``.
    :param max_noise: the noise sweep's last level.
    :param models: already loaded models by run folder (not loaded again).
    :param push_directions: ``"any"`` (uniform on the sphere) and/or ``"horizontal"`` (in the world's x-y plane): a
        force column (and sweep) for each on every push body.
    :return: ``rows``, ``aggregate``, ``summary_runs``, ``summary``, ``stops`` (:class:`SweepStop`), ``markdown``,
        ``notes`` and the written ``files``.
    :raises ValueError: on a bad magnitude, friction range, body, direction set, mode, manager setting or sweep
        argument, all before anything is evaluated.
    """
    out = Path(out)
    fraction, sweeps = check_sweeps(until_below, force_step, max_force, noise_step, max_noise)
    if forces is None:
        forces = (0.0,) if any(s.kind == "force" for s in sweeps) else (0.0, 5.0, 10.0, 15.0)
    bodies = list(dict.fromkeys(check_body(b) for b in ((push_bodies,) if isinstance(push_bodies, str) else push_bodies)))
    directions = list(check_directions(push_directions))
    settings = _settings(check_modes(modes, deterministic), check_managers(managers))
    cells = columns(forces, noises, frictions, bodies, directions)  # validates before any evaluation
    if sweeps and Perturbation() not in cells:
        cells.insert(0, Perturbation())  # every sweep starts unperturbed
    run_dirs = find_runs(runs)
    envs, env_notes = _envs_of(run_dirs, env_kwargs)
    _check_bodies(envs, bodies)
    evaluator = _Evaluator(episodes, seed, env_kwargs, True, verbose, models)
    rows = evaluator.rows(run_dirs, cells, settings)
    notes: list[str] = list(env_notes) if expert else []
    expert_rows: dict[str, Any] = {}  # env id -> {cell: row}, or the reason there is no expert row
    expert_cache = _ExpertCache(out / EXPERT_CACHE_FILE, episodes, seed)

    def expert_cells(env_id: str, wanted: Sequence[Perturbation]) -> list[dict[str, Any]]:
        memo = expert_rows.setdefault(env_id, {})
        if not expert or isinstance(memo, str):
            return []
        env_kw = envs[env_id][0]
        memo.update((c, r) for c in wanted if c not in memo and (r := expert_cache.get(env_id, env_kw, c)) is not None)
        new, reason = evaluate_expert_rows(env_id, env_kw, [c for c in wanted if c not in memo], episodes, seed,
                                           verbose=verbose)  # fmt: skip
        if reason is not None:
            expert_rows[env_id] = reason
            notes.append(reason)
            return []
        for r in new:
            memo[Perturbation.from_row(r)] = r
            expert_cache.put(env_id, env_kw, Perturbation.from_row(r), r)
        return [memo[c] for c in wanted]

    for env_id in envs:
        rows += expert_cells(env_id, cells)

    def level_rows(env_id: str, dimension: str, level: float) -> list[dict[str, Any]]:
        if dimension == "noise":
            cell = Perturbation(noise=level)
        else:
            body, along = parse_force_dimension(dimension)
            cell = Perturbation(force=level, body=body, directions=along)
        return evaluator.rows(envs[env_id][1], [cell], settings) + expert_cells(env_id, [cell])

    swept, stops = sweep_all(list(envs), sweeps, bodies, level_rows, fraction, verbose, directions)
    rows += swept
    if expert and (note := action_mode_note([r["mode"] for r in rows if r["algo"] != EXPERT])):
        notes.append(note)
    for n in notes:
        print(f"robustness: {n}", flush=True)
    return _write(_unique(rows), out, notes, stops)


def _write(rows: list[dict[str, Any]], out: Path, notes: list[str], stops: list[SweepStop]) -> dict[str, Any]:
    """The CSVs, figures and ``robustness.md`` of :func:`robustness`."""
    agg = aggregate(rows)
    out.mkdir(parents=True, exist_ok=True)
    files = [write_rows(rows, out / "robustness_runs.csv", RUN_COLUMNS), write_rows(agg, out / "robustness.csv", AGG_COLUMNS)]
    curves, curve_files, curve_md, curve_notes = write_curves(rows, agg, out, stops)
    notes += curve_notes
    md = markdown_table(agg, notes) + curve_md
    (out / "robustness.md").write_text(md)
    files += [*curve_files, out / "robustness.md"]
    return {"rows": rows, "aggregate": agg, **curves, "stops": stops, "markdown": md, "notes": notes, "files": files}


__all__ = ["AGG_COLUMNS", "CACHE_FILE", "EXPERT_CACHE_FILE", "HAND", "RUN_COLUMNS", "Perturbation", "aggregate",
           "check_managers", "check_modes", "columns", "evaluate_expert_rows", "evaluate_runs", "markdown_table",
           "parse_friction", "robustness"]  # fmt: skip
