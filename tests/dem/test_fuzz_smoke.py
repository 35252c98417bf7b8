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
