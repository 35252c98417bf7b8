"""SceneConfig: the geometry of the elevator head (and, in ``full`` mode, the whole elevator).

Coordinates (metres): x horizontal toward the discharge chute, y across the bucket width,
z up; the head pulley's centre is the origin. Buckets rise on the up-leg (x < 0), pass over
the head pulley clockwise seen from the camera (-y looking toward +y), and descend on the
down-leg (x > 0); the chute lip stands beside the down-leg.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from afrlift.validation import require, require_choice, require_known_keys, require_number

_OWNER = "SceneConfig"


@dataclass(frozen=True)
class SceneConfig:
    """Everything geometric about the elevator and how one measurement is run."""

    mode: str = "head"
    """``head`` (buckets enter just below the head already filled) or ``full`` (an infeed chute on
    the up-leg above the boot fills them)."""
    slice: bool = True
    """True: a periodic slice of ``slice_width`` across y; False: the full bucket width with
    front (plexiglass side, y = 0) and back walls."""
    slice_width: float = 0.13
    """Width of the periodic slice [m]; at least two diameters of the largest sphere."""
    bucket_width: float = 0.30
    """Full width of the buckets across y [m]."""
    pulley_radius: float = 0.25
    """Head pulley radius R_p [m]: the belt runs at this radius; omega = v / R_p."""
    bucket_projection: float = 0.14
    """How far the bucket lip stands out from the belt, P [m]."""
    bucket_depth: float = 0.16
    """Length of the bucket's back plate along the belt, D [m]."""
    bucket_bottom: float = 0.06
    """How far the bucket's bottom plate stands out from the belt [m] (< projection)."""
    front_lip_angle: float = 40.0
    """Angle of the front plate above the horizontal on the up-leg [deg]; the lip must stay
    below the top of the back plate."""
    pitch: float = 0.30
    """Bucket spacing along the belt [m]."""
    belt_plate: float = 0.075
    """Length of the rigid plates the belt surface is made of [m] (chords on the pulley)."""
    acceleration: float = 1.0
    """Belt acceleration for speed changes [m/s^2]."""
    casing_clearance: float = 0.05
    """Gap between the up-leg bucket lips and the back wall of the casing [m]."""
    lip_clearance: float = 0.02
    """Gap between the down-leg bucket lips and the chute lip [m] (x_lip = R_p + P + gap)."""
    lip_height: float = -0.30
    """Height of the chute lip relative to the pulley centre [m]."""
    chute_width: float = 0.15
    """Horizontal opening of the chute from the lip to the hood's front wall [m]."""
    hood_clearance: float = 0.08
    """Gap between the bucket lip circle and the hood roof [m]."""
    fallback_level: float = -0.45
    """Top of the fall-back sink in the casing, relative to the pulley centre [m]. Material
    inside the casing (up-leg side of the chute lip) this far below the lip cannot reach the
    chute any more, so it is counted and removed here (0.15 m below the default lip)."""
    chute_sink_drop: float = 0.10
    """The chute sink begins this far below the lip [m]."""
    head_entry: float = 0.05
    """Head mode: buckets receive their fill this far below the pulley centre on the up-leg [m]."""
    lower_loop: float = 0.55
    """Head mode: length of the straight legs below the pulley centre before the belt turns
    around a virtual boot pulley [m] (a lower bound: see ``straight_length``)."""
    elevator_height: float = 1.5
    """Full mode: boot-to-head pulley centre distance [m]."""
    feed_height: float = 0.35
    """Full mode: height of the feed chute mouth above the boot pulley centre [m]."""
    feed_opening: float = 0.05
    """Length of the feed opening across the stream (x) [m]; its area is this times
    ``bucket_width``. The feed velocity times area times bulk density is the mass flow."""
    window: tuple[float, float, float, float] = (0.05, 0.56, -0.55, 0.42)
    """Plexiglass window (x_min, x_max, z_min, z_max) on the front wall [m]: a rectangle of the
    head's front wall, so it lies inside the casing (between the back wall and the hood's front
    wall, below the roof). The default spans the lip to the hood's front wall and the discharge
    from the top of the pulley to below the lip; 0.51 m x 0.97 m, so the camera's image is taller
    than wide (square pixels: 320 x 608 px at laptop scale)."""
    reward_height: float = 0.30
    """Height of the reward window above and below the chute lip [m]."""
    reward_reach: float = 0.25
    """Horizontal reach of the reward window each side of the chute lip [m]."""
    buckets_measured: int = 3
    """Buckets measured per record (article: 5)."""
    air_density: float = 1.2
    """Air density [kg/m^3] for sphere drag (0 switches drag off)."""
    air_viscosity: float = 1.8e-5
    """Air dynamic viscosity [Pa s]."""

    def __post_init__(self) -> None:
        o = _OWNER
        require_choice(o, "mode", self.mode, ("head", "full"), sentence=False)
        require(isinstance(self.slice, bool), o, "slice", self.slice, "true or false")
        require_number(o, "slice_width", self.slice_width, 0.125, 5.0, sentence=False)
        require_number(o, "bucket_width", self.bucket_width, 0.12, 5.0, sentence=False)
        require_number(o, "pulley_radius", self.pulley_radius, 0.05, 3.0, sentence=False)
        require_number(o, "bucket_projection", self.bucket_projection, 0.03, 1.0, sentence=False)
        require_number(o, "bucket_depth", self.bucket_depth, 0.03, 1.0, sentence=False)
        require_number(o, "bucket_bottom", self.bucket_bottom, 0.0, self.bucket_projection, hi_open=True, sentence=False)
        hi_angle = math.degrees(math.atan2(self.bucket_depth,
                                           self.bucket_projection - self.bucket_bottom))
        require_number(o, "front_lip_angle", self.front_lip_angle, 10.0, hi_angle, hi_open=True, sentence=False)
        require_number(o, "pitch", self.pitch, 1.2 * self.bucket_depth, 5.0, sentence=False)
        require_number(o, "belt_plate", self.belt_plate, 0.01, self.pitch, sentence=False)
        require_number(o, "acceleration", self.acceleration, 0.01, 100.0, sentence=False)
        require_number(o, "casing_clearance", self.casing_clearance, 0.01, 1.0, sentence=False)
        require_number(o, "lip_clearance", self.lip_clearance, 0.01, 1.0, sentence=False)
        require_number(o, "lip_height", self.lip_height, -3.0, self.pulley_radius, sentence=False)
        require_number(o, "chute_width", self.chute_width, 0.05, 5.0, sentence=False)
        require_number(o, "hood_clearance", self.hood_clearance, 0.02, 3.0, sentence=False)
        require_number(o, "fallback_level", self.fallback_level, -10.0, self.lip_height - 0.05, sentence=False)
        require_number(o, "chute_sink_drop", self.chute_sink_drop, 0.02, 2.0, sentence=False)
        require_number(o, "head_entry", self.head_entry, 0.0, 2.0, sentence=False)
        require_number(o, "lower_loop", self.lower_loop, -self.fallback_level + 0.1, 20.0, sentence=False)
        require_number(o, "elevator_height", self.elevator_height, 2 * self.pulley_radius + 0.5, 100.0, sentence=False)
        require_number(o, "feed_height", self.feed_height, 0.0, self.elevator_height - 0.5, sentence=False)
        require_number(o, "feed_opening", self.feed_opening, 0.005, 2.0, sentence=False)
        require(len(self.window) == 4, o, "window", self.window, "(x_min, x_max, z_min, z_max)")
        object.__setattr__(self, "window", tuple(float(v) for v in self.window))
        x0, x1, z0, z1 = self.window
        require(x1 > x0 and z1 > z0, o, "window", self.window, "x_max > x_min and z_max > z_min")
        # The window is part of the head's front wall: past the hood's front wall or above the
        # roof the camera would look at the outside of the casing.
        tol = 1e-9
        require(x0 >= self.x_back - tol and x1 <= self.x_front + tol and z1 <= self.z_roof + tol,
                o, "window", self.window,
                f"inside the head casing: x from the back wall ({self.x_back:.3f} m) to the hood's "
                f"front wall ({self.x_front:.3f} m = lip radius + lip_clearance + chute_width) and "
                f"z up to the roof ({self.z_roof:.3f} m)")
        require_number(o, "reward_height", self.reward_height, 0.01, 5.0, sentence=False)
        require_number(o, "reward_reach", self.reward_reach, 0.01, 5.0, sentence=False)
        require_number(o, "buckets_measured", self.buckets_measured, 1, 50, integer=True, sentence=False)
        require_number(o, "air_density", self.air_density, 0.0, 10.0, sentence=False)
        require_number(o, "air_viscosity", self.air_viscosity, 1e-7, 1e-2, sentence=False)

    @property
    def width(self) -> float:
        """Simulated width across y [m]."""
        return self.slice_width if self.slice else self.bucket_width

    def max_skin(self, r_max: float) -> float:
        """Thickest neighbour skin [m] the DEM core accepts with spheres up to ``r_max``: a
        periodic slice must stay twice the largest contact reach 2 (2 r_max + skin) wide
        (less 0.1 mm of margin); unbounded without a slice."""
        return 0.5 * self.width - 2.0 * r_max - 1e-4 if self.slice else math.inf

    @property
    def straight_length(self) -> float:
        """Length of the straight legs of the simulated belt loop [m]: ``lower_loop`` (head mode)
        or ``elevator_height`` (full mode), lengthened so that the loop is a whole number of
        pitches and every bucket has its neighbours at exactly one pitch."""
        nominal = self.elevator_height if self.mode == "full" else self.lower_loop
        arcs = 2.0 * math.pi * self.pulley_radius
        n = math.ceil((2.0 * nominal + arcs) / self.pitch - 1e-9)
        return 0.5 * (n * self.pitch - arcs)

    @property
    def lip_radius(self) -> float:
        """Radius of the bucket lip circle around the pulley centre [m]."""
        return self.pulley_radius + self.bucket_projection

    @property
    def x_back(self) -> float:
        """x of the casing's back wall (up-leg side) [m]."""
        return -(self.lip_radius + self.casing_clearance)

    @property
    def x_lip(self) -> float:
        """x of the chute lip (top of the down-leg wall) [m]."""
        return self.lip_radius + self.lip_clearance

    @property
    def x_front(self) -> float:
        """x of the hood's front wall, the far side of the chute [m]."""
        return self.x_lip + self.chute_width

    @property
    def z_roof(self) -> float:
        """z of the hood's roof [m]."""
        return self.lip_radius + self.hood_clearance

    def to_dict(self) -> dict:
        d = asdict(self)
        d["window"] = list(self.window)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SceneConfig":
        d = dict(d)
        if "window" in d:
            d["window"] = tuple(d["window"])
        require_known_keys(_OWNER, d, (f.name for f in fields(cls)))
        return cls(**d)
