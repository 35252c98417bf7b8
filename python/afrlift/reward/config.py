"""RewardConfig: every constant of the reward (article Section 2.2.4, Eq. 1) in one frozen record.

Validated when built: a bad value raises :class:`~afrlift.validation.InvalidValue` (a
``ValueError``) naming the key, the value and the allowed range, so a Hydra config with a typo
fails at start-up, not in the middle of training.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from afrlift.validation import require, require_known_keys, require_number

_OWNER = "RewardConfig"


@dataclass(frozen=True)
class RewardConfig:
    """Constants of the outlier removal and of Equation (1).

    Equation (1), with ``share`` the fraction of white pixels in the reward window that lie
    outside the red (fall-back) region and ``red = 1 - share``::

        R = success_reward + throughput_weight * q           if m_o >= success_ratio * m_i
        R = penalty_offset + share                           elif red > red_threshold
        R = base_offset + share_weight * share
            + speed_weight * (1 - norm(v))                   otherwise

    with ``norm(v) = (v - speed_min) / (speed_max - speed_min)`` clipped to [0, 1] and ``q`` the
    delivered mass flow into the chute over the feed mass flow at ``throughput_reference``
    (:mod:`afrlift.elevator.throughput`). ``throughput_weight`` 0 (the default) is the article's
    Eq. (1) exactly; above 0, every successful state still outranks every other one and, among
    successful states, the one delivering more material per second ranks higher.
    """

    eps_px: float = 30.0
    """DBSCAN radius [px] at the reference resolution (article: 30 at 496 x 320)."""
    reference_width: int = 496
    """Image width [px] at which ``eps_px`` holds."""
    reference_height: int = 320
    """Image height [px] at which ``eps_px`` holds."""
    mask_pool: int = 1
    """Masks are reduced by this factor on each axis before Eq. (1): a reduced pixel is
    material where at least half of its block is (the compositor's own rule for its masks),
    and ``eps_px`` is scaled to the reduced size. A segmenter run at twice the resolution
    then pays the reward of one at the base resolution (the outlier removal's cost grows with
    the pixels). 1: the masks as they are."""
    min_samples: int = 5
    """DBSCAN core-point count (itself included); the article names only eps, so this is
    scikit-learn's default. Not scaled with the resolution."""
    remove_outliers: bool = True
    """Remove DBSCAN noise pixels before counting (article: yes)."""
    red_threshold: float = 0.30
    """Penalty branch when more than this fraction of the window's material is in the red region."""
    penalty_offset: float = -2.0
    """Offset of the penalty branch."""
    base_offset: float = -1.0
    """Offset of the shaped branch."""
    share_weight: float = 0.9
    """Weight of the outside-red share in the shaped branch."""
    speed_weight: float = 0.1
    """Weight of (1 - normalised speed) in the shaped branch."""
    success_reward: float = 2.0
    """Reward when the outlet receives enough of the inlet mass (also ends the episode)."""
    success_ratio: float = 0.95
    """Success when m_o >= success_ratio * m_i."""
    speed_min: float = 0.5
    """Lowest belt speed [m/s], normalised to 0."""
    speed_max: float = 2.0
    """Highest belt speed [m/s], normalised to 1."""
    throughput_weight: float = 0.0
    """Weight of the delivered mass flow q in the success branch (0: the article's Eq. 1)."""
    throughput_reference: float = 1.0
    """Feed velocity [m/s] whose feed mass flow makes q = 1 (material- and scene-independent
    scale: q is the delivered flow in units of that feed)."""

    def __post_init__(self) -> None:
        require_number(_OWNER, "eps_px", self.eps_px, 0.0, 1e4, lo_open=True, sentence=False)
        for name in ("reference_width", "reference_height", "min_samples"):
            require_number(_OWNER, name, getattr(self, name), 1, 100_000, integer=True, sentence=False)
        require_number(_OWNER, "mask_pool", self.mask_pool, 1, 16, integer=True, sentence=False)
        require(isinstance(self.remove_outliers, bool), _OWNER, "remove_outliers",
                self.remove_outliers, "true or false")
        require_number(_OWNER, "red_threshold", self.red_threshold, 0.0, 1.0, hi_open=True, sentence=False)
        for name in ("penalty_offset", "base_offset", "success_reward"):
            require_number(_OWNER, name, getattr(self, name), -100.0, 100.0, sentence=False)
        require_number(_OWNER, "share_weight", self.share_weight, 0.0, 100.0, sentence=False)
        require_number(_OWNER, "speed_weight", self.speed_weight, 0.0, 100.0, sentence=False)
        require_number(_OWNER, "success_ratio", self.success_ratio, 0.0, 1.0, lo_open=True, sentence=False)
        require_number(_OWNER, "speed_min", self.speed_min, 0.0, 100.0, lo_open=True, sentence=False)
        require_number(_OWNER, "speed_max", self.speed_max, self.speed_min, 100.0, lo_open=True, sentence=False)
        require_number(_OWNER, "throughput_weight", self.throughput_weight, 0.0, 100.0, sentence=False)
        require_number(_OWNER, "throughput_reference", self.throughput_reference, 0.0, 10.0, lo_open=True, sentence=False)

    def eps_for(self, width: int, height: int) -> float:
        """DBSCAN radius [px] for an image of width x height: ``eps_px`` scaled by the
        geometric mean of the two resolution ratios."""
        if width < 1 or height < 1:
            raise ValueError(f"image size must be positive, got {width} x {height} px")
        scale = math.sqrt((width / self.reference_width) * (height / self.reference_height))
        return self.eps_px * scale

    def normalised_speed(self, speed: float) -> float:
        """Belt speed [m/s] mapped to [0, 1] over speed_min..speed_max (clipped)."""
        v = (float(speed) - self.speed_min) / (self.speed_max - self.speed_min)
        return min(1.0, max(0.0, v))

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "RewardConfig":
        """Build from a mapping; an unknown key is an error that lists the known ones."""
        require_known_keys(_OWNER, d, (f.name for f in fields(cls)))
        return cls(**dict(d))
