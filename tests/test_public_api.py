"""The public API: every name in ``__all__`` of a lazily importing package (``dvsgrasp``, ``dvsgrasp.evaluate``)
resolves, and its type stub declares exactly those names."""

from __future__ import annotations

import ast
from pathlib import Path

import importlib

import pytest


@pytest.mark.parametrize("package", ["dvsgrasp", "dvsgrasp.evaluate"])
def test_every_public_name_resolves_and_the_stub_lists_them_all(package):
    pkg = importlib.import_module(package)
    stub = Path(pkg.__file__).with_suffix(".pyi")
    tree = ast.parse(stub.read_text())
    declared = {a.asname or a.name for node in tree.body if isinstance(node, ast.ImportFrom) for a in node.names}
    assert declared == set(pkg.__all__)
    for name in pkg.__all__:
        assert getattr(pkg, name) is not None, name
    # the stub's imports name the modules that really define them
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            module = importlib.import_module(f"{package}{'.' + node.module if node.module else ''}")
            for a in node.names:
                assert hasattr(module, a.name), (node.module, a.name)
