"""The whole pipeline at TINY size: stages in order, artifacts in the output directory,
caching by content (a rerun simulates and trains nothing; a reward change retrains only the
agent), the Appendix A sweep, and the report opened in headless Chromium."""
from __future__ import annotations

import csv
import html.parser
import json
import os
import shutil
import subprocess
import sys

import pytest

from orchestrator import run

from conftest import ROOT, TINY, compose_cfg

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_wood_run_writes_config_logs_models_csvs_figures_and_report(tiny_run):
    out, metric, m = tiny_run
    for f in ("config_resolved.yaml", "metrics.json", "report.html", "a3c/model.pt", "a3c/steps.csv",
              "a3c/episodes.csv", "evaluation/comparison.csv",
              "evaluation/traces.json", "segmenter_history.json", "segmenter/best.pt"):
        assert (out / f).is_file() and (out / f).stat().st_size > 0, f
    figs = {p.name for p in (out / "figures").glob("*.png")}
    for prefix in ("fig14", "fig15", "fig18", "fig19", "fig20", "fig21", "fig22", "trace_train_00"):
        assert any(n.startswith(prefix) for n in figs), (prefix, figs)
    st = m["stages"]
    assert st["fill"]["simulated"] == st["fill"]["states"] == 3          # 1 context x 3 speeds
    assert 0.0 <= metric <= 1.0 and metric == m["metrics"]["success_rate"]
    assert m["metrics"]["scenarios"] == 1                                # the training context
    text = (out / "report.html").read_text()
    for words in ("Table 1", "Table 2", "Table 3", "Table 4", "31,037,633", "0.9725", "1.05"):
        assert words in text, words


def test_dqn_baseline_sits_beside_the_agent_in_the_comparison_and_the_report(tiny_run):
    out, _, m = tiny_run
    dqn = m["stages"]["dqn"]
    assert dqn["summary"]["timesteps"] == 600 and not dqn["cached"]
    assert 1 <= dqn["summary"]["n_simulations"] <= 3                    # 1 context x 3 speeds
    assert dqn["metrics"]["scenarios"] == m["metrics"]["scenarios"] == 1
    traces = json.loads((out / "dqn" / "traces.json").read_text())
    rows = list(csv.DictReader(open(out / "evaluation" / "comparison.csv")))
    assert len(rows) == len(traces) == 1
    assert float(rows[0]["dqn_final_speed"]) == traces[0]["speeds"][-1]
    assert int(rows[0]["dqn_simulations"]) == len(set(traces[0]["speeds"]))
    assert rows[0]["dqn_success"] == str(traces[0]["success"])
    assert (out / "dqn" / "weights.pt").stat().st_size > 0
    text = (out / "report.html").read_text()
    assert "DQN reached it" in text and "DQN (Stable-Baselines3)" in text


def test_rerun_with_everything_cached_simulates_and_trains_nothing(tiny_run, cache_dir, tmp_path):
    cfg = compose_cfg(["+experiment=wood", *TINY], cache_dir)
    run(cfg, out_dir=tmp_path, base_dir=ROOT)
    m = json.loads((tmp_path / "metrics.json").read_text())
    st = m["stages"]
    assert st["fill"]["simulated"] == 0
    assert st["dataset"]["cached"] and st["segmenter"]["cached"] and st["a3c"]["cached"]
    assert st["dqn"]["cached"] and st["dqn"]["metrics"] == tiny_run[2]["stages"]["dqn"]["metrics"]
    assert m["metrics"] == tiny_run[2]["metrics"]                      # same agent, same answer


def test_changing_a_reward_constant_retrains_only_the_agent(tiny_run, cache_dir, tmp_path):
    cfg = compose_cfg(["+experiment=wood", *TINY, "reward.speed_weight=0.2"], cache_dir)
    run(cfg, out_dir=tmp_path, base_dir=ROOT)
    st = json.loads((tmp_path / "metrics.json").read_text())["stages"]
    assert st["fill"]["simulated"] == 0 and st["dataset"]["cached"] and st["segmenter"]["cached"]
    assert not st["a3c"]["cached"]
    assert st["a3c"]["key"] != tiny_run[2]["stages"]["a3c"]["key"]


def test_sweep_experiment_plots_appendix_a_from_the_store(tiny_run, cache_dir, tmp_path):
    cfg = compose_cfg(["+experiment=sweep", *TINY, "sweep.speeds=[1.0,1.5,2.0]"], cache_dir)
    best = run(cfg, out_dir=tmp_path, base_dir=ROOT)
    rows = (tmp_path / "sweep" / "sweep.csv").read_text().splitlines()
    assert len(rows) == 4 and (tmp_path / "figures" / "figA1_wood_sweep.png").stat().st_size > 0
    assert 0.0 <= best <= 1.0
    assert json.loads((tmp_path / "metrics.json").read_text())["timings"]["sweep"] < 60   # store hits


