"""The atlas and bifurcation figures: drawn from small tables, with a panel per category or
eps and the closed-form curves overlaid where sim/orbits.py puts them."""

import math

import numpy as np
import pandas as pd

from bouncing_bead.analysis.attractors import CATEGORIES, category
from bouncing_bead.plots import attractors
from bouncing_bead.plots._common import words
from bouncing_bead.plots.paper import draw


def runs():
    rng = np.random.default_rng(0)
    rows = [(e, g, r) for e in (0.8, 0.9) for g in (1.0, 1.5, 2.0) for r in range(3)]
    labels = ["periodic", "chaotic", "stuck", "sticking_cycle"]
    return pd.DataFrame({"sweep": "free", "eps": [r[0] for r in rows],
                         "gamma": [r[1] for r in rows], "replicate": [r[2] for r in rows],
                         "attractor": rng.choice(labels, len(rows)),
                         "period": rng.integers(1, 4, len(rows))})


def test_atlas_has_a_panel_per_category_that_some_run_ends_on_and_the_bound_curves():
    table = runs()
    fig = attractors.atlas(table)
    titles = [ax.get_title() for ax in fig.axes]
    # the categories of the runs (periodic split by period): each a panel with its count
    cats = [category(a, p) for a, p in zip(table["attractor"], table["period"], strict=True)]
    for name in CATEGORIES:
        n = cats.count(name)
        panel = [t for t in titles if t.startswith(words(name) + "\n(")]
        assert panel == ([f"{words(name)}\n({n} run{'s' if n != 1 else ''})"] if n else []), name
    # the others are named in the title, and no panel is empty
    assert "no run ends " in fig._suptitle.get_text()
    assert "no collision" not in titles and "without collision" in fig._suptitle.get_text()
    drawn = [ax for ax in fig.axes if ax.get_visible() and ax.axison]
    assert all(ax.collections or ax.patches for ax in drawn if ax.get_label() != "<colorbar>")
    ax = fig.axes[0]
    # the first curve is Gamma_1(eps) = pi (1 - eps) / (1 + eps), as a function of eps
    line = ax.get_lines()[0]
    x, y = line.get_xdata(), line.get_ydata()
    np.testing.assert_allclose(x, math.pi * (1 - y) / (1 + y), rtol=1e-12)


def test_bifurcation_has_a_panel_per_eps_and_the_period_1_phase(tmp_path):
    table = pd.DataFrame({"eps": [0.88, 0.88, 0.95, 0.95], "gamma": [0.8, 0.8, 1.5, 1.5],
                          "replicate": [0, 1, 0, 0], "seed": 1, "attractor":
                          ["periodic", "stuck", "chaotic", "chaotic"], "period": [1, 0, 0, 0],
                          "n_bounces": [1, 0, 0, 0], "impact": [0, 0, 0, 1],
                          "phase": [6.0, np.nan, 1.0, 2.0], "v_after": [3.9, np.nan, 1, 1]})
    fig = attractors.bifurcation(table)
    assert len(fig.axes) == 2
    stable = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "period 1, stable"][0]
    g, th = stable.get_xdata(), stable.get_ydata()
    ok = ~np.isnan(th)
    gk = math.pi * 0.12 / 1.88
    np.testing.assert_allclose(-np.sin(th[ok]), gk / g[ok], rtol=1e-12)
    # drawn through the registry as the workflow does
    path = tmp_path / "b.parquet"
    table.to_parquet(path)
    draw("bifurcation", {"bifurcation": str(path)}, {}, [tmp_path / "b.png"])
    assert (tmp_path / "b.png").stat().st_size > 1000
