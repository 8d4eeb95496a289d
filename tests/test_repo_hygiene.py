"""results/ and docs/ hold data (CSV, JSON, PNG, Markdown, small logs), not binaries, and results/ holds no scripts.

Model zips, replay buffers and torch checkpoints are what the scripts in ``benchmarks/reproduce/`` recreate; they do
not belong in git, and neither does any file over 1 MB there. The scripts that produce results live in
``benchmarks/``, so that they are found, tested and kept on the public API. The check reads what git tracks
(``git ls-files``: the index, so a file staged with ``git add`` or ``git add -N`` counts before it is committed).
"""

from __future__ import annotations

import subprocess
from collections.abc import Iterable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: folders whose tracked files must be data
DATA_FOLDERS = ("results", "docs")
#: model and buffer formats (also compressed: ``buffer.pkl.gz``)
BINARY_SUFFIXES = (".zip", ".pkl", ".pt", ".pth")
MAX_BYTES = 1_000_000
#: script formats that belong in benchmarks/, not in results/
SCRIPT_SUFFIXES = (".sh", ".bash", ".py", ".ipynb")


def tracked_files(root: Path) -> list[str] | None:
    """The paths git tracks under ``root`` (relative, ``/``-separated), or ``None`` when ``root`` is not a git checkout
    (an sdist, an exported tree) or git is not installed.

    :param root: the repository root.
    """
    try:
        proc = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return None
    if proc.returncode != 0:
        return None
    return [name for name in proc.stdout.decode("utf-8", "surrogateescape").split("\0") if name]


def _is_script(path: Path, name: str) -> bool:
    if name.endswith(SCRIPT_SUFFIXES):
        return True
    try:
        with open(path, "rb") as f:
            return f.read(2) == b"#!"  # an executable script without a suffix
    except OSError:
        return False


def violations(root: Path, files: Iterable[str]) -> list[str]:
    """One ``path: why`` line per file among ``files`` (relative to ``root``) that breaks the rules above.

    A tracked file missing from the work tree is judged by its name only.

    :param root: the repository root.
    :param files: relative paths, as ``git ls-files`` lists them.
    """
    found = []
    for rel in files:
        top = rel.split("/", 1)[0]
        if top not in DATA_FOLDERS:
            continue
        path = root / rel
        name = rel.rsplit("/", 1)[-1].lower()
        if any(name.endswith(suffix) or f"{suffix}." in name for suffix in BINARY_SUFFIXES):
            found.append(f"{rel}: model or buffer binary (reproduce it with benchmarks/reproduce/, do not commit it)")
        if path.is_file() and path.stat().st_size > MAX_BYTES:
            found.append(f"{rel}: {path.stat().st_size / 1e6:.1f} MB, over the {MAX_BYTES / 1e6:g} MB limit")
        if top == "results" and _is_script(path, name):
            found.append(f"{rel}: a script under results/ (scripts belong in benchmarks/)")
    return found


def test_tracked_results_and_docs_hold_data_only():
    files = tracked_files(ROOT)
    if files is None:
        pytest.skip("not a git checkout (or no git): the tracked files cannot be listed")
    problems = violations(ROOT, files)
    assert not problems, "\n".join(problems)


def _write(root: Path, rel: str, data: bytes = b"x") -> str:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return rel


def test_checker_flags_binaries_big_files_and_scripts(tmp_path):
    bad = {
        _write(tmp_path, "results/lift/runs/hsac_seed0/model.zip"): "binary",
        _write(tmp_path, "results/maze/runs/hsac_0.pkl"): "binary",
        _write(tmp_path, "docs/results/buffer.pkl.gz"): "binary",
        _write(tmp_path, "results/policy.pt"): "binary",
        _write(tmp_path, "docs/weights.PTH"): "binary",
        _write(tmp_path, "results/curves.png", b"\0" * (MAX_BYTES + 1)): "MB",
        _write(tmp_path, "docs/results/throughput.json", b"{" * (MAX_BYTES + 1)): "MB",
        _write(tmp_path, "results/lift.sh", b"#!/usr/bin/env bash\n"): "script",
        _write(tmp_path, "results/maze/probe.py"): "script",
        _write(tmp_path, "results/maze/run_all", b"#!/bin/sh\necho\n"): "script",
    }
    good = [
        _write(tmp_path, "results/maze/summary.json", b"{}"),
        _write(tmp_path, "results/reach/robustness.csv", b"a,b\n" * 1000),
        _write(tmp_path, "results/reach/learning_curves.png", b"\x89PNG" + b"\0" * 1000),
        _write(tmp_path, "results/maze/runs/hsac_0.jsonl", b"{}\n"),
        _write(tmp_path, "results/notes.md", b"# notes\n"),
        _write(tmp_path, "results/tuning/log.txt", b"x" * MAX_BYTES),  # exactly the limit: allowed
        _write(tmp_path, "docs/benchmarks.md", b"#!not a script: docs may start with anything\n"),
        _write(tmp_path, "docs/examples/plot.py"),  # code in docs/ is documentation
        _write(tmp_path, "benchmarks/reproduce/lift.sh", b"#!/usr/bin/env bash\n"),  # outside the data folders
        _write(tmp_path, "sb3_hier/model.zip"),
    ]
    problems = violations(tmp_path, [*bad, *good])
    flagged = {line.split(": ", 1)[0] for line in problems}
    assert flagged == set(bad), problems
    for rel, why in bad.items():
        assert any(line.startswith(f"{rel}: ") and why in line for line in problems), (rel, problems)
    # a tracked file deleted from the work tree is still judged by its name
    assert violations(tmp_path, ["results/gone/model.zip"]) == [
        "results/gone/model.zip: model or buffer binary (reproduce it with benchmarks/reproduce/, do not commit it)"
    ]


def test_a_file_staged_in_git_is_caught(tmp_path):
    """End to end through git: a model zip added with ``git add -N`` (intent to add, not yet committed) is listed."""

    def git(*args: str) -> None:
        subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True)

    try:
        git("init", "-q")
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("git is not available")
    _write(tmp_path, "results/summary.csv", b"a\n")
    git("add", "results/summary.csv")
    assert violations(tmp_path, tracked_files(tmp_path) or []) == []
    _write(tmp_path, "results/runs/model.zip")
    _write(tmp_path, "results/untracked.pkl")  # never added: not git's concern
    git("add", "-N", "results/runs/model.zip")
    assert tracked_files(tmp_path) == ["results/runs/model.zip", "results/summary.csv"]
    assert [line.split(":")[0] for line in violations(tmp_path, tracked_files(tmp_path) or [])] == ["results/runs/model.zip"]
    assert tracked_files(tmp_path.parent / "nonexistent") is None
