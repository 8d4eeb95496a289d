"""Import robosuite once, quietly, and configure its logger.

robosuite 1.5.2 logs five WARNINGs on every import (no private macro file, robosuite_models and mink not installed)
and an INFO line on every ``make`` (controller config path). None of them concern this project, and with
``SubprocVecEnv`` they are repeated per worker. robosuite's logger (``robosuite_logs``) sets its own level while it
is being created during the import, so a level set beforehand would be overwritten; a logger *filter* is not touched
by robosuite, so one drops the import-time records below ERROR and is removed afterwards, and the level is then
raised to WARNING so real runtime warnings still show. Nothing in site-packages is edited.
"""

from __future__ import annotations

import logging
import os
from types import ModuleType

from sb3_hier.common.extras import MissingExtraError, require

ROBOSUITE_LOGGER = "robosuite_logs"


class _BelowError(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno >= logging.ERROR


def robosuite_import() -> ModuleType:
    """Import and return :mod:`robosuite` with its import-time warnings silenced (idempotent).

    :return: the robosuite module.
    :raises MissingExtraError: when robosuite is not installed (``pip install "sb3-hier[robosuite]"``).
    """
    logger = logging.getLogger(ROBOSUITE_LOGGER)
    quiet = _BelowError()
    logger.addFilter(quiet)
    try:
        with require("robosuite", feature="the Panda envs, sb3_hier/Panda*-v0"):
            import robosuite
    except MissingExtraError:
        raise
    except (ImportError, AttributeError) as e:
        # mujoco loads the GL backend named by MUJOCO_GL at import time; a backend whose library is missing
        # (e.g. osmesa without libOSMesa) fails deep inside PyOpenGL with an unhelpful message.
        gl = os.environ.get("MUJOCO_GL")
        if gl:
            raise ImportError(
                f"importing robosuite/mujoco failed with MUJOCO_GL={gl!r} ({type(e).__name__}: {e}); that OpenGL "
                "backend is probably not installed: unset MUJOCO_GL, or use 'egl' (libEGL) or 'osmesa' (libOSMesa)"
            ) from e
        raise
    finally:
        logger.removeFilter(quiet)
    # robosuite's default console level is INFO ("Loading controller configuration from ..." on every make).
    logger.setLevel(logging.WARNING)
    return robosuite
