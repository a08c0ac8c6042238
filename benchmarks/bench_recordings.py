"""Benchmark of the recording reader and the collision detector on long CSV recordings: the
memory they take must not grow with the length of the recording.

Writes synthetic recordings of about 50 MB and 500 MB (60 kHz, white noise, a weak 60 Hz
pickup and a damped-sine pulse every 50 ms; written chunk by chunk, so that the generator stays
small too) under a temporary directory, analyses each in a fresh subprocess
(``recordings.open_recording`` + ``detect.detect_in_chunks``, as the workflow's analysis does),
and prints the file size, the wall time and the subprocess's peak resident memory; then, for
comparison, the 50 MB one read whole into memory (``read_recording`` + ``detect_collisions``).
The files are deleted afterwards. Asserts nothing.

``--stages``: the cost of each stage of the analysis of one recording of the full config (8 s
at 60 kHz, a collision every 17 ms): the calibration of the ringing, the detection and the
inject-and-recover of ``inject_pulses`` pulses, in this process, best of 3.

``--issue13``: issue 13's table: recordings of Gamma = 2.0, 1.6, 1.0 (eps 0.88, nu 60 Hz, 8 s
at 60 kHz) by a sensor ringing at 9 kHz with a 0.2 ms decay, a 2nd pickup harmonic of 1.5 %,
4 mV noise, a gain of 40 V/(N s), without and with a 10 mV drift at 0.3 Hz, analysed with the
template set to the sensor's (as the issue did) and with the defaults (calibrated); the
detected fraction and the <E> of Eq. (5) against the generator's truth.

    uv run python benchmarks/bench_recordings.py [--sizes-mb 50 500] [--keep DIR]
    uv run python benchmarks/bench_recordings.py --stages
    uv run python benchmarks/bench_recordings.py --issue13

``--issue17``: issue 17's three recordings (issue 13's sensor, 4 mV noise, 40 V/(N s)): drive
40 Hz sampled at 40 kHz, inverted polarity, 50 Hz mains hum with a 150 Hz harmonic; drive
80 Hz at 100 kHz, time stamps rounded to 1 us, Parquet, the converter clipping at +-0.5 V;
drive 60 Hz, a random-walk baseline of 20 mV after 1 s, 5 single-sample glitches of 0.3 V.
Analysed with the defaults (calibrated) as ``bouncing-bead analyse`` does, against the
generator's truth. ``--keep DIR`` writes the recordings and their truth there;
``--from DIR`` analyses recordings written so before (an older checkout of the package can
then analyse the same files).

    uv run python benchmarks/bench_recordings.py --issue17 [--keep DIR | --from DIR]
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


def stages(repeat=3):
    """Print the wall time of calibration, detection and injection on one 8 s recording."""
    from bouncing_bead.cli import DETECT_DEFAULTS
    from bouncing_bead.experiment import calibrate, detect, efficiency, signal

    rng = np.random.default_rng(0)
    n = int(8.0 * FS)
    t = np.arange(n) / FS
    x = 0.3 * np.cos(2 * math.pi * NU * t) + rng.normal(0.0, NOISE, n)
    onsets = np.arange(0.01, 7.99, 1.0 / NU) + rng.uniform(0, 2e-3, 479)
    for t0, a in zip(onsets, rng.uniform(0.05, 0.5, len(onsets)), strict=True):
        lo, hi = np.searchsorted(t, [t0, t0 + 12 * RING_DECAY])
        u = t[lo:hi] - t0
        x[lo:hi] += a * np.exp(-u / RING_DECAY) * np.sin(2 * math.pi * RING_F * u)
    src = signal.ArraySource(t, x, FS, chunk_rows=1 << 18)
    params = dict(DETECT_DEFAULTS)

    def best(fn):
        times, out = [], None
        for _ in range(repeat):
            t0 = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - t0)
        return min(times), out

    t_cal, cal = best(lambda: calibrate.calibrate_in_chunks(src, NU, params))
    p = dict(params, template_frequency=cal["ring_frequency"], template_decay=cal["ring_decay"])
    t_det, (ev, info) = best(lambda: detect.detect_in_chunks(src, NU, p))
    p3 = dict(p, n_harmonics=3)
    t_det3, _ = best(lambda: detect.detect_in_chunks(src, NU, p3))
    t_inj, inj = best(lambda: efficiency.inject_and_recover(
        info["detector"], info, ev["amplitude"].to_numpy(), p,
        efficiency.injection_seed(0, "bench", n)))
    print(f"one recording of 8 s at 60 kHz, {len(ev)} collisions detected of {len(onsets)}, "
          f"best of {repeat}:")
    print(f"  calibration     {t_cal:6.2f} s  ({cal['n_pulses']} pulses: "
          f"{cal['ring_frequency']:.1f} Hz, {1e3 * cal['ring_decay']:.4f} ms)")
    print(f"  detection       {t_det:6.2f} s  (n_harmonics auto: {info['harmonics']}; "
          f"with n_harmonics = 3: {t_det3:.2f} s)")
    print(f"  inject/recover  {t_inj:6.2f} s  ({len(inj['amplitude'])} pulses)")
    total = t_cal + t_det + t_inj
    print(f"  total           {total:6.2f} s per recording; the full config's 61: "
          f"{61 * total / 60:.1f} min on one core (the analysis is one job)")


def issue13_table():
    """Print issue 13's table (see the module's docstring)."""
    import pandas as pd

    from bouncing_bead.cli import DETECT_DEFAULTS
    from bouncing_bead.experiment import generate as gen
    from bouncing_bead.experiment.analyse import analyse_recording
    from bouncing_bead.experiment.energy import mean_energy
    from bouncing_bead.experiment.recordings import write_recording
    from bouncing_bead.experiment.score import match_times
    from bouncing_bead.experiment.sensor import sensor_signal
    from bouncing_bead.sim import State
    from bouncing_bead.units import amplitude, bead_mass

    eps, g, dur = 0.88, 9.81, 8.0
    mass = bead_mass(0.01, 7800.0)
    sensor = dict(sampling_rate=FS, ring_frequency=9000.0, ring_decay=2e-4, gain=40.0,
                  pickup_per_gamma=0.3, pickup_harmonic2=0.015, noise_rms=0.004, adc_bits=16,
                  adc_range=10.0, drift_frequency=0.3)
    configured = dict(DETECT_DEFAULTS, template_frequency=9000.0, template_decay=2e-4)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for gamma in (2.0, 1.6, 1.0):
            state = State(phase=0.0, h=0.005 / amplitude(gamma, NU, g), v=0.0)
            state = gen.run_unrecorded(gamma, eps, int(3 * NU), state, 0.0, 7)
            coll, truth, _ = gen.simulate_setting(gamma, eps, NU, dur, state, mass, g, seed=11)
            tt = coll["time_s"].to_numpy()
            e_tt = mean_energy(np.diff(tt), mass, g)
            for drift in (0.0, 0.01):
                t, x = sensor_signal(tt, coll["impulse_Ns"], gamma, NU, state.phase,
                                     dict(sensor, drift_amplitude=drift), dur,
                                     np.random.default_rng(123 + int(gamma * 10)))
                path = Path(tmp) / f"G{gamma}_{drift}.parquet"
                write_recording(t, x, path)
                for label, params in (("configured", configured),
                                      ("calibrated", DETECT_DEFAULTS)):
                    ev, s = analyse_recording({"file": str(path), "nu": NU, "gamma": gamma,
                                               "mass": mass}, 0, params, eps, g)
                    i_d, _ = match_times(ev["time_s"].to_numpy(), tt, 2e-4)
                    rows.append({
                        "gamma": gamma, "drift_mV": 1e3 * drift, "template": label,
                        "detected": len(i_d) / len(tt), "false": len(ev) - len(i_d),
                        "sigma_mV": 1e3 * s["noise_sigma"],
                        "E_vs_true": s["mean_E_eq5"] / truth["true_mean_E"] - 1,
                        "E_vs_true_times": s["mean_E_eq5"] / e_tt - 1,
                        "E_corr_vs_true_times": s["mean_E_eq5_corrected"] / e_tt - 1,
                        "efficiency": s["detection_efficiency"], "false_rate": s["false_rate"],
                        "lost": s["lost_fraction"], "quality": s["quality"]})
    pd.set_option("display.width", 200)
    pd.set_option("display.max_colwidth", 40)
    print(pd.DataFrame(rows).to_string(float_format=lambda v: f"{v:.4g}"))


ISSUE17 = {  # name: (nu, fs, gamma, gain, duration, sensor faults, time rounding (s))
    "40Hz_hum_inverted": (40.0, 40000.0, 2.0, -40.0, 4.0,
                          dict(hum_amplitude=0.02, hum_frequency=50.0, hum_harmonic3=0.3), 0.0),
    "80Hz_clipped": (80.0, 100000.0, 3.0, 350.0, 4.0,
                     dict(adc_range=0.5, pickup_per_gamma=0.05), 1e-6),
    "60Hz_walk_glitches": (60.0, 60000.0, 2.0, 40.0, 4.0,
                           dict(random_walk=0.02, glitch_count=5, glitch_amplitude=0.3), 0.0),
}


def issue17_recordings(directory):
    """Write issue 17's recordings and their truth (collisions, true <E>) to ``directory``."""
    import pandas as pd

    from bouncing_bead.experiment import generate as gen
    from bouncing_bead.experiment.recordings import write_recording, write_table
    from bouncing_bead.experiment.sensor import sensor_signal
    from bouncing_bead.sim import State
    from bouncing_bead.units import amplitude, bead_mass

    eps, g = 0.88, 9.81
    mass = bead_mass(0.01, 7800.0)
    base = dict(ring_frequency=9000.0, ring_decay=2e-4, pickup_per_gamma=0.3,
                pickup_harmonic2=0.015, noise_rms=0.004, adc_bits=16, adc_range=10.0)
    rows = []
    for i, (name, (nu, fs, gamma, gain, dur, faults, rounding)) in enumerate(ISSUE17.items()):
        state = State(phase=0.0, h=0.005 / amplitude(gamma, nu, g), v=0.0)
        state = gen.run_unrecorded(gamma, eps, int(3 * nu), state, 0.0, 7 + i)
        coll, truth, _ = gen.simulate_setting(gamma, eps, nu, dur, state, mass, g, seed=11 + i)
        sensor = {**base, "sampling_rate": fs, "gain": gain, **faults}
        t, x = sensor_signal(coll["time_s"], coll["impulse_Ns"], gamma, nu, state.phase, sensor,
                             dur, np.random.default_rng(1700 + i))
        if rounding:
            t = np.round(t / rounding) * rounding
        path = Path(directory) / f"{name}.parquet"
        write_recording(t, x, path)
        write_table(coll, Path(directory) / f"{name}_truth.parquet")
        rows.append({"file": str(path), "nu": nu, "gamma": gamma, "mass": mass,
                     "true_mean_E": truth["true_mean_E"],
                     "n_rail": int(np.sum(np.abs(x) >= 0.5 - 1e-4)) if "adc_range" in faults
                     else 0})
    pd.DataFrame(rows).to_csv(Path(directory) / "issue17.csv", index=False)


