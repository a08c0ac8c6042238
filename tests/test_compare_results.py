"""tools/compare_results.py on real files: parquet tables written with NaN, nulls, a one-ulp
change, -0.0, a changed CSV byte, a table on one side only."""

import importlib.util
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

_PATH = Path(__file__).resolve().parents[1] / "tools" / "compare_results.py"
_spec = importlib.util.spec_from_file_location("compare_results", _PATH)
compare_results = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare_results)


def _table(**changes):
    cols = {
        "x": pa.array([1.0, np.nan, 3.5, -2.0], type=pa.float64()),
        "y": pa.array([np.nan, np.nan, 0.25, None], type=pa.float32()),
        "n": pa.array([1, None, 3, 4], type=pa.int64()),
        "s": pa.array(["a", "b", None, "d"]),
        "l": pa.array([[1.0, np.nan], [], None, [2.0]], type=pa.list_(pa.float64())),
    }
    cols.update(changes)
    return pa.table(cols)


def _run(tmp_path, before_tables, after_tables, csv_before=b"a,b\n1,nan\n", csv_after=None):
    """Write two results/ trees and compare them."""
    for side, tables, csv in (("before", before_tables, csv_before),
                              ("after", after_tables, csv_after or csv_before)):
        d = tmp_path / side / "tables"
        d.mkdir(parents=True)
        for name, t in tables.items():
            pq.write_table(t.replace_schema_metadata({"commit": side}), d / name)
        (d / "points.csv").write_bytes(csv)
        (d / "provenance.json").write_text(side)  # differs by construction: skipped
    return compare_results.compare(tmp_path / "before", tmp_path / "after")


def test_identical_tables_with_nan_and_nulls_do_not_differ(tmp_path):
    t = _table()
    # the bug: pyarrow itself calls these columns different
    assert not t["x"].equals(_table()["x"])
    assert _run(tmp_path, {"runs.parquet": t}, {"runs.parquet": _table()}) == []


def test_identical_tables_written_in_chunks_do_not_differ(tmp_path):
    t = _table()
    chunked = pa.concat_tables([t.slice(0, 1), t.slice(1)])
    assert chunked["x"].num_chunks == 2
    assert compare_results.compare_tables(t, chunked) == []


@pytest.mark.parametrize("column, index", [("x", 0), ("x", 2), ("y", 2)])
def test_one_ulp_change_is_a_difference_naming_table_and_column(tmp_path, column, index):
    t = _table()
    values = t[column].to_numpy(zero_copy_only=False).copy()
    values[index] = np.nextafter(values[index], np.inf, dtype=values.dtype)
    changed = _table(**{column: pa.array(values, type=t[column].type,
                                         mask=t[column].is_null().to_numpy(zero_copy_only=False))})
    problems = _run(tmp_path, {"runs.parquet": t}, {"runs.parquet": changed})
    assert problems == [f"tables/runs.parquet: columns differ: ['{column} (1 rows)']"]


def test_signed_zero_nan_against_number_and_null_against_value_differ():
    t = _table()
    last_null = np.array([0, 0, 0, 1], bool)
    for col, arr in [("x", pa.array([1.0, 0.0, 3.5, -2.0])),          # NaN -> 0.0
                     ("x", pa.array([1.0, np.nan, 3.5, -2.0], mask=last_null)),  # -> null
                     ("n", pa.array([1, 0, 3, 4])),                     # null -> 0
                     ("s", pa.array(["a", "b", None, "e"]))]:
        assert compare_results.compare_tables(t, _table(**{col: arr})) == [
            f"table: columns differ: ['{col} (1 rows)']"]
    zero = pa.table({"z": pa.array([0.0])})
    assert compare_results.compare_tables(zero, pa.table({"z": pa.array([-0.0])})) != []


def test_nan_inside_lists_and_list_changes():
    t = _table()
    same = _table(l=pa.array([[1.0, np.nan], [], None, [2.0]], type=pa.list_(pa.float64())))
    assert compare_results.compare_tables(t, same) == []
    for other in ([[1.0, np.nan], [], [], [2.0]],        # null -> empty list
                  [[1.0, np.nan, 1.0], [], None, [2.0]],  # longer
                  [[1.0, 1.0], [], None, [2.0]]):         # NaN -> 1
        changed = _table(l=pa.array(other, type=pa.list_(pa.float64())))
        assert compare_results.compare_tables(t, changed) == [
            "table: columns differ: ['l (1 rows)']"]


