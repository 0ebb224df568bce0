"""The package's face: every public name has a docstring and a type stub."""
import ast
from pathlib import Path

import cloudcurves as cc

STUB = Path(__file__).resolve().parents[2] / "python" / "cloudcurves" / "__init__.pyi"


def test_every_public_name_is_documented_and_stubbed():
    tree = ast.parse(STUB.read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    for name in cc.__all__:
        assert name in stubbed, name
        assert (getattr(cc, name).__doc__ or "").strip(), name


def test_version():
    assert cc.__version__ == "0.1.0"