class _Imgs(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.src = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.src.append(dict(attrs).get("src"))


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (apt-get install chromium)")
def test_report_opens_in_headless_chromium_and_every_figure_loads(tiny_run, tmp_path):
    out = tiny_run[0]
    report = out / "report.html"
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run",
             f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([CHROMIUM, *flags, "--dump-dom", report.as_uri()], capture_output=True,
                         text=True, timeout=120, check=True).stdout
    parser = _Imgs()
    parser.feed(dom)
    assert len(parser.src) >= 8, dom[:500]
    for src in parser.src:
        png = out / src
        assert png.is_file() and png.stat().st_size > 1000, src
        assert png.read_bytes()[:8] == PNG_MAGIC, src
    # the browser decodes them: every <img> reports a natural width once loaded
    probe = tmp_path / "probe.html"
    probe.write_text(report.read_text().replace(
        "</body>", "<script>window.onload=()=>{document.title='loaded:'+[...document.images]"
                   ".map(i=>i.complete&&i.naturalWidth>0?1:0).join('')}</script></body>"))
    shutil.copytree(out / "figures", tmp_path / "figures")
    dom2 = subprocess.run([CHROMIUM, *flags, "--virtual-time-budget=5000", "--dump-dom", probe.as_uri()],
                          capture_output=True, text=True, timeout=120, check=True).stdout
    title = dom2.split("<title>")[1].split("</title>")[0]
    assert title == "loaded:" + "1" * len(parser.src), title
    shot = tmp_path / "report.png"
    subprocess.run([CHROMIUM, *flags, f"--screenshot={shot}", "--window-size=1200,2400", report.as_uri()],
                   capture_output=True, timeout=120, check=True)
    assert shot.read_bytes()[:8] == PNG_MAGIC and shot.stat().st_size > 10_000


@pytest.mark.slow   # 2 Hydra jobs in loky processes, each with 2 spawned A3C workers: 20 s idle, 130 s loaded
def test_reward_sweep_multirun_with_joblib_ends_with_a_success_table(tiny_run, cache_dir, tmp_path):
    env = dict(os.environ, AFRLIFT_CACHE=str(cache_dir))
    cmd = [sys.executable, "-m", "orchestrator", "-m", "+experiment=reward_sweep", *TINY,
           "hydra.sweeper.params=null", "reward.speed_weight=0.1,0.2",
           f"hydra.sweep.dir={tmp_path / 'multi'}", "hydra.launcher.n_jobs=2"]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=400)
    assert proc.returncode == 0, proc.stderr[-3000:]
    table = (tmp_path / "multi" / "sweep_table.csv").read_text().splitlines()
    assert table[0].startswith("job,") and "reward.speed_weight" in table[0] and "success_rate" in table[0]
    assert len(table) == 3
    assert (tmp_path / "multi" / "sweep_table.html").exists()
    assert "joblib" in (tmp_path / "multi" / "0" / ".hydra" / "hydra.yaml").read_text()


def test_bad_value_on_the_command_line_exits_with_the_key_value_and_range(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "orchestrator", "+experiment=wood",
                           "scene.pulley_radius=9", f"hydra.run.dir={tmp_path}"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "scene" in proc.stderr and "pulley_radius' = 9" in proc.stderr \
        and "allowed: a number in [0.05, 3.0]" in proc.stderr


def test_training_in_the_shifted_style_renders_train_and_test_frames_so_and_keeps_the_shifted_set(
        tiny_run, cache_dir, tmp_path):
    from afrlift.vision import StyleRanges
    from afrlift.vision.dataset import load_manifest
    cache = tmp_path / "cache"
    shutil.copytree(cache_dir, cache, ignore=shutil.ignore_patterns("locks"))
    cfg = compose_cfg(["+experiment=wood", *TINY, "stages=[fill,dataset]", "vision.data.train_style=shifted"], cache)
    run(cfg, out_dir=tmp_path / "run", base_dir=ROOT)
    st = json.loads((tmp_path / "run" / "metrics.json").read_text())["stages"]["dataset"]
    default = tiny_run[2]["stages"]["dataset"]
    assert st["key"] != default["key"] and not st["cached"]          # another dataset, rendered anew
    ceiling, usual = (cache / "vision" / "datasets" / st["key"]), (cache / "vision" / "datasets" / default["key"])
    shifted = StyleRanges.shifted().to_dict()
    for split in ("train", "test"):
        m = load_manifest(ceiling / split)
        assert m.data["style"] == shifted
        assert m.data["sprites"] == load_manifest(usual / split).data["sprites"]   # the training sprites
    same = [(it["image_sha256"], it["mask_sha256"]) for it in load_manifest(ceiling / "shifted").data["items"]]
    assert same == [(it["image_sha256"], it["mask_sha256"]) for it in load_manifest(usual / "shifted").data["items"]]
