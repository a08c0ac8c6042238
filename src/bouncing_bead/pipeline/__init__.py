"""The workflow's steps as plain functions (the Snakemake rules and scripts only unpack and
call these), by what they serve:

* ``config``: the config read and checked (parse time);
* ``jobs``: the jobs a config asks for, and the parameters of each;
* ``run``: running a job, aggregating the jobs' tables, the jobs' environment and scheduling;
* ``scripts``: what the rules call, each step with its log file.

Every public name of the four is also a name of this package (``pipeline.check_config``).
Nothing here imports numba: the simulator is imported by ``run`` when a job runs.
"""

from .config import *  # noqa: F403
from .config import __all__ as _config
from .jobs import *  # noqa: F403
from .jobs import __all__ as _jobs
from .run import *  # noqa: F403
from .run import __all__ as _run
from .scripts import *  # noqa: F403
from .scripts import __all__ as _scripts

__all__ = [*_config, *_jobs, *_run, *_scripts]
