"""06 - Using the workflow as a module from another Snakefile.

Writes, into a new directory (a temporary one unless --dir), a wrapper Snakefile that loads
this project's workflow with Snakemake's ``module`` directive and uses all its rules
(``use rule * from bead``), and a config for it (config/ci.yaml, small), then prints
the command that runs it. With --run it also runs a dry run of the wrapper (``-n``, nothing is
simulated) and writes the rule graph's job list; with --run-target TARGET it builds TARGET
for real (e.g. results/figures/bifurcation.png, about a minute with the CI config).

The figure this example makes is the list of jobs of the dry run, as a bar chart per rule
(when --run is given; otherwise a figure that shows the wrapper's text).

Run:  uv run python examples/06_workflow_module.py       (writes the wrapper, prints the command)
      uv run python examples/06_workflow_module.py --run --out /tmp/x
"""

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

WRAPPER = '''# A workflow of your own that reuses the bouncing-bead reproduction as a module.
configfile: "config.yaml"


module bead:
    snakefile:
        "{snakefile}"
    config:
        config


# every rule of the reproduction, its default target (rule all) included; add your own
# rules below, reading its outputs (e.g. "results/tables/bifurcation.parquet")
use rule * from bead
'''


def write_wrapper(directory):
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "Snakefile").write_text(WRAPPER.format(snakefile=ROOT / "Snakefile"))
    (directory / "config.yaml").write_text((ROOT / "config/ci.yaml").read_text())
    return directory / "Snakefile"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path(__file__).parent / "output")
    p.add_argument("--dir", type=Path, default=None, help="where to write the wrapper "
                   "(default: a new temporary directory)")
    p.add_argument("--small", action="store_true", help="(accepted for the tests; the "
                   "example is small anyway)")
    p.add_argument("--run", action="store_true", help="also run a dry run of the wrapper")
    p.add_argument("--run-target", default=None, help="build this target of the wrapper")
    args = p.parse_args(argv)

    directory = args.dir or Path(tempfile.mkdtemp(prefix="bead_module_"))
    snakefile = write_wrapper(directory)
    # --configfile: the wrapper's config replaces the project's default config/config.yaml
    command = f"cd {directory} && uv run --project {ROOT} snakemake -j2 --configfile config.yaml"
    print(f"wrote {snakefile} and {directory / 'config.yaml'}")
    print(f"run it with:\n  {command}            # the whole reproduction (CI config)")
    print(f"  {command} -n         # a dry run")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.out.mkdir(parents=True, exist_ok=True)
    out = args.out / "06_workflow_module.png"
    counts = None
    if args.run or args.run_target:
        target = [args.run_target] if args.run_target else []
        cmd = [sys.executable, "-m", "snakemake", "-j2", "--configfile", "config.yaml", *target]
        if not args.run_target:
            cmd.append("-n")
        res = subprocess.run(cmd, cwd=directory, capture_output=True, text=True)
        print(res.stdout[-2000:] + res.stderr[-2000:])
        if res.returncode != 0:
            sys.exit(f"the wrapper's run failed (exit {res.returncode}); the wrapper is in "
                     f"{directory}")
        table = re.search(r"job\s+count\n[-\s]+\n(.*?)\n\s*total", res.stdout + res.stderr,
                          re.S)
        if table:
            counts = [ln.split() for ln in table.group(1).splitlines() if ln.strip()]
    from bouncing_bead.plots import style
    from bouncing_bead.plots._common import save

    with style():
        fig = _draw(plt, counts, snakefile, command, directory)
    save(fig, [out])
    print(out)


SHOWN_ROOT = "path/to/bouncing-bead"
SHOWN_DIR = "my-study"
"""How the figure names the checkout and the wrapper's directory: no machine's paths."""


def _draw(plt, counts, snakefile, command, directory):
    from bouncing_bead.plots._common import figsize

    if counts:
        fig, ax = plt.subplots(figsize=figsize("double", height=0.2 * len(counts) + 1.2))
        names, n = [c[0] for c in counts], [int(c[-1]) for c in counts]
        ax.barh(names, n, color="C0")
        ax.invert_yaxis()
        ax.set_xlabel("jobs")
        ax.set_title("Jobs of the wrapper's dry run")
    else:
        text = (snakefile.read_text() + "\n$ " + command).replace(str(ROOT), SHOWN_ROOT)
        text = text.replace(str(directory), SHOWN_DIR).replace("$", r"\$")
        fig, ax = plt.subplots(figsize=figsize("double", height=0.135 * text.count("\n") + 0.7))
        ax.axis("off")
        ax.text(0.0, 1.0, text, family="monospace", va="top", transform=ax.transAxes)
        ax.set_title(f"The wrapper's Snakefile ({SHOWN_DIR}/Snakefile) and its command",
                     loc="left")
    return fig


if __name__ == "__main__":
    main()
