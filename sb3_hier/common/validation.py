"""Argument checks shared by both hierarchical algorithms and their policy, in one message style.

Every check runs at construction time and names the argument, its value and what is allowed:
``TypeError`` for a value of the wrong kind, ``ValueError`` for one out of range, e.g.
``manager_period=0: must be an integer >= 1``. The checks that need the environment (goal dims and ranges) live
with the goal space (:func:`sb3_hier.common.goals.resolve_goal_config`); this module imports nothing of the package.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces


# ---------------------------------------------------------------------- values
def check_int(name: str, value: Any, minimum: int = 1, meaning: str = "") -> int:
    """An integer ``>= minimum`` (``bool`` refused), returned as ``int``.

    :param name: the argument's name (for the message).
    :param value: its value.
    :param minimum: the smallest allowed value.
    :param meaning: what the smallest value means, when it is special (e.g. ``"-1: one per transition"``).
    """
    allowed = f"an integer >= {minimum}" + (f" ({meaning})" if meaning else "")
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}={value!r}: must be {allowed}")
    if value < minimum:
        raise ValueError(f"{name}={value!r}: must be {allowed}")
    return int(value)


def check_float(
    name: str, value: Any, minimum: float | None = None, maximum: float | None = None, strict: bool = False
) -> float:
    """A finite number (anything ``float()`` accepts, e.g. a YAML string ``"3e-3"``), returned as ``float``.

    :param name: the argument's name (for the message).
    :param value: its value.
    :param minimum: the smallest allowed value (``None``: no lower bound).
    :param maximum: the largest allowed value (``None``: no upper bound).
    :param strict: the lower bound itself is excluded.
    """
    try:
        number = float(value)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name}={value!r}: must be a number") from e
    if not math.isfinite(number):
        raise ValueError(f"{name}={value!r}: must be finite")
    below = minimum is not None and (number <= minimum if strict else number < minimum)
    if below or (maximum is not None and number > maximum):
        if maximum is None:
            allowed = f"{'>' if strict else '>='} {minimum}"
        elif minimum is None:
            allowed = f"<= {maximum}"
        else:
            allowed = f"in {'(' if strict else '['}{minimum}, {maximum}]"
        raise ValueError(f"{name}={value!r}: must be {allowed}")
    return number


def check_fraction(name: str, value: Any, also: str = "") -> float:
    """A float in [0, 1) (``bool`` and strings refused), returned as ``float``.

    :param name: the argument's name (for the message).
    :param value: its value.
    :param also: another value the option takes, named in the message of a wrong kind (e.g. ``"'auto'"``).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}={value!r}: must be a float in [0, 1)" + (f" or {also}" if also else ""))
    if not 0.0 <= float(value) < 1.0:  # also refuses NaN
        raise ValueError(f"{name}={value!r}: must be a float in [0, 1) (0: off; 1 would leave no real transition)")
    return float(value)


def check_index_list(name: str, value: Any) -> list[int]:
    """A non-empty sequence of distinct integers >= 0 (a ``range`` too), returned as a list (the upper bound needs the
    observation space and is checked where it is known).

    :param name: the argument's name (for the message).
    :param value: its value.
    """
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) == 0:
        raise TypeError(f"{name}={value!r}: must be a non-empty list of observation indices")
    items = list(value)
    if any(isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)) for i in items):
        raise TypeError(f"{name}={value!r}: must be a non-empty list of integer observation indices")
    if min(items) < 0 or len(set(items)) != len(items):
        raise ValueError(f"{name}={[int(i) for i in items]}: indices must be distinct and >= 0")
    return [int(i) for i in items]


