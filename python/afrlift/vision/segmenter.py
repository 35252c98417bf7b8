"""Segmenter: a trained checkpoint in, camera frames in, boolean material masks out.

The frames get the same preprocessing the network was trained with (median filter, [0, 1]),
are padded (reflect) up to a multiple of the network's stride and cropped back, and are run
in batches. Frames of another size than the training size work (the UNET is fully
convolutional, the TransUNET interpolates its positional embedding).
"""
from __future__ import annotations

import contextlib
import math
import os

import numpy as np
import torch
import torch.nn.functional as F

from afrlift.validation import require_choice, require_number
from afrlift.vision.checkpoint import load_checkpoint, model_from_checkpoint
from afrlift.vision.models.fuse import fold_batchnorm
from afrlift.vision.preprocess import network_input, to_network_layout

AMP_MODES = ("off", "bf16")


class Segmenter:
    """Batched inference of a segmentation network.

    ``model``: a UNet/TransUNet (eval mode is set); ``median_ksize``: preprocessing median
    filter [px]; ``threshold``: probability above which a pixel is material; ``batch_size``:
    frames per forward pass; ``device``: torch device; ``num_threads``: torch CPU threads
    (None: leave as is); ``fuse``: run a copy with batch norm folded into the convolutions
    (same masks to float32 rounding, faster); ``amp``: "off" (float32) or "bf16" (bfloat16
    autocast on the CPU: faster where the CPU has bf16 units, masks differ from float32 on a
    few boundary pixels)."""

    def __init__(self, model: torch.nn.Module, *, median_ksize: int = 3, threshold: float = 0.5,
                 batch_size: int = 16, device: str | torch.device = "cpu", num_threads: int | None = None,
                 fuse: bool = True, amp: str = "off") -> None:
        require_number("", "threshold", threshold, 0.0, 1.0, lo_open=True, hi_open=True)
        require_choice("", "amp", amp, AMP_MODES)
        require_number("", "batch_size", batch_size, 1, 4096, integer=True)
        if num_threads is not None:
            require_number("", "num_threads", num_threads, 1, 1024, integer=True)
            torch.set_num_threads(num_threads)
        self.device = torch.device(device)
        self.model = model.to(self.device).eval()
        # channels-last, as its inputs (preprocess.to_network_layout); the numbers are the same
        self.net = (fold_batchnorm(self.model) if fuse else self.model).to(memory_format=torch.channels_last)
        self.amp = amp
        self.median_ksize = median_ksize
        self.threshold = threshold
        self.batch_size = batch_size
        self._logit_thr = math.log(threshold / (1 - threshold))

    @classmethod
    def from_checkpoint(cls, path: str | os.PathLike, *, device: str | torch.device = "cpu",
                        threshold: float | None = None, batch_size: int = 16,
                        num_threads: int | None = None, fuse: bool = True, amp: str = "auto") -> "Segmenter":
        """Load a checkpoint of :func:`afrlift.vision.train.train` (``best.pt`` or ``last.pt``).

        ``amp="auto"``: bfloat16 autocast on the CPU where the training run used it (it ran on
        a CPU with bf16 instructions, and its test scores were computed in bf16), float32
        otherwise; "off" / "bf16" force either."""
        state = load_checkpoint(path, map_location=device)
        if amp == "auto":
            trained = state.get("amp", {})
            amp = "bf16" if (torch.device(device).type == "cpu" and trained.get("device") == "cpu"
                             and trained.get("dtype") == "bfloat16") else "off"
        return cls(model_from_checkpoint(state), median_ksize=int(state["preprocess"]["median_ksize"]),
                   threshold=float(state["threshold"] if threshold is None else threshold),
                   batch_size=batch_size, device=device, num_threads=num_threads, fuse=fuse, amp=amp)

    @property
    def stride(self) -> int:
        return int(getattr(self.model, "stride", 1))

    @torch.inference_mode()
    def probabilities(self, frames) -> np.ndarray:
        """Material probability float32 (N, H, W) of uint8 RGB frames (N, H, W, 3), a list of
        (H, W, 3) frames of one size, or one (H, W, 3) frame (-> (H, W))."""
        arr, single = self._as_batch(frames)
        n, h, w = arr.shape[:3]
        s = self.stride
        ph, pw = (-h) % s, (-w) % s
        out = np.empty((n, h, w), np.float32)
        for i in range(0, n, self.batch_size):
            x = network_input(arr[i:i + self.batch_size], self.median_ksize, self.device)
            if ph or pw:
                x = to_network_layout(F.pad(x, (0, pw, 0, ph), mode="reflect" if min(h, w) > max(ph, pw)
                                            else "replicate"), self.device)
            with self._autocast():
                logits = self.net(x)
            logits = logits[:, 0, :h, :w].float()
            out[i:i + len(x)] = torch.sigmoid(logits).cpu().numpy()
        return out[0] if single else out

    @torch.inference_mode()
    def predict(self, frames) -> np.ndarray:
        """Boolean masks (N, H, W) (or (H, W) for one frame): probability > ``threshold``."""
        return self.probabilities(frames) > self.threshold

    __call__ = predict

    def _autocast(self):
        if self.amp == "bf16":
            return torch.autocast(device_type=self.device.type, dtype=torch.bfloat16)
        return contextlib.nullcontext()

    @staticmethod
    def _as_batch(frames) -> tuple[np.ndarray, bool]:
        if isinstance(frames, np.ndarray) and frames.ndim == 3:
            arr, single = frames[None], True
        elif isinstance(frames, np.ndarray):
            arr, single = frames, False
        else:
            frames = list(frames)
            if not frames:
                raise ValueError("frames is empty: give at least one uint8 (H, W, 3) frame")
            shapes = {np.asarray(f).shape for f in frames}
            if len(shapes) != 1:
                raise ValueError(f"frames must all have one shape, got {sorted(shapes)}")
            arr, single = np.stack([np.asarray(f) for f in frames]), False
        if arr.ndim != 4 or arr.shape[-1] != 3 or arr.dtype != np.uint8:
            raise ValueError(f"frames must be uint8 RGB (N, H, W, 3) or (H, W, 3), got {arr.dtype} {arr.shape}")
        return arr, single
