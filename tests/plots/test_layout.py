"""Every figure the workflow makes can be read alone: no two texts it draws overlap, none leaves
the figure, no label sits on a curve, and none shows a code name (an underscore outside
mathtext), a file path or a module. The checks measure the drawn texts (window extents after
``fig.canvas.draw()``); the figures are drawn from the tables of a CI run (the session's
``ci_run``) by the functions the workflow calls, and the list of figures is checked against the
files that run wrote."""

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from matplotlib.legend import Legend  # noqa: E402

from tests.support import CI_CONFIG  # noqa: E402

TOL = 0.5
"""Pixels by which two extents must intersect (each way) to count as an overlap."""


def _legend_texts(where, leg):
    if leg is None or not leg.get_visible():
        return []
    return [(f"{where} legend title", leg.get_title())] + [
        (f"{where} legend", t) for t in leg.get_texts()]


def drawn_texts(fig):
    """(where, Text) of every non-empty text that ``fig`` draws: titles, axis labels, tick
    labels (major and minor, in view), offset texts, texts and annotations, legend texts and
    titles, of the figure, its axes, their secondary axes and colour bars."""
    fig.canvas.draw()
    found = [("suptitle", fig._suptitle), ("supxlabel", fig._supxlabel),
             ("supylabel", fig._supylabel)]
    found += [("figure text", t) for t in fig.texts]
    for leg in fig.legends:
        found += _legend_texts("figure", leg)
    axes = list(fig.axes)
    axes += [c for ax in fig.axes for c in ax.child_axes]
    for i, ax in enumerate(axes):
        if not ax.get_visible():
            continue
        where = f"axes {i} ({ax.title.get_text() or ax.get_label()})"
        found += [(f"{where} title", t) for t in (ax.title, ax._left_title, ax._right_title)]
        found += [(f"{where} text", t) for t in ax.texts]
        for leg in [a for a in ax.get_children() if isinstance(a, Legend)]:
            found += _legend_texts(where, leg)
        if not ax.axison:
            continue
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            if not axis.get_visible():
                continue
            found += [(f"{where} {name} label", axis.label),
                      (f"{where} {name} offset", axis.offsetText)]
            for tick in axis._update_ticks():  # the ticks drawn: in view
                if tick.get_visible():
                    found += [(f"{where} {name} tick", t) for t in (tick.label1, tick.label2)]
    seen, texts = set(), []
    for w, t in found:  # the suptitle is among fig.texts too: each text once
        if t is not None and id(t) not in seen and t.get_visible() and t.get_text().strip():
            seen.add(id(t))
            texts.append((w, t))
    return texts


def _extent(text, renderer):
    return text.get_window_extent(renderer)


def overlaps(fig):
    """Pairs of drawn texts whose window extents intersect, as readable strings."""
    renderer = fig.canvas.get_renderer()
    texts = drawn_texts(fig)
    boxes = [(w, t, _extent(t, renderer)) for w, t in texts]
    bad = []
    for i, (w1, t1, b1) in enumerate(boxes):
        for w2, t2, b2 in boxes[i + 1:]:
            if t1 is t2:
                continue
            dx = min(b1.x1, b2.x1) - max(b1.x0, b2.x0)
            dy = min(b1.y1, b2.y1) - max(b1.y0, b2.y0)
            if dx > TOL and dy > TOL:
                bad.append(f"{w1} {t1.get_text()!r} overlaps {w2} {t2.get_text()!r}")
    return bad


def outside(fig):
    """Drawn texts that leave the figure."""
    renderer = fig.canvas.get_renderer()
    f = fig.bbox
    bad = []
    for w, t in drawn_texts(fig):
        b = _extent(t, renderer)
        if b.x0 < f.x0 - TOL or b.y0 < f.y0 - TOL or b.x1 > f.x1 + TOL or b.y1 > f.y1 + TOL:
            bad.append(f"{w} {t.get_text()!r} leaves the figure")
    return bad


