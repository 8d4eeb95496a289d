"""The README's Python examples run as written, so they cannot rot: each ``python`` block is executed unchanged, with
the budget it reads from ``SB3_HIER_EXAMPLE_STEPS`` made small."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_examples_and_the_training_ones_take_their_budget_from_the_env():
    assert len(BLOCKS) >= 2
    for block in BLOCKS:
        if ".learn(" in block:
            assert "SB3_HIER_EXAMPLE_STEPS" in block, "a training example must read its budget from SB3_HIER_EXAMPLE_STEPS"


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs_as_written(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("SB3_HIER_EXAMPLE_STEPS", "1100")  # just past the examples' learning_starts: both levels train
    exec(compile(BLOCKS[index], f"README.md python block {index}", "exec"), {"__name__": "__readme__"})


def test_ci_runs_the_two_commands_verbatim():
    """.ci/run repeats the README's two commands (install with every extra, main job; tests, slow ones included)."""
    section = README.read_text().split("## Two commands", 1)[1].split("\n## ", 1)[0]
    commands = [b.strip() for b in re.findall(r"```bash\n(.*?)```", section, flags=re.S)]
    assert len(commands) == 2
    assert 'pip install -e ".[all,test]"' in commands[0] and commands[0].endswith("sb3-hier quickstart")
    assert commands[1].endswith("python -m pytest -q")  # no -m "not slow": CI runs everything
    ci = (README.parent / ".ci" / "run").read_text().splitlines()
    for command in commands:
        assert command in ci, f".ci/run does not run the README's command verbatim: {command}"
