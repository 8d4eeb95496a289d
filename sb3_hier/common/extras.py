"""Optional dependencies: which extra of ``pip install "sb3-hier[...]"`` brings which module, and one clear error.

The core install (``pip install sb3-hier``) holds the algorithms and the point-mass envs. Everything else lives in an
extra of ``pyproject.toml``, and every import of an optional module in this package sits in a :func:`require` block,
so a missing one fails with a :class:`MissingExtraError` that says what to install::

    with require("tune", feature=__name__):
        import optuna
    # without optuna: MissingExtraError: 'optuna' is not installed (needed by sb3_hier.tuning.study):
    #                 pip install "sb3-hier[tune]"
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

#: extra -> {module imported by sb3_hier: the distribution pip installs it from}, as declared in pyproject.toml
EXTRAS: dict[str, dict[str, str]] = {
    "robosuite": {"robosuite": "robosuite", "mujoco": "mujoco", "h5py": "h5py"},
    "zoo": {
        "yaml": "pyyaml",
        "tensorboard": "tensorboard",
        "scipy": "scipy",
        "rl_zoo3": "rl_zoo3",
        "huggingface_hub": "huggingface_hub",
    },
    "tune": {"optuna": "optuna", "sqlalchemy": "sqlalchemy", "psycopg": "psycopg"},
    "plots": {"matplotlib": "matplotlib", "seaborn": "seaborn", "pandas": "pandas"},
    "mazes": {"gymnasium_robotics": "gymnasium-robotics"},
}


class MissingExtraError(ModuleNotFoundError):
    """An optional module is not installed; the message names the extras that bring it.

    :param message: the message (it ends with the ``pip install`` command).
    :param name: the missing module.
    :param extras: the extras that install it and whatever else the failing feature needs.
    """

    def __init__(self, message: str, name: str | None, extras: tuple[str, ...]) -> None:
        super().__init__(message, name=name)
        self.extras = extras

    def __reduce__(self) -> tuple[type, tuple[str, str | None, tuple[str, ...]]]:
        # Exceptions pickle as cls(*args), i.e. with the message alone; a worker process (SubprocVecEnv, a process
        # pool) must be able to send this one back to its parent.
        return (type(self), (str(self), self.name, self.extras))


def install_hint(*extras: str) -> str:
    """The pip command that installs ``extras``, e.g. ``pip install "sb3-hier[zoo,plots]"``.

    :param extras: names of extras (keys of :data:`EXTRAS`).
    :raises ValueError: on an unknown extra.
    """
    unknown = [e for e in extras if e not in EXTRAS]
    if unknown or not extras:
        raise ValueError(f"extras {list(extras)!r}: expected one or more of {', '.join(EXTRAS)}")
    return f'pip install "sb3-hier[{",".join(extras)}]"'


def extra_of(module: str) -> str | None:
    """The extra that installs ``module`` (a top-level import name such as ``"optuna"``), or ``None``.

    :param module: the import name.
    """
    return next((extra for extra, modules in EXTRAS.items() if module in modules), None)


@contextmanager
def require(*extras: str, feature: str | None = None) -> Iterator[None]:
    """Turn a ``ModuleNotFoundError`` raised in the block into a :class:`MissingExtraError` naming what to install.

    Only modules listed in :data:`EXTRAS` are converted; any other missing module (a bug, a broken install, a
    user's env package) passes through unchanged. The message names ``extras``, the extras of a
    :class:`MissingExtraError` raised by a nested ``require`` (so an outer ``require`` of a command speaks for the
    whole command), and the extra that owns the missing module.

    :param extras: the extras the block needs (keys of :data:`EXTRAS`).
    :param feature: what needs them, for the message: a command (``"sb3-hier tune"``) or a module (``__name__``).
    :raises MissingExtraError: when a module imported in the block is not installed.
    :raises ValueError: on an unknown extra name.
    """
    install_hint(*extras)  # validates the names before the block runs
    try:
        yield
    except ModuleNotFoundError as e:
        top = (e.name or "").partition(".")[0]
        owner = extra_of(top)
        if owner is None:
            raise
        inner = e.extras if isinstance(e, MissingExtraError) else ()
        needed = tuple(dict.fromkeys([*extras, *inner, owner]))
        dist = EXTRAS[owner][top]
        needed_by = f" (needed by {feature})" if feature else ""
        message = f"{dist!r} is not installed{needed_by}: {install_hint(*needed)}"
        raise MissingExtraError(message, name=e.name, extras=needed) from e
