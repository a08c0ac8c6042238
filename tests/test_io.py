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


def test_a_table_changed_behind_the_workflows_back_is_moved_aside(tmp_path):
    """Every table written through io records its size, mtime and SHA-256: a truncated
    parquet, a truncated CSV and a CSV rewritten with other bytes of the same size are all
    found and moved to the corrupt directory (never deleted); a table only touched (its bytes
    the same), or rewritten by io, passes, and so does one whose size and mtime are those
    recorded (it is not read: the documented limit of the cheap check)."""
    par = tmp_path / "runs.parquet"
    io.write_parquet({"a": list(range(1000))}, par)
    csv = tmp_path / "c.csv"
    io.write_text("a\n1\n", csv)
    same = tmp_path / "same.csv"
    io.write_text("a\n1\n", same)
    touched = tmp_path / "touched.csv"
    io.write_text("a\n5\n", touched)
    unrecorded = tmp_path / "plain.csv"
    unrecorded.write_text("x\n")
    paths = [par, csv, same, touched, unrecorded, tmp_path / "missing.csv"]
    corrupt = tmp_path / "corrupt"
    assert io.recover_tables(paths, corrupt) == []
    par_bytes = par.read_bytes()
    par.write_bytes(par_bytes[:100])                      # truncated
    with open(csv, "r+") as fh:                           # truncated CSV
        fh.truncate(3)
    st = same.stat()
    same.write_text("a\n2\n")                            # same size, another mtime
    os.utime(same, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    os.utime(touched, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    kept = tmp_path / "kept.csv"                          # same size and mtime: not read
    io.write_text("a\n1\n", kept)
    st_kept = kept.stat()
    kept.write_text("a\n3\n")
    os.utime(kept, ns=(st_kept.st_atime_ns, st_kept.st_mtime_ns))
    paths.append(kept)
    # the check alone only reads (what a dry run reports): the same three, each in place
    assert [p for p, _ in io.corrupt_tables(paths)] == [str(par), str(csv), str(same)]
    assert par.read_bytes() == par_bytes[:100] and not corrupt.exists()
    moved = {p: (what, where) for p, what, where in io.recover_tables(paths, corrupt, "T")}
    assert set(moved) == {str(par), str(csv), str(same)}
    assert "truncated" in moved[str(par)][0] and "truncated" in moved[str(csv)][0]
    assert "SHA-256" in moved[str(same)][0]
    assert not par.exists() and (corrupt / "runs.parquet.T").read_bytes() == par_bytes[:100]
    assert (corrupt / "same.csv.T").read_text() == "a\n2\n"
    assert touched.exists() and unrecorded.exists() and kept.exists()
    # rebuilt through io: recorded anew, nothing to report
    io.write_parquet({"a": list(range(1000))}, par)
    assert io.recover_tables(paths, corrupt) == []


def test_report_mismatch_names_both_configs(tmp_path):
    made = {"seed": 1}
    prov = tmp_path / "provenance.json"
    assert io.report_mismatch(made, ["config/ci.yaml"], prov) is None  # no tables yet
    io.write_provenance([], made, prov, configfiles=["config/ci.yaml"])
    assert io.report_mismatch(made, ["config/ci.yaml"], prov) is None
    msg = io.report_mismatch({"seed": 2}, ["config/config.yaml"], prov)
    assert "config/ci.yaml" in msg and "config/config.yaml" in msg
    assert io.config_hash(made) in msg and io.config_hash({"seed": 2}) in msg


def test_full_configuration_compares_the_sweeps_with_the_reference(tmp_path):
    ref = tmp_path / "config.yaml"
    ref.write_text("sweeps:\n  free: {eps: [0.8], n_seeds: 8}\nseed: 1\n")
    assert io.full_configuration({"sweeps": {"free": {"eps": [0.8], "n_seeds": 8}},
                                  "seed": 5}, ref) is True
    assert io.full_configuration({"sweeps": {"free": {"eps": [0.8], "n_seeds": 3}}}, ref) is False
    assert io.full_configuration({"sweeps": {}}, tmp_path / "none.yaml") is None


def test_log_to_ends_with_the_cpu_seconds_of_the_process(tmp_path):
    """A block that ends well leaves the process's CPU seconds as the log's last line: at
    least the CPU the block burnt (measured apart, by time.process_time) and at most all the
    CPU the process and its children have used; its wall seconds and when it ended; a failed
    block leaves its traceback last."""
    import resource
    import time

    log = tmp_path / "logs" / "job.log"
    t0 = time.process_time()
    w0 = time.time()
    t = os.times()  # as log_to counts: this process and its finished children
    before = t.user + t.system + t.children_user + t.children_system
    with io.log_to(log):
        print("working")
        x = 0
        while time.process_time() - t0 < 0.3:
            x += 1
    burnt = time.process_time() - t0
    total = sum(u.ru_utime + u.ru_stime for u in (resource.getrusage(resource.RUSAGE_SELF),
                                                  resource.getrusage(resource.RUSAGE_CHILDREN)))
    lines = log.read_text().splitlines()
    assert lines[0] == "working"
    w1 = time.time()
    key, value, start_key, start, compile_key, compiled, wall_key, wall, end_key, ended = (
        lines[-1].split())
    assert (key, start_key, compile_key, wall_key, end_key) == (
        io.CPU_LINE, "start_seconds:", "compile_seconds:", "wall_seconds:", "ended:")
    assert w0 <= float(ended) <= w1 + 0.01
    assert float(wall) >= w1 - w0 - 0.01  # from the process's start: test_a_script_job_...
    assert burnt - 0.02 <= float(value) <= total + 0.02
    # what the process had spent before the block began; the compiles are the process's
    assert 0.0 < float(start) <= before + 0.02 and float(value) - float(start) >= burnt - 0.02
    assert float(compiled) == pytest.approx(io.compile_seconds(), abs=0.006)
    with pytest.raises(RuntimeError), io.log_to(log):
        raise RuntimeError("boom")
    assert io.CPU_LINE not in log.read_text()


_WALL_PROBE = """
import sys, time
time.sleep(0.5)
from bouncing_bead import io
with io.log_to(sys.argv[1]):
    time.sleep(0.2)
"""


def test_a_script_job_logs_its_wall_seconds_from_its_process_start(tmp_path):
    """A script job's wall seconds count its process from its start (the interpreter, the
    imports: here half a second of sleep before the block) to the block's end, within the
    wall time the parent measured around the whole process; it ended within that time too."""
    import subprocess
    import sys
    import time

    (tmp_path / "probe.py").write_text(_WALL_PROBE)
    log = tmp_path / "job.log"
    t0 = time.time()
    subprocess.run([sys.executable, "probe.py", str(log)], cwd=tmp_path, check=True)
    t1 = time.time()
    fields = log.read_text().split()
    wall, ended = float(fields[fields.index("wall_seconds:") + 1]), float(fields[-1])
    assert 0.7 <= wall <= t1 - t0 + 0.01
    assert t0 + 0.7 <= ended <= t1 + 0.01


_COMPILE_PROBE = """
import sys, time
import numba
from bouncing_bead import _jit
from bouncing_bead.io import compile_seconds
@numba.njit(cache=True)
def f(x):
    return x * 2.5 + 1.0
t0 = time.process_time()
f(1.0)
print(compile_seconds(), time.process_time() - t0)
"""


def test_compile_seconds_count_compiles_not_cache_loads(tmp_path):
    """A jitted function compiled in a fresh cache costs compile seconds (within the CPU the
    call burnt); a second process loads it from the cache and counts none."""
    import subprocess
    import sys

    (tmp_path / "probe.py").write_text(_COMPILE_PROBE)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    runs = [subprocess.run([sys.executable, "probe.py"], cwd=tmp_path, env=env, check=True,
                           capture_output=True, text=True).stdout.split() for _ in range(2)]
    (first, call_cpu), (second, _) = ([float(v) for v in r] for r in runs)
    assert 0.0 < first <= float(call_cpu) + 0.02
    assert second == 0.0


def test_a_thread_job_logs_its_own_thread_cpu(tmp_path):
    """A job in a thread (pipeline.scripts) logs its thread's CPU, not that of a job burning
    CPU in another thread of the same process at the same time."""
    import threading
    import time

    from bouncing_bead.pipeline import scripts

    def burn(seconds, log=None):
        t0 = time.thread_time()
        while time.thread_time() - t0 < seconds:
            pass

    other = threading.Thread(target=burn, args=(0.6,))
    other.start()
    log = tmp_path / "job.log"
    job = threading.Thread(target=scripts._logged, args=(burn, log, 0.2))
    job.start()
    job.join()
    other.join()
    key, cpu, _, start, _, compiled, _, wall, _, _ = log.read_text().split()
    assert key == io.CPU_LINE and float(start) == 0.0 and float(compiled) == 0.0
    assert 0.2 <= float(cpu) < 0.3
    assert float(wall) >= 0.2  # the thread's job from its start: at least its own CPU


def test_compile_seconds_while_another_thread_imports_the_kernels(monkeypatch):
    """A job in a thread of Snakemake can ask while another thread is importing the kernels:
    the module is in sys.modules without its names yet, and nothing has compiled."""
    import sys
    import types

    monkeypatch.setitem(sys.modules, "bouncing_bead._jit", types.ModuleType("bouncing_bead._jit"))
    assert io.compile_seconds() == 0.0 and io.compile_seconds(1) == 0.0
