"""The committed results keep no model binaries: their curves can still be drawn again from the logs."""

from pathlib import Path

import pytest

from sb3_hier.experiments.common import find_runs
from sb3_hier.experiments.plot import learning_curves, steps_to_success

RUNS = Path(__file__).resolve().parents[1] / "results" / "reach" / "runs"


def test_learning_curves_of_committed_runs_need_no_model_zip():
    assert not list(RUNS.rglob("*.zip"))
    with pytest.raises(FileNotFoundError, match=r"run\.json \+ model\.zip"):
        find_runs([RUNS])  # what loads models (evaluate, robustness) still asks for them
    runs = find_runs([RUNS], need_model=False)
    assert len(runs) >= 12  # 4 algorithms x 3 seeds
    rows = learning_curves([RUNS])
    assert {r["algo"] for r in rows} == {"hsac", "sac", "hddpg", "ddpg"}
    assert all(r["n_seeds"] >= 1 for r in rows)
    assert {r["seed"] for r in steps_to_success([RUNS])} == {0, 1, 2}
