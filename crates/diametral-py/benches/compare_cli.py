"""Speed of the Python package against the CLI (run by hand, not a test: timings are noisy).

    python crates/diametral-py/benches/compare_cli.py [PATH/TO/diametral] [THREADS]

1. A sweep of the `four-legs` preset (theta0 x rate, 2,000 designs): the CLI's designs/s
   (`diametral sweep --json`, its own timing of the evaluations) against `diametral.sweep`
   (its timing of the evaluations, and the wall time of the whole call with the arrays).
2. `simulate` of one cycle at 1 kHz: the time of the native run, the time to turn its
   samples into numpy arrays, and the whole Python call.
Best of 5 for each figure.
"""

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import diametral
from diametral import _native

REPO = Path(__file__).resolve().parents[3]
cli = sys.argv[1] if len(sys.argv) > 1 else str(REPO / "target" / "release" / "diametral")
threads = int(sys.argv[2]) if len(sys.argv) > 2 else 1
theta = "70:79.5:0.5"  # 20 values
rate = "0.1:0.3:0.002"  # 101 values -> 2,020 designs

best_cli = 0.0
with tempfile.TemporaryDirectory() as d:
    for _ in range(5):
        p = subprocess.run([cli, "sweep", "--preset", "four-legs", "--vary", f"gait.theta0_deg={theta}",
                            "--vary", f"gait.profile.rate_mps={rate}", "--threads", str(threads),
                            "--json", "--out", f"{d}/s.csv"], capture_output=True, text=True, check=True)
        best_cli = max(best_cli, json.loads(p.stdout)["designs_per_s"])

cfg = diametral.preset("four-legs")
vary = {"gait.theta0_deg": np.round(np.arange(70, 79.75, 0.5), 10),
        "gait.profile.rate_mps": np.round(np.arange(0.1, 0.3001, 0.002), 10)}
best_py, best_wall = 0.0, 0.0
for _ in range(5):
    t = time.perf_counter()
    res = diametral.sweep(cfg, vary=vary, threads=threads)
    wall = time.perf_counter() - t
    best_py = max(best_py, res.designs_per_s)
    best_wall = max(best_wall, res.designs / wall)
print(f"sweep, {res.designs} designs, {threads} thread(s):")
print(f"  CLI                      {best_cli:10.0f} designs/s")
print(f"  Python (evaluations)     {best_py:10.0f} designs/s  ({best_py / best_cli:.3f} x CLI)")
print(f"  Python (whole call)      {best_wall:10.0f} designs/s  ({best_wall / best_cli:.3f} x CLI)")

one = cfg.replace({"simulation.cycles": 1, "simulation.sample_rate_hz": 1000.0})
native, arrays, whole = [], [], []
for _ in range(5):
    t0 = time.perf_counter()
    nr = _native.simulate(one._native)
    t1 = time.perf_counter()
    nr.trajectory(), nr.legs(), nr.forces()
    t2 = time.perf_counter()
    run = diametral.simulate(one)
    run.trajectory, run.legs, run.forces
    t3 = time.perf_counter()
    native.append(t1 - t0)
    arrays.append(t2 - t1)
    whole.append(t3 - t2)
n = len(run.trajectory["t_s"])
cols = len(run.trajectory) + len(run.legs) + len(run.forces)
print(f"simulate, 1 cycle at 1 kHz ({n} samples, {cols} columns):")
print(f"  native run (forces incl.)   {min(native) * 1e3:8.3f} ms")
print(f"  numpy arrays of the tables  {min(arrays) * 1e3:8.3f} ms")
print(f"  whole Python call + arrays  {min(whole) * 1e3:8.3f} ms")
