"""Speed sweep (article Appendix A): m_o/m_i, fall-back share and hood share against belt speed.

    PYTHONPATH=python python tools/speed_sweep.py --material wood --psd uniform \
        --speeds 0.5 0.75 1.0 1.25 1.5 1.75 2.0 --out sweeps/wood

Writes ``<out>.csv`` and ``<out>.png``; records go through the outcome store (``--store``), so a
repeated sweep costs nothing.
"""
from __future__ import annotations

import argparse
import csv
import pathlib
import sys

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

from afrlift.elevator import (PSD, Infeed, MaterialConfig, MeasurementRequest,  # noqa: E402
                              OutcomeStore, RunConfig, SceneConfig)


def load(group: str, name: str) -> dict:
    return yaml.safe_load((ROOT / "conf" / group / f"{name}.yaml").read_text())


def sweep(material: str, psd: str, speeds, store_dir, scene: str = "elevator", seed: int = 0,
          buckets: int | None = None, threads: int = 1):
    sc = load("scene", scene)
    if buckets is not None:
        sc["buckets_measured"] = buckets
    base = MeasurementRequest(scene=SceneConfig.from_dict(sc),
                              material=MaterialConfig.from_dict(load("material", material)),
                              psd=PSD.from_dict(load("psd", psd)), infeed=Infeed(0.5, "m/s"),
                              seed=seed, run=RunConfig(threads=threads))
    store = OutcomeStore(store_dir)
    rows = []
    for v in speeds:
        r = store.get_or_run(base.with_speed(v))
        rows.append({"speed": v, "m_i": r.m_i, "m_o": r.m_o, "outlet_share": r.outlet_share,
                     "fallback_share": r.fallback_share, "hood_share": r.hood_share,
                     "residual_share": sum(r.extra.get("residual_mass", [0])) / max(
                         float(r.inlet_mass.sum()), 1e-12),
                     "release_deg": sum(r.extra["release_angle_deg"]) / len(r.extra["release_angle_deg"]),
                     "wall_s": r.wall_seconds, "key": r.key})
        print(f"{material}/{psd} v={v:.2f}  m_i={r.m_i:.3f} kg  m_o/m_i={r.outlet_share:.3f}  "
              f"fallback={r.fallback_share:.3f}  hood={r.hood_share:.3f}  "
              f"({r.wall_seconds:.1f} s)", flush=True)
    return rows


def write(rows, out: pathlib.Path, title: str) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.with_suffix(".csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = [r["speed"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(v, [r["outlet_share"] for r in rows], "o-", label="outlet m_o/m_i")
    ax.plot(v, [r["fallback_share"] for r in rows], "s-", label="fall-back share")
    ax.plot(v, [r["hood_share"] for r in rows], "^-", label="touched hood")
    ax.set_xlabel("belt speed [m/s]")
    ax.set_ylabel("share of inlet mass [-]")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=110)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--material", default="wood")
    ap.add_argument("--psd", default="uniform")
    ap.add_argument("--scene", default="elevator")
    ap.add_argument("--speeds", type=float, nargs="+",
                    default=[0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    ap.add_argument("--buckets", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--store", default="outcomes")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    rows = sweep(a.material, a.psd, a.speeds, a.store, a.scene, a.seed, a.buckets, a.threads)
    out = pathlib.Path(a.out or f"sweeps/{a.material}_{a.psd}")
    write(rows, out, f"{a.material}, PSD {a.psd}")
    print(f"wrote {out.with_suffix('.csv')} and {out.with_suffix('.png')}")


if __name__ == "__main__":
    main()
