"""The files the workflow writes (bouncing_bead.io): atomic writes, metadata, checksums and the
provenance document, checked against hashlib and pyarrow directly."""

import hashlib
import json
import os

import pandas as pd
import pyarrow.parquet as pq
import pytest

from bouncing_bead import io


def test_atomic_path_leaves_the_old_file_when_the_block_fails(tmp_path):
    target = tmp_path / "t.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), io.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["t.txt"]  # no temporary left behind


def test_atomic_path_gives_the_usual_file_mode(tmp_path):
    io.write_text("x", tmp_path / "f.txt")
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "f.txt").stat().st_mode & 0o777 == 0o666 & ~mask


def test_unwritable_directory_is_named(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OSError, match="cannot write .*file/sub/t.csv"):
        io.write_text("x", blocker / "sub" / "t.csv")


def test_parquet_metadata_round_trip(tmp_path):
    path = tmp_path / "t.parquet"
    io.write_parquet({"a": [1, 2]}, path, {"git_commit": "abc", "n": 3})
    assert io.read_metadata(path) == {"git_commit": "abc", "n": "3"}
    assert pq.read_table(path)["a"].to_pylist() == [1, 2]


def test_csv_comment_lines_precede_a_table_pandas_reads(tmp_path):
    path = tmp_path / "t.csv"
    io.write_csv(pd.DataFrame({"x": [1.5]}), path, comment="made by a test\nline two")
    assert path.read_text().startswith("# made by a test\n# line two\n")
    assert pd.read_csv(path, comment="#")["x"].tolist() == [1.5]


def test_config_hash_ignores_key_order_and_sees_values():
    a = {"x": 1, "y": {"b": 2, "a": 3}}
    b = {"y": {"a": 3, "b": 2}, "x": 1}
    assert io.config_hash(a) == io.config_hash(b)
    assert io.config_hash(a) != io.config_hash({**a, "x": 2})


def test_provenance_records_the_checksum_of_every_table(tmp_path):
    csv = tmp_path / "c.csv"
    csv.write_text("a\n1\n")
    par = tmp_path / "p.parquet"
    io.write_parquet({"a": [1]}, par, {"git_commit": "abc"})
    doc = io.write_provenance([csv, par], {"seed": 1}, tmp_path / "prov.json")
    assert doc["tables"]["c.csv"]["sha256"] == hashlib.sha256(csv.read_bytes()).hexdigest()
    assert doc["tables"]["p.parquet"]["embedded"] == {"git_commit": "abc"}
    assert json.loads((tmp_path / "prov.json").read_text())["config"] == {"seed": 1}


def test_verify_tables_finds_truncated_and_silently_changed_tables(tmp_path):
    par = tmp_path / "runs.parquet"
    io.write_parquet({"a": list(range(1000))}, par)
    csv = tmp_path / "c.csv"
    csv.write_text("a\n1\n")
    prov = tmp_path / "provenance.json"
    io.write_provenance([par, csv], {}, prov)
    assert io.verify_tables(prov) == []
    # same size and mtime, other content: what Snakemake cannot see
    st = csv.stat()
    csv.write_text("a\n2\n")
    os.utime(csv, ns=(st.st_atime_ns, st.st_mtime_ns))
    # truncated parquet (any mtime)
    par.write_bytes(par.read_bytes()[:100])
    found = dict(io.verify_tables(prov))
    assert "not a readable parquet" in found[str(par)]
    assert "SHA-256 no longer matches" in found[str(csv)]
    # a table rewritten since (new mtime) is the next provenance's business
    csv.write_text("a\n3\n")
    assert str(csv) not in dict(io.verify_tables(prov))
