"""The monitor sits after vision and reward: it imports neither control, the pipeline, the
orchestrator nor Hydra."""
from __future__ import annotations

import ast
import pathlib

import afrlift.monitor

FORBIDDEN = ("afrlift.control", "afrlift.pipeline", "orchestrator", "hydra", "omegaconf")


def test_monitor_imports_no_later_stage():
    root = pathlib.Path(afrlift.monitor.__file__).parent
    for path in root.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
            for n in names:
                assert not n.startswith(FORBIDDEN), f"{path.name} imports {n}"


def test_monitor_config_imports_without_opencv_or_torch():
    import subprocess
    import sys
    code = ("import sys; from afrlift.monitor import MonitorConfig; "
            "print(sorted(m for m in ('cv2', 'torch') if m in sys.modules))")
    root = pathlib.Path(afrlift.monitor.__file__).parents[2]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env={"PYTHONPATH": str(root), "PATH": ""})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
