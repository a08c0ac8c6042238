"""Compare the tables of two runs of the workflow exactly (a refactor must not change a result).

    uv run python tools/compare_results.py BEFORE/results AFTER/results

Parquet tables are compared by content (the same set of columns, each with the same type and
the same values bit for bit, row by row; column order and the key-value metadata, which holds
the git commit, are left out); every other file under tables/
byte for byte, except provenance.json, whose commit and checksums differ by construction.
Exits 1 and lists the differences if any.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pyarrow.parquet as pq

SKIPPED = {"provenance.json"}


def compare(before: Path, after: Path) -> list[str]:
    problems = []
    names_b = {p.relative_to(before) for p in (before / "tables").rglob("*") if p.is_file()}
    names_a = {p.relative_to(after) for p in (after / "tables").rglob("*") if p.is_file()}
    for name in sorted(names_b ^ names_a):
        problems.append(f"{name}: only in {'before' if name in names_b else 'after'}")
    for name in sorted(names_b & names_a):
        if name.name in SKIPPED:
            continue
        a, b = before / name, after / name
        if name.suffix == ".parquet":
            ta = pq.read_table(a).replace_schema_metadata(None)
            tb = pq.read_table(b).replace_schema_metadata(None)
            only = set(ta.column_names) ^ set(tb.column_names)
            if only:
                problems.append(f"{name}: columns in one table only: {sorted(only)}")
                continue
            bad = [c for c in ta.column_names if not ta[c].equals(tb[c])]
            if bad:
                problems.append(f"{name}: columns differ: {bad}")
        elif a.read_bytes() != b.read_bytes():
            problems.append(f"{name}: bytes differ")
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path, help="results/ directory of the reference run")
    ap.add_argument("after", type=Path, help="results/ directory of the run to check")
    args = ap.parse_args(argv)
    problems = compare(args.before, args.after)
    for p in problems:
        print(p)
    n = len({p for p in (args.before / "tables").rglob("*") if p.is_file()})
    print(f"{n} tables compared, {len(problems)} differences")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
