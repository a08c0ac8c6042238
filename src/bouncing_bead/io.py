"""Files the workflow writes: atomic parquet and CSV with provenance, and provenance itself.

Every output is written to a temporary name in its own directory and renamed into place, so a
killed job never leaves a half-written file where a later rule could read it. Each file written
so also gets a record of its size, modification time and SHA-256 (``<dir>/.records/<name>.json``,
see ``write_record``), so that a change made behind the workflow's back is found
(``recover_tables``): the damaged file is moved aside to ``results/corrupt/`` and rebuilt.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import tempfile
from contextlib import contextmanager
from datetime import UTC
from glob import escape as glob_escape
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq


class WriteError(OSError):
    """An output that cannot be written: its message names the path and the cause, and is
    all a rule's log and the terminal show (no traceback)."""


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fresh_temporary(path):
    """``mkstemp`` beside ``path``, named ``.<name>.<random>.tmp``, after removing any such file
    a killed writer of this same ``path`` left behind (SIGKILL cannot be caught): Snakemake runs
    one job per output at a time, so no live writer owns one."""
    for stale in path.parent.glob(f".{glob_escape(path.name)}.*.tmp"):
        stale.unlink(missing_ok=True)
    return tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)


@contextmanager
def atomic_path(path):
    """Yield a temporary path next to ``path``; rename it onto ``path`` if the block succeeds,
    remove it otherwise. Errors name the path that could not be written."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = _fresh_temporary(path)
        os.close(fd)
    except OSError as err:
        raise WriteError(f"cannot write {path}: {err.strerror or err}") from None
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        digest = file_sha256(tmp)
        os.replace(tmp, path)
        write_record(path, digest)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(err, WriteError):
            raise
        raise WriteError(f"cannot write {path}: {err.strerror or err}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


CPU_LINE = "cpu_seconds:"
"""The start of a job's last log line, ``cpu_line``: a script job's (``log_to``) or a job's in a
thread of Snakemake (``pipeline.scripts``)."""


def compile_seconds(thread=None):
    """CPU seconds this process has spent compiling kernels (in the thread ``thread`` only, if
    given): 0 where the kernels were never imported."""
    import sys

    # None: the kernels not imported, or being imported by another thread right now (a job in
    # a thread of Snakemake): either way nothing has compiled yet
    seconds = getattr(sys.modules.get("bouncing_bead._jit"), "compile_seconds", None)
    return 0.0 if seconds is None else seconds(thread)


def cpu_line(cpu, start, compiled, wall):
    """The last line of a job's log: its CPU seconds, of which ``start`` before its work began
    (the interpreter and the imports of a script job; 0 in a thread) and ``compiled`` compiling
    kernels, its wall seconds (from its process's start for a script job, from its start in a
    thread) and when it ended (Unix time); ``benchmarks/bench_workflow.py`` reads it. (The
    rules have no ``benchmark:`` files: Snakemake samples each job's memory for them every
    0.5 s, reading the smaps of its whole process tree, Snakemake's own process for a job in a
    thread, at some 20 core-s per full run.)"""
    import time

    return (f"{CPU_LINE} {cpu:.2f} start_seconds: {start:.2f} compile_seconds: {compiled:.2f} "
            f"wall_seconds: {wall:.2f} ended: {time.time():.3f}\n")


def _process_age():
    """Wall seconds since this process started (Linux: /proc), 0 where that is not known."""
    try:
        ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return max(uptime - ticks / os.sysconf("SC_CLK_TCK"), 0.0)
    except (OSError, ValueError, IndexError):
        return 0.0


def _process_cpu():
    """CPU seconds of this process and its finished children, user + system."""
    import os

    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


@contextmanager
def log_to(path):
    """Send stdout and stderr of the block to the file ``path`` (a rule's log). A WriteError
    ends the script with its one line, in the log and on stderr, and no traceback. A block
    that ends well leaves a last line ``cpu_line``: the CPU seconds of the process (a script
    job's own), those it had spent when the block began (the interpreter, the script's
    imports), those numba spent compiling kernels, and the wall seconds since the process
    started."""
    import contextlib
    import sys
    import time

    start = _process_cpu()
    began = time.perf_counter() - _process_age()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh, contextlib.redirect_stdout(fh), contextlib.redirect_stderr(fh):
        try:
            yield fh
        except WriteError as err:
            fh.write(f"error: {err}\n")
            raise SystemExit(f"error: {err}") from None
        except BaseException:
            import traceback

            traceback.print_exc(file=fh)
            raise
        finally:
            sys.stdout.flush()
        fh.write(cpu_line(_process_cpu(), start, compile_seconds(), time.perf_counter() - began))


def _column(values):
    """A column of a dict of columns: a 2-d numpy array as a fixed-size list per row."""
    if isinstance(values, np.ndarray) and values.ndim == 2:
        flat = pa.array(np.ascontiguousarray(values).ravel())
        return pa.FixedSizeListArray.from_arrays(flat, values.shape[1])
    return values


def write_parquet(table, path, metadata=None):
    """Write a pyarrow Table, a pandas DataFrame or a dict of columns to ``path`` atomically,
    with ``metadata`` (str -> str) in the file's key-value metadata."""
    if isinstance(table, dict):
        table = pa.table({k: _column(v) for k, v in table.items()})
    elif not isinstance(table, pa.Table):
        table = pa.Table.from_pandas(table, preserve_index=False)
    if metadata:
        meta = dict(table.schema.metadata or {})
        meta.update({str(k).encode(): str(v).encode() for k, v in metadata.items()})
        table = table.replace_schema_metadata(meta)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)


