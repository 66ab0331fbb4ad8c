"""The examples in the docstrings of the whole package run and print what they show."""

import ast
import doctest
import importlib
import pkgutil
import re
from pathlib import Path

import pytest

import beamparticle

#: every module of the package that has a docstring example
MODULES = sorted(
    info.name
    for info in pkgutil.walk_packages(beamparticle.__path__, prefix="beamparticle.")
    if ">>> " in (importlib.util.find_spec(info.name).loader.get_source(info.name) or "")
)


def test_the_package_has_docstring_examples():
    # the walk reaches every layer, not only the imaging package
    for name in ("imaging.pipeline", "lattice.failure", "drying.kelvin", "continuum.mazars"):
        assert f"beamparticle.{name}" in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failures, tried = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert tried > 0
    assert failures == 0


def _old_style_entries(doc: str) -> list[str]:
    """Entries of Parameters / Attributes sections written ``name:`` (no numpydoc type)."""
    lines = doc.expandtabs().split("\n")
    found = []
    for i in range(len(lines) - 1):
        if lines[i].strip() in ("Parameters", "Attributes") and set(lines[i + 1].strip()) == {"-"}:
            indent = len(lines[i]) - len(lines[i].lstrip())
            for line in lines[i + 2 :]:
                if line.strip() and len(line) - len(line.lstrip()) < indent:
                    break
                stripped = line.strip()
                if len(line) - len(line.lstrip()) == indent and set(stripped) == {"-"}:
                    break
                at_entry = len(line) - len(line.lstrip()) == indent
                if at_entry and re.fullmatch(r"[A-Za-z_][\w, ]*:", stripped):
                    found.append(stripped)
    return found


def test_parameters_are_written_in_numpydoc_style():
    """``name : type`` in every Parameters and Attributes section of the package."""
    root = Path(beamparticle.__file__).parent
    offenders = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
                doc = ast.get_docstring(node, clean=False)
                if doc:
                    offenders += [f"{path.name}: {entry}" for entry in _old_style_entries(doc)]
    assert offenders == []


def test_the_numpydoc_check_sees_an_untyped_parameter():
    doc = "Do it.\n\n    Parameters\n    ----------\n    size:\n        the size (m).\n    "
    assert _old_style_entries(doc) == ["size:"]
    typed = doc.replace("size:", "size : float")
    assert _old_style_entries(typed) == []