def issue17_table(directory):
    """Analyse issue 17's recordings in ``directory`` (``issue17_recordings``); print the
    table."""
    import pandas as pd

    from bouncing_bead.cli import DETECT_DEFAULTS
    from bouncing_bead.experiment.analyse import analyse_recording
    from bouncing_bead.experiment.energy import mean_energy
    from bouncing_bead.experiment.score import match_times

    out = []
    for row in pd.read_csv(Path(directory) / "issue17.csv").to_dict("records"):
        tt = pd.read_parquet(str(row["file"]).replace(".parquet", "_truth.parquet"))
        tt = tt["time_s"].to_numpy()
        ev, s = analyse_recording({k: row[k] for k in ("file", "nu", "gamma", "mass")}, 0,
                                  dict(DETECT_DEFAULTS), 0.88, 9.81)
        if "accepted" in ev:
            ev = ev[ev["accepted"]]
        i_d, _ = match_times(ev["time_s"].to_numpy(), tt, 2e-4)
        e_tt = mean_energy(np.diff(tt), row["mass"], 9.81)
        out.append({
            "recording": Path(row["file"]).stem, "rail_samples": row["n_rail"],
            "detected": len(ev), "true": len(tt), "matched": len(i_d),
            "E_vs_true_times": s["mean_E_eq5"] / e_tt - 1,
            "E_corr_vs_true_times": s["mean_E_eq5_corrected"] / e_tt - 1,
            "E_vs_true": s["mean_E_eq5"] / row["true_mean_E"] - 1,
            "n_spurious": s.get("n_spurious", np.nan),
            "n_clipped": s.get("n_clipped_pulses", np.nan),
            "false_rate": s["false_rate"], "lost": s["lost_fraction"],
            "quality": s["quality"]})
    pd.set_option("display.width", 250)
    pd.set_option("display.max_colwidth", 120)
    print(pd.DataFrame(out).to_string(float_format=lambda v: f"{v:.4g}"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes-mb", type=float, nargs="+", default=[50.0, 500.0])
    ap.add_argument("--keep", type=Path, help="write the files here and keep them")
    ap.add_argument("--child", nargs=2, metavar=("PATH", "MODE"), help=argparse.SUPPRESS)
    ap.add_argument("--stages", action="store_true",
                    help="time calibration, detection and injection on one 8 s recording")
    ap.add_argument("--issue13", action="store_true", help="print issue 13's table")
    ap.add_argument("--issue17", action="store_true", help="print issue 17's table")
    ap.add_argument("--from", dest="from_dir", type=Path,
                    help="--issue17: analyse the recordings written there before")
    args = ap.parse_args(argv)
    if args.child:
        child(*args.child)
        return
    if args.stages:
        stages()
        return
    if args.issue13:
        issue13_table()
        return
    if args.issue17:
        if args.from_dir:
            issue17_table(args.from_dir)
            return
        with tempfile.TemporaryDirectory() as tmp:
            where = args.keep or Path(tmp)
            where.mkdir(parents=True, exist_ok=True)
            issue17_recordings(where)
            issue17_table(where)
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
