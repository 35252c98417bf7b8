"""Seeded fuzz of the DEM API with random and hostile arguments.

Each case builds a simulation from random arguments (a share of them hostile: NaN, inf,
zero, negative, huge, booleans, wrong shapes and dtypes, ids that do not exist, requests
that cannot be met), steps it, reads it back, and sometimes drives it from two threads or
closes it under a step. Every call must either work or raise ValueError/RuntimeError with a
message; a successful step must leave every particle finite.

Cases run in a worker process with faulthandler on; the parent watches it, so a signal
(segfault, abort) or a case that runs past --case-timeout is reported with its case number
and the worker is restarted at the next case. Findings: signal, hang, nan (non-finite state
after a successful step), unexpected (an exception type other than ValueError/RuntimeError,
or an empty message). The exit status is 1 if there is any finding.

    python tools/fuzz_dem.py --seed 0 --cases 200
    python tools/fuzz_dem.py --seed 0 --cases 1 --first 57     # replay case 57 alone

Case i of seed s draws from numpy's default_rng([s, i]), so a case replays on its own; what
one case does is tools/fuzz_dem_cases.py, this file the watcher and the command line.
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import pathlib
import select
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "tools"))  # fuzz_dem_cases, what one case does

from fuzz_dem_cases import Case  # noqa: E402

def worker(seed: int, first: int, last: int, self_test: str = "") -> None:
    import faulthandler
    faulthandler.enable(all_threads=True)
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(first, last):
            print(f"BEGIN {i}", flush=True)
            if self_test and i == 0:  # checks the watcher: case 0 dies or never ends
                if self_test == "signal":
                    import signal
                    os.kill(os.getpid(), signal.SIGSEGV)
                time.sleep(3600)
            case = Case(seed, i, tmp)
            cpu = time.process_time()
            case.run()
            print("END " + json.dumps({"case": i, "calls": dict(case.calls),
                                       "findings": case.findings,
                                       "cpu_s": round(time.process_time() - cpu, 3)}), flush=True)


# ---- the watching parent ------------------------------------------------------------------------
def fuzz(seed: int, cases: int, first: int, case_timeout: float, self_test: str = "") -> dict:
    calls = collections.Counter()
    cpu: dict[int, float] = {}
    findings: list[dict] = []
    done = 0
    i = first
    end = first + cases
    while i < end:
        err = tempfile.TemporaryFile(mode="w+")
        proc = subprocess.Popen([sys.executable, __file__, "--worker", "--seed", str(seed),
                                 "--first", str(i), "--cases", str(end - i)]
                                + (["--self-test", self_test] if self_test else []),
                                stdout=subprocess.PIPE, stderr=err, text=True, bufsize=1)
        current, started = None, time.monotonic()
        while True:
            ready, _, _ = select.select([proc.stdout], [], [], 1.0)
            if ready:
                line = proc.stdout.readline()
                if not line:
                    break
                if line.startswith("BEGIN "):
                    current, started = int(line.split()[1]), time.monotonic()
                elif line.startswith("END "):
                    res = json.loads(line[4:])
                    calls.update(res["calls"])
                    cpu[res["case"]] = res["cpu_s"]
                    for f in res["findings"]:
                        findings.append({"case": res["case"], **f})
                    done += 1
                    current = None
                    i = res["case"] + 1
            elif current is not None and time.monotonic() - started > case_timeout:
                proc.kill()
                findings.append({"case": current, "kind": "hang",
                                 "error": f"no result after {case_timeout:.0f} s"})
                done += 1
                i = current + 1
                break
        proc.wait()
        if proc.returncode != 0 and current is not None and i == current:
            err.seek(0)
            tail = err.read()[-1500:]
            kind = "signal" if proc.returncode < 0 else "crash"
            findings.append({"case": current, "kind": kind, "returncode": proc.returncode,
                             "error": tail})
            done += 1
            i = current + 1
        elif proc.returncode != 0 and current is None and i < end:
            err.seek(0)
            raise RuntimeError("the fuzz worker failed between cases:\n" + err.read()[-1500:])
        err.close()
    kinds = collections.Counter(f["kind"] for f in findings)
    return {"seed": seed, "first": first, "cases": done,
            "findings_by_kind": {k: kinds.get(k, 0) for k in ("signal", "hang", "nan", "crash",
                                                               "unexpected")},
            "findings": findings, "cpu_s": round(sum(cpu.values()), 2),
            "slowest_cases_cpu_s": dict(sorted(cpu.items(), key=lambda kv: -kv[1])[:5]),
            "calls": dict(sorted(calls.items()))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cases", type=int, default=100)
    ap.add_argument("--first", type=int, default=0, help="index of the first case")
    ap.add_argument("--case-timeout", type=float, default=120.0,
                    help="seconds after which a case counts as a hang")
    ap.add_argument("--out", help="write the JSON summary here as well")
    ap.add_argument("--replay", action="store_true",
                    help="run the cases in this process, printing every refusal")
    ap.add_argument("--self-test", choices=("signal", "hang"), default="",
                    help="make case 0 die by SIGSEGV or hang, to check that the watcher "
                         "reports it and goes on")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.seed, args.first, args.first + args.cases, args.self_test)
        return 0
    if args.replay:
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(args.first, args.first + args.cases):
                case = Case(args.seed, i, tmp)
                case.verbose = True
                print(f"case {i}", file=sys.stderr)
                case.run()
                print(json.dumps({"case": i, "findings": case.findings}))
        return 0
    summary = fuzz(args.seed, args.cases, args.first, args.case_timeout, args.self_test)
    text = json.dumps(summary, indent=1)
    if args.out:
        pathlib.Path(args.out).write_text(text + "\n")
    print(json.dumps({k: v for k, v in summary.items() if k != "calls"}, indent=1))
    refused = sum(v for k, v in summary["calls"].items() if k.endswith(":refused"))
    ok = sum(v for k, v in summary["calls"].items() if k.endswith(":ok"))
    print(f"{summary['cases']} cases, {ok} calls ok, {refused} refused with a message")
    return 1 if summary["findings"] else 0


if __name__ == "__main__":
    sys.exit(main())