def _display_points(line, step=2.0):
    """Display coordinates of what ``line`` draws: its vertices (steps included), and points
    every ``step`` pixels along its segments when it has a line style."""
    import numpy as np

    pts = line._get_transformed_path().get_fully_transformed_path().vertices
    pts = pts[np.isfinite(pts).all(axis=1)]
    if line.get_linestyle() in ("None", "", " ") or len(pts) < 2:
        return pts
    out = [pts]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = int(np.hypot(*(b - a)) // step)
        if n > 1:
            out.append(a + (b - a) * np.linspace(0, 1, n)[:, None])
    return np.concatenate(out)


def texts_on_data(fig):
    """Texts placed in an axes (``ax.texts``: direct labels, annotations) that a drawn line or
    marker of that axes runs through."""
    renderer = fig.canvas.get_renderer()
    fig.canvas.draw()
    bad = []
    for ax in fig.axes:
        for t in ax.texts:
            if not (t.get_visible() and t.get_text().strip()):
                continue
            b = _extent(t, renderer)
            for line in ax.get_lines():
                if not line.get_visible():
                    continue
                p = _display_points(line)
                inside = ((p[:, 0] > b.x0) & (p[:, 0] < b.x1) & (p[:, 1] > b.y0)
                          & (p[:, 1] < b.y1))
                if inside.any():
                    bad.append(f"text {t.get_text()!r} lies on the line {line.get_label()!r}")
                    break
    return bad


PATH = re.compile(r"(^|[\s(])(/|~/)[\w.-]+|[\w.-]+/[\w.-]+\.\w+|"
                  r"\.(py|csv|parquet|png|pdf|yaml|smk|json)\b")


def plain_parts(text):
    """The parts of ``text`` outside mathtext ($...$, '\\$' escaped)."""
    return re.split(r"(?<!\\)\$", text)[::2]


def code_names(fig):
    """Drawn texts that show an underscore outside mathtext, a file path or a module name."""
    bad = []
    for w, t in drawn_texts(fig):
        s = t.get_text()
        if any("_" in p for p in plain_parts(s)) or PATH.search(s):
            bad.append(f"{w} {s!r}")
    return bad


# --- the checks themselves can fail ------------------------------------------------------------

def _two_panels():
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(4, 3), layout="constrained")
    ax.set_xlabel(r"$\Gamma$")
    bx.set_ylabel(r"$\langle H_b \rangle / A$")
    return fig, ax, bx


def test_the_overlap_check_finds_labels_drawn_on_each_other():
    fig, ax, bx = _two_panels()
    assert overlaps(fig) == [] and outside(fig) == [] and code_names(fig) == []
    ax.text(0.5, 0.5, "Gamma = 1.2", transform=ax.transAxes)
    ax.text(0.52, 0.51, "eps = 0.9", transform=ax.transAxes)
    (found,) = overlaps(fig)
    assert "'Gamma = 1.2' overlaps" in found and "'eps = 0.9'" in found
    plt.close(fig)


def test_the_overlap_check_finds_a_y_label_over_the_neighbour_panel_and_crowded_ticks():
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(4, 3))
    bx.set_ylabel("a label moved over the left panel's ticks")
    bx.yaxis.set_label_coords(-1.15, 0.5)
    found = overlaps(fig)
    assert found and all("y label" in o for o in found)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(3, 2), layout="constrained")
    ax.set_xticks(range(8), [f"setting {i}" for i in range(8)])
    found = overlaps(fig)
    assert len(found) == 7 and all(o.count("x tick") == 2 for o in found)
    plt.close(fig)


def test_the_checks_find_a_text_outside_the_figure_and_code_names():
    fig, ax, bx = _two_panels()
    ax.text(1.5, 2.0, "far away", transform=ax.transAxes).set_in_layout(False)
    assert outside(fig) == ["axes 0 () text 'far away' leaves the figure"]
    ax.set_title("sticking_cycle")
    bx.set_title("from sim/orbits.py")
    ax.set_ylabel(r"$\Gamma_s$ of no_collision runs")
    found = code_names(fig)
    assert len(found) == 3
    plt.close(fig)


def test_the_data_check_finds_a_label_drawn_over_a_curve():
    fig, ax, bx = _two_panels()
    ax.step([0, 1, 2, 3], [0, 1, 0, 1], where="post")
    ax.text(1.5, 0.5, "clear", ha="center", va="center", fontsize=5)
    assert texts_on_data(fig) == []
    ax.text(0.2, 1.0, "on the curve", va="center")
    (found,) = texts_on_data(fig)
    assert found.startswith("text 'on the curve' lies on the line")
    plt.close(fig)


