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
        read_options=pacsv.ReadOptions(block_size=max(int(chunk_rows) * 24, 1 << 16)),
        convert_options=pacsv.ConvertOptions(
            column_types={c: types for c in REQUIRED_COLUMNS},
            include_columns=list(REQUIRED_COLUMNS)))
    try:
        yield from reader
    finally:
        reader.close()


def _first_non_numeric(path, where, chunk_rows):
    """The CSV parser stops at a value that is not a number without saying where: find the
    first such value (or NaN) by reading the columns again as text, and raise naming it."""
    start = 0
    for batch in _csv_batches(path, chunk_rows, as_float=False):
        for c in REQUIRED_COLUMNS:
            _check_finite(_to_float(batch.column(c)), c, start, where)
        start += batch.num_rows
    raise ValueError(f"{where}: cannot be read as numbers (columns {list(REQUIRED_COLUMNS)})")


def _check_finite(x, column, start, where):
    bad = np.flatnonzero(~np.isfinite(x))
    if len(bad):
        raise ValueError(f"{where}: column {column!r} has a NaN, infinite or non-numeric value "
                         f"at row {start + int(bad[0])} (the first such row)")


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
    start, pend = 0, []  # rows read but not yet given out, to give out chunks of chunk_rows
    n_pend = 0
    try:
        for batch in batches:
            cols = [_to_float(batch.column(c)) for c in REQUIRED_COLUMNS]
            for c, x in zip(REQUIRED_COLUMNS, cols, strict=True):
                _check_finite(x, c, start + n_pend, where)
            pend.append(cols)
            n_pend += batch.num_rows
            while n_pend >= chunk_rows:
                t, x = (np.concatenate([p[k] for p in pend]) for k in (0, 1))
                yield start, t[:chunk_rows], x[:chunk_rows]
                start += chunk_rows
                pend, n_pend = [(t[chunk_rows:], x[chunk_rows:])], n_pend - chunk_rows
    except pa.ArrowInvalid as err:
        if suffix == ".csv" and "conversion error" in str(err):
            _first_non_numeric(path, where, chunk_rows)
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

    def chunks(self, chunk_rows=None):
        """Read the file again: chunks (start_row, t, signal), t the fitted grid t0 + i step.

        Every time stamp is checked to lie within ``time_tolerance`` sampling intervals of the
        grid (a ValueError names the first that does not), so that a full pass over the chunks
        completes the checks of ``open_recording``."""
        t0, step, tol = self.t0, self.step, self.time_tolerance
        n = 0
        for start, t, x in _raw_chunks(self.path, self.where, chunk_rows or self.chunk_rows):
            grid = t0 + step * np.arange(start, start + len(t), dtype=float)
            dev = np.abs(t - grid) / step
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
            yield start, grid, x
        if n != self.n:
            raise ValueError(f"{self.where}: has {n} samples now, {self.n} when it was opened")


TIME_TOLERANCE = 0.2
"""Default of ``experiment.detect.time_tolerance``: largest distance, in sampling intervals, of a
time stamp from the fitted uniform grid. Time stamps rounded to 1 us at 60 kHz are off by at
most 0.03 interval; a jump of half an interval halfway through a recording, by 0.25."""

CHUNK_ROWS = 1 << 18
"""Rows per chunk of the streaming readers (a few MB per array)."""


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
        prev = np.concatenate([[t_last], t[:-1]]) if t_last is not None else t[:-1]
        dt = t[1:] - t[:-1] if t_last is None else t - prev
        off = 1 if t_last is None else 0  # row of dt[k] within the chunk: k + off
        if np.any(dt <= 0):
            k = int(np.flatnonzero(dt <= 0)[0]) + off
            before = t[k - 1] if k > 0 else t_last
            raise ValueError(f"{where}: time_s is not increasing: row {start + k} "
                             f"({_num(t[k])} s) follows row {start + k - 1} ({_num(before)} s)")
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
    (time_s, signal, sampling_rate) : numpy arrays and float (Hz); ``time_s`` is the fitted
    uniform grid (the file's stamps, rounded or not, lie within ``time_tolerance`` of it).
    """
    rec = open_recording(path, nu, min_samples_per_period=min_samples_per_period,
                         time_tolerance=time_tolerance, chunk_rows=chunk_rows)
    t, x = np.empty(rec.n), np.empty(rec.n)
    for start, tc, xc in rec.chunks():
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
