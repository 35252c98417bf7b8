"""Training scalars for TensorBoard, where the optional ``tensorboard`` package is installed.

The segmenter's per-epoch losses and A3C's episode returns and success rate go to the log in any
case; a :class:`ScalarLog` given a directory also writes them as TensorBoard event files
(``tensorboard --logdir <dir>``). Without a directory it records nothing, so a trainer calls it
unconditionally. A directory given without ``tensorboard`` installed is an error at
construction, naming the package to install, never a silent no-op.
"""
from __future__ import annotations

import pathlib
from typing import Optional, Union


class ScalarLog:
    """``add(tag, value, step)`` to a TensorBoard event file under ``log_dir``, or nowhere."""

    def __init__(self, log_dir: Optional[Union[str, pathlib.Path]] = None) -> None:
        self.log_dir = None if log_dir is None else pathlib.Path(log_dir)
        self._writer = None
        if self.log_dir is not None:
            try:
                from torch.utils.tensorboard import SummaryWriter
            except ImportError as err:  # tensorboard is an optional extra
                raise ImportError(
                    f"ScalarLog(log_dir={str(self.log_dir)!r}) needs the 'tensorboard' package: "
                    "pip install 'afrlift[tensorboard]' (or pass log_dir=None)") from err
            self.log_dir.mkdir(parents=True, exist_ok=True)
            self._writer = SummaryWriter(log_dir=str(self.log_dir))

    @property
    def enabled(self) -> bool:
        return self._writer is not None

    def add(self, tag: str, value: float, step: int) -> None:
        if self._writer is not None:
            self._writer.add_scalar(tag, float(value), int(step))

    def flush(self) -> None:
        if self._writer is not None:
            self._writer.flush()

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self) -> "ScalarLog":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_scalars(log_dir: Union[str, pathlib.Path]) -> dict:
    """``{tag: [(step, value), ...]}`` from the event files under ``log_dir`` (for tests and
    reports), read with TensorBoard's own reader."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(log_dir))
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}