# --- every figure of a CI run -------------------------------------------------------------------

SIMULATION_TABLES = {
    "free": dict(points="points_free.csv", constants="constants_free.csv",
                 lines="lines_free.csv", runs="runs_free.parquet"),
    "collisions": dict(points="points.csv", constants="constants.csv", lines="lines.csv",
                       per_eps="nu_c_star.csv"),
    "cycles": dict(convergence="convergence.csv", deterministic="deterministic_cycles.csv"),
    "claims": dict(b_nu_c="b_nu_c.csv", comparison="limit_comparison.csv",
                   plateau="limit_plateau.csv", constants_limit="limit_constants.csv",
                   limit="renewal_limit.csv"),
    "atlas": dict(simulations="simulations.parquet"),
    "bifurcation": dict(bifurcation="bifurcation.parquet"),
    "impacts": dict(impacts="impact_statistics.parquet", limit="impact_limit.parquet",
                    per_eps="nu_c_star.csv"),
}
"""The tables of each input set in results/tables/ (as workflow/rules/common.smk names them)."""

OTHER_FIGURES = ["model_variants", "fig3_threshold_eps"]
"""The workflow's figures outside the registry (analysis.model_variants, the threshold
variant of the synthetic experiment)."""


def _all_names():
    from bouncing_bead import plots

    return list(plots.FIGURES) + OTHER_FIGURES


def _draw(name, root):
    """Figure ``name`` drawn from the tables of the run in ``root`` as the workflow draws it."""
    from bouncing_bead import plots
    from bouncing_bead.plots import experiment, model_variants, paper

    tables = root / "results/tables"
    exp = CI_CONFIG["experiment"]
    if name in plots.FIGURES and plots.FIGURES[name].inputs in plots.SIMULATION_INPUTS:
        inputs = {k: tables / v for k, v in
                  SIMULATION_TABLES[plots.FIGURES[name].inputs].items()}
        return paper.figure_of(name, inputs, plots.figure_params(CI_CONFIG))
    if name == "model_variants":
        return model_variants.draw(pd.read_csv(tables / "model_variants.csv"),
                                   CI_CONFIG["claims"]["threshold_tolerance"])
    if name == "fig3_threshold_eps":
        fig = experiment.fig3(pd.read_parquet(tables / "experiment_energy_threshold_eps.parquet"),
                              pd.read_csv(tables / "constants_free.csv"), exp["eps"])
        experiment.variant_title(fig, exp["eps"])
        return fig
    analysis = root / "results/experiment/synthetic"
    drawn = experiment.draw_figures(
        pd.read_parquet(tables / "experiment_events.parquet"),
        pd.read_parquet(tables / "experiment_energy.parquet"),
        pd.read_csv(tables / "constants_free.csv"), eps=exp["eps"], figures=exp["figures"],
        truth=pd.read_parquet(analysis / "truth/collisions.parquet"),
        injections=pd.read_parquet(analysis / "analysis/injections.parquet"),
        model_line=exp.get("model_line") or "fit")
    for other, fig in drawn.items():
        if other != name:
            plt.close(fig)
    return drawn[name]


@pytest.mark.slow
def test_the_list_is_every_figure_the_ci_run_wrote(ci_run):
    written = sorted(p.stem for p in (ci_run / "results/figures").glob("*.png"))
    assert written == sorted(_all_names())
    for name in written:  # each as vector PDF beside the PNG
        assert (ci_run / f"results/figures/{name}.pdf").read_bytes()[:4] == b"%PDF", name


@pytest.mark.slow
@pytest.mark.parametrize("name", _all_names())
def test_no_text_overlaps_leaves_the_figure_or_shows_a_code_name(name, ci_run, monkeypatch):
    monkeypatch.chdir(ci_run)  # the energy table names its recordings relative to the run
    fig = _draw(name, ci_run)
    try:
        problems = overlaps(fig) + outside(fig) + code_names(fig) + texts_on_data(fig)
        assert problems == [], "\n".join(problems)
    finally:
        plt.close(fig)
