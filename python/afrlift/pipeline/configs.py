"""The pipeline's own config sections as frozen dataclasses, validated on construction.

Each ``__post_init__`` checks its fields through :func:`afrlift.validation.require`, so a bad
value raises :class:`~afrlift.validation.InvalidValue` naming the owner, the key, the value and
what is allowed. Checks that relate two sections (the image's aspect and the scene's window)
live in :class:`afrlift.pipeline.plan.Plan`. The Hydra schema is derived from these classes:
the field docstrings below are the config's reference.
"""
from __future__ import annotations

import dataclasses
import pathlib
from dataclasses import dataclass, field

from afrlift.monitor.config import MonitorConfig
from afrlift.validation import is_int, is_real, require, require_choice
from afrlift.vision import TrainConfig
from afrlift.vision.choices import LIGHT_KINDS, unet_stride
from afrlift.vision.record_frames import RENDER_STYLES


@dataclass(frozen=True)
class DatasetConfig:
    """Synthetic segmentation data rendered from the outcome store's window frames (Alg. 2)."""

    width: int = 160
    """Image width [px] (article: 496; ours: square pixels over the scene's window)."""
    height: int = 304
    """Image height [px] (article: 320)."""
    train_images: int = 480
    """Training images (article Table 1: 3380); frames are cycled with new draws of sprites and
    style when there are fewer frames than images."""
    test_images: int = 120
    """Test images (article Table 1: 820), from records held out of training."""
    shifted_images: int = 120
    """Images of the shifted set (unseen sprites, backgrounds, light, blur): stands in for the
    article's real photographs (Fig. 19)."""
    test_record_fraction: float = 0.2
    """Fraction of the records whose frames make the test set (split by record, not by frame)."""
    sprites_per_material: int = 300
    """Procedural sprites per material (Algorithm 1 on generated photos)."""
    shifted_sprites: int = 100
    """Procedural sprites per material of the shifted set (other seed)."""
    photos: tuple[tuple[str, str], ...] = ()
    """Your own particle photos: (material, folder) pairs (the config: {material: folder});
    empty = procedural photos."""
    seed: int = 0
    """Seed of the sprite bank, the split and every render."""
    train_style: str = "training"
    """Style of the training and test frames: ``training`` (domain randomisation,
    ``StyleRanges.training()``) or ``shifted`` (the shifted set's own style, with the training
    sprites: what the network reaches on the shifted set when trained in its style, the ceiling
    of transfer). The shifted set itself is always the shifted style."""

    def __post_init__(self) -> None:
        o = "DatasetConfig"
        require_choice(o, "train_style", self.train_style, RENDER_STYLES)
        for k in ("width", "height"):
            v = getattr(self, k)
            require(is_int(v, 8, 8192), o, k, v, "integer in [8, 8192]")
            require(v % 16 == 0, o, k, v,
                    "a multiple of 16 (the networks halve the image four times; article: 496 x 320)")
        for k in ("train_images", "test_images", "shifted_images"):
            require(is_int(getattr(self, k), 1, 10**6), o, k, getattr(self, k), "integer in [1, 1e6]")
        require(is_real(self.test_record_fraction, 0.0, 1.0, lo_open=True, hi_open=True), o,
                "test_record_fraction", self.test_record_fraction, "(0, 1)")
        for k in ("sprites_per_material", "shifted_sprites"):
            require(is_int(getattr(self, k), 1, 100_000), o, k, getattr(self, k), "integer in [1, 100000]")
        object.__setattr__(self, "photos", tuple(sorted(tuple(p) for p in (
            self.photos.items() if isinstance(self.photos, dict) else self.photos))))


