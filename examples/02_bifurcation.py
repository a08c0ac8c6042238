"""02 - The bifurcation diagram at eps = 0.88: impact phase mod 2 pi against Gamma.

Runs of their own at nu_c = 0 (seeds from the point, as in the workflow), each settled for
n_transient plate periods and then recorded for its next impacts, with the period-1 and
period-2 orbits' impact phases from the closed forms (sim/orbits.py) overlaid. The same package
functions as the workflow's rule bifurcation and its figure: ``pipeline.bifurcation_params``,
``analysis.bifurcation.simulate_bifurcation`` and ``plots.attractors.bifurcation``.
(The workflow's version: ``uv run snakemake -j2 results/figures/bifurcation.png``.)

Run:  uv run python examples/02_bifurcation.py           (-> examples/output/02_bifurcation.png)
      uv run python examples/02_bifurcation.py --small --out /tmp/x
"""

import argparse
from pathlib import Path

import pandas as pd
import yaml

from bouncing_bead import pipeline
from bouncing_bead.analysis import bifurcation

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path(__file__).parent / "output")
    p.add_argument("--small", action="store_true", help="a coarse grid (for the tests)")
    p.add_argument("--eps", type=float, default=0.88)
    args = p.parse_args(argv)

    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    block = pipeline.bifurcation_block(config)
    block["eps"] = [args.eps]
    if args.small:
        block.update(gamma={"start": 0.5, "stop": 3.0, "step": 0.25}, n_seeds=2,
                     n_transient=300, n_impacts=16)
    else:  # a lighter grid than the workflow's: a few seconds
        block.update(gamma={"start": 0.5, "stop": 3.0, "step": 0.02}, n_seeds=4)
    config["bifurcation"] = block
    job = pipeline.bifurcation_params(config)
    table, _ = bifurcation.simulate_bifurcation(job)

    from bouncing_bead.plots._common import save
    from bouncing_bead.plots.attractors import bifurcation as draw

    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "02_bifurcation.png"
    save(draw(pd.DataFrame(table)), [path])
    print(path)


if __name__ == "__main__":
    main()
