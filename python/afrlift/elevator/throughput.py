"""Delivered mass flow of a run record: what the chute receives per second, full bucket width.

A record measures masses per bucket [kg] in the simulated width (a periodic slice at laptop
scale). Buckets pass the head at v / pitch per second, so the chute receives

    m_dot_out = m_o * (v / pitch) * (bucket_width / width)      [kg/s]

and the feed delivers m_dot_in = rho_bulk * v_f * feed_opening * bucket_width [kg/s]
(:meth:`afrlift.elevator.infeed.Infeed.mass_flow`). Where the feed brings more than a bucket
holds, the bucket keeps its capacity (``fill = min(capacity, m_dot * pitch / v)``), so the
delivered flow saturates at capacity * v / pitch whatever the feed.
"""
from __future__ import annotations

from afrlift.elevator.infeed import Infeed
from afrlift.elevator.bulk_material import MaterialConfig
from afrlift.elevator.scene_config import SceneConfig


def _request_parts(record) -> tuple[SceneConfig, MaterialConfig, Infeed]:
    cfg = getattr(record, "config", None)
    if not isinstance(cfg, dict) or not {"scene", "material", "infeed"} <= set(cfg):
        raise ValueError(f"record {getattr(record, 'key', '')!r} has no measurement request in its "
                         f"config (keys {sorted(cfg) if isinstance(cfg, dict) else cfg!r}); "
                         f"allowed: a RunRecord made by afrlift.elevator.measure")
    return (SceneConfig.from_dict(cfg["scene"]), MaterialConfig.from_dict(cfg["material"]),
            Infeed.from_dict(cfg["infeed"]))


def delivered_mass_flow(record) -> float:
    """Mass flow into the chute [kg/s] over the full bucket width (see the module docstring)."""
    scene, _, _ = _request_parts(record)
    return float(record.m_o * record.speed / scene.pitch * scene.bucket_width / scene.width)


def feed_mass_flow(record, feed_velocity: float | None = None) -> float:
    """Feed mass flow [kg/s] over the full width at ``feed_velocity`` [m/s] (default: the
    record's own infeed)."""
    scene, material, infeed = _request_parts(record)
    if feed_velocity is not None:
        infeed = Infeed(float(feed_velocity), "m/s")
    return infeed.mass_flow(scene.feed_opening * scene.bucket_width, material.bulk_density)
