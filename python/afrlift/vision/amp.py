"""Mixed precision of a training run (``TrainConfig.amp``).

On CUDA, "auto" and "on" train under float16 autocast with a GradScaler. On the CPU, "on" forces
bfloat16 autocast, and "auto" chooses bfloat16 where the CPU has bf16 instructions (AMX-BF16 or
AVX512-BF16, which oneDNN's convolutions use) and float32 elsewhere, where bf16 is emulated and
slower. The choice depends only on the config and the CPU's instruction set, never on a timing,
so a config trains the same network on every machine with the same instructions;
``tools/bench_cpu_bf16.py`` times both precisions on a machine. A resumed run keeps the
decision recorded in its checkpoint.
"""
from __future__ import annotations

import contextlib

import torch

from afrlift.vision.train_config import TrainConfig

BF16_INSTRUCTIONS = ("amx_bf16", "avx512_bf16")
"""CPU features (as ``torch.cpu.get_capabilities`` names them) that make bf16 autocast pay."""


def autocast(device: torch.device, dtype: torch.dtype | None):
    """``torch.autocast`` to ``dtype`` on ``device``, or nothing for None (float32)."""
    if dtype is None:
        return contextlib.nullcontext()
    return torch.autocast(device_type=device.type, dtype=dtype)


def cpu_bf16_instructions() -> tuple[str, ...]:
    """Which of :data:`BF16_INSTRUCTIONS` this CPU has (empty where torch cannot tell)."""
    caps = getattr(torch.cpu, "get_capabilities", None)
    if caps is not None:
        found = caps()
        return tuple(name for name in BF16_INSTRUCTIONS if found.get(name))
    probes = (("amx_bf16", "_is_amx_tile_supported"), ("avx512_bf16", "_is_avx512_bf16_supported"))
    return tuple(name for name, probe in probes if getattr(torch.cpu, probe, lambda: False)())


def choose_amp(config: TrainConfig, device: torch.device, recorded: dict) -> tuple[torch.dtype | None, dict]:
    """The autocast dtype (None: float32) and its record for the history and checkpoints.
    ``recorded``: the decision of the run being resumed ({} for a new run)."""
    if device.type == "cuda":
        on = config.amp in ("auto", "on")
        return (torch.float16 if on else None), {"device": "cuda", "dtype": "float16" if on else "float32",
                                                 "grad_scaler": on}
    if config.amp == "on":
        return torch.bfloat16, {"device": "cpu", "dtype": "bfloat16", "reason": "forced (amp='on')"}
    if config.amp == "off":
        return None, {"device": "cpu", "dtype": "float32", "reason": "amp='off'"}
    info = recorded if "dtype" in recorded else _cpu_auto()
    return (torch.bfloat16 if info["dtype"] == "bfloat16" else None), info


def _cpu_auto() -> dict:
    found = cpu_bf16_instructions()
    if found:
        return {"device": "cpu", "dtype": "bfloat16", "reason": f"CPU bf16 instructions: {', '.join(found)}"}
    return {"device": "cpu", "dtype": "float32", "reason": "no bf16 instructions on this CPU"}
