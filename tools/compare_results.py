"""Compare the tables of two runs of the workflow exactly (a refactor must not change a result).

    uv run python tools/compare_results.py BEFORE/results AFTER/results

Parquet tables are compared by content (the same set of columns, each with the same type and
the same values bit for bit, row by row; column order and the key-value metadata, which holds
the git commit, are left out); every other file under tables/
byte for byte, except provenance.json, whose commit and checksums differ by construction, and
the write records under tables/.records/, whose mtimes do.
Exits 1 and lists the differences if any. A table only in AFTER is new (a refactor may add
one): it is listed apart and is not a difference; a table only in BEFORE is one. Likewise a
column only in AFTER's table (a new record of how a run was made) is listed apart, and every
column the two share is compared; a column only in BEFORE's is a difference.

Bit for bit means: nulls are compared by their validity (the same rows are null on both
sides; what a null slot's buffer holds is not data and is ignored), floating-point values by
their bit patterns (viewed as unsigned integers of the same width). So NaN equals NaN (pyarrow's
``equals`` says it does not, and reported every column holding a NaN as different), while
-0.0 differs from 0.0 and a one-ulp change is found. NaN payloads are compared too (a NaN
with another sign or payload counts as different): the kernel's NaNs come from the same
operations in two runs of the same code, so a changed payload means a changed computation,
which is what this tool is for. Lists and structs are compared element by element, with the
same rules for the floats they hold.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

SKIPPED = {"provenance.json"}
RECORDS_DIR = ".records"
"""The write records of the tables (size, mtime, checksum; see ``bouncing_bead.io``): their
mtime differs between two runs by construction, and the tables they describe are compared."""

_UINT = {2: np.uint16, 4: np.uint32, 8: np.uint64}


def _valid(arr: pa.Array) -> np.ndarray:
    """Row validity of ``arr`` as a numpy bool array (True: not null)."""
    return np.asarray(arr.is_valid().to_numpy(zero_copy_only=False), dtype=bool)


def _float_bits(arr: pa.Array) -> np.ndarray:
    """The bit patterns of a floating-point array, nulls set to 0."""
    width = arr.type.bit_width // 8
    values = arr.fill_null(pa.scalar(0, type=arr.type)) if arr.null_count else arr
    return np.asarray(values.to_numpy(zero_copy_only=False)).view(_UINT[width])


def differing_rows(a: pa.Array, b: pa.Array) -> np.ndarray:
    """Boolean mask of the rows where two arrays of the same type and length differ: in
    validity, or (both valid) in value, floats by bit pattern (see the module docstring)."""
    if isinstance(a, pa.ChunkedArray):
        a = a.combine_chunks()
    if isinstance(b, pa.ChunkedArray):
        b = b.combine_chunks()
    va, vb = _valid(a), _valid(b)
    bad = va != vb
    both = va & vb
    t = a.type
    if pa.types.is_floating(t):
        bad |= both & (_float_bits(a) != _float_bits(b))
    elif pa.types.is_list(t) or pa.types.is_large_list(t):
        la = np.asarray(a.value_lengths().fill_null(0).to_numpy(zero_copy_only=False))
        lb = np.asarray(b.value_lengths().fill_null(0).to_numpy(zero_copy_only=False))
        same_len = both & (la == lb)
        bad |= both & (la != lb)
        for i in np.flatnonzero(same_len):  # per row: the lists' elements, recursively
            if differing_rows(a[i].values, b[i].values).any():
                bad[i] = True
    elif pa.types.is_fixed_size_list(t):
        size = t.list_size
        if a.null_count == 0 and b.null_count == 0:  # every row holds size elements
            inner = differing_rows(a.flatten(), b.flatten())
            bad |= both & inner.reshape(len(a), size).any(axis=1)
        else:
            for i in np.flatnonzero(both):
                if differing_rows(a[i].values, b[i].values).any():
                    bad[i] = True
    elif pa.types.is_struct(t):
        for j in range(t.num_fields):
            bad |= both & differing_rows(a.field(j), b.field(j))
    else:  # integers, booleans, strings, ...: no NaN, so equality is identity
        eq = np.asarray(
            pc.equal(a, b).fill_null(True).to_numpy(zero_copy_only=False), dtype=bool
        )
        bad |= both & ~eq
    return bad


def new_columns(ta: pa.Table, tb: pa.Table) -> list[str]:
    """The columns of ``tb`` (after) that ``ta`` (before) does not have."""
    return sorted(set(tb.column_names) - set(ta.column_names))


def compare_tables(ta: pa.Table, tb: pa.Table, name="table") -> list[str]:
    """The differences between two tables: columns only in ``ta`` (before), a different number
    of rows, and the shared columns whose type or values (bit for bit) differ. Columns only in
    ``tb`` are new, not differences (``new_columns``)."""
    ta, tb = ta.replace_schema_metadata(None), tb.replace_schema_metadata(None)
    lost = sorted(set(ta.column_names) - set(tb.column_names))
    if lost:
        return [f"{name}: columns only in before: {lost}"]
    if ta.num_rows != tb.num_rows:
        return [f"{name}: {ta.num_rows} rows before, {tb.num_rows} after"]
    bad = []
    for c in ta.column_names:
        if ta[c].type != tb[c].type:
            bad.append(f"{c} (type {ta[c].type} -> {tb[c].type})")
            continue
        n = int(differing_rows(ta[c], tb[c]).sum())
        if n:
            bad.append(f"{c} ({n} rows)")
    return [f"{name}: columns differ: {bad}"] if bad else []


def tables(results: Path) -> set[Path]:
    """The files under ``results``/tables/ (relative to ``results``), the write records left
    out."""
    root = results / "tables"
    return {p.relative_to(results) for p in root.rglob("*")
            if p.is_file() and RECORDS_DIR not in p.relative_to(root).parts}


def compare(before: Path, after: Path, notes: list | None = None) -> list[str]:
    """Every difference between the tables/ of two results/ directories (see the module
    docstring), one line each, naming the file (and for parquet tables the columns). The new
    columns of shared tables are appended to ``notes`` if given."""
    problems = []
    names_b, names_a = tables(before), tables(after)
    for name in sorted(names_b - names_a):
        problems.append(f"{name}: only in before")
    for name in sorted(names_b & names_a):
        if name.name in SKIPPED:
            continue
        a, b = before / name, after / name
        if name.suffix == ".parquet":
            ta, tb = pq.read_table(a), pq.read_table(b)
            problems += compare_tables(ta, tb, str(name))
            if notes is not None and new_columns(ta, tb):
                notes.append(f"{name}: new columns {new_columns(ta, tb)}")
        elif a.read_bytes() != b.read_bytes():
            problems.append(f"{name}: bytes differ")
    return problems


def new_tables(before: Path, after: Path) -> list[str]:
    """The files under AFTER's tables/ that BEFORE does not have."""
    return [str(n) for n in sorted(tables(after) - tables(before))]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path, help="results/ directory of the reference run")
    ap.add_argument("after", type=Path, help="results/ directory of the run to check")
    args = ap.parse_args(argv)
    notes = []
    problems = compare(args.before, args.after, notes)
    for p in problems:
        print(p)
    n = len(tables(args.before))
    new = new_tables(args.before, args.after)
    if new:
        print(f"new tables, only in after (not compared): {', '.join(new)}")
    for note in notes:
        print(f"{note} (not compared)")
    print(f"{n} tables compared, {len(problems)} differences")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
