"""Shared fixtures of the monitor tests: one CPU thread."""
from __future__ import annotations

import pathlib
import sys

try:
    import afrlift  # noqa: F401
except ImportError:  # running from a checkout without `pip install -e .`
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "python"))

import torch  # noqa: E402

torch.set_num_threads(1)