def test_fixed_size_lists_are_compared_element_by_element():
    """The runs tables' histograms and lags (fixed-size lists): NaN equals NaN, a one-ulp
    change in one element of one row is found, in that row only."""
    def table(rows):
        flat = pa.array(np.asarray(rows, dtype=float).ravel())
        return pa.table({"h": pa.FixedSizeListArray.from_arrays(flat, 3)})

    rows = [[1.0, np.nan, 3.0], [4.0, 5.0, 6.0]]
    assert compare_results.compare_tables(table(rows), table(rows)) == []
    bumped = [[1.0, np.nan, 3.0], [4.0, np.nextafter(5.0, 6.0), 6.0]]
    assert compare_results.compare_tables(table(rows), table(bumped)) == [
        "table: columns differ: ['h (1 rows)']"]


def test_type_change_and_missing_column_are_differences():
    t = _table()
    assert "type double -> float" in compare_results.compare_tables(
        t, _table(x=pa.array([1.0, np.nan, 3.5, -2.0], type=pa.float32())))[0]
    assert "columns only in before: ['s']" in compare_results.compare_tables(
        t, t.drop_columns(["s"]))[0]
    assert "4 rows before, 3 after" in compare_results.compare_tables(t, t.slice(1))[0]


def test_changed_csv_byte(tmp_path):
    t = _table()
    problems = _run(tmp_path, {"runs.parquet": t}, {"runs.parquet": t},
                    csv_before=b"a,b\n1,nan\n", csv_after=b"a,b\n1,nam\n")
    assert problems == ["tables/points.csv: bytes differ"]


def test_table_on_one_side_only(tmp_path, capsys):
    t = _table()
    problems = _run(tmp_path, {"runs.parquet": t, "extra.parquet": t}, {"runs.parquet": t})
    assert problems == ["tables/extra.parquet: only in before"]
    assert compare_results.main([str(tmp_path / "before"), str(tmp_path / "after")]) == 1
    assert "1 differences" in capsys.readouterr().out


def test_a_new_table_is_listed_apart_not_a_difference(tmp_path, capsys):
    t = _table()
    problems = _run(tmp_path, {"runs.parquet": t}, {"runs.parquet": t, "new.parquet": t})
    assert problems == []
    assert compare_results.new_tables(tmp_path / "before", tmp_path / "after") == [
        "tables/new.parquet"]
    assert compare_results.main([str(tmp_path / "before"), str(tmp_path / "after")]) == 0
    out = capsys.readouterr().out
    assert "new tables, only in after (not compared): tables/new.parquet" in out
    assert "0 differences" in out


def test_column_order_and_metadata_are_ignored(tmp_path):
    t = _table()
    reordered = t.select(list(reversed(t.column_names)))
    assert _run(tmp_path, {"runs.parquet": t}, {"runs.parquet": reordered}) == []
    assert compare_results.main([str(tmp_path / "before"), str(tmp_path / "after")]) == 0


def test_write_records_are_left_out_but_a_table_under_a_records_name_is_not(tmp_path):
    """The write records hold an mtime, which differs between two runs by construction; the
    tables they describe are compared themselves. Only the .records directory is left out."""
    t = _table()
    _run(tmp_path, {"runs.parquet": t}, {"runs.parquet": t})
    for side, mtime in (("before", 1), ("after", 2)):
        d = tmp_path / side / "tables" / ".records"
        d.mkdir()
        (d / "runs.parquet.json").write_text(f'{{"mtime_ns": {mtime}}}')
        (tmp_path / side / "tables" / "records.csv").write_text(side)
    problems = compare_results.compare(tmp_path / "before", tmp_path / "after")
    assert problems == ["tables/records.csv: bytes differ"]


def test_a_new_column_is_listed_apart_and_the_shared_ones_are_still_compared(tmp_path, capsys):
    t = _table()
    wider = t.append_column("model", pa.array(["[]"] * t.num_rows))
    assert compare_results.compare_tables(t, wider) == []
    assert compare_results.new_columns(t, wider) == ["model"]
    changed = _table(x=pa.array([1.0, np.nan, 3.5, -2.5])).append_column(
        "model", pa.array(["[]"] * t.num_rows))
    assert "x (1 rows)" in compare_results.compare_tables(t, changed)[0]
    _run(tmp_path, {"runs.parquet": t}, {"runs.parquet": wider})
    assert compare_results.main([str(tmp_path / "before"), str(tmp_path / "after")]) == 0
    out = capsys.readouterr().out
    assert "tables/runs.parquet: new columns ['model'] (not compared)" in out
