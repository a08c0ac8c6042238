"""03 - The attractor atlas on a coarse grid, computed directly with the API.

``simulate_many`` runs a few initial conditions at each (Gamma, eps) of a coarse grid
(nu_c = 0, seeds from the point); the figure shows the share of the runs that end stuck, on a
period-1, period-2 or longer orbit, on a sticking cycle or chaotic, with the period-k orbits'
existence bound Gamma_k(eps) and stability bound overlaid (``plots.attractors.atlas``, as the
workflow's results/figures/atlas.png, which reads the free sweep's runs instead).

Run:  uv run python examples/03_atlas.py                 (-> examples/output/03_atlas.png)
      uv run python examples/03_atlas.py --small --out /tmp/x
"""

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

import bouncing_bead as bb


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path(__file__).parent / "output")
    p.add_argument("--small", action="store_true", help="a tiny grid (for the tests)")
    args = p.parse_args(argv)

    if args.small:
        eps, gamma, n_seeds, n_periods = [0.8, 0.9], np.arange(0.8, 2.41, 0.4), 2, 200
    else:
        eps, gamma, n_seeds, n_periods = (np.round(np.arange(0.60, 0.96, 0.05), 2),
                                          np.arange(0.8, 3.01, 0.1), 4, 2000)
    rows = [(e, round(float(g), 6), r) for e in eps for g in gamma for r in range(n_seeds)]
    points = pd.DataFrame({
        "eps": [r[0] for r in rows], "gamma": [r[1] for r in rows],
        "replicate": [r[2] for r in rows], "n_periods": n_periods, "n_transient": 500,
        "seed": np.array([bb.point_seed(e, g, 0.0, r) for e, g, r in rows], dtype=np.uint64),
    })
    runs = bb.simulate_many(points)
    runs["sweep"] = "free"

    from bouncing_bead.plots._common import save
    from bouncing_bead.plots.attractors import atlas

    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "03_atlas.png"
    save(atlas(runs), [path])
    print(path)


if __name__ == "__main__":
    main()
