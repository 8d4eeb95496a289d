"""Installs like SB3: a light core, extras for the rest, one clear error naming a missing extra, configs in the wheel."""

import ast
import pickle
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import gymnasium as gym
import pytest

from sb3_hier.common.extras import EXTRAS, MissingExtraError, extra_of, require
from sb3_hier.experiments import config as cfg

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "sb3_hier"
tomllib = pytest.importorskip("tomllib")
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())

#: what the core install brings (besides the standard library): [project].dependencies and what they pull in
CORE_MODULES = {"sb3_hier", "numpy", "torch", "gymnasium", "stable_baselines3", "sb3_contrib", "tqdm", "rich"}
#: optional imports outside the extras, each with its own message (record_video: ``pip install 'imageio[ffmpeg]'``)
OWN_MESSAGE = {"imageio"}


def _name(requirement: str) -> str:
    """The normalised distribution name of a requirement string (``"psycopg[binary]>=3"`` → ``"psycopg"``)."""
    return re.split(r"[\s<>=!~\[;]", requirement, maxsplit=1)[0].lower().replace("_", "-")


def _extra_requirements(extra: str) -> set[str]:
    """Distribution names an extra installs, following ``sb3-hier[...]`` references to other extras."""
    names = set()
    for requirement in PYPROJECT["project"]["optional-dependencies"][extra]:
        if _name(requirement) == "sb3-hier":
            for other in re.search(r"\[(.*)\]", requirement).group(1).split(","):
                names |= _extra_requirements(other.strip())
        else:
            names.add(_name(requirement))
    return names


def test_core_dependencies_are_light_and_torch_is_a_range():
    core = {_name(r): r for r in PYPROJECT["project"]["dependencies"]}
    assert {"torch", "stable-baselines3", "sb3-contrib", "gymnasium", "numpy"} <= core.keys()
    assert "==" not in core["torch"] and ">=" in core["torch"]
    optional = {_name(dist) for modules in EXTRAS.values() for dist in modules.values()}
    assert not optional & core.keys(), "an optional dependency is a core one"


@pytest.mark.parametrize("extra", sorted(EXTRAS))
def test_every_optional_module_is_installed_by_its_extra_and_by_all(extra):
    declared = _extra_requirements(extra)
    for module, dist in EXTRAS[extra].items():
        if module == "sqlalchemy":  # comes with optuna; pinned in [tune] for the psycopg 3 default
            continue
        assert _name(dist) in declared, f"{dist} ({module}) is not in pyproject's [{extra}]"
    assert declared <= _extra_requirements("all")


def _optional_imports(path: Path) -> list[tuple[int, str, bool]]:
    """(line, top-level module, guarded) of every non-core import in ``path``; guarded: inside ``with require(...)``
    or ``if TYPE_CHECKING:``."""
    found = []

    def visit(node: ast.AST, guarded: bool) -> None:
        if isinstance(node, ast.With):
            calls = [item.context_expr for item in node.items if isinstance(item.context_expr, ast.Call)]
            guarded = guarded or any(getattr(c.func, "id", None) == "require" for c in calls)
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            guarded = True
        if isinstance(node, ast.Import | ast.ImportFrom) and not getattr(node, "level", 0):
            for name in [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]:
                top = name.partition(".")[0]
                if top and top not in sys.stdlib_module_names and top not in CORE_MODULES:
                    found.append((node.lineno, top, guarded))
        for child in ast.iter_child_nodes(node):
            visit(child, guarded)

    visit(ast.parse(path.read_text()), False)
    return found


def test_optional_imports_sit_in_require_blocks():
    """``import sb3_hier`` stays light and a missing optional module fails with the name of its extra: every import of
    one sits in a ``require`` block, or in a module whose own ``require`` block already imports its extra."""
    problems = []
    for path in sorted(PACKAGE.rglob("*.py")):
        imports = [(line, module, guarded) for line, module, guarded in _optional_imports(path) if module not in OWN_MESSAGE]
        required = {extra_of(module) for _, module, guarded in imports if guarded}
        for line, module, guarded in imports:
            where = f"{path.relative_to(ROOT)}:{line}"
            if extra_of(module) is None:
                problems.append(f"{where}: {module} belongs to no extra of sb3_hier.common.extras.EXTRAS")
            elif not guarded and extra_of(module) not in required:
                problems.append(f"{where} imports {module} outside `with require(...)`")
    assert not problems, "\n".join(problems)