@dataclass(frozen=True)
class ModelSize:
    """The scale's knobs on the segmentation network, turned into ``TrainConfig.model_kwargs``."""

    model_width: int | None = None
    """Network width set by the scale (None: ``train.model_kwargs`` as given). UNET: its
    ``width`` (article: 64). TransUNET: 64 or more = the article's size (``model_kwargs`` {}),
    less = CNN widths (w, 2w, 4w) with an 8w embedding."""
    unet_widths: tuple[int, ...] | None = None
    """UNET channels per level set by the scale (None: ``model_width`` doubling per level, the
    article's shape). The laptop's [8, 8, 16, 32] keeps the full-resolution level at 8 channels
    and thins the deep ones, for <= 30 ms a frame on one core (docs/vision.md)."""
    unet_patch_size: int = 1
    """UNET patchify stem set by the scale: 1 = the article's net; 2 = a stride-2 stem and
    output so the blocks run on a quarter of the pixels (for a camera of twice the resolution
    at the same cost; the image and the crops must then be multiples of 2 * 2**depth)."""
    unet_light_channels: tuple[str, ...] = ()
    """UNET light channels set by the scale: copies of the frame divided by its local light
    (``"brightness"``, ``"colour"``) or its local log contrast (``"contrast"``) beside it
    (models/light_channels.py), so a dimmer, tinted or unevenly lit camera, or another tone
    curve, looks like the training frames (docs/vision.md). Empty: the frame alone, the
    article's input."""
    crop_size: tuple[int, int] | None = None
    """Training crops [height, width] set by the scale, for the models that can train on crops
    (UNET: ``train.crop_size``); TransUNET's positional encoding fixes its input size, so it
    trains on whole frames whatever this says. None: ``train.crop_size`` as given."""

    def __post_init__(self) -> None:
        o, uw, ps, w = "ModelSize", self.unet_widths, self.unet_patch_size, self.model_width
        if uw is not None:
            require(isinstance(uw, (list, tuple)) and 1 <= len(uw) <= 8
                    and all(is_int(k, 1, 1024) for k in uw), o, "unet_widths",
                    list(uw) if isinstance(uw, (list, tuple)) else uw,
                    "a list of 1 to 8 channel counts in [1, 1024]")
            object.__setattr__(self, "unet_widths", tuple(uw))
        require(is_int(ps, 1, 8), o, "unet_patch_size", ps, "integer in [1, 8]")
        lc = self.unet_light_channels
        require(isinstance(lc, (list, tuple)) and all(k in LIGHT_KINDS for k in lc)
                and len(set(lc)) == len(lc), o, "unet_light_channels",
                list(lc) if isinstance(lc, (list, tuple)) else lc,
                f"a list of distinct kinds among {list(LIGHT_KINDS)}")
        object.__setattr__(self, "unet_light_channels", tuple(lc))
        if w is not None:
            require(is_int(w, 1, 1024), o, "model_width", w, "integer in [1, 1024]")
        if self.crop_size is not None:
            object.__setattr__(self, "crop_size", tuple(self.crop_size))

    def model_kwargs(self, model: str, given: dict) -> dict:
        """Keyword arguments of ``model`` at this size (``given``: ``train.model_kwargs``)."""
        kw = self._shape_kwargs(model, given)
        if model == "unet" and self.unet_light_channels:
            return {**(kw or {}), "light_channels": list(self.unet_light_channels)}
        return kw

    def _shape_kwargs(self, model: str, given: dict) -> dict:
        uw, ps = self.unet_widths, self.unet_patch_size
        if self.model_width is not None:
            return model_kwargs_for(model, self.model_width, uw, ps)
        if model == "unet" and uw is not None:
            return model_kwargs_for("unet", 0, uw, ps)
        if model == "unet" and ps > 1:
            return {**(given or {}), "patch_size": ps}
        return given

    def apply(self, train: dict) -> dict:
        """The ``vision.train`` section with these knobs applied (model_kwargs, crop_size)."""
        out = dict(train)
        out["model_kwargs"] = self.model_kwargs(out["model"], out.get("model_kwargs") or {})
        if self.crop_size is not None and out["model"] == "unet":
            out["crop_size"] = list(self.crop_size)
        return out


def model_kwargs_for(model: str, width: int, unet_widths=None, unet_patch_size: int = 1) -> dict:
    """Keyword arguments of the vision model at ``width`` (a UNET takes ``unet_widths`` instead
    when they are given, and ``unet_patch_size``)."""
    if model == "unet":
        kw = {"widths": list(unet_widths)} if unet_widths else {"width": width}
        return {**kw, "patch_size": unet_patch_size} if unet_patch_size > 1 else kw
    if model == "transunet":
        if width >= 64:
            return {}
        return {"widths": [width, 2 * width, 4 * width], "embed_dim": 8 * width, "num_heads": 4,
                "mlp_dim": 16 * width, "decoder_width": 8 * width, "dropout": 0.0}
    return {}


