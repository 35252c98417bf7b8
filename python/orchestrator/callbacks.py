"""Hydra callback: at the end of a multirun, one table of every job's settings and metrics."""
from __future__ import annotations

import csv
import html
import json
import logging
import pathlib
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

log = logging.getLogger("orchestrator")


def collect(sweep_dir: pathlib.Path) -> list[dict]:
    """One row per job of the sweep: its overrides (key=value) and its metrics.json."""
    rows = []
    for mfile in sorted(sweep_dir.glob("*/metrics.json"), key=lambda p: (len(p.parent.name), p.parent.name)):
        job = mfile.parent
        overrides = []
        ofile = job / ".hydra" / "overrides.yaml"
        if ofile.exists():
            import yaml
            overrides = yaml.safe_load(ofile.read_text()) or []
        m = json.loads(mfile.read_text())
        row: dict[str, Any] = {"job": job.name}
        for o in overrides:
            k, _, v = str(o).partition("=")
            if k.startswith(("+experiment", "hydra", "progress", "paths")):
                continue
            row[k.lstrip("+~")] = v
        for k in ("success_rate", "within_one_step", "mean_outlet_share", "sweep_success_rate",
                  "search_success_rate", "best_outlet_share"):
            if k in m.get("metrics", {}):
                row[k] = m["metrics"][k]
        row["wall_s"] = m.get("timings", {}).get("total")
        rows.append(row)
    return rows


def write_table(rows: list[dict], sweep_dir: pathlib.Path) -> list[pathlib.Path]:
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    csv_path, html_path = sweep_dir / "sweep_table.csv", sweep_dir / "sweep_table.html"
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    fmt = lambda v: f"{v:.3g}" if isinstance(v, float) else str(v)  # noqa: E731
    body = ["<!doctype html><html><head><meta charset='utf-8'><title>afrlift sweep</title></head><body>",
            "<h1>Agent success against the reward settings</h1><table border='1'>",
            "<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>"]
    for r in rows:
        body.append("<tr>" + "".join(
            f"<td><a href='{html.escape(r['job'])}/report.html'>{html.escape(r['job'])}</a></td>" if c == "job"
            else f"<td>{html.escape(fmt(r.get(c, '')))}</td>" for c in cols) + "</tr>")
    body.append("</table></body></html>")
    html_path.write_text("\n".join(body), encoding="utf-8")
    return [csv_path, html_path]


class SweepTable(Callback):
    """``hydra.callbacks.sweep_table._target_: orchestrator.callbacks.SweepTable``."""

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = pathlib.Path(config.hydra.sweep.dir)
        rows = collect(sweep_dir)
        if not rows:
            log.warning("sweep table: no metrics.json under %s", sweep_dir)
            return
        paths = write_table(rows, sweep_dir)
        cols = [k for k in rows[0] if k != "job"]
        lines = ["  ".join(f"{k}" for k in cols)]
        for r in rows:
            lines.append("  ".join(f"{r.get(k, ''):.3g}" if isinstance(r.get(k), float) else str(r.get(k, ''))
                                   for k in cols))
        msg = "sweep table (" + str(paths[0]) + "):\n" + "\n".join(lines)
        log.info(msg)
        print(msg)
