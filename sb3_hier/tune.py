"""``python -m sb3_hier.tune --algo hsac --env <id> --trials N --timesteps T ...``: see :mod:`sb3_hier.tuning`."""

from __future__ import annotations

import sys

from sb3_hier.tuning.cli import main

if __name__ == "__main__":
    sys.exit(main())
