"""The simulation figures (bouncing_bead.plots.paper): each drawing function, given tables built
here from Eqs. (3), (7), (8) with known constants, returns a Figure whose axes and series are
checked (never pixels); ``draw`` writes the files of a registered figure."""

import math

import numpy as np
import pandas as pd
import pytest
from matplotlib.container import ErrorbarContainer
from matplotlib.patches import Polygon, Rectangle

from bouncing_bead.plots import paper as plots

C = dict(a0=3.1, b=5.0, Gamma_s0=0.7, nu_c_star_prefactor=2.0, nu_c_star_exponent=1.3,
         a_star=1.2)
EPS = [0.8, 0.9]
NU_C = [0.0, 0.1, 1.0]
GAMMAS = np.round(np.arange(1.0, 2.51, 0.25), 6)
PARAMS = dict(fig4_eps=0.8, fig5_eps=[0.8, 0.9], fig5_nu_c=[0.0, 1.0])


def height(g, e, a, b, gs):
    return a * (g - gs) / ((1 - e) + b * (1 - e) ** 2)


def star(e):
    return C["nu_c_star_prefactor"] * (1 - e) ** C["nu_c_star_exponent"]


def a_gs(nu, e):
    x = math.exp(-nu / star(e))
    return C["a_star"] + (C["a0"] - C["a_star"]) * x, C["Gamma_s0"] * x


@pytest.fixture
def tables():
    pts, runs, lines = [], [], []
    for e in EPS:
        for sweep, nus in (("free", [0.0]), ("collisions", NU_C)):
            for nu in nus:
                a, gs = a_gs(nu, e)
                lines.append(dict(sweep=sweep, eps=e, nu_c=nu, gamma_s=gs, se_gamma_s=0.01,
                                  a=a if sweep == "collisions" else np.nan))
                for g in GAMMAS:
                    h = height(g, e, a, C["b"], gs)
                    pts.append(dict(sweep=sweep, eps=e, nu_c=nu, gamma=g, H=h, sem=0.01 * h))
                    if sweep == "free":
                        for r, att in enumerate(["chaotic", "chaotic", "periodic"]):
                            runs.append(dict(sweep=sweep, eps=e, nu_c=0.0, gamma=g,
                                             replicate=r, mean_H=h * (1 + 0.01 * r),
                                             attractor=att))
    per_eps = pd.DataFrame(dict(eps=EPS, gamma_s0=C["Gamma_s0"], nu_c_star=[star(e) for e in EPS]))
    return dict(points=pd.DataFrame(pts), runs=pd.DataFrame(runs), lines=pd.DataFrame(lines),
                per_eps=per_eps,
                constants=pd.DataFrame(dict(constant=list(C), value=list(C.values()))))


def xy(line):
    return (np.asarray(line.get_xdata(), dtype=float),
            np.asarray(line.get_ydata(), dtype=float))


def errorbars(ax):
    return [c for c in ax.containers if isinstance(c, ErrorbarContainer)]


def curves(ax, linestyle):
    """The lines drawn without markers in ``linestyle`` (the equations, not the data)."""
    return [ln for ln in ax.get_lines()
            if ln.get_linestyle() == linestyle and ln.get_marker() in ("None", None, "")]


def line_labelled(ax, start):
    (ln,) = [ln for ln in ax.get_lines() if ln.get_label().startswith(start)]
    return ln


def test_fig1_draws_eq3_per_eps_and_the_rescaled_line(tables):
    fig = plots.fig1(**tables, params=PARAMS)
    ax, bx = fig.axes[:2]
    assert len(errorbars(ax)) == len(EPS) and len(errorbars(bx)) == len(EPS)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [f"$\\varepsilon$ = {e:g}"
                                                                    for e in EPS]
    eq3 = curves(ax, "-")
    assert len(eq3) == len(EPS)
    for ln, e in zip(eq3, EPS, strict=True):
        g = ln.get_xdata()
        np.testing.assert_allclose(ln.get_ydata(), height(g, e, C["a0"], C["b"], C["Gamma_s0"]))
        assert g.min() == pytest.approx(C["Gamma_s0"])
    ours = line_labelled(bx, "Eq. (3), fitted")
    np.testing.assert_allclose(ours.get_ydata(), C["a0"] * (ours.get_xdata() - C["Gamma_s0"]))
    theirs = line_labelled(bx, "Eq. (3), the paper's")  # a = 3.8, Gamma_s = 0.85 (below Eq. 3)
    np.testing.assert_allclose(theirs.get_ydata(), 3.8 * (theirs.get_xdata() - 0.85))
    # the rescaled data collapse on the fitted line
    for cont in errorbars(bx):
        x, y = xy(cont.lines[0])
        np.testing.assert_allclose(y, C["a0"] * (x - C["Gamma_s0"]), rtol=1e-12)
    # every run is shown: dots for the chaotic ones, crosses for the others
    dots = [ln for ln in ax.get_lines() if ln.get_marker() == "."]
    crosses = [ln for ln in ax.get_lines() if ln.get_marker() == "x"]
    assert sum(len(ln.get_xdata()) for ln in dots) == 2 * len(EPS) * len(GAMMAS)
    assert sum(len(ln.get_xdata()) for ln in crosses) == len(EPS) * len(GAMMAS)


def test_fig4_shows_every_nu_c_at_one_eps(tables):
    fig = plots.fig4(**tables, params=PARAMS)
    (ax,) = fig.axes
    assert ax.get_title() == "Fig. 4: $\\varepsilon$ = 0.8"
    assert len(errorbars(ax)) == len(NU_C)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [f"$\\nu_c/\\nu$ = {n:g}"
                                                                    for n in NU_C]
    assert curves(ax, "--") == []


