"""The README's Python example runs as written (with a smaller budget), so it cannot rot."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example_runs(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    example = next(b for b in blocks if "HierarchicalSAC(" in b and ".learn(" in b)
    assert len(example.strip().splitlines()) <= 16
    monkeypatch.chdir(tmp_path)
    code = example.replace("total_timesteps=5_000", "total_timesteps=300").replace("progress_bar=True", "progress_bar=False")
    code = code.replace("verbose=1", "verbose=0, learning_starts=100, batch_size=32, policy_kwargs=dict(net_arch=[32, 32])")
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "hsac_point.zip").exists()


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
