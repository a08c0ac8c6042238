"""The experiment's files: the recordings, the manifest that lists them, and the table writer.

* A *recording* is what a data acquisition gives a user: columns ``time_s`` (s, uniformly
  sampled) and ``signal`` (V), as CSV or Parquet. ``read_recording`` reads and checks one (any
  lab's file, not only ours); ``write_recording`` writes the synthetic ones.
* The *manifest* lists the recordings of a ramp with their setting: file, nu (Hz), Gamma,
  direction and the bead's mass, or its diameter and density (``setting_mass``). The synthetic
  ramp writes its own (``generate.run_ramp``); ``write_manifest`` checks and writes a user's.
* ``write_table``: every table of the experiment, atomically (``io.atomic_path``), Parquet or
  CSV by suffix, with optional key-value metadata (the provenance).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..io import atomic_path
from ..units import bead_mass

REQUIRED_COLUMNS = ("time_s", "signal")
RECORDING_PARQUET = {"compression": "zstd", "use_dictionary": ["signal"],
                     "column_encoding": {"time_s": "BYTE_STREAM_SPLIT"}}
"""Parquet options of the recordings: ~1 MB per 8 s at 60 kHz (the 16-bit codes take a
dictionary; the uniform times compress once their bytes are split)."""
MANIFEST_COLUMNS = ("file", "nu", "gamma")


# ------------------------------------------------------------------------------------------
# Tables
# ------------------------------------------------------------------------------------------
def write_table(df, path, metadata=None, **parquet_options):
    """Write ``df`` atomically (``io.atomic_path``): Parquet via pyarrow, with ``metadata``
    (str -> str) added to the file's key-value metadata and ``parquet_options`` passed to
    ``pyarrow.parquet.write_table``; or CSV when the name ends in .csv (``metadata`` and the
    options are then ignored)."""
    with atomic_path(path) as tmp:
        if Path(path).suffix == ".csv":
            df.to_csv(tmp, index=False, float_format="%.10g")
            return
        table = pa.Table.from_pandas(df, preserve_index=False)
        if metadata:
            meta = dict(table.schema.metadata or {})
            meta.update({str(k).encode(): str(v).encode() for k, v in metadata.items()})
            table = table.replace_schema_metadata(meta)
        pq.write_table(table, tmp, **parquet_options)


# ------------------------------------------------------------------------------------------
# Recordings
# ------------------------------------------------------------------------------------------
def write_recording(time_s, signal, path):
    """Write a recording (``signal`` stored as float32, the converter's codes times its step);
    Parquet with ``RECORDING_PARQUET`` or CSV, by suffix."""
    rec = pd.DataFrame({"time_s": time_s, "signal": np.asarray(signal).astype(np.float32)})
    write_table(rec, path, **RECORDING_PARQUET)


def read_recording(path, nu, *, min_samples_per_period=100, uniform_rtol=1e-3):
    """Read a recording (CSV or Parquet with columns ``time_s`` and ``signal``) and check it.

    Parameters
    ----------
    path : str or Path
        ``.csv`` or ``.parquet``/``.pq`` file.
    nu : float
        Drive frequency (Hz) of the setting: a flight lasts ~1/nu or more.
    min_samples_per_period : float
        The sampling rate must be at least this many samples per plate period 1/nu, so that a
        flight of one period is timed to better than 1/min_samples_per_period of itself.
    uniform_rtol : float
        Largest relative deviation of a sampling interval from the median one.

    Returns
    -------
    (time_s, signal, sampling_rate) : numpy arrays and float (Hz).

    Raises
    ------
    ValueError
        Naming the file and the problem: missing file, unknown format, unreadable or empty
        file, missing column, non-numeric value or NaN, time not increasing, non-uniform
        sampling, sampling rate too low.
    """
    path = Path(path)
    where = f"recording {str(path)!r}"
    if not path.is_file():
        raise ValueError(f"{where}: no such file")
    suffix = path.suffix.lower()
    try:
        if suffix == ".csv":
            df = pd.read_csv(path)
        elif suffix in (".parquet", ".pq"):
            df = pd.read_parquet(path)
        else:
            raise ValueError(f"{where}: unknown format {suffix!r} (use .csv or .parquet)")
    except pd.errors.EmptyDataError:
        raise ValueError(f"{where}: the file is empty") from None
    except ValueError:
        raise
    except Exception as err:  # pyarrow and the CSV parser raise many kinds
        raise ValueError(f"{where}: cannot be read ({type(err).__name__}: {err})") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{where}: missing column(s) {missing}; found {list(df.columns)} "
                         f"(required: {list(REQUIRED_COLUMNS)})")
    if len(df) == 0:
        raise ValueError(f"{where}: the file is empty (no samples)")
    if len(df) < 3:
        raise ValueError(f"{where}: only {len(df)} samples")
    cols = {}
    for c in REQUIRED_COLUMNS:
        x = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(x))
        if len(bad):
            raise ValueError(f"{where}: column {c!r} has {len(bad)} NaN, infinite or "
                             f"non-numeric value(s), the first at row {bad[0]}")
        cols[c] = x
    t, x = cols["time_s"], cols["signal"]
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise ValueError(f"{where}: time_s is not increasing: row {i + 1} ({t[i + 1]!r}) "
                         f"follows row {i} ({t[i]!r})")
    step = float(np.median(dt))
    dev = np.abs(dt - step) / step
    if dev.max() > uniform_rtol:
        i = int(np.argmax(dev))
        raise ValueError(f"{where}: time_s is not uniformly sampled: interval {dt[i]!r} s at row "
                         f"{i + 1} vs median {step!r} s (tolerance {uniform_rtol:g} relative)")
    fs = 1.0 / step
    if fs < min_samples_per_period * nu:
        raise ValueError(f"{where}: sampling rate {fs:.6g} Hz is too low to resolve the "
                         f"flights: need >= {min_samples_per_period:g} samples per plate period "
                         f"1/nu = {1e3 / nu:.4g} ms, i.e. >= {min_samples_per_period * nu:.6g} Hz")
    return t, x, fs


# ------------------------------------------------------------------------------------------
# The manifest
# ------------------------------------------------------------------------------------------
def _missing(x):
    return x is None or (isinstance(x, float) and math.isnan(x))


def setting_mass(row, where):
    """Bead mass (kg) of a manifest row: ``mass``, or ``diameter`` (m) and ``density``
    (``units.bead_mass``). Errors name the row (``where``)."""
    if not _missing(row.get("mass")):
        return float(row["mass"])
    d, rho = row.get("diameter"), row.get("density")
    if _missing(d) or _missing(rho):
        raise ValueError(f"{where}: give the bead's mass, or its diameter and density")
    try:
        return bead_mass(float(d), float(rho))
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None


def write_manifest(entries, path):
    """Write the manifest of a user's own recordings (the config's ``recordings`` list: file,
    nu, gamma, direction, and mass or diameter and density), checking each entry."""
    rows = []
    for i, e in enumerate(entries):
        where = f"recordings[{i}] ({e.get('file', '?')!r})"
        missing = [c for c in MANIFEST_COLUMNS if c not in e]
        if missing:
            raise ValueError(f"{where}: missing key(s) {missing}")
        setting_mass(e, where)
        rows.append({"step": i, "direction": e.get("direction", "none"), **e})
    if not rows:
        raise ValueError("experiment.recordings is empty: list the recordings to analyse")
    write_table(pd.DataFrame(rows), path)
