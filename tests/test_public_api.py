"""The public API: every name in ``dvsgrasp.__all__`` resolves, and the type stub declares exactly those names."""

from __future__ import annotations

import ast
from pathlib import Path

import dvsgrasp


def test_every_public_name_resolves_and_the_stub_lists_them_all():
    stub = Path(dvsgrasp.__file__).with_suffix(".pyi")
    tree = ast.parse(stub.read_text())
    declared = {a.asname or a.name for node in tree.body if isinstance(node, ast.ImportFrom) for a in node.names}
    assert declared == set(dvsgrasp.__all__)
    for name in dvsgrasp.__all__:
        assert getattr(dvsgrasp, name) is not None, name
    # the stub's imports name the modules that really define them
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            module = __import__(f"dvsgrasp{'.' + node.module if node.module else ''}", fromlist=["_"])
            for a in node.names:
                assert hasattr(module, a.name), (node.module, a.name)
