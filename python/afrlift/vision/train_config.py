"""TrainConfig: every hyperparameter of a segmentation training run (article Table 1).

A frozen dataclass validated on construction; a bad value raises ValueError naming the key,
the value and the allowed range. Defaults are the article's UNET at laptop scale (a width-8
UNET, batch 4, lr 2e-3 annealed over a budget of optimizer steps, no median filter: see
docs/vision.md for the measurements behind each); ``TrainConfig.article_unet()`` /
``article_transunet()`` give Table 1.

The budget of a run is counted in optimizer steps (``steps``) or epochs, never in seconds, so
the same config trains the same network on any machine; ``time_limit_s`` is only a safety cap.
"""
from __future__ import annotations

import inspect
from dataclasses import asdict, dataclass, field, replace

from afrlift.validation import require, require_choice, require_number
from afrlift.vision.choices import MEDIAN_KSIZES, MODEL_NAMES

LR_SCHEDULES = ("cosine", "step", "plateau", "constant", "cosine_steps", "cosine_time")
AMP_MODES = ("auto", "on", "off")
DEVICES = ("auto", "cpu", "cuda")
TIME_CLOCKS = ("wall", "cpu")


@dataclass(frozen=True)
class TrainConfig:
    """One training run.

    model: "unet" or "transunet"; model_kwargs: keyword arguments of that class.
    epochs: most epochs to run (early stopping or ``steps`` may end sooner).
    steps: the run's budget in optimizer steps (0: none, ``epochs`` bounds it): training ends
        after this many steps, mid-epoch if need be (that epoch is then evaluated and recorded).
    batch_size: images per step (Table 1: 8).
    lr: Adam's starting learning rate (Table 1: 1e-3 UNET, 1e-4 TransUNET).
    lr_schedule: "cosine" (to lr_min over ``epochs``), "step" (× lr_gamma every lr_step epochs),
        "plateau" (× lr_gamma when test dice stalls lr_step epochs), "constant", "cosine_steps"
        (cosine to lr_min over the ``steps`` budget, set every step), "cosine_time" (cosine to lr_min over the ``time_limit_s`` seconds of training, set every step: a run
        cut short by the time limit still anneals; the lr then depends on
        measured times, so a resumed run is not bit-identical to an uninterrupted one).
    lr_min, lr_gamma, lr_step: schedule parameters.
    weight_decay: Adam's L2 term.
    grad_clip: largest gradient norm (0: no clipping).
    dice_weight: weight of a soft-dice term added to the BCE, (1 - soft dice of the batch)
        (0: BCE alone, the article's loss).
    patience: epochs without a better test dice before stopping (article: 10).
    min_delta: improvement in test dice that counts as better.
    median_ksize: median filter of the preprocessing [px] (0: none).
    augment_flips: random horizontal/vertical flips of training batches.
    crop_size: (height, width) of the random crops a UNET trains on, each a multiple of 16
        (None: whole frames). The network is fully convolutional, so it is scored and used on
        whole frames; a crop costs its share of the pixels, so a time budget sees that many
        times more samples. The discharge covers ~1 % of a window frame: most of a whole frame
        teaches nothing new.
    crops_per_image: crops of each image per epoch (with ``crop_size``): an epoch then covers
        about as many pixels as one of whole frames, and the test set is scored once per epoch.
    crop_foreground: share of the crops centred on a random material pixel of their frame
        (nnU-Net's foreground oversampling, 1/3 there); the others lie anywhere.
    amp: mixed precision. On CUDA "auto"/"on" = float16 autocast + GradScaler. On the CPU
        "auto" trains under bfloat16 autocast where the CPU has bf16 instructions (AMX-BF16 or
        AVX512-BF16) and in float32 elsewhere (decided from the instruction set, not a timing;
        recorded in the checkpoints); "on" forces bf16; "off" is float32 everywhere.
    device: "auto" (CUDA if available), "cpu" or "cuda".
    num_threads: torch CPU threads (the laptop target is 2 cores).
    data_parallel: shares of each batch computed at once, each on its own thread with
        ``num_threads // data_parallel`` torch threads, their gradients averaged in share order
        (bit-reproducible; :mod:`afrlift.vision.data_parallel`). On two cores the laptop UNET
        trains 1.56x the crops per second in two shares of 8 as in one batch of 8 on two threads.
    seed: seeds initialisation, shuffling, flips and dropout (epoch by epoch, so a resumed run
        continues exactly as an uninterrupted one).
    time_limit_s: stop before an epoch that would end after this many seconds of training
        (0: no limit); counted across resumes. With a ``steps`` budget this is a safety cap
        only (a run it stops is recorded as stopped by "time_limit": its network then depends
        on the machine).
    time_clock: what ``time_limit_s`` (and "cosine_time") counts: "wall" seconds, or "cpu":
        CPU seconds of this process divided by ``num_threads``, i.e. about the wall time of the
        run on ``num_threads`` cores of its own. The wall clock also counts time spent waiting
        for a core; the CPU clock only this run's work. The history records
        both (``epoch_seconds``, ``epoch_cpu_seconds``, and their sums).
    threshold: probability above which a pixel is material (for metrics and the Segmenter).
    progress: tqdm progress bars.
    tensorboard: also write each epoch's losses, test dice and iou, lr and extra sets' dice as
        TensorBoard scalars in ``<out_dir>/tensorboard`` (needs the optional ``tensorboard``
        package); the log gets them in any case.
    """

    model: str = "unet"
    model_kwargs: dict = field(default_factory=lambda: {"width": 8})
    epochs: int = 30
    steps: int = 2400
    batch_size: int = 4
    lr: float = 2e-3
    lr_schedule: str = "cosine_steps"
    lr_min: float = 1e-5
    lr_gamma: float = 0.5
    lr_step: int = 5
    weight_decay: float = 0.0
    grad_clip: float = 1.0
    dice_weight: float = 0.0
    patience: int = 10
    min_delta: float = 0.0
    median_ksize: int = 0
    augment_flips: bool = True
    crop_size: tuple[int, int] | None = None
    crops_per_image: int = 1
    crop_foreground: float = 0.33
    amp: str = "auto"
    device: str = "auto"
    num_threads: int = 2
    data_parallel: int = 1
    seed: int = 0
    time_limit_s: float = 1800.0
    time_clock: str = "cpu"
    threshold: float = 0.5
    progress: bool = True
    tensorboard: bool = False

    def __post_init__(self) -> None:
        require_choice("TrainConfig", "model", self.model, MODEL_NAMES)
        require(isinstance(self.model_kwargs, dict), "TrainConfig", "model_kwargs", self.model_kwargs,
                "a dict", sentence=True)
        from afrlift.vision.models import MODELS   # torch: only once a config is built
        allowed = set(inspect.signature(MODELS[self.model].__init__).parameters) - {"self"}
        for key in self.model_kwargs:
            require_choice("TrainConfig", f"model_kwargs key for {self.model}", key, sorted(allowed))
        require_number("TrainConfig", "epochs", self.epochs, 1, 100_000, integer=True)
        require_number("TrainConfig", "steps", self.steps, 0, 100_000_000, integer=True)
        require_number("TrainConfig", "batch_size", self.batch_size, 1, 4096, integer=True)
        require_number("TrainConfig", "lr", self.lr, 0.0, 1.0, lo_open=True)
        require_choice("TrainConfig", "lr_schedule", self.lr_schedule, LR_SCHEDULES)
        require_number("TrainConfig", "lr_min", self.lr_min, 0.0, self.lr)
        require_number("TrainConfig", "lr_gamma", self.lr_gamma, 0.0, 1.0, lo_open=True)
        require_number("TrainConfig", "lr_step", self.lr_step, 1, 100_000, integer=True)
        require_number("TrainConfig", "weight_decay", self.weight_decay, 0.0, 1.0)
        require_number("TrainConfig", "grad_clip", self.grad_clip, 0.0, None)
        require_number("TrainConfig", "dice_weight", self.dice_weight, 0.0, 10.0)
        require_number("TrainConfig", "patience", self.patience, 1, 100_000, integer=True)
        require_number("TrainConfig", "min_delta", self.min_delta, 0.0, 1.0)
        require_choice("TrainConfig", "median_ksize", self.median_ksize, MEDIAN_KSIZES)
        require_choice("TrainConfig", "augment_flips", self.augment_flips, (True, False))
        if self.crop_size is not None:
            crop = self.crop_size
            require(isinstance(crop, (tuple, list)) and len(crop) == 2
                    and all(isinstance(c, int) and c >= 16 and c % 16 == 0 for c in crop),
                    "TrainConfig", "crop_size", crop,
                    "None or (height, width), each a multiple of 16 and >= 16", sentence=True)
            if self.model != "unet":
                raise ValueError(f"TrainConfig.crop_size needs model 'unet' (got {self.model!r}: "
                                 "its positional encoding fixes the input size); set it to None")
            object.__setattr__(self, "crop_size", tuple(crop))
        require_number("TrainConfig", "crops_per_image", self.crops_per_image, 1, 10_000, integer=True)
        require_number("TrainConfig", "crop_foreground", self.crop_foreground, 0.0, 1.0)
        require_choice("TrainConfig", "amp", self.amp, AMP_MODES)
        require_choice("TrainConfig", "device", self.device, DEVICES)
        require_number("TrainConfig", "num_threads", self.num_threads, 1, 1024, integer=True)
        require_number("TrainConfig", "data_parallel", self.data_parallel, 1, 64, integer=True)
        require(self.batch_size % self.data_parallel == 0, "TrainConfig", "batch_size", self.batch_size,
                f"a multiple of data_parallel ({self.data_parallel}): each share gets as many images")
        require(self.num_threads % self.data_parallel == 0, "TrainConfig", "num_threads", self.num_threads,
                f"a multiple of data_parallel ({self.data_parallel}): each share gets as many threads")
        require_number("TrainConfig", "seed", self.seed, 0, 2 ** 31 - 1, integer=True)
        require_number("TrainConfig", "time_limit_s", self.time_limit_s, 0.0, None)
        require_choice("TrainConfig", "time_clock", self.time_clock, TIME_CLOCKS)
        require_number("TrainConfig", "threshold", self.threshold, 0.0, 1.0, lo_open=True, hi_open=True)
        require_choice("TrainConfig", "progress", self.progress, (True, False))
        require_choice("TrainConfig", "tensorboard", self.tensorboard, (True, False))
        if self.lr_schedule == "cosine_steps" and not self.steps:
            raise ValueError("TrainConfig.lr_schedule 'cosine_steps' needs TrainConfig.steps > 0, "
                             f"got {self.steps!r}")
        if self.lr_schedule == "cosine_time" and not self.time_limit_s:
            raise ValueError("TrainConfig.lr_schedule 'cosine_time' needs TrainConfig.time_limit_s > 0, "
                             f"got {self.time_limit_s!r}")

    def to_dict(self) -> dict:
        d = asdict(self)
        if d["crop_size"] is not None:
            d["crop_size"] = list(d["crop_size"])  # as JSON and checkpoints hold it
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "TrainConfig":
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown TrainConfig keys {sorted(unknown)}; allowed: "
                             f"{sorted(cls.__dataclass_fields__)}")
        return cls(**d)

    def replace(self, **changes) -> "TrainConfig":
        return replace(self, **changes)

    @classmethod
    def article_unet(cls) -> "TrainConfig":
        """Table 1, UNET: width 64, batch 8, 30 epochs, lr 1e-3, Adam, BCE."""
        return cls(model="unet", model_kwargs={"width": 64}, epochs=30, steps=0, batch_size=8, lr=1e-3,
                   lr_schedule="cosine", median_ksize=3, time_limit_s=0.0, time_clock="wall",
                   num_threads=16)

    @classmethod
    def article_transunet(cls) -> "TrainConfig":
        """Table 1, TransUNET: default size, batch 8, 68 epochs, lr 1e-4."""
        return cls(model="transunet", model_kwargs={}, epochs=68, steps=0, batch_size=8, lr=1e-4,
                   lr_min=1e-6, lr_schedule="cosine", median_ksize=3, time_limit_s=0.0,
                   time_clock="wall", num_threads=16)


# keys that may change when a run is resumed (they do not change what an epoch computes)
# (``epochs`` is not one: the cosine schedule is laid out over it)
RESUMABLE_CHANGES = ("time_limit_s", "time_clock", "progress", "patience", "num_threads", "tensorboard")
