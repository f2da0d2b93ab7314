"""What a plain `pip install` gets: every package, the models, complete dependencies, a version.

These check the packaging configuration against the source tree; `scripts/check_wheel.py`
(run by `scripts/test`) builds the wheel, installs it in a fresh venv and runs every command.
"""

from __future__ import annotations

import ast
import fnmatch
import importlib.metadata
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.version import Version

from sim.cli import main

tomllib = pytest.importorskip("tomllib", reason="tomllib is in the standard library from 3.11")

ROOT = Path(__file__).resolve().parent.parent
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
PROJECT = CONFIG["project"]
FIRST_PARTY = {"sim", "bezier_ik"}
OPTIONAL = {"ikpy": "baselines", "mink": "baselines", "qpsolvers": "baselines", "ray": "ray"}
"""Modules that only optional features import, and the extra that installs each."""


def _requirements(specs: list[str]) -> dict[str, Requirement]:
    return {Requirement(s).name.lower().replace("_", "-"): Requirement(s) for s in specs}


CORE = _requirements(PROJECT["dependencies"])


def _imports(package: str) -> dict[str, set[str]]:
    """Top-level modules imported anywhere in a package -> the files importing them."""
    found: dict[str, set[str]] = {}
    for path in (ROOT / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                found.setdefault(name.split(".")[0], set()).add(str(path.relative_to(ROOT)))
    return found


def _third_party(package: str) -> dict[str, set[str]]:
    skip = set(sys.stdlib_module_names) | FIRST_PARTY | {"__future__"}
    return {m: files for m, files in _imports(package).items() if m not in skip}


def _distributions(module: str) -> set[str]:
    """The installed distributions that provide a module (mujoco 4 has several)."""
    names = importlib.metadata.packages_distributions().get(module, [module])
    return {name.lower().replace("_", "-") for name in names}


def test_the_solver_library_imports_numpy_only():
    assert set(_third_party("bezier_ik")) == {"numpy"}


def test_every_module_the_harness_imports_is_a_declared_dependency():
    extras = {k: _requirements(v) for k, v in PROJECT["optional-dependencies"].items()}
    for module, files in _third_party("sim").items():
        if module in OPTIONAL:
            extra = OPTIONAL[module]
            assert module in extras.get(extra, {}), f"{module} ({files}) needs the extra {extra}"
            continue
        if importlib.util.find_spec(module) is None:
            # A backport for other Pythons: declared with a marker that does not hold here.
            other = CORE.get(module)
            if other is not None and other.marker is not None and not other.marker.evaluate():
                continue
            pytest.fail(f"{module}, imported by {sorted(files)}, is not installed")
        dists = _distributions(module)
        assert dists & set(CORE), f"{module} ({sorted(files)}) is from {dists}: not a dependency"


def test_the_env_base_class_needs_are_declared():
    # gymnasium's MuJoCo base class imports `packaging`, which plain gymnasium does not bring.
    assert "mujoco" in CORE["gymnasium"].extras
    assert "packaging" in CORE


@pytest.mark.parametrize(
    ("name", "next_minor"), [("mujoco", "4.1.0"), ("gymnasium", "1.5.0")]
)
def test_version_bounds_keep_a_fresh_install_on_the_tested_minor(name, next_minor):
    spec: SpecifierSet = CORE[name].specifier
    assert Version(importlib.metadata.version(name)) in spec
    assert Version(next_minor) not in spec


def test_every_subpackage_is_found_for_the_wheel():
    from setuptools import find_packages

    include = CONFIG["tool"]["setuptools"]["packages"]["find"]["include"]
    found = set(find_packages(where=str(ROOT), include=include))
    wanted = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for top in FIRST_PARTY
        for p in (ROOT / top).rglob("__init__.py")
    }
    assert wanted <= found, f"left out of the wheel: {sorted(wanted - found)}"
    assert not {p for p in found if p.split(".")[0] not in FIRST_PARTY}


def test_package_data_ships_every_model_file():
    globs = CONFIG["tool"]["setuptools"]["package-data"]["sim"]
    models = [p.relative_to(ROOT / "sim").as_posix() for p in (ROOT / "sim/models").rglob("*")]
    missing = [m for m in models if Path(ROOT / "sim" / m).is_file()
               and not any(fnmatch.fnmatch(m, g) for g in globs)]  # fmt: skip
    assert models and not missing, f"not shipped: {missing}"


def test_the_license_file_is_mit_and_shipped():
    assert PROJECT["license"] == "MIT"
    assert PROJECT["license-files"] == ["LICENSE"]
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").startswith("MIT License")


def test_the_sdist_manifest_carries_the_tests_and_their_helpers():
    manifest = (ROOT / "MANIFEST.in").read_text(encoding="utf-8").splitlines()
    assert "graft tests" in manifest
    assert any(line.startswith("include LICENSE") for line in manifest)


def test_version_comes_from_the_package_metadata(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"bezier-ik {importlib.metadata.version('bezier-ik')}"
    assert importlib.metadata.version("bezier-ik") == PROJECT["version"]


def test_ci_runs_the_readme_test_command_which_checks_the_wheel():
    if not (ROOT / ".ci" / "run").exists():
        pytest.skip("not a checkout: an sdist carries no CI scripts")
    assert "scripts/test" in (ROOT / ".ci/run").read_text(encoding="utf-8")
    assert "scripts/check_wheel.py" in (ROOT / "scripts/test").read_text(encoding="utf-8")


def test_the_console_script_is_the_cli():
    (entry,) = [e for e in importlib.metadata.entry_points(group="console_scripts")
                if e.name == "bezier-ik"]  # fmt: skip
    assert entry.value == "sim.cli:main"
    done = subprocess.run(
        [sys.executable, "-m", "sim.cli", "--version"],
        check=False,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0 and done.stdout.startswith("bezier-ik ")
