"""What the benchmarks share: timing and writing their figures."""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def best_time(fn, repeat, number):
    """Best mean over ``repeat`` batches of ``number`` calls (s per call)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def best_times(fns, repeat):
    """Best mean time (s per call) of each ``name: (fn, number)``, timed in
    turns: every round times each function once, so a slow phase of the
    machine (this one has them, up to +-50 %) falls on all of them alike
    and their ratios stay fair."""
    best = {name: np.inf for name in fns}
    for _ in range(repeat):
        for name, (fn, number) in fns.items():
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            best[name] = min(best[name], (time.perf_counter() - t0) / number)
    return best


def write_figures(name, figures):
    """Write ``results/benchmarks/<name>.json`` atomically; returns its path."""
    out = ROOT / "results" / "benchmarks" / f"{name}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(figures, indent=2))
    tmp.replace(out)
    print(f"  written {out.relative_to(ROOT)}")
    return out


def cold_first_call(statement):
    """Seconds a fresh process with an empty numba cache spends on ``statement``
    (JIT compilation and the first call), after importing halfcar."""
    code = ("import sys, time; sys.path.insert(0, %r); import numpy as np; "
            "import halfcar as hc; t0 = time.perf_counter(); %s; "
            "print(time.perf_counter() - t0)" % (str(ROOT), statement))
    with tempfile.TemporaryDirectory() as cache_dir:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
        out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                             capture_output=True, text=True, cwd=ROOT)
    return float(out.stdout.strip().splitlines()[-1])