@dataclass(frozen=True)
class VisionConfig:
    """The vision section: data, the network's training, and which masks the reward sees."""

    data: DatasetConfig = field(default_factory=DatasetConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    mask_source: str = "segmenter"
    """Masks the reward sees: 'segmenter' (the trained network on rendered frames, the article)
    or 'truth' (the compositor's ground-truth masks)."""
    samples: int = 3
    """Test images shown in the report's Fig. 18."""

    def __post_init__(self) -> None:
        o = "VisionConfig"
        require(self.mask_source in ("segmenter", "truth"), o, "mask_source", self.mask_source,
                "'segmenter' or 'truth'")
        require(is_int(self.samples, 1, 1000), o, "samples", self.samples, "integer in [1, 1000]")
        if self.train.model == "unet":        # a patch stem or a deeper net needs more than 16
            stride = unet_stride(**self.train.model_kwargs)
            for k in ("width", "height"):
                v = getattr(self.data, k)
                require(v % stride == 0, o, f"data.{k}", v,
                        f"a multiple of the UNET's stride {stride} (patch size x 2**depth)")
            crop = self.train.crop_size
            if crop is not None:
                require(all(k % stride == 0 for k in crop), o, "crop_size", list(crop),
                        f"multiples of the UNET's stride {stride} (patch size x 2**depth)")


FILL_BACKENDS = ("local", "ray")
"""Executors of the fill (``afrlift.pipeline.fill.EXECUTORS`` has one per name)."""


@dataclass(frozen=True)
class FillConfig:
    """Outcome-store fill before training: every (context, speed) a later stage will need."""

    workers: int = 2
    """Processes simulating at once (one DEM thread each)."""
    backend: str = "local"
    """Where the records are simulated: 'local' (a process pool of ``workers`` on this machine)
    or 'ray' (one Ray task per record asking for ``dem.threads`` CPUs; the records come back to
    this process, which writes the store, so the store needs no shared file system)."""
    ray_address: str = ""
    """With backend 'ray': 'auto' (the cluster this machine belongs to), a head's address
    (``host:port`` or ``ray://host:port``), or empty to start a Ray on this machine."""
    ray_max_retries: int = 3
    """With backend 'ray': retries of a task whose worker or node died, or that raised."""
    train_grid: bool = True
    """Fill every speed of the env grid for each discrete training context."""
    eval_sweeps: bool = True
    """Fill the baseline sweep grids of the evaluation scenarios."""
    sampled_contexts: int = 0
    """Dirichlet training contexts: this many contexts drawn (seeded) from the training
    distribution are filled over the whole grid; their records make the segmentation dataset
    (0: the evaluation scenarios' sweeps do)."""

    def __post_init__(self) -> None:
        o = "FillConfig"
        require(is_int(self.workers, 1, 1024), o, "workers", self.workers, "integer in [1, 1024]")
        require(self.backend in FILL_BACKENDS, o, "backend", self.backend, f"one of {list(FILL_BACKENDS)}")
        require(isinstance(self.ray_address, str), o, "ray_address", self.ray_address,
                "'auto', a head's address or '' (a Ray on this machine)")
        require(is_int(self.ray_max_retries, 0, 100), o, "ray_max_retries", self.ray_max_retries,
                "integer in [0, 100]")
        if self.backend == "ray":
            from afrlift.elevator.ray_runner import ray_available
            require(ray_available(), o, "backend", self.backend,
                    "'local' unless Ray is installed (pip install 'afrlift[ray]')")
        require(is_int(self.sampled_contexts, 0, 10**5), o, "sampled_contexts", self.sampled_contexts,
                "integer in [0, 100000]")


@dataclass(frozen=True)
class EvaluationConfig:
    """Greedy evaluation (article Section 3.2.2) and the baselines beside it."""

    table4: bool = True
    """Play the article's Table 4 scenarios of the trained materials."""
    training_contexts: bool = False
    """Also play one scenario per discrete training context, from the highest speed."""
    random_scenarios: int = 20
    """Seeded random scenarios with PSDs held out from training."""
    random_seed: int = 0
    """Seed of the random scenarios."""
    sweep_step: float = 0.05
    """Speed step [m/s] of the brute-force sweep on training contexts."""
    random_sweep_step: float = 0.05
    """Speed step [m/s] of the brute-force sweep on random scenarios (coarser at laptop)."""
    snapshots: int = 4
    """Frames shown per Table 4 trace (Figs. 24/26)."""
    agreement_records: int = 12
    """Records scored with segmenter and ground-truth masks (reward agreement)."""
    dqn_steps: int = 6000
    """Environment steps of the Stable-Baselines3 DQN baseline trained beside A3C on the same
    environment and contexts, then played greedily on the same scenarios (stage ``dqn``;
    0: off). Needs the optional extra: pip install 'afrlift[sb3]'."""
    dqn_seed: int = 0
    """Seed of the DQN baseline (network, exploration, replay sampling, environment resets)."""
    dqn_tensorboard: bool = False
    """Also write Stable-Baselines3's TensorBoard scalars of the DQN's training (under the run's
    ``dqn/tensorboard``; needs the 'tensorboard' extra). Written while it trains: a cached
    baseline is not retrained for them."""

    def __post_init__(self) -> None:
        o = "EvaluationConfig"
        require(is_int(self.random_scenarios, 0, 1000), o, "random_scenarios", self.random_scenarios,
                "integer in [0, 1000]")
        require(is_int(self.random_seed, 0, 2**31 - 1), o, "random_seed", self.random_seed,
                "integer in [0, 2**31 - 1]")
        for k in ("sweep_step", "random_sweep_step"):
            require(is_real(getattr(self, k), 0.0, 5.0, lo_open=True), o, k, getattr(self, k),
                    "a speed step in (0, 5] m/s")
        for k in ("snapshots", "agreement_records"):
            require(is_int(getattr(self, k), 1, 10_000), o, k, getattr(self, k), "integer in [1, 10000]")
        require(is_int(self.dqn_steps, 0, 10**8), o, "dqn_steps", self.dqn_steps,
                "integer in [0, 10**8] (0: no DQN baseline)")
        require(is_int(self.dqn_seed, 0, 2**31 - 1), o, "dqn_seed", self.dqn_seed,
                "integer in [0, 2**31 - 1]")


@dataclass(frozen=True)
class SweepConfig:
    """Appendix A: one material and PSD over a list of speeds (Figs. A1/A2)."""

    material: str = "wood"
    """Material name (a key of ``materials``); the PSD is the ``psd`` group's."""
    speeds: tuple[float, ...] = (0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0)
    """Belt speeds [m/s]."""

    def __post_init__(self) -> None:
        require(len(self.speeds) > 0, "SweepConfig", "speeds", list(self.speeds), "at least one speed")
        for v in self.speeds:
            require(is_real(v, 0.1, 5.0), "SweepConfig", "speeds", v, "speeds in [0.1, 5.0] m/s")
        object.__setattr__(self, "speeds", tuple(float(v) for v in self.speeds))


@dataclass(frozen=True)
class ContextsConfig:
    """Operating contexts the agent trains on (material, PSD, infeed rate)."""

    kind: str = "discrete"
    """'discrete': every material x every PSD below; 'dirichlet': PSDs drawn from a flat
    Dirichlet on a 1 % grid (article-like, full scale)."""
    materials: tuple[str, ...] = ("wood",)
    """Material names (keys of ``materials``)."""
    psds: tuple[tuple[float, ...], ...] = ()
    """Discrete PSDs (mass fractions over the psd radii); empty = the ``psd`` group's."""
    alpha: tuple[float, ...] = (1.0, 1.0, 1.0)
    """Dirichlet concentration."""
    resolution: float = 0.01
    """Dirichlet PSDs are rounded to this."""
    hold_out_table4: bool = True
    """Dirichlet: keep PSDs within min_distance of Table 4's out of training."""
    min_distance: float = 0.05
    """Largest fraction difference that counts as 'another' PSD."""
    infeed_rate: float = 0.5
    """Feed velocity [m/s] (article: 0.5)."""

    def __post_init__(self) -> None:
        o = "ContextsConfig"
        require(self.kind in ("discrete", "dirichlet"), o, "kind", self.kind, "'discrete' or 'dirichlet'")
        require(len(self.materials) > 0, o, "materials", list(self.materials), "at least one name")
        require(is_real(self.min_distance, 0.0, 1.0, hi_open=True), o, "min_distance",
                self.min_distance, "a number in [0, 1)")
        require(is_real(self.resolution, 0.0, 0.5, lo_open=True), o, "resolution",
                self.resolution, "a number in (0, 0.5]")
        require(is_real(self.infeed_rate, 0.0, 10.0, lo_open=True), o, "infeed_rate",
                self.infeed_rate, "a number in (0, 10] m/s")
        object.__setattr__(self, "materials", tuple(self.materials))
        object.__setattr__(self, "psds", tuple(tuple(float(q) for q in p) for p in self.psds))
        object.__setattr__(self, "alpha", tuple(self.alpha))


def from_mapping(cls, d: dict, **changes):
    """``cls`` from a mapping of its fields (lists become tuples where the field is a tuple)."""
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - names)
    require(not unknown, cls.__name__, ",".join(unknown), unknown, f"the keys {sorted(names)}")
    kw = {k: tuple(map(_tuple, v)) if isinstance(v, list) else v for k, v in d.items()}
    kw.update(changes)
    return cls(**kw)


def _tuple(v):
    return tuple(v) if isinstance(v, list) else v


@dataclass(frozen=True)
class MonitorStageConfig:
    """The ``monitor`` stage of a run: a camera's frames through the segmenter and Eq. (1)."""

    monitor: MonitorConfig
    """The monitoring run (input, window corners, the scene's window, Eq. (1)'s constants)."""
    out_dir: pathlib.Path
    """Where it writes (the run's ``monitor/``)."""
    own_segmenter: bool = False
    """True: ``monitor.checkpoint`` was not given, the run's own segmenter (the segmenter
    stage's best checkpoint) is used; ``monitor.checkpoint`` then only names that default."""

    def __post_init__(self) -> None:
        o = "MonitorStageConfig"
        require(isinstance(self.monitor, MonitorConfig), o, "monitor", type(self.monitor).__name__,
                "a MonitorConfig")
        require(isinstance(self.own_segmenter, bool), o, "own_segmenter", self.own_segmenter, "true or false")
        object.__setattr__(self, "out_dir", pathlib.Path(self.out_dir))