def test_import_sb3_hier_pulls_in_no_optional_module():
    # SB3's logger itself imports tensorboard when it is installed: count only what sb3_hier adds
    code = (
        "import sys, stable_baselines3, sb3_contrib; before = set(sys.modules); import sb3_hier; "
        "print(sorted({m.partition('.')[0] for m in set(sys.modules) - before} & set(sys.argv[1:])))"
    )
    known = sorted({m for modules in EXTRAS.values() for m in modules})
    out = subprocess.run([sys.executable, "-c", code, *known], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_require_names_the_extra_and_what_needs_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "optuna", None)  # `import optuna` now fails as if it were not installed
    expected = "'optuna' is not installed (needed by sb3-hier tune): pip install \"sb3-hier[tune]\""
    with pytest.raises(MissingExtraError, match=re.escape(expected)):
        with require("tune", feature="sb3-hier tune"):
            import optuna  # noqa: F401
    # an outer require speaks for the whole command: the inner extra, its own and the missing module's
    monkeypatch.setitem(sys.modules, "yaml", None)
    with pytest.raises(MissingExtraError, match=r"'pyyaml' .*sb3-hier plot.*\[plots,zoo\]") as info:
        with require("plots", feature="sb3-hier plot"), require("zoo", feature="a module"):
            import yaml  # noqa: F401
    assert info.value.extras == ("plots", "zoo") and info.value.name == "yaml"
    # it survives pickling, as when a worker process (SubprocVecEnv, a process pool) sends it back to its parent
    back = pickle.loads(pickle.dumps(info.value))
    assert (type(back), str(back), back.name, back.extras) == (MissingExtraError, str(info.value), "yaml", ("plots", "zoo"))
    # a module in no extra (a bug, a user's package) passes through unchanged
    with pytest.raises(ModuleNotFoundError) as info:
        with require("zoo"):
            import sb3_hier_no_such_module  # noqa: F401
    assert not isinstance(info.value, MissingExtraError)
    with pytest.raises(ValueError, match="expected one or more of"):
        with require("robotics"):
            pass


def _forget(monkeypatch, *prefixes):
    """Drop already-imported sb3_hier modules so that the next import runs their module-level imports again."""
    for name in [n for n in sys.modules if n.startswith(prefixes)]:
        monkeypatch.delitem(sys.modules, name)


def test_panda_env_without_robosuite_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "robosuite", None)
    with pytest.raises(MissingExtraError, match=r"Panda envs.*pip install \"sb3-hier\[robosuite\]\""):
        gym.make("sb3_hier/PandaLift-v0")


def test_cli_without_an_extra_exits_with_one_line_naming_it(monkeypatch, tmp_path, capsys):
    from sb3_hier.__main__ import main

    monkeypatch.setitem(sys.modules, "optuna", None)
    _forget(monkeypatch, "sb3_hier.tuning.study", "sb3_hier.tuning.objective", "sb3_hier.tuning.storage")
    with pytest.raises(SystemExit) as info:
        main(["tune", "--algo", "hsac", "--env", "sb3_hier/PointMass-v0", "--trials", "1", "--timesteps", "10"])
    assert info.value.code == 2
    assert "sb3-hier tune: error: 'optuna' is not installed (needed by sb3-hier tune): pip install \"sb3-hier[tune]\"" in (
        capsys.readouterr().err
    )

    csv = tmp_path / "robustness.csv"
    csv.write_text("env,algo,force,success_mean,success_ci95\nsb3_hier/PointMass-v0,hsac,0,0.5,0.1\n")
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(SystemExit) as info:
        main(["plot", "--out", str(tmp_path), "--robustness", str(csv)])
    assert info.value.code == 2
    assert "'matplotlib' is not installed (needed by sb3-hier plot): pip install \"sb3-hier[zoo,plots]\"" in (
        capsys.readouterr().err
    )


