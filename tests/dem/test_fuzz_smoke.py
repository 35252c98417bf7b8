"""A short run of tools/fuzz_dem.py: seeded hostile DEM API cases in a watched worker process
end with no signal, no hang, no NaN after a successful step and no unexpected exception."""
import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_fuzz_cases_of_seed_0_have_no_findings(tmp_path):
    out = tmp_path / "fuzz.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "fuzz_dem.py"), "--seed", "0",
                           "--cases", "25", "--case-timeout", "120", "--out", str(out)],
                          env=env, capture_output=True, text=True)
    summary = json.loads(out.read_text())
    assert summary["findings"] == [], summary["findings"]
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert summary["cases"] == 25
    calls = summary["calls"]
    # the cases reached the core: steps ran, and hostile arguments were refused with a message
    assert calls.get("step:ok", 0) > 10 and sum(v for k, v in calls.items()
                                                if k.endswith(":refused")) > 25


def _fuzz(tmp_path, *extra):
    out = tmp_path / "fuzz.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "fuzz_dem.py"), "--seed", "0",
                           "--out", str(out), *extra], env=env, capture_output=True, text=True)
    return proc, json.loads(out.read_text())


def test_fuzz_reports_a_signal_with_its_case_and_goes_on(tmp_path):
    proc, summary = _fuzz(tmp_path, "--cases", "3", "--self-test", "signal")
    assert proc.returncode == 1
    assert summary["cases"] == 3 and summary["findings_by_kind"]["signal"] == 1
    f = summary["findings"][0]
    assert f["case"] == 0 and f["kind"] == "signal" and f["returncode"] == -11
    assert "Segmentation fault" in f["error"]  # faulthandler's report of the worker


def test_fuzz_reports_a_hang_with_its_case_and_goes_on(tmp_path):
    proc, summary = _fuzz(tmp_path, "--cases", "2", "--self-test", "hang", "--case-timeout", "3")
    assert proc.returncode == 1
    assert summary["cases"] == 2 and summary["findings_by_kind"]["hang"] == 1
    assert summary["findings"][0]["case"] == 0 and summary["findings"][0]["kind"] == "hang"