def read_metadata(path):
    """The key-value metadata of a parquet file (str -> str), pandas' own entry left out."""
    meta = pq.read_schema(path).metadata or {}
    return {k.decode(): v.decode() for k, v in meta.items() if k != b"pandas"}


def write_text(text, path):
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)


def write_csv(df, path, comment=None):
    """Write a DataFrame as CSV atomically, with optional '# ' comment lines on top."""
    head = "".join(f"# {line}\n" for line in (comment or "").splitlines())
    write_text(head + df.to_csv(index=False), path)


def config_hash(config):
    """SHA-256 (first 16 hex digits) of the configuration as canonical JSON."""
    blob = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def git_commit(directory="."):
    """Commit of the checkout at ``directory`` ('-dirty' appended when tracked files changed),
    or 'unknown' outside git."""
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=directory, check=True,
                             capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=directory, check=True, capture_output=True, text=True,
                               timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return sha + ("-dirty" if dirty else "")


def provenance(config, directory="."):
    """What every table records: package version, git commit, config hash, Snakemake version."""
    from . import __version__

    try:
        import snakemake

        smk = snakemake.__version__
    except ImportError:  # pragma: no cover - the package is usable without the workflow
        smk = "none"
    return {
        "bouncing_bead_version": __version__,
        "git_commit": git_commit(directory),
        "config_hash": config_hash(config),
        "snakemake_version": smk,
    }


PROVENANCE_FIELDS = ("bouncing_bead_version", "git_commit", "config_hash", "snakemake_version")