def test_fig5_dashed_lines_are_eqs_3_7_8(tables):
    fig = plots.fig5(**tables, params=PARAMS)
    assert len(fig.axes) == len(PARAMS["fig5_eps"])
    for ax, e in zip(fig.axes, PARAMS["fig5_eps"], strict=True):
        assert ax.get_title() == f"$\\varepsilon$ = {e:g}"
        assert len(errorbars(ax)) == len(PARAMS["fig5_nu_c"])
        dashed = curves(ax, "--")
        assert len(dashed) == len(PARAMS["fig5_nu_c"])
        for ln, nu in zip(dashed, PARAMS["fig5_nu_c"], strict=True):
            a, gs = a_gs(nu, e)
            g = ln.get_xdata()
            np.testing.assert_allclose(ln.get_ydata(), height(g, e, a, C["b"], gs), rtol=1e-12)
            # the symbols lie on their line (the tables were built from the same equations)
            (cont,) = [c for c in errorbars(ax) if c.get_label() == f"$\\nu_c/\\nu$ = {nu:g}"]
            x, y = xy(cont.lines[0])
            np.testing.assert_allclose(y, height(x, e, a, C["b"], gs), rtol=1e-12)


def test_gamma_s_nu_c_collapses_on_exp_minus_x(tables):
    fig = plots.gamma_s_nu_c(**tables, params=PARAMS)
    ax1, ax2 = fig.axes
    for ax in (ax1, ax2):
        (ref,) = curves(ax, "-")
        np.testing.assert_allclose(ref.get_ydata(), np.exp(-ref.get_xdata()))
        data = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
        assert len(data) == len(EPS)
        for ln in data:
            np.testing.assert_allclose(ln.get_ydata(), np.exp(-np.asarray(ln.get_xdata())),
                                       rtol=1e-12)


def test_nu_c_star_has_our_power_law_and_the_papers(tables):
    fig = plots.nu_c_star(**tables, params=PARAMS)
    (ax,) = fig.axes
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    (pts,) = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
    np.testing.assert_allclose(pts.get_xdata(), 1 - np.array(EPS))
    ours = line_labelled(ax, "2.00 ")
    np.testing.assert_allclose(ours.get_ydata(), 2.0 * ours.get_xdata() ** 1.3)
    theirs = line_labelled(ax, "1.4 ")  # nu_c* = 1.4 (1 - eps)^1.5, below Eq. (7)
    np.testing.assert_allclose(theirs.get_ydata(), 1.4 * theirs.get_xdata() ** 1.5)
    assert theirs.get_label() == "1.4 $(1-\\varepsilon)^{1.5}$ (paper)"


def test_gamma_s_eps_shows_the_lines_the_fit_and_the_papers_band(tables):
    fig = plots.gamma_s_eps(**tables, params=PARAMS)
    (ax,) = fig.axes
    (cont,) = errorbars(ax)
    np.testing.assert_allclose(xy(cont.lines[0])[1], C["Gamma_s0"])
    fitted = line_labelled(ax, "Eq. (3) fit")
    np.testing.assert_allclose(fitted.get_ydata(), C["Gamma_s0"])
    (band,) = [p for p in ax.patches if isinstance(p, (Polygon, Rectangle))]
    assert band.get_label() == "paper: 0.85 $\\pm$ 0.01"
    ys = band.get_xy()[:, 1] if isinstance(band, Polygon) else [band.get_y(),
                                                                band.get_y() + band.get_height()]
    assert min(ys) == pytest.approx(0.84) and max(ys) == pytest.approx(0.86)


def write_inputs(tables, tmp_path):
    paths = {}
    for k, df in tables.items():
        suffix = ".parquet" if k == "runs" else ".csv"
        paths[k] = str(tmp_path / f"{k}{suffix}")
        df.to_parquet(paths[k]) if k == "runs" else df.to_csv(paths[k], index=False)
    return paths


@pytest.mark.parametrize("name", ["fig1", "nu_c_star"])
def test_draw_writes_png_and_pdf(tables, tmp_path, name):
    inputs = write_inputs(tables, tmp_path)
    inputs["sources"] = ["src/bouncing_bead/io.py"]  # the rule's other inputs are ignored
    out = [tmp_path / "out" / f"{name}.png", tmp_path / "out" / f"{name}.pdf"]
    plots.draw(name, inputs, PARAMS, out)
    assert out[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out[1].read_bytes()[:4] == b"%PDF"
    # nothing else but the records of what was written (io.RECORDS)
    assert sorted(p.name for p in out[0].parent.iterdir() if p.is_file()) == sorted(
        p.name for p in out)


def test_draw_refuses_unknown_figures_and_missing_tables(tables, tmp_path):
    inputs = write_inputs(tables, tmp_path)
    with pytest.raises(ValueError, match="unknown figure 'fig9'"):
        plots.draw("fig9", inputs, PARAMS, [tmp_path / "x.png"])
    with pytest.raises(ValueError, match="unknown figure 'fig2'"):  # the experiment's
        plots.draw("fig2", inputs, PARAMS, [tmp_path / "x.png"])
    del inputs["runs"]
    with pytest.raises(ValueError, match=r"\['runs'\]"):
        plots.draw("fig1", inputs, PARAMS, [tmp_path / "x.png"])
    assert not (tmp_path / "x.png").exists()
