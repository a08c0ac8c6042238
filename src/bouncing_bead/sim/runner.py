"""The interrupt runner: a kernel call that Ctrl-C, or ``request_stop`` from another thread,
stops within ~10 ms of work, with a progress bar for batches of runs."""

import numpy as np

from .records import STATUS_INTERRUPTED


class SimulationInterrupted(KeyboardInterrupt):
    """The runs were asked to stop (Ctrl-C, or ``request_stop`` from another thread). From
    ``simulate_columns`` and ``simulate_many`` its ``partial`` holds the rows of the runs that
    had finished (a dict of columns), so that nothing finished is lost."""

    partial = None


STOP = np.zeros(1, dtype=np.int64)
"""The kernels' stop flag: every running kernel looks at it every ~10 ms of work."""


def request_stop():
    """Ask every running simulation of this process to stop (safe from a signal handler)."""
    STOP[0] = 1


def _call_kernel(work, n_runs=1, done=None, progress=None):
    """Run ``work()`` (which calls a kernel with ``STOP``) so that Ctrl-C stops it.

    In the main thread the kernel runs in a worker thread (the kernels release the GIL) while
    this one waits, so that KeyboardInterrupt arrives at once; it then sets the stop flag, waits
    for the kernel to return (within ~10 ms of work) and raises SimulationInterrupted. A
    progress bar (tqdm) counts finished runs (``done``) when ``progress`` is true, or when it is
    None and stderr is a terminal and there are several runs. In any other thread (a Snakemake
    job) the kernel runs directly; ``request_stop`` stops it."""
    import sys
    import threading

    if threading.current_thread() is not threading.main_thread():
        work()
        return
    failure = []

    def target():
        try:
            work()
        except BaseException as err:  # re-raised in the calling thread
            failure.append(err)

    worker = threading.Thread(target=target, daemon=True)
    if progress is None:
        progress = n_runs > 1 and done is not None and sys.stderr.isatty()
    bar = None
    if progress and done is not None:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_runs, unit="run", desc="simulate")
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.1)
            if bar is not None:
                bar.update(int(done.sum()) - bar.n)
        if bar is not None:  # the runs may all finish before the first look
            bar.update(int(done.sum()) - bar.n)
    except KeyboardInterrupt:
        STOP[0] = 1
        worker.join()
        STOP[0] = 0
        raise SimulationInterrupted("simulation stopped by Ctrl-C") from None
    finally:
        if bar is not None:
            bar.close()
    if failure:
        raise failure[0]


def _raise_if_stopped(out):
    import threading

    if np.any(out["status"] == STATUS_INTERRUPTED):
        if threading.current_thread() is threading.main_thread():
            STOP[0] = 0  # the caller has its answer; in a worker thread (a Snakemake job) the
            # flag stays set, for the other jobs of the stopping process
        raise SimulationInterrupted("simulation stopped on request (request_stop)")