def file_sha256(path):
    """SHA-256 of a file's bytes (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def full_configuration(config, reference):
    """True if the sweeps of ``config`` are those of the YAML file ``reference`` (the shipped
    config/config.yaml), False if not (a reduced or changed configuration), None if it cannot
    be read."""
    import yaml

    try:
        with open(reference) as fh:
            ref = yaml.safe_load(fh)
    except (OSError, yaml.YAMLError):
        return None
    canon = lambda x: json.dumps(x, sort_keys=True, default=str)  # noqa: E731
    return canon(config.get("sweeps")) == canon((ref or {}).get("sweeps"))


def write_provenance(tables, config, path, directory=".", configfiles=(), reference=None):
    """Write the provenance of a set of tables to ``path`` (JSON, atomically): the four
    fields of ``provenance``, the config file(s) the run was given (``configfiles``), the
    date, whether its sweeps are those of the ``reference`` config (``full_configuration``;
    False: a reduced configuration), the config itself, and per table its SHA-256 (so that
    anyone can check that a file is the one described) and, for parquet, the provenance
    embedded in it.

    CSV tables cannot carry metadata without breaking ``pd.read_csv(path)``; this file is
    theirs. Returns the document written."""
    from datetime import datetime

    doc = dict(provenance(config, directory))
    doc["config_files"] = [str(f) for f in configfiles]
    doc["date"] = datetime.now(UTC).isoformat(timespec="seconds")
    doc["full_configuration"] = (None if reference is None
                                 else full_configuration(config, reference))
    entries = {}
    for table in tables:
        st = os.stat(table)
        entry = {"sha256": file_sha256(table), "path": str(table), "size": st.st_size,
                 "mtime_ns": st.st_mtime_ns}
        if str(table).endswith(".parquet"):
            meta = read_metadata(table)
            entry["embedded"] = {k: meta[k] for k in PROVENANCE_FIELDS if k in meta}
        entries[Path(table).name] = entry
    doc["tables"] = entries
    doc["config"] = config
    write_text(json.dumps(doc, indent=2, sort_keys=True, default=str) + "\n", path)
    return doc


RECORDS = ".records"
"""The directory, beside each written file, of the records of ``write_record``."""


def record_path(path):
    path = Path(path)
    return path.parent / RECORDS / f"{path.name}.json"


def write_record(path, digest=None):
    """Record the size, mtime and SHA-256 of the file ``path`` as it was just written."""
    path = Path(path)
    st = path.stat()
    rec = {"size": st.st_size, "mtime_ns": st.st_mtime_ns,
           "sha256": digest or file_sha256(path)}
    target = record_path(path)
    target.parent.mkdir(exist_ok=True)
    fd, tmp = _fresh_temporary(target)
    with os.fdopen(fd, "w") as fh:
        json.dump(rec, fh)
    os.replace(tmp, target)


def check_table(path):
    """What is wrong with the file ``path`` against its record, or None (nothing recorded, or
    the bytes that were written). Read from the file's metadata first: another size is a
    truncated or overwritten file; the recorded size and mtime both kept is the file as it was
    written, and is not read (so that every Snakemake start, ``-n`` included, checks the tables
    of a full run in milliseconds); the same size with another mtime (rewritten, touched,
    copied) is hashed, and passes if its bytes are the same. A change made on purpose to keep
    both the size and the mtime to the nanosecond is not looked for."""
    path = Path(path)
    try:
        rec = json.loads(record_path(path).read_text())
        st = path.stat()
    except (OSError, ValueError):
        return None
    if st.st_size != rec.get("size"):
        return (f"has {st.st_size} bytes, but {rec.get('size')} were written (truncated or "
                "overwritten behind the workflow's back)")
    if st.st_mtime_ns == rec.get("mtime_ns"):
        return None
    if file_sha256(path) != rec.get("sha256"):
        return "has changed since it was written (its SHA-256 no longer matches its record)"
    return None


def corrupt_tables(paths):
    """The files of ``paths`` that changed behind the workflow's back (``check_table``), as
    [(path, what is wrong)], in the order given, each once. Reads only: what a dry run
    reports."""
    found = []
    for p in dict.fromkeys(str(x) for x in paths):
        what = check_table(p)
        if what is not None:
            found.append((p, what))
    return found


def recover_tables(paths, corrupt_dir="results/corrupt", stamp=None):
    """Check every existing file of ``paths`` against its record (``corrupt_tables``) and move
    each one that changed behind the workflow's back to ``corrupt_dir/<name>.<UTC time>`` (never
    deleted), so that the run rebuilds it. Returns [(path, what was wrong, where it went)]."""
    import shutil
    from datetime import datetime

    stamp = stamp or datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    moved = []
    for p, what in corrupt_tables(paths):
        target = Path(corrupt_dir) / f"{Path(p).name}.{stamp}"
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.move(p, target)
            record_path(p).unlink(missing_ok=True)
        except OSError as err:
            raise OSError(f"{p} {what}, and cannot be moved to {target}: "
                          f"{err.strerror or err}") from None
        moved.append((p, what, str(target)))
    return moved


def report_mismatch(config, configfiles, provenance_path):
    """A message if the tables described by ``provenance_path`` were made from another config
    than ``config`` (given by ``configfiles``), else None (no tables yet, or the same)."""
    try:
        doc = json.loads(Path(provenance_path).read_text())
    except (OSError, ValueError):
        return None
    if doc.get("config_hash") in (None, config_hash(config)):
        return None
    theirs = ", ".join(doc.get("config_files") or []) or "an unrecorded config"
    return (f"the tables in {Path(provenance_path).parent} were made from {theirs} (config "
            f"hash {doc['config_hash']}, {doc.get('date', 'date unrecorded')}), not from "
            f"{', '.join(configfiles)} (hash {config_hash(config)}): give --report the same "
            "--configfile as the run, or rerun the workflow with this one first")


def unwritable(root="results"):
    """The first directory under ``root`` (itself included) where no file can be created, and
    why, or None: Snakemake's own failure there (removing an old output before a job) is a
    long traceback. Tries a file in each (permission bits alone say nothing for root)."""
    root = Path(root)
    if not root.is_dir():
        return None
    dirs = [root] + sorted(p for p in root.rglob("*") if p.is_dir() and p.name != RECORDS)
    for d in dirs:
        try:
            fd, tmp = tempfile.mkstemp(prefix=".writable.", suffix=".tmp", dir=d)
            os.close(fd)
            os.unlink(tmp)
        except OSError as err:
            return str(d), err.strerror or str(err)
    return None
