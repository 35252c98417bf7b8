"""The vision stage imports only stages before it (elevator), never reward, control or the
orchestrator, and the library never imports Hydra."""
from __future__ import annotations

import ast
import pathlib

import afrlift.vision

FORBIDDEN = ("afrlift.reward", "afrlift.control", "orchestrator", "hydra", "omegaconf")


def test_vision_imports_no_later_stage():
    root = pathlib.Path(afrlift.vision.__file__).parent
    for path in root.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for n in names:
                assert not n.startswith(FORBIDDEN), f"{path.name} imports {n}"


def test_public_api_is_exported():
    from afrlift.vision import Segmenter, TransUNet, UNet, models
    assert models.UNet is UNet and models.TransUNet is TransUNet and callable(Segmenter.from_checkpoint)
