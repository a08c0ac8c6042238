# What the workflow does while Snakemake parses it, before the DAG is built and before any
# job: install the Ctrl-C handler, set the jobs' BLAS to one thread, keep the scheduler to one
# pending wake-up, set aside the tables changed behind its back (so that the DAG sees them
# missing and this run rebuilds them), check that results/ can be written, and refuse a report
# of another config's tables. Included last: every rule is known, so a dry run can name the
# rule that writes a table. On a dry run (-n) nothing here writes a file.
import signal
import sys

from snakemake.logging import logger

from bouncing_bead import io
from bouncing_bead.sim.runner import request_stop

# Snakemake's workflow.dryrun comes from the executor, which is chosen after the Snakefile is
# parsed (it is False here, -n or not); the output settings carry -n from the start (a run
# through the Python API passes OutputSettings(dryrun=True) for it, as the command line does).
DRY_RUN = bool(getattr(workflow.output_settings, "dryrun", False))
# Snakemake does not tell a Snakefile that it is building a report either: the command line
# says (sys.argv is only read).
REPORTING = any(a == "--report" or a.startswith("--report=") for a in sys.argv)
CORRUPT_DIR = "results/corrupt"


# Ctrl-C stops the simulations at once: the jobs run in threads of this process
# (force-use-threads), where no KeyboardInterrupt arrives, so the kernels' stop flag is set
# here, then Snakemake's own handling goes on (jobs that finished stay finished). It lives in
# memory only: installed on a dry run too, where it writes nothing.
_previous_sigint = signal.getsignal(signal.SIGINT)


def _stop_simulations(signum, frame):
    request_stop()
    if callable(_previous_sigint):
        _previous_sigint(signum, frame)
    else:
        raise KeyboardInterrupt


try:
    signal.signal(signal.SIGINT, _stop_simulations)
except ValueError:  # not the main thread of the interpreter: nothing to install
    pass


# One BLAS thread in each job (pipeline.one_blas_thread: a threaded BLAS sums in an order set
# by the machine's core count): every job inherits this process's environment, SLURM's too.
pipeline.one_blas_thread()
# One pending wake-up of Snakemake's job-rate limiter, not one more per finished job
# (pipeline.one_pending_reevaluation).
pipeline.one_pending_reevaluation()


def rules_writing(path):
    """The names of the rules whose outputs match ``path`` (one, for a table of this
    workflow), as a dry run names them."""
    return [r.name for r in workflow.rules if r.is_producer(path)] or ["unknown"]


# A table changed behind the workflow's back (truncated, overwritten) would fail every rerun,
# or pass unnoticed: it is moved aside to results/corrupt/ (never deleted), here, while the
# Snakefile is parsed, so that the DAG finds it missing and this same run rebuilds it (an
# onstart handler runs after the DAG is built: too late). A dry run moves nothing: it names
# each such table and the rule that would rerun, one line each on stderr (Snakemake's log goes
# to stdout under -n, with the job list, which leaves that rule out). Only the main
# process checks: a SLURM job's own Snakemake (or a job run as a subprocess) does not repeat it.
if workflow.is_main_process:
    _checked = ALL_TABLES + ["results/tables/provenance.json"] + sim_outputs()
    if DRY_RUN:
        for _path, _what in io.corrupt_tables(_checked):
            print(
                f"warning: {_path} {_what}: a run would move it to {CORRUPT_DIR}/ and rerun "
                f"rule {', '.join(rules_writing(_path))} that writes it, with the jobs "
                "downstream; this dry run moves nothing (its job list leaves that rule out)",
                file=sys.stderr,
            )
    else:
        for _path, _what, _where in io.recover_tables(_checked, CORRUPT_DIR):
            logger.warning(
                f"warning: {_path} {_what}: moved to {_where}; this run rebuilds it"
            )


# Outputs that cannot be written: one line naming the directory, before any job. The probe
# creates and removes a file in every directory under results/, so it is skipped where no
# job writes there: a dry run, a report, a job's own process.
if workflow.is_main_process and not DRY_RUN and not REPORTING:
    _unwritable = io.unwritable("results")
    if _unwritable:
        raise WorkflowError(
            f"cannot write in {_unwritable[0]}/: {_unwritable[1]} (the workflow writes its "
            "outputs under results/; make it writable, or run in another directory)"
        )


# A report packages the tables in results/: refuse one whose config is not theirs (reads
# provenance.json only).
if REPORTING:
    _problem = io.report_mismatch(
        config, CONFIG_FILES, "results/tables/provenance.json"
    )
    if _problem:
        raise WorkflowError(_problem)
