"""The columns of ``sb3-hier robustness``: :class:`Perturbation` (a force on a body, a sensor-noise std, a friction
scale range), the grid of them a call evaluates (:func:`columns`), and the checks of its action modes and manager
settings. Plain values, no evaluation: :mod:`sb3_hier.experiments.robustness` runs them.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sb3_hier.envs.panda import HAND_BODY
from sb3_hier.envs.wrappers import PUSH_DIRECTIONS
from sb3_hier.experiments.robustness_curves import ACTION_MODES, COMBINED, MANAGER_SETTINGS, NONE, force_dimension

#: the default push body (the Panda hand); ``"object"`` is the task's manipulated object
HAND = "hand"


def parse_friction(value: str | Sequence[float]) -> tuple[float, float]:
    """A friction scale range from ``"LOW-HIGH"`` (``"0.5-1.5"``) or a pair.

    :param value: the text of ``--friction`` or a ``(low, high)`` pair.
    :return: ``(low, high)`` with ``0 < low <= high``.
    :raises ValueError: on a malformed or empty range.
    """
    text = value if isinstance(value, str) else "-".join(map(str, value))
    parts = re.split(r"(?<![eE])-", value.strip()) if isinstance(value, str) else list(value)
    try:
        low, high = (float(v) for v in parts)
    except (TypeError, ValueError):
        raise ValueError(f"--friction {text!r}: expected LOW-HIGH scale factors, e.g. 0.5-1.5") from None
    if not (math.isfinite(low) and math.isfinite(high) and 0 < low <= high):
        raise ValueError(f"--friction {text!r}: expected LOW-HIGH with 0 < LOW <= HIGH, e.g. 0.5-1.5")
    return low, high


def check_body(body: Any) -> str:
    if not isinstance(body, str) or not body or "|" in body:  # "|" separates the fields of a cache key
        raise ValueError(f"--push-body {body!r}: expected hand, object or a MuJoCo body name")
    return HAND if body == HAND_BODY else body


@dataclass(frozen=True)
class Perturbation:
    """One column of Table 2: the perturbation wrappers an evaluation runs under.

    :param force: ``ForceDisturbance`` magnitude in N (0: none).
    :param noise: ``SensorNoise`` std on every observation entry (0: none).
    :param friction: ``FrictionRandomization`` scale range ``(low, high)``, or None.
    :param body: what the force pushes: ``"hand"``, ``"object"`` (the task's manipulated object) or a MuJoCo body
        name; at 0 N it is ``"hand"`` whatever is given, since nothing is pushed (one unperturbed column for all).
    :param directions: the push directions, ``"any"`` (uniform on the sphere) or ``"horizontal"`` (in the world's
        x-y plane); ``"any"`` at 0 N.
    """

    force: float = 0.0
    noise: float = 0.0
    friction: tuple[float, float] | None = None
    body: str = HAND
    directions: str = PUSH_DIRECTIONS[0]

    def __post_init__(self) -> None:
        if not (math.isfinite(self.force) and self.force >= 0):
            raise ValueError(f"--force {self.force}: must be a finite number >= 0 (N)")
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ValueError(f"--noise {self.noise}: must be a finite std >= 0")
        object.__setattr__(self, "force", float(self.force))
        object.__setattr__(self, "noise", float(self.noise))
        object.__setattr__(self, "body", check_body(self.body) if self.force > 0 else HAND)
        directions = check_directions((self.directions,))[0] if self.force > 0 else PUSH_DIRECTIONS[0]
        object.__setattr__(self, "directions", directions)
        if self.friction is not None:
            object.__setattr__(self, "friction", parse_friction(self.friction))

    @property
    def friction_text(self) -> str:
        """``"LOW-HIGH"`` as ``sb3-hier evaluate`` writes it, ``""`` without friction randomization."""
        return "" if self.friction is None else f"{self.friction[0]}-{self.friction[1]}"

    @property
    def label(self) -> str:
        """The column header: ``"5 N"``, ``"5 N (object)"``, ``"5 N (object, horizontal)"``, ``"noise 0.01"``,
        ``"friction 0.5-1.5"`` (joined by ``+`` when combined)."""
        parts = [f"{self.force:g} N"] if self.force or (not self.noise and self.friction is None) else []
        where = [w for w, default in ((self.body, HAND), (self.directions, PUSH_DIRECTIONS[0])) if w != default]
        if where:
            parts[0] += f" ({', '.join(where)})"
        if self.noise:
            parts.append(f"noise {self.noise:g}")
        if self.friction is not None:
            parts.append(f"friction {self.friction[0]:g}-{self.friction[1]:g}")
        return " + ".join(parts)

    @property
    def order(self) -> tuple[bool, bool, bool, str, int, float, float, tuple[float, float]]:
        """Sort key of the columns: the forces on the hand, on the other bodies (pushes in any direction before
        horizontal ones), then noise levels, friction ranges."""
        extra = self.noise > 0 or self.friction is not None
        friction = self.friction or (0.0, 0.0)
        directions = PUSH_DIRECTIONS.index(self.directions)
        return extra, self.friction is not None, self.body != HAND, self.body, directions, self.force, self.noise, friction

    @property
    def dimension(self) -> str:
        """The sweep it lies on: ``force-<body>`` (``force-<body>|horizontal``), ``noise``, ``friction``, ``none``
        (unperturbed) or ``combined``."""
        on = [self.force > 0, self.noise > 0, self.friction is not None]
        if sum(on) > 1:
            return COMBINED
        return force_dimension(self.body, self.directions) if on[0] else "noise" if on[1] else "friction" if on[2] else NONE

    @property
    def magnitude(self) -> float:
        """Its position on :attr:`dimension`: N, std, or for friction the largest deviation of the scale from 1."""
        if self.dimension == COMBINED:
            return math.nan
        if self.friction is not None:
            return round(max(1.0 - self.friction[0], self.friction[1] - 1.0, 0.0), 10)
        return self.force or self.noise

    def key(self, episodes: int, seed: int, deterministic: bool, manager: str = MANAGER_SETTINGS[0],
            manager_deterministic: bool | None = None) -> str:  # fmt: skip
        """The cache key in ``robustness.json`` (unchanged from the force-only format for a force-only column on the
        hand with the manager re-planning).

        :param episodes: episodes per evaluation.
        :param seed: seed of the first episode.
        :param deterministic: deterministic actions.
        :param manager: ``"replan"`` or ``"frozen"``.
        :param manager_deterministic: the manager's mode where it differs from ``deterministic`` (None: the same).
        """
        key = f"force={self.force}|episodes={episodes}|seed={seed}|deterministic={deterministic}"
        if self.noise:
            key += f"|noise={self.noise}"
        if self.friction is not None:
            key += f"|friction={self.friction_text}"
        if self.body != HAND:
            key += f"|body={self.body}"
        if self.directions != PUSH_DIRECTIONS[0]:
            key += f"|directions={self.directions}"
        if manager != MANAGER_SETTINGS[0]:
            key += f"|manager={manager}"
        if manager_deterministic is not None:
            key += f"|manager_deterministic={manager_deterministic}"
        return key

    def fields(self) -> dict[str, Any]:
        """The ``perturbation``, ``force``, ``noise``, ``friction``, ``body``, ``dimension``, ``magnitude`` and
        ``directions`` entries of a CSV row."""
        return {"perturbation": self.label, "force": self.force, "noise": self.noise, "friction": self.friction_text,
                "body": self.body, "dimension": self.dimension, "magnitude": self.magnitude,
                "directions": self.directions}  # fmt: skip

    def force_kwargs(self) -> dict[str, Any] | None:
        """The ``ForceDisturbance`` kwargs besides the magnitude (None: the defaults, a push on the hand in any
        direction)."""
        kwargs: dict[str, Any] = {}
        if self.body != HAND:
            kwargs["body"] = self.body
        if self.directions != PUSH_DIRECTIONS[0]:
            kwargs["directions"] = self.directions
        return kwargs or None

    @classmethod
    def from_row(cls, row: Mapping[str, Any]) -> Perturbation:
        """The column of a result row (rows of older CSVs without ``noise``/``friction``/``body``/``directions`` are
        force-only, on the hand, in any direction).

        :param row: a row of ``robustness_runs.csv`` / ``robustness.csv`` or of :func:`evaluate_runs`.
        """
        friction = row.get("friction")
        noise = row.get("noise")
        return cls(
            float(row.get("force") or 0.0),
            float(noise) if noise not in (None, "") else 0.0,
            None if friction in (None, "") else parse_friction(friction),
            str(row.get("body") or HAND),
            str(row.get("directions") or PUSH_DIRECTIONS[0]),
        )


def _check_choices(flag: str, values: Sequence[str] | str, allowed: Sequence[str], what: str) -> tuple[str, ...]:
    checked = (values,) if isinstance(values, str) else tuple(values)
    bad = [v for v in checked if v not in allowed]
    if bad or not checked:
        raise ValueError(f"{flag} {' '.join(map(str, bad)) or '(none)'!r}: expected {' and/or '.join(allowed)} ({what})")
    return tuple(dict.fromkeys(checked))


def check_modes(modes: Sequence[str] | str | None, deterministic: bool = True) -> tuple[str, ...]:
    """The action modes to evaluate: ``modes``, or that of ``deterministic`` when None.

    :raises ValueError: naming ``--modes`` on anything but ``deterministic`` / ``stochastic`` /
        ``stochastic-worker``.
    """
    if modes is None:
        return (ACTION_MODES[0] if deterministic else ACTION_MODES[1],)
    return _check_choices("--modes", modes, ACTION_MODES, "deterministic actions, sampled ones, or a sampling worker")


def check_directions(directions: Sequence[str] | str) -> tuple[str, ...]:
    """The push direction sets: ``any`` (uniform on the sphere) and/or ``horizontal`` (in the world's x-y plane).

    :raises ValueError: naming ``--push-directions`` otherwise (or when none is given).
    """
    return _check_choices("--push-directions", directions, PUSH_DIRECTIONS,
                          "any: uniform on the sphere; horizontal: in the world's x-y plane")  # fmt: skip


def check_managers(managers: Sequence[str] | str) -> tuple[str, ...]:
    """The manager settings: ``replan`` and/or ``frozen`` (hierarchical runs hold the episode's first target).

    :raises ValueError: naming ``--manager`` otherwise.
    """
    return _check_choices("--manager", managers, MANAGER_SETTINGS, "frozen: hsac/hddpg hold the episode's first target")


def columns(
    forces: Iterable[float] = (0, 5, 10, 15),
    noises: Iterable[float] = (),
    frictions: Iterable[str | Sequence[float]] = (),
    push_bodies: Iterable[str] = (HAND,),
    push_directions: Iterable[str] = PUSH_DIRECTIONS[:1],
) -> list[Perturbation]:
    """The table's columns: each force level on each push body in each direction set, then each noise std and each
    friction range at 0 N (duplicates dropped: 0 N is one column for every body).

    :param forces: ForceDisturbance magnitudes (N).
    :param noises: SensorNoise stds (``0`` is the unperturbed column).
    :param frictions: friction scale ranges, ``"LOW-HIGH"`` or ``(low, high)``.
    :param push_bodies: what the forces push: ``"hand"``, ``"object"`` or MuJoCo body names.
    :param push_directions: ``"any"`` and/or ``"horizontal"``.
    :raises ValueError: on a negative force or std, a malformed friction range, body name or direction set.
    """
    directions = list(push_directions)
    cells = [Perturbation(force=f, body=b, directions=d) for f in forces for b in push_bodies for d in directions]
    cells += [Perturbation(noise=s) for s in noises]
    cells += [Perturbation(friction=parse_friction(r)) for r in frictions]
    return list(dict.fromkeys(cells))


__all__ = ["HAND", "Perturbation", "check_body", "check_directions", "check_managers", "check_modes", "columns",
           "parse_friction"]  # fmt: skip