def test_every_package_and_config_file_is_listed_for_the_wheel():
    setuptools = PYPROJECT["tool"]["setuptools"]
    on_disk = {".".join(p.parent.relative_to(ROOT).parts) for p in PACKAGE.rglob("__init__.py")}
    assert set(setuptools["packages"]) == on_disk | {"sb3_hier.zoo_configs"}, "new sub-package? list it in pyproject.toml"
    assert setuptools["package-dir"]["sb3_hier.zoo_configs"] == "zoo_configs"
    patterns = setuptools["package-data"]["sb3_hier.zoo_configs"]
    configs = sorted((ROOT / "zoo_configs").rglob("*.yml"))
    assert configs
    for path in configs:
        assert any(path.relative_to(ROOT / "zoo_configs").match(p) for p in patterns), f"{path} is not shipped"


def test_default_configs_come_from_the_package_first_then_the_checkout():
    packaged, checkout = cfg.CONFIG_DIRS
    assert packaged == PACKAGE / "zoo_configs" and checkout == ROOT / "zoo_configs"
    assert cfg.DEFAULT_CONFIG_DIR == (packaged if packaged.is_dir() else checkout)
    assert cfg.config_file("hsac") == cfg.DEFAULT_CONFIG_DIR / "hsac.yml"
    with pytest.raises(cfg.ConfigError, match=r"no default config for 'nope'.*--config"):
        cfg.config_file("nope")


@pytest.mark.slow
def test_a_regular_install_finds_its_configs(tmp_path):
    """Build the wheel, install it (no dependencies) into a folder and load a default config from outside the clone."""
    pip = [sys.executable, "-m", "pip"]
    if subprocess.run([*pip, "--version"], capture_output=True).returncode != 0:
        pytest.skip("pip is not available in this environment")
    source = tmp_path / "source"  # a copy: building in the clone would leave build/ and *.egg-info behind
    source.mkdir()
    for name in ("pyproject.toml", "README.md", "sb3_hier", "zoo_configs"):
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(ROOT / name, source / name)
    build = subprocess.run([*pip, "wheel", "--no-deps", "-q", "-w", str(tmp_path / "dist"), str(source)],
                           capture_output=True, text=True, timeout=600)  # fmt: skip
    assert build.returncode == 0, build.stderr[-3000:]
    (wheel,) = (tmp_path / "dist").glob("sb3_hier-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert {"sb3_hier/zoo_configs/hsac.yml", "sb3_hier/zoo_configs/torque/hsac.yml"} <= set(names)
    site = tmp_path / "site"
    install = subprocess.run([*pip, "install", "--no-deps", "-q", "--target", str(site), str(wheel)],
                             capture_output=True, text=True, timeout=600)  # fmt: skip
    assert install.returncode == 0, install.stderr[-3000:]
    code = (
        "import sb3_hier.experiments.config as c; "
        "print(c.DEFAULT_CONFIG_DIR); print(sorted(c.load_config('hsac', 'sb3_hier/PointMass-v0'))[:3]); "
        # the rl-zoo3 entry's default config, and a model that trains, from the installed wheel alone
        "from sb3_hier.zoo import with_default_config; print(with_default_config(['--algo', 'hsac'])[1]); "
        "from sb3_hier import HierarchicalSAC; "
        "m = HierarchicalSAC('MlpPolicy', 'sb3_hier/PointMass-v0', learning_starts=20, policy_kwargs=dict(net_arch=[8]), "
        "manager_kwargs=dict(batch_size=4, train_freq=2), seed=0).learn(60); "
        "print(m._n_updates, m._n_manager_updates, type(m.goal_box).__module__)"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path,
                         env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"})  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    lines = run.stdout.splitlines()
    assert lines[0] == str(site / "sb3_hier" / "zoo_configs")
    assert lines[2] == str(site / "sb3_hier" / "zoo_configs" / "hsac.yml")
    assert lines[3] == "40 20 sb3_hier.common.goals"  # 40 worker rounds, the manager at every 2nd
