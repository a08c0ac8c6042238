"""Benchmark of the recording reader and the collision detector on long CSV recordings: the
memory they take must not grow with the length of the recording.

Writes synthetic recordings of about 50 MB and 500 MB (60 kHz, white noise, a weak 60 Hz
pickup and a damped-sine pulse every 50 ms; written chunk by chunk, so that the generator stays
small too) under a temporary directory, analyses each in a fresh subprocess
(``recordings.open_recording`` + ``detect.detect_in_chunks``, as the workflow's analysis does),
and prints the file size, the wall time and the subprocess's peak resident memory; then, for
comparison, the 50 MB one read whole into memory (``read_recording`` + ``detect_collisions``).
The files are deleted afterwards. Asserts nothing.

    uv run python benchmarks/bench_recordings.py [--sizes-mb 50 500] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv

FS, NU = 60000.0, 60.0
NOISE, PULSE_EVERY, PULSE_AMP = 2e-3, 0.05, 0.5  # V rms, s, V
RING_F, RING_DECAY = 6000.0, 1.5e-4  # Hz, s: the sensor of config/config.yaml
DETECT = dict(n_harmonics=3, threshold_sigma=6.0, dead_time=1e-3, template_frequency=RING_F,
              template_decay=RING_DECAY, template_decays=6.0, min_samples_per_period=100,
              time_tolerance=0.2)
CHUNK = 1 << 18  # rows generated at a time


def pulse_onsets(t_lo, t_hi):
    """The onsets (s) of the pulses whose ringing reaches [t_lo, t_hi): every PULSE_EVERY s,
    offset by a fraction of a sample that changes from pulse to pulse."""
    k = np.arange(max(math.floor((t_lo - 10 * RING_DECAY) / PULSE_EVERY), 1),
                  math.ceil(t_hi / PULSE_EVERY) + 1)
    return k * PULSE_EVERY + (0.37 * k % 1.0) / FS


def write_recording(path, target_bytes, seed=0):
    """Write a CSV recording of at least ``target_bytes``, CHUNK rows at a time; return
    (rows, pulses placed)."""
    rng = np.random.default_rng(seed)
    schema = pa.schema([("time_s", pa.float64()), ("signal", pa.float32())])
    start, onsets = 0, set()
    with open(path, "wb") as f, pacsv.CSVWriter(f, schema) as w:
        while f.tell() < target_bytes:
            t = (start + np.arange(CHUNK)) / FS
            x = 0.05 * np.cos(2 * math.pi * NU * t) + rng.normal(0.0, NOISE, CHUNK)
            for t0 in pulse_onsets(t[0], t[-1]):
                lo, hi = np.searchsorted(t, [t0, t0 + 10 * RING_DECAY])
                u = t[lo:hi] - t0
                x[lo:hi] += PULSE_AMP * np.exp(-u / RING_DECAY) * np.sin(2 * math.pi * RING_F * u)
                onsets.add(round(float(t0), 9))
            w.write_table(pa.table({"time_s": t, "signal": x.astype(np.float32)}, schema=schema))
            f.flush()
            start += CHUNK
    n_pulses = sum(1 for t0 in onsets if t0 + 10 * RING_DECAY < start / FS)
    return start, n_pulses


def child(path, mode):
    """Run in the subprocess: analyse ``path``; print the figures as JSON."""
    from bouncing_bead.experiment import detect, recordings

    t0 = time.perf_counter()
    if mode == "streaming":
        rec = recordings.open_recording(path, NU, time_tolerance=DETECT["time_tolerance"])
        events, info = detect.detect_in_chunks(rec, NU, DETECT)
        n, fs = rec.n, rec.fs
    else:
        t, x, fs = recordings.read_recording(path, NU)
        events, info = detect.detect_collisions(t, x, NU, fs, DETECT)
        n = len(t)
    wall = time.perf_counter() - t0
    hwm = next((int(line.split()[1]) for line in Path("/proc/self/status").read_text()
                .splitlines() if line.startswith("VmHWM:")), None)
    print(json.dumps({"rows": n, "fs": fs, "n_detected": len(events), "sigma": info["sigma"],
                      "analysis_s": wall, "vmhwm_kb": hwm,
                      "maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))


def run_child(path, mode):
    """Analyse ``path`` in a fresh interpreter; return its figures and wall time (s)."""
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, __file__, "--child", str(path), mode],
                         capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        raise SystemExit(f"the {mode} analysis of {path} failed:\n{res.stderr[-3000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1]), wall


def import_baseline():
    """Peak RSS of a subprocess that only imports the modules (the floor of the figures)."""
    code = ("import resource; import bouncing_bead.experiment.detect, "
            "bouncing_bead.experiment.recordings; "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return int(res.stdout.strip())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes-mb", type=float, nargs="+", default=[50.0, 500.0])
    ap.add_argument("--keep", type=Path, help="write the files here and keep them")
    ap.add_argument("--child", nargs=2, metavar=("PATH", "MODE"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(*args.child)
        return
    t_start = time.perf_counter()
    tmp = args.keep or Path(tempfile.mkdtemp(prefix="bench_recordings_"))
    tmp.mkdir(parents=True, exist_ok=True)
    try:
        print(f"python {sys.version.split()[0]}, numpy {np.__version__}, "
              f"pyarrow {pa.__version__}; files under {tmp}")
        print(f"peak RSS of a subprocess that only imports the modules: "
              f"{import_baseline() / 1024:.0f} MB")
        header = (f"{'file':>10} {'rows':>11} {'duration':>9} {'mode':>10} {'write':>7} "
                  f"{'wall':>7} {'MB/s':>6} {'peak RSS':>9} {'RSS/file':>8} {'detected':>9}")
        print(header)
        print("-" * len(header))
        files = []
        for mb in args.sizes_mb:
            path = tmp / f"recording_{mb:g}MB.csv"
            t0 = time.perf_counter()
            rows, n_pulses = write_recording(path, mb * 1e6)
            files.append((path, rows, n_pulses, time.perf_counter() - t0))
        runs = [(f, "streaming") for f in files] + [(files[0], "in memory")]
        for (path, rows, n_pulses, t_write), mode in runs:
            size = path.stat().st_size / 1e6
            out, wall = run_child(path, mode)
            rss = out["vmhwm_kb"] or out["maxrss_kb"]
            print(f"{size:7.1f} MB {rows:11d} {rows / FS:8.1f}s {mode:>10} {t_write:6.1f}s "
                  f"{wall:6.1f}s {size / wall:6.1f} {rss / 1024:6.0f} MB {rss / 1024 / size:8.2f} "
                  f"{out['n_detected']:>4}/{n_pulses:<4}")
        print(f"(wall: the subprocess, interpreter start and imports included; peak RSS: its "
              f"VmHWM; ru_maxrss of all children: "
              f"{resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024:.0f} MB)")
        print(f"total {time.perf_counter() - t_start:.0f} s")
    finally:
        if args.keep is None:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