def check_bool(name: str, value: Any) -> None:
    """``True`` or ``False`` (a numpy bool too; 0 and 1 refused).

    :param name: the argument's name (for the message).
    :param value: its value.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name}={value!r}: must be True or False")


def check_bool_or_auto(name: str, value: Any) -> None:
    """``True``, ``False`` or ``"auto"``.

    :param name: the argument's name (for the message).
    :param value: its value.
    """
    if not (value is True or value is False or value == "auto"):
        raise ValueError(f"{name}={value!r}: must be True, False or 'auto'")


def check_ent_coef(name: str, value: Any) -> tuple[bool, float]:
    """An entropy coefficient as SB3's ``SAC(ent_coef=...)`` takes it: a positive float (fixed α), ``"auto"``
    (learned, starting at 1) or ``"auto_<initial value>"`` (learned, starting there).

    :param name: the argument's name (for the message).
    :param value: its value.
    :return: whether α is learned, and its (initial) value.
    """
    if isinstance(value, str):
        head, _, tail = value.partition("_")
        try:
            if head != "auto":
                raise ValueError
            init_value = float(tail) if tail else 1.0
        except ValueError:
            raise ValueError(f"{name}={value!r}: must be a positive float, 'auto' or 'auto_<initial value>'") from None
        if not init_value > 0:
            raise ValueError(f"{name}={value!r}: the initial value must be > 0")
        return True, init_value
    alpha = check_float(name, value)
    if not alpha > 0:
        raise ValueError(f"{name}={value!r}: a fixed entropy coefficient must be > 0")
    return False, alpha


# ---------------------------------------------------------------------- spaces
def check_box(name: str, space: Any, one_d: bool = True, hint: str = "") -> None:
    """A ``gymnasium.spaces.Box`` (1-D unless ``one_d=False``).

    :param name: what the space is (for the message), e.g. ``"action_space"``.
    :param space: the space.
    :param one_d: require a 1-D Box.
    :param hint: appended to the message (why, or what to do instead).
    """
    if isinstance(space, spaces.Box) and (not one_d or len(space.shape) == 1):
        return
    raise TypeError(f"{name}={space}: must be a {'1-D' if one_d else 'continuous'} gymnasium.spaces.Box{hint}")


def check_observation_space(observation_space: Any) -> None:
    """An observation space a hierarchical agent can flatten: a 1-D ``Box`` or a ``Dict`` of 1-D ``Box`` entries
    (:class:`~sb3_hier.common.spaces.FlatObservation`). The message names the offending Dict entry.

    :param observation_space: the env's observation space.
    """
    if isinstance(observation_space, spaces.Box):
        check_box(
            "observation_space",
            observation_space,
            hint=" (goal_dims index its entries); flatten it first, e.g. gymnasium.wrappers.FlattenObservation",
        )
        return
    if not isinstance(observation_space, spaces.Dict):
        raise TypeError(
            f"observation_space={observation_space}: must be a 1-D gymnasium.spaces.Box or a gymnasium.spaces.Dict of "
            "1-D Box entries"
        )
    if len(observation_space.spaces) == 0:
        raise TypeError(f"observation_space={observation_space}: an empty Dict has nothing to observe")
    for key, sub in observation_space.spaces.items():
        if isinstance(sub, spaces.Dict):
            raise TypeError(
                f"observation_space[{key!r}] is a nested Dict ({sub}): only a Dict of 1-D Box entries is supported; "
                "flatten the inner Dict into the outer one"
            )
        check_box(f"observation_space[{key!r}]", sub, hint=" (goal_dims index the concatenated entries of a Dict)")


def check_spaces(observation_space: Any, action_space: Any, algo: str) -> None:
    """A hierarchical agent needs 1-D Box observations or a Dict of them (goal dims index the flat vector) and Box actions.

    :param observation_space: the env's observation space.
    :param action_space: the env's action space.
    :param algo: the algorithm's (or policy's) name, for the message.
    """
    try:
        check_observation_space(observation_space)
        check_box("action_space", action_space, one_d=False, hint=" (the worker is a tanh-Gaussian or deterministic actor)")
    except TypeError as e:
        raise TypeError(f"{algo}: {e}") from None


def check_policy_alias(policy: Any, observation_space: Any, algo: str) -> None:
    """Refuse ``"MlpPolicy"`` on a Dict observation space, as SB3 does, pointing to ``"MultiInputPolicy"``.

    :param policy: the ``policy`` argument.
    :param observation_space: the env's observation space.
    :param algo: the algorithm's name, for the message.
    """
    if policy == "MlpPolicy" and isinstance(observation_space, spaces.Dict):
        raise ValueError(
            f"policy='MlpPolicy' with a Dict observation space ({list(observation_space.spaces)}): use "
            f"{algo}('MultiInputPolicy', env, ...), as with SB3. It is the same policy; its networks see the Dict "
            "entries concatenated in key order."
        )


# ---------------------------------------------------------------------- the algorithm's own arguments and env data
def check_policy_kwargs(policy_kwargs: dict[str, Any], set_by_algorithm: dict[str, str]) -> None:
    """Refuse ``policy_kwargs`` entries the algorithm sets itself, and the per-level names of before the regrouping,
    pointing to the argument that sets each.

    :param policy_kwargs: the user's policy kwargs.
    :param set_by_algorithm: policy argument -> the algorithm's argument that sets it.
    """
    renamed = {"manager_kwargs": "manager_net_kwargs", "worker_kwargs": "worker_net_kwargs"}
    for name in policy_kwargs:
        if name in renamed:
            raise ValueError(
                f"policy_kwargs[{name!r}]: the network overrides of one level are policy_kwargs[{renamed[name]!r}] "
                f"(the algorithm's {name} holds that level's training options)"
            )
        if name in set_by_algorithm:
            raise ValueError(f"policy_kwargs[{name!r}] is set by the algorithm: pass {set_by_algorithm[name]} instead")


def check_finite_rows(what: str, values: np.ndarray, step: int, rows: np.ndarray | None = None) -> None:
    """Stop with the env index, the step and the offending entries when ``values`` (one row per env) is not finite.

    Called on what enters the buffers at every env step: one vectorised ``isfinite`` over a few numbers when all is
    well. Without it a NaN from the env reaches the buffers and surfaces much later as torch's
    ``ValueError: Expected parameter loc ...`` from inside the networks.

    :param what: what the values are (``"observation"``, ``"reward"``, …), for the message.
    :param values: ``(n_envs, ...)``.
    :param step: the model's ``num_timesteps``.
    :param rows: the env index of each row (default: row i is env i).
    """
    finite = np.isfinite(values)
    if finite.all():
        return
    bad_rows = ~finite.reshape(len(values), -1).all(axis=1)
    row = int(np.flatnonzero(bad_rows)[0])
    flat = np.asarray(values[row]).reshape(-1)
    entries = np.flatnonzero(~np.isfinite(flat))
    env = int(rows[row]) if rows is not None else row
    raise ValueError(
        f"env {env} gave a non-finite {what} at num_timesteps={step}: entries {entries.tolist()} = {flat[entries].tolist()}. "
        "Nothing of this step was stored. Fix the env (SB3's VecCheckNan wrapper finds where it starts), or, for a "
        "sub-goal, lower the manager's learning rate: its networks have diverged."
    )


def check_worker_buffer_class(buffer_class: Any) -> None:
    """Refuse SB3's Dict buffers as the worker's ``replay_buffer_class`` (what an SB3 user passes on a GoalEnv:
    ``HerReplayBuffer``), pointing to the hierarchy's own hindsight options.

    :param buffer_class: the algorithm's ``replay_buffer_class`` (None: SB3's ``ReplayBuffer``).
    """
    from stable_baselines3.common.buffers import DictReplayBuffer

    if isinstance(buffer_class, type) and issubclass(buffer_class, DictReplayBuffer):
        raise ValueError(
            f"replay_buffer_class={buffer_class.__name__}: the worker's buffer holds flat observation ⊕ sub-goal vectors, "
            "so SB3's Dict buffers (HerReplayBuffer, DictReplayBuffer) do not fit. Hindsight at both levels is built in "
            "and on by default for GoalEnvs: manager_kwargs['her_kwargs'] (the env goal, SB3's n_sampled_goal / "
            "goal_selection_strategy) and worker_kwargs['hindsight_fraction'] (the sub-goals); leave replay_buffer_class "
            "at None (SB3's ReplayBuffer)"
        )
