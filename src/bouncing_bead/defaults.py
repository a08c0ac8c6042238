"""The recommended settings, with one home: the defaults of the config schemas.

The workflow validates every config against ``workflow/schemas/config.schema.yaml`` and
``experiment.schema.yaml``, which fill in the keys a config leaves out. The API
(``simulate``, ``simulate_many``, ``simulate_columns``, ``trajectory``) and the command line
read their defaults from the same files here, so that a call, a command and a workflow run that
leave a choice open all make the same one. The schemas ship inside the wheel
(``bouncing_bead/schemas``, pyproject's force-include) and are read from the checkout in an
editable install.

The recommended release is the regularised one (``release_noise`` = 1e-3 rad): the paper's
deterministic release (``release_noise: 0``) is a named, explicit choice.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

SCHEMA_DIRS = (Path(__file__).with_name("schemas"),
               Path(__file__).resolve().parents[2] / "workflow" / "schemas")
"""Where the schemas are looked for: inside the installed package, then in the checkout."""

N_PERIODS = 10_000
"""Plate periods averaged by one ``simulate`` call (API and CLI) unless told otherwise: a single
call has no point target, so its length is fixed, as the workflow's sweeps give theirs
(``sweeps.<name>.n_periods``, required there)."""


MAX_ROWS = 1_000_000
"""Default bound on the events that ``impacts`` and ``trajectory`` (with renewals) record, in
the API and the command line: 40 MB."""


def schema_dir():
    """The directory holding config.schema.yaml and experiment.schema.yaml."""
    for d in SCHEMA_DIRS:
        if (d / "config.schema.yaml").is_file():
            return d
    raise FileNotFoundError("the config schemas are not found in "
                            + " or ".join(str(d) for d in SCHEMA_DIRS))


def read_schema(directory, name):
    """The schema ``name`` ('config' or 'experiment') of the schema ``directory`` as a new
    dict, read with libyaml's loader where it is built."""
    import yaml

    with open(Path(directory) / f"{name}.schema.yaml") as fh:
        return yaml.load(fh, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


@cache
def schema(name="config"):
    """The schema ``name`` ('config' or 'experiment') of this package, as a dict (shared:
    not to be changed)."""
    return read_schema(schema_dir(), name)


def _defaults(properties):
    return {k: v["default"] for k, v in properties.items() if "default" in v}


def block(name):
    """The schema's defaults of the config block ``name`` (a new dict)."""
    return dict(_defaults(schema("config")["properties"][name]["properties"]))


@cache
def _simulation():
    return block("simulation")


def simulation(key=None):
    """The schema's defaults of the ``simulation`` block (a new dict), or the one of ``key``."""
    values = _simulation()
    if key is None:
        return dict(values)
    return values[key]


@cache
def _detect():
    return _defaults(schema("experiment")["properties"]["detect"]["properties"])


def detect():
    """The schema's defaults of ``experiment.detect`` (a new dict)."""
    return dict(_detect())
