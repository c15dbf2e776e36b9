#!/usr/bin/env python3
"""Training speed of skid side by side with the PyTorch reference (issue 20).

Runs `skid bench` and the reference (`skid_torch.py --bench N --threads 1`)
for 1-D, 3-D and 2-D teaching, alternately, ROUNDS times each, one thread
each, in this one invocation, and prints ms per iteration of both, their
ratio and skid's ratio to the matmul floor. Only a ratio measured in one run
on one machine is a comparison (docs/performance.md).

Where torch (or numpy/scipy, which the reference imports) is not installed,
or the reference folder is missing, the reference is skipped with a message
saying so, and only skid's columns are filled.

Usage: scripts/bench-vs-torch.py --skid target/release/skid \
           --reference ../shared/reference/torch_skid [--rounds 2] [--iterations 100]
(`make bench-vs-torch REFERENCE=...` builds skid and runs this.)
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

# skid bench config, reference config, label.
PAIRS = [
    ("synthetic-1d", "1d", "1-D"),
    ("synthetic-3d", "3d", "3-D"),
    ("teaching-2d-sized", "2d_teach", "2-D teaching"),
]

ONE_THREAD = {
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "RAYON_NUM_THREADS": "1",
}


def fail(msg):
    print(f"bench-vs-torch: {msg}", file=sys.stderr)
    sys.exit(2)


def reference_problem(ref_dir, python):
    """None if the reference can run, else why not (one sentence with the fix)."""
    script = os.path.join(ref_dir, "skid_torch.py")
    if not os.path.isfile(script):
        return (f"no reference at {script}; pass --reference (make: REFERENCE=) "
                "the folder holding skid_torch.py")
    check = ("import importlib.util, sys; "
             "sys.exit(0 if all(importlib.util.find_spec(m) for m in "
             "('torch', 'numpy', 'scipy')) else 1)")
    if subprocess.run([python, "-c", check]).returncode != 0:
        return (f"torch, numpy or scipy is not installed for {python}; install "
                "them with `pip install torch numpy scipy` to compare")
    return None


def run_skid(skid, config, iterations):
    out = subprocess.run(
        [skid, "bench", "--config", config, "--iterations", str(iterations), "--json"],
        capture_output=True, text=True, env={**os.environ, **ONE_THREAD})
    if out.returncode != 0:
        fail(f"`{skid} bench --config {config}` failed:\n{out.stderr}")
    rows = json.loads(out.stdout)
    if len(rows) != 1:
        fail(f"`skid bench --config {config}` printed {len(rows)} rows, expected 1")
    return rows[0]


def run_reference(python, ref_dir, config, iterations, out_dir):
    cmd = [python, os.path.join(ref_dir, "skid_torch.py"), "--config", config,
           "--bench", str(iterations), "--threads", "1", "--out", out_dir,
           # The data set only has to be there; its size does not change an iteration.
           "--n-train-per", "2000", "--n-test-per", "100"]
    out = subprocess.run(cmd, capture_output=True, text=True,
                         env={**os.environ, **ONE_THREAD})
    if out.returncode != 0:
        fail(f"the reference failed ({' '.join(cmd)}):\n{out.stderr[-2000:]}")
    path = os.path.join(out_dir, f"bench_{config}_t1.json")
    with open(path) as f:
        return json.load(f)


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skid", default="target/release/skid", help="the skid binary")
    ap.add_argument("--reference", default="../shared/reference/torch_skid",
                    help="folder with the reference's skid_torch.py")
    ap.add_argument("--python", default=sys.executable,
                    help="the Python that has torch (default: this one)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--iterations", type=int, default=100,
                    help="timed iterations per run, both programs")
    ap.add_argument("--only", choices=[p[0] for p in PAIRS],
                    help="one config instead of all three")
    ap.add_argument("--json", help="also write the rows to this JSON file")
    args = ap.parse_args()
    if args.rounds < 1 or args.iterations < 1:
        fail("--rounds and --iterations must be at least 1")
    if not os.access(args.skid, os.X_OK):
        fail(f"no skid binary at {args.skid}; build it with `cargo build --release` "
             "or pass --skid")

    problem = reference_problem(args.reference, args.python)
    if problem:
        print(f"reference skipped: {problem}", file=sys.stderr, flush=True)
    pairs = [p for p in PAIRS if args.only in (None, p[0])]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {cpu_model()}, "
          f"{os.cpu_count()} cores, load {load:.1f} at start; one thread each, "
          f"{args.iterations} timed iterations per run")
    if problem:
        print(f"# reference skipped: {problem}")
    header = (f"{'round':>5}  {'config':<13} {'skid ms':>8} {'cpu ms':>7} "
              f"{'torch ms':>9} {'torch/skid':>10} {'floor ms':>8} {'skid/floor':>10}")
    print(header)
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-vs-torch-") as tmp:
        for rnd in range(1, args.rounds + 1):
            for skid_cfg, ref_cfg, label in pairs:
                s = run_skid(args.skid, skid_cfg, args.iterations)
                t = None
                if not problem:
                    t = run_reference(args.python, args.reference, ref_cfg,
                                      args.iterations, tmp)["median_ms"]
                row = dict(round=rnd, config=skid_cfg, reference_config=ref_cfg,
                           skid_ms=s["ms_per_iter"], skid_cpu_ms=s["cpu_ms_per_iter"],
                           torch_ms=t, speedup=(t / s["ms_per_iter"]) if t else None,
                           floor_ms=s["floor_ms"], ratio_to_floor=s["ratio_to_floor"])
                rows.append(row)
                torch_s = f"{t:9.2f}" if t else f"{'-':>9}"
                ratio_s = f"{row['speedup']:9.2f}x" if t else f"{'-':>10}"
                print(f"{rnd:>5}  {label:<13} {s['ms_per_iter']:8.2f} "
                      f"{s['cpu_ms_per_iter']:7.2f} {torch_s} {ratio_s} "
                      f"{s['floor_ms']:8.2f} {s['ratio_to_floor']:10.2f}", flush=True)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# load {load:.1f} at the end; skid ms and torch ms are medians of wall "
          "time per iteration, cpu ms is skid's thread CPU time")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
