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
