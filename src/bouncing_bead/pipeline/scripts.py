"""What the Snakemake rules call: each step of ``run`` (and a figure, a table page) with its
log file, so that a rule's ``run:`` block is one call (the jobs run in Snakemake's threads,
where the package is imported once per workflow)."""

from __future__ import annotations

import threading

from .run import aggregate, compile_kernels, run_convergence_job, run_sweep_job

__all__ = [
    "run_sweep_job_logged",
    "draw_figure_logged",
    "aggregate_logged",
    "table_page_logged",
    "run_convergence_job_logged",
    "compile_kernels_logged",
]

def run_sweep_job_logged(job, output, log_path, threads=1, reuse=None):
    """``run_sweep_job`` writing its report, or the traceback of its failure, to ``log_path``.

    The workflow calls this from a ``run:`` block, in a thread of the Snakemake process (the
    default profile sets force-use-threads): the package is imported once per workflow instead
    of once per job, and the kernels release the GIL. So it never touches sys.stdout, which
    the other thread shares."""
    _logged(run_sweep_job, log_path, job, output, threads=threads, reuse=reuse)

_FIGURE_LOCK = threading.Lock()
"""pyplot keeps global state (the current figure): the figures that the workflow draws in
threads of the Snakemake process are drawn one at a time."""

def draw_figure_logged(name, inputs, params, outputs, log_path):
    """``plots.paper.draw`` of the simulation figure ``name``, for the workflow's ``run:``
    block (a thread of the Snakemake process, as ``run_sweep_job_logged``): no interpreter to
    start nor matplotlib and the package to import for each figure (~1.5 s each)."""

    def step(log):
        import matplotlib.pyplot as plt

        from ..plots.paper import draw

        with _FIGURE_LOCK:
            try:
                draw(name=name, inputs=inputs, params=params, outputs=outputs)
            finally:  # a drawing that failed leaves no figure in this long-lived process
                plt.close("all")
        log(f"figure {name}: {', '.join(outputs)}")

    _logged(step, log_path)

def aggregate_logged(inputs, output, config, directory, log_path):
    """``aggregate`` for the workflow's ``run:`` block (as ``run_sweep_job_logged``), with the
    provenance of ``config`` and the checkout ``directory``."""
    from ..io import provenance

    def step(log):
        runs = [p for p in inputs if str(p).endswith(".parquet")]
        aggregate(runs, output, provenance(config, directory))
        log(f"{len(runs)} tables -> {output}")

    _logged(step, log_path)

def table_page_logged(table, output, title, log_path):
    """``report.write_table_page`` for the workflow's ``run:`` block (as
    ``run_sweep_job_logged``)."""

    def step(log):
        from ..report import write_table_page

        write_table_page(table, output, title)
        log(f"{table} -> {output}")

    _logged(step, log_path)

def _logged(step, log_path, *args, **kwargs):
    """Run ``step(*args, log=..., **kwargs)`` with its messages, or the traceback of its
    failure, in the file ``log_path``, which ends with the ``cpu_line`` of the calling
    thread."""
    import time
    import traceback
    from pathlib import Path

    from ..io import WriteError, compile_seconds, cpu_line

    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    me = threading.get_ident()
    cpu0, compiled0, wall0 = time.thread_time(), compile_seconds(me), time.perf_counter()
    with open(log_path, "w") as fh:
        try:
            step(*args, log=lambda msg: print(msg, file=fh), **kwargs)
        except WriteError as err:  # the path and the cause say it all
            print(f"error: {err}", file=fh)
            raise
        except BaseException:
            traceback.print_exc(file=fh)
            raise
        # this thread's CPU: the job's, kernels included (they run in the job's thread, one
        # thread per job), not that of the jobs in the process's other threads
        fh.write(cpu_line(time.thread_time() - cpu0, 0.0, compile_seconds(me) - compiled0,
                          time.perf_counter() - wall0))

def run_convergence_job_logged(job, output, log_path, threads=1):
    """``run_convergence_job`` with its report or traceback in ``log_path`` (see
    ``run_sweep_job_logged``)."""
    _logged(run_convergence_job, log_path, job, output, threads=threads)

def compile_kernels_logged(output, log_path):
    """``compile_kernels`` with its report in ``log_path`` (see ``run_sweep_job_logged``)."""
    _logged(compile_kernels, log_path, output)
