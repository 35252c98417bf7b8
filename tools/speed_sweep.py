"""Speed sweep (article Appendix A): m_i, m_o and the window share outside the red region
against belt speed, through the pipeline's fill and sweep stages.

    python tools/speed_sweep.py --material wood --speeds 0.5 0.75 1.0 1.25 1.5 1.75 2.0 \
        --out sweeps/wood -- psd=uniform fill.workers=2

Extra arguments after ``--`` are Hydra overrides of ``+experiment=sweep`` (the schema checks
them). Writes ``<out>/sweep/sweep.csv``, the figure and ``report.html``; records go through the
outcome store under ``paths.cache_dir``, so a repeated sweep costs nothing.
"""
from __future__ import annotations

import argparse
import pathlib

from orchestrator.compose import ROOT, compose_plan
from orchestrator.pipeline import run_stages


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--material", default="wood")
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    ap.add_argument("--out", type=pathlib.Path, default=None)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (after --)")
    a = ap.parse_args(argv)
    speeds = ",".join(f"{v:g}" for v in a.speeds)
    plan = compose_plan(["+experiment=sweep", f"sweep.material={a.material}", f"sweep.speeds=[{speeds}]",
                         *a.overrides], ROOT)
    out = (a.out or pathlib.Path("sweeps") / a.material).resolve()
    sw = run_stages(plan, out)["stages"]["sweep"]
    rows = (out / "sweep" / "sweep.csv").read_text().splitlines()
    print("\n".join(rows))
    print(f"best outlet share {sw['best_outlet_share']:.3f} at {sw['best_speed']:.2f} m/s; wrote "
          f"{out / 'sweep' / 'sweep.csv'} and {out / 'report.html'}")


if __name__ == "__main__":
    main()
