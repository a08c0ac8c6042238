"""Files the workflow writes: atomic parquet and CSV with provenance, and provenance itself.

Every output is written to a temporary name in its own directory and renamed into place, so a
killed job never leaves a half-written file where a later rule could read it.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import tempfile
from contextlib import contextmanager
from glob import escape as glob_escape
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path):
    """Yield a temporary path next to ``path``; rename it onto ``path`` if the block succeeds,
    remove it otherwise. Errors name the path that could not be written."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        # A writer of this same output that was killed (SIGKILL cannot be caught) left its
        # temporary file behind: remove it, Snakemake runs one job per output at a time.
        for stale in path.parent.glob(f".{glob_escape(path.name)}.*.tmp"):
            stale.unlink(missing_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
    except OSError as err:
        raise OSError(f"cannot write {path}: {err.strerror or err}") from err
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise OSError(f"cannot write {path}: {err.strerror or err}") from err
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextmanager
def log_to(path):
    """Send stdout and stderr of the block to the file ``path`` (a rule's log)."""
    import contextlib
    import sys

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh, contextlib.redirect_stdout(fh), contextlib.redirect_stderr(fh):
        try:
            yield fh
        except BaseException:
            import traceback

            traceback.print_exc(file=fh)
            raise
        finally:
            sys.stdout.flush()


def write_parquet(table, path, metadata=None):
    """Write a pyarrow Table, a pandas DataFrame or a dict of columns to ``path`` atomically,
    with ``metadata`` (str -> str) in the file's key-value metadata."""
    if isinstance(table, dict):
        table = pa.table(table)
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


def write_provenance(tables, config, path, directory="."):
    """Write the provenance of a set of tables to ``path`` (JSON, atomically): the four
    fields of ``provenance``, the config itself, and per table its SHA-256 (so that anyone can
    check that a file is the one described) and, for parquet, the provenance embedded in it.

    CSV tables cannot carry metadata without breaking ``pd.read_csv(path)``; this file is
    theirs. Returns the document written."""
    doc = dict(provenance(config, directory))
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


def verify_tables(provenance_path):
    """Problems with the tables that ``provenance_path`` (a provenance.json) describes: a
    parquet table that cannot be read (truncated, overwritten), or a table whose content no
    longer matches the SHA-256 recorded when it was written although its size and modification
    time are the same (corruption that keeps the mtime, which Snakemake cannot see). A table
    rewritten since (another mtime) is not checked: the next provenance.json describes it.
    Returns [(path, what is wrong)]; nothing if there is no provenance.json yet."""
    path = Path(provenance_path)
    if not path.is_file():
        return []
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        return [(str(path), f"cannot be read ({err})")]
    problems = []
    for entry in doc.get("tables", {}).values():
        table = Path(entry.get("path", ""))
        if not table.is_file():
            continue
        if table.suffix == ".parquet":
            try:
                pq.read_metadata(table)
            except Exception as err:  # pyarrow raises several kinds for a damaged file
                problems.append((str(table), f"is not a readable parquet file ({err})"))
                continue
        st = table.stat()
        if (st.st_size, st.st_mtime_ns) == (entry.get("size"), entry.get("mtime_ns")) and \
                file_sha256(table) != entry["sha256"]:
            problems.append((str(table), "has changed since it was written (its SHA-256 no "
                                         "longer matches provenance.json, same size and mtime)"))
    return problems
