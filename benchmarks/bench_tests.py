"""Wall time of the fast test tier in a fresh clone, where its first run compiles the kernels,
and again once they are cached.

    uv run python benchmarks/bench_tests.py
    uv run python benchmarks/bench_tests.py --costs docs/tables/test_costs.csv   # the README's

Copies this checkout's files (those git tracks or would track: no compiled caches, no
results) into a temporary directory, as a fresh clone has them, runs
``pytest -m "not slow and not slurm"`` there twice with this environment's interpreter and the
clone's package first on the path, and prints both wall times and their difference: what the
kernels' compile adds to the first run. Asserts nothing; a failing test tier is an error.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
FAST = "not slow and not slurm"


def timed_tier(clone, env):
    """Wall seconds of one run of the fast tier in ``clone``."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", FAST],
                   cwd=clone, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--costs", type=Path, metavar="CSV",
                    help="also write both times as one row of CSV (the README quotes "
                         "docs/tables/test_costs.csv)")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench_tests_"))
    try:
        clone = work / "clone"
        files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                               check=True, capture_output=True, text=True).stdout.split("\0")
        for name in filter(None, files):
            if (ROOT / name).is_file():
                (clone / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / name, clone / name)
        # the clone's package, not the one the environment was installed from; no SLURM probe
        env = {**os.environ, "PYTHONPATH": str(clone / "src"), "SLURM_CONF": "/dev/null"}
        first, second = timed_tier(clone, env), timed_tier(clone, env)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"fast tier (pytest -m \"{FAST}\"), {os.cpu_count()} cores: {first:.1f} s in a fresh "
          f"clone, {second:.1f} s with the kernels cached; the compile adds {first - second:.1f} s")
    if args.costs:
        pd.DataFrame([{"machine_cpus": os.cpu_count(), "fresh_clone_s": round(first, 1),
                       "cached_s": round(second, 1)}]).to_csv(args.costs, index=False)
        print(f"wrote {args.costs}")


if __name__ == "__main__":
    main()
