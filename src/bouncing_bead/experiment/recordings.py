"""The experiment's files: the recordings, the manifest that lists them, and the table writer.

* A *recording* is what a data acquisition gives a user: columns ``time_s`` (s, uniformly
  sampled, the stamps possibly rounded) and ``signal`` (V), as CSV or Parquet.
  ``open_recording`` checks one (any lab's file, not only ours) in one streaming pass and fits
  its sampling grid; the ``Recording`` it returns reads it again chunk by chunk, so that the
  analysis takes the same memory for a recording of any length. ``read_recording`` reads one
  whole into memory (short ones: figures, tests); ``write_recording`` writes the synthetic
  ones.
* The *manifest* lists the recordings of a ramp with their setting: file, nu (Hz), Gamma,
  direction and the bead's mass, or its diameter and density (``setting_mass``). The synthetic
  ramp writes its own (``generate.run_ramp``); ``write_manifest`` checks and writes a user's.
* ``write_table``: every table of the experiment, atomically (``io.atomic_path``), Parquet or
  CSV by suffix, with optional key-value metadata (the provenance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ..io import atomic_path
from ..units import bead_mass

REQUIRED_COLUMNS = ("time_s", "signal")
RECORDING_PARQUET = {"compression": "zstd", "use_dictionary": ["signal"],
                     "column_encoding": {"time_s": "BYTE_STREAM_SPLIT"}}
"""Parquet options of the recordings: ~1 MB per 8 s at 60 kHz (the 16-bit codes take a
dictionary; the uniform times compress once their bytes are split)."""
MANIFEST_COLUMNS = ("file", "nu", "gamma")

TIME_TOLERANCE = 0.2
"""Default of ``experiment.detect.time_tolerance``: largest distance, in sampling intervals, of a
time stamp from the fitted uniform grid. Time stamps rounded to 1 us at 60 kHz are off by at
most 0.03 interval (accepted); a jump of half an interval halfway through a recording puts
its samples 0.25 interval off the fitted grid (rejected)."""

CHUNK_ROWS = 1 << 18
"""Rows per chunk of the streaming readers (a few MB per array)."""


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


def _num(v):
    """A number as Python prints a float (never a numpy repr such as np.float64(...))."""
    return repr(float(v))


def _to_float(arr):
    """A pyarrow column as float64 numpy; values that are not numbers become NaN."""
    if pa.types.is_floating(arr.type) or pa.types.is_integer(arr.type):
        return arr.to_numpy(zero_copy_only=False).astype(float, copy=False)
    return pd.to_numeric(arr.to_pandas(), errors="coerce").to_numpy(dtype=float)


def _csv_column_names(path):
    reader = pacsv.open_csv(path)
    try:
        return reader.schema.names
    finally:
        reader.close()


def _csv_batches(path, chunk_rows, as_float):
    """Record batches of the columns time_s and signal of a CSV file, read in blocks."""
    types = pa.float64() if as_float else pa.string()
    reader = pacsv.open_csv(
        path,
        # blocks of <= 1 MiB: larger ones only make pyarrow hold more (not read faster)
        read_options=pacsv.ReadOptions(block_size=min(max(int(chunk_rows) * 24, 1 << 16),
                                                      1 << 20)),
        convert_options=pacsv.ConvertOptions(
            column_types={c: types for c in REQUIRED_COLUMNS},
            include_columns=list(REQUIRED_COLUMNS)))
    try:
        yield from reader
    finally:
        reader.close()


def _bad_values(path, where, chunk_rows):
    """The error for a file with values that are not finite numbers: a pass of its own counts
    them (CSV read as text: its parser stops at the first non-number without saying where) and
    names the first column that has any, with the first row."""
    if path.suffix.lower() == ".csv":
        batches = _csv_batches(path, chunk_rows, as_float=False)
    else:
        batches = pq.ParquetFile(path).iter_batches(batch_size=int(chunk_rows),
                                                    columns=list(REQUIRED_COLUMNS))
    count, first, start = dict.fromkeys(REQUIRED_COLUMNS, 0), {}, 0
    for batch in batches:
        for c in REQUIRED_COLUMNS:
            bad = np.flatnonzero(~np.isfinite(_to_float(batch.column(c))))
            if len(bad):
                count[c] += len(bad)
                first.setdefault(c, start + int(bad[0]))
        start += batch.num_rows
    for c in REQUIRED_COLUMNS:
        if count[c]:
            return ValueError(f"{where}: column {c!r} has {count[c]} NaN, infinite or "
                              f"non-numeric value(s), the first at row {first[c]}")
    return ValueError(f"{where}: columns {list(REQUIRED_COLUMNS)} cannot be read as numbers")


def _raw_chunks(path, where, chunk_rows):
    """Chunks (start_row, time_s, signal) of a recording, float64 numpy arrays of chunk_rows
    rows (the last one shorter), read with pyarrow's streaming readers; every value checked
    to be a finite number. Memory: a few chunks, whatever the length of the file."""
    if not path.is_file():
        raise ValueError(f"{where}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".csv":
        try:
            names = _csv_column_names(path)
        except pa.ArrowInvalid as err:
            if "Empty CSV" in str(err):
                raise ValueError(f"{where}: the file is empty") from None
            raise ValueError(f"{where}: not a readable CSV file ({err})") from None
        batches = _csv_batches(path, chunk_rows, as_float=True)
    elif suffix in (".parquet", ".pq"):
        try:
            pf = pq.ParquetFile(path)
        except Exception as err:  # pyarrow raises ArrowInvalid, OSError, ...
            raise ValueError(f"{where}: not a readable Parquet file "
                             f"({type(err).__name__}: {err})") from None
        names = pf.schema_arrow.names
        batches = pf.iter_batches(batch_size=int(chunk_rows), columns=list(REQUIRED_COLUMNS))
    else:
        raise ValueError(f"{where}: unknown format {suffix!r} (use .csv or .parquet)")
    missing = [c for c in REQUIRED_COLUMNS if c not in names]
    if missing:
        raise ValueError(f"{where}: missing column(s) {missing}; found {list(names)} "
                         f"(required: {list(REQUIRED_COLUMNS)})")
    start, pend, n_pend = 0, [], 0  # rows given out; rows read but not yet given out
    try:
        for batch in batches:
            cols = [_to_float(batch.column(c)) for c in REQUIRED_COLUMNS]
            if not all(np.isfinite(x).all() for x in cols):
                raise _bad_values(path, where, chunk_rows)
            pend.append(cols)
            n_pend += batch.num_rows
            if n_pend < chunk_rows:
                continue
            t, x = (np.concatenate([p[k] for p in pend]) for k in (0, 1))
            k = 0
            while n_pend - k >= chunk_rows:
                yield start, t[k:k + chunk_rows], x[k:k + chunk_rows]
                start, k = start + chunk_rows, k + chunk_rows
            pend, n_pend = [(t[k:], x[k:])], n_pend - k
    except pa.ArrowInvalid as err:
        if suffix == ".csv" and "conversion error" in str(err):
            raise _bad_values(path, where, chunk_rows) from None
        raise ValueError(f"{where}: cannot be read ({type(err).__name__}: {err})") from None
    except OSError as err:
        raise ValueError(f"{where}: cannot be read ({type(err).__name__}: {err})") from None
    if n_pend:
        yield start, *(np.concatenate([p[k] for p in pend]) for k in (0, 1))


class _LineFit:
    """Least squares t = a + b i of time against sample index, accumulated chunk by chunk
    (means and centred sums merged as in Chan et al.'s pairwise update: no cancellation)."""

    def __init__(self):
        self.n, self.mi, self.mt, self.sii, self.sit = 0, 0.0, 0.0, 0.0, 0.0

    def add(self, start, t):
        m = len(t)
        i = np.arange(start, start + m, dtype=float)
        mi, mt = float(i.mean()), float(t.mean())
        sii, sit = float(np.sum((i - mi) ** 2)), float(np.sum((i - mi) * (t - mt)))
        n = self.n + m
        di, dt = mi - self.mi, mt - self.mt
        w = self.n * m / n
        self.sii += sii + di * di * w
        self.sit += sit + di * dt * w
        self.mi += di * m / n
        self.mt += dt * m / n
        self.n = n

    def line(self):
        b = self.sit / self.sii
        return self.mt - b * self.mi, b


@dataclass(frozen=True)
class Recording:
    """A recording checked by ``open_recording``, read again chunk by chunk by ``chunks``.

    ``t0`` (s) and ``step`` (s) are the least-squares grid t_i = t0 + i step of its time
    column, ``fs = 1 / step`` its sampling rate, ``n`` its number of samples."""

    path: Path
    n: int
    t0: float
    step: float
    time_tolerance: float
    chunk_rows: int

    @property
    def where(self):
        return f"recording {str(self.path)!r}"

    @property
    def fs(self):
        return 1.0 / self.step

    @property
    def duration(self):
        return self.n * self.step

    def chunks(self, chunk_rows=None, *, grid=True):
        """Read the file again: chunks (start_row, t, signal), t the fitted grid t0 + i step
        (``grid``; else the file's time stamps).

        Every time stamp is checked to lie within ``time_tolerance`` sampling intervals of the
        grid (a ValueError names the first that does not), so that a full pass over the chunks
        completes the checks of ``open_recording``."""
        t0, step, tol = self.t0, self.step, self.time_tolerance
        n = 0
        for start, t, x in _raw_chunks(self.path, self.where, chunk_rows or self.chunk_rows):
            t_grid = t0 + step * np.arange(start, start + len(t), dtype=float)
            dev = np.abs(t - t_grid) / step
            bad = np.flatnonzero(dev > tol)
            if len(bad):
                i = int(bad[0])
                raise ValueError(
                    f"{self.where}: time_s is not uniformly sampled: row {start + i} is at "
                    f"{_num(t[i])} s, {float(dev[i]):.3g} sampling intervals off the fitted "
                    f"grid t0 + row x step, t0 = {_num(t0)} s, step = {_num(step)} s "
                    f"({1.0 / step:.9g} Hz); the tolerance is {tol:g} intervals "
                    f"(experiment.detect.time_tolerance)")
            n = start + len(t)
            yield start, (t_grid if grid else t), x
        if n != self.n:
            raise ValueError(f"{self.where}: has {n} samples now, {self.n} when it was opened")


def open_recording(path, nu, *, min_samples_per_period=100, time_tolerance=TIME_TOLERANCE,
                   chunk_rows=CHUNK_ROWS):
    """Check a recording (CSV or Parquet with columns ``time_s`` and ``signal``) in one
    streaming pass and fit its sampling grid; return a ``Recording`` to read it in chunks.

    Parameters
    ----------
    path : str or Path
        ``.csv`` or ``.parquet``/``.pq`` file.
    nu : float
        Drive frequency (Hz) of the setting: a flight lasts ~1/nu or more.
    min_samples_per_period : float
        The sampling rate must be at least this many samples per plate period 1/nu, so that a
        flight of one period is timed to better than 1/min_samples_per_period of itself.
    time_tolerance : float
        Largest distance, in sampling intervals, of a time stamp from the uniform grid fitted
        to the time column by least squares (time against row): a uniform grid whose stamps
        were rounded (60 kHz to 1 us: intervals of 16 and 17 us) is accepted, its fitted rate
        used. The stamps are compared with the grid as the chunks are read
        (``Recording.chunks``).
    chunk_rows : int
        Rows per chunk: memory does not grow with the length of the recording.

    Raises
    ------
    ValueError
        Naming the file and the problem: missing file, unknown format, unreadable or empty
        file, missing column, non-numeric value or NaN, time not increasing, sampling rate too
        low; and, from ``Recording.chunks``, non-uniform sampling.
    """
    path = Path(path)
    where = f"recording {str(path)!r}"
    if not time_tolerance > 0:
        raise ValueError(f"experiment.detect.time_tolerance must be > 0, got {time_tolerance}")
    chunk_rows = max(int(chunk_rows), 1)
    fit, t_first, t_last, n = _LineFit(), None, None, 0
    for start, t, _ in _raw_chunks(path, where, chunk_rows):
        if t_first is None:
            t_first = float(t[0])
        full = t if t_last is None else np.concatenate([[t_last], t])
        dt = np.diff(full)  # full[k + 1] is the time of row start + k + (t_last is None)
        if np.any(dt <= 0):
            k = int(np.flatnonzero(dt <= 0)[0])
            row = start + k + (t_last is None)
            raise ValueError(f"{where}: time_s is not increasing: row {row} "
                             f"({_num(full[k + 1])} s) follows row {row - 1} ({_num(full[k])} s)")
        t_last = float(t[-1])
        fit.add(start, t - t_first)
        n = start + len(t)
    if n == 0:
        raise ValueError(f"{where}: the file is empty (no samples)")
    if n < 3:
        raise ValueError(f"{where}: only {n} samples")
    a, step = fit.line()
    fs = 1.0 / step
    if fs < min_samples_per_period * nu:
        raise ValueError(f"{where}: sampling rate {fs:.6g} Hz is too low to resolve the "
                         f"flights: need >= {min_samples_per_period:g} samples per plate period "
                         f"1/nu = {1e3 / nu:.4g} ms, i.e. >= {min_samples_per_period * nu:.6g} Hz")
    return Recording(path, n, t_first + a, step, float(time_tolerance), chunk_rows)


def read_recording(path, nu, *, min_samples_per_period=100, time_tolerance=TIME_TOLERANCE,
                   chunk_rows=CHUNK_ROWS):
    """Read a whole recording into memory, checked (``open_recording``, whose parameters and
    errors these are, then one pass of ``Recording.chunks``).

    Returns
    -------
    (time_s, signal, sampling_rate) : numpy arrays and float (Hz); ``time_s`` as in the file
    (within ``time_tolerance`` sampling intervals of the uniform grid of rate sampling_rate
    fitted to it: ``Recording.t0``, ``Recording.step``).
    """
    rec = open_recording(path, nu, min_samples_per_period=min_samples_per_period,
                         time_tolerance=time_tolerance, chunk_rows=chunk_rows)
    t, x = np.empty(rec.n), np.empty(rec.n)
    for start, tc, xc in rec.chunks(grid=False):
        t[start:start + len(tc)], x[start:start + len(xc)] = tc, xc
    return t, x, rec.fs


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
