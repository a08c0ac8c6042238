"""The experiment's figures (bouncing_bead.plots.experiment): Fig. 2, Fig. 3 and the detection
figure from small tables with known content; ``make_figures`` writes all three from files."""

import math

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.plots import experiment as plots

NU = 60.0
EPS = 0.88


def xy(line):
    return (np.asarray(line.get_xdata(), dtype=float),
            np.asarray(line.get_ydata(), dtype=float))


def settings():
    return pd.DataFrame(dict(step=[0, 1, 2, 3], direction=["down", "down", "up", "up"],
                             gamma=[2.0, 0.9, 0.9, 2.0], nu=NU, file="",
                             mean_E_eq5_u=[30.0, 6.0, 5.0, 31.0],
                             true_mean_E_u=[30.5, 6.1, 5.1, 31.2]))


def events():
    """Step 1 flies k = 2 periods, step 2 one period (Fig. 2's two synchronised modes)."""
    rows = [dict(step=1, delta_tau_s=2 / NU, time_s=i * 2 / NU) for i in range(50)]
    rows += [dict(step=2, delta_tau_s=1 / NU, time_s=i / NU) for i in range(80)]
    return pd.DataFrame(rows)


def constants(a0=3.1, b=5.0, gs=0.7):
    return pd.DataFrame(dict(constant=["a0", "b", "Gamma_s0"], value=[a0, b, gs]))


def eq3(g, a, b, gs, eps=EPS):
    """Eq. (3) in units of m g^2/omega^2, NaN below Gamma_s."""
    e = a * (g - gs) * g / ((1 - eps) + b * (1 - eps) ** 2)
    return np.where(g >= gs, e, np.nan)


def test_fig2_one_rescaled_histogram_per_choice_peaking_at_k_over_nu():
    choices = [{"gamma": 0.95, "direction": "down"}, {"gamma": 0.8, "direction": "up"},
               {"gamma": 1.0, "direction": "sideways"}]  # no such direction: left out
    fig = plots.fig2(events(), settings(), choices)
    ax = fig.axes[0]
    steps = [ln for ln in ax.get_lines() if ln.get_drawstyle() == "steps-post"]
    assert len(steps) == 2
    for i, (ln, k) in enumerate(zip(steps, (2, 1), strict=True)):
        x, y = xy(ln)
        assert y.max() == pytest.approx(1.0 + 1.2 * i)  # peak 1, shifted by 1.2 per curve
        peak = x[np.argmax(y)]  # left edge (ms) of the bin that holds k / nu
        assert peak <= 1e3 * k / NU < peak + 0.5
    marks = [ln for ln in ax.get_lines() if ln.get_linestyle() == ":"]
    np.testing.assert_allclose(sorted(xy(ln)[0][0] for ln in marks),
                               1e3 * np.arange(1, int(0.1 * NU) + 1) / NU)
    texts = [t.get_text() for t in ax.texts]
    assert texts == ["$\\Gamma$ = 0.90 from above\n$n$ = 50 flights",
                     "$\\Gamma$ = 0.90 from below\n$n$ = 80 flights"]
    # each named in its curve's colour
    assert [t.get_color() for t in ax.texts] == [ln.get_color() for ln in steps]
    # the dotted lines keyed on the top axis: k / nu
    (top,) = ax.child_axes
    np.testing.assert_allclose(top.get_xticks(), 1e3 * np.arange(1, int(0.1 * NU) + 1) / NU)
    assert top.get_xticklabels()[1].get_text() == "$2/\\nu$"


def test_fig3_eq3_fitted_and_papers_eq6_modes_and_the_data():
    fig = plots.fig3(settings(), constants(), EPS)
    (ax,) = fig.axes
    by_label = {ln.get_label(): ln for ln in ax.get_lines()}
    g, y = xy(by_label["Eq. (3), paper's constants"])
    np.testing.assert_allclose(y, eq3(g, 3.8, 4.45, 0.85), rtol=1e-12)  # below Eq. (3)
    assert np.isnan(y[g < 0.85]).all() and np.isfinite(y[g >= 0.85]).all()
    (fitted,) = [ln for k, ln in by_label.items() if k.startswith("Eq. (3), fitted")]
    g, y = xy(fitted)
    np.testing.assert_allclose(y, eq3(g, 3.1, 5.0, 0.7), rtol=1e-12)
    modes = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(modes) == 3  # Gamma_1, Gamma_2, Gamma_3 < 3 at eps = 0.88
    for k, ln in enumerate(modes, start=1):
        gk = k * math.pi * (1 - EPS) / (1 + EPS)
        g, y = xy(ln)
        assert g[0] == pytest.approx(gk)
        np.testing.assert_allclose(y, math.pi**2 * k**2 / 2 + np.sqrt(g**2 - gk**2))  # Eq. (6)
    down, up = by_label["Eq. (5), down-sweep"], by_label["Eq. (5), up-sweep"]
    assert (down.get_marker(), up.get_marker()) == ("v", "^")
    np.testing.assert_allclose(xy(down)[1], [30.0, 6.0])
    np.testing.assert_allclose(xy(up)[1], [5.0, 31.0])
    assert "true $\\langle E\\rangle$ (simulation)" in by_label
    assert ax.get_xlim() == (0.0, 3.0)


def test_fig3_without_fitted_constants_draws_the_papers_only():
    fig = plots.fig3(settings(), constants().iloc[:0], EPS)
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert "Eq. (3), paper's constants" in labels
    assert not any(lab.startswith("Eq. (3), fitted") for lab in labels)


def test_detection_figure_marks_detected_and_true_collisions():
    t = np.arange(0.0, 0.1, 1e-5)
    rec = pd.DataFrame({"time_s": t, "signal": np.sin(2 * np.pi * 1e3 * t)})
    det = pd.DataFrame({"time_s": [0.0105, 0.0305, 0.0505, 0.09]})
    fig = plots.detection_figure(rec, det, [0.0104, 0.0304, 0.0504, 0.0704], start=0.0,
                                 duration=0.06, title="setting")
    a1, a2 = fig.axes
    assert a1.get_title() == "setting"
    (onsets,) = [ln for ln in a1.get_lines() if ln.get_label() == "detected onset"]
    np.testing.assert_allclose(xy(onsets)[0], [10.5, 30.5, 50.5])  # ms, inside the stretch
    truths = [ln for ln in a1.get_lines() if ln.get_color() == "C2"]
    np.testing.assert_allclose(sorted(xy(ln)[0][0] for ln in truths), [10.4, 30.4, 50.4])
    # the zoom spans the first detected pulse
    assert a2.get_xlim() == pytest.approx((10.5 - 0.3, 10.5 + 1.2))


@pytest.mark.slow
def test_make_figures_writes_the_three_figures(tmp_path):
    t = np.arange(0.0, 0.5, 1 / 6000)
    rec = tmp_path / "setting1.csv"
    pd.DataFrame({"time_s": t, "signal": np.cos(2 * np.pi * NU * t)}).to_csv(rec, index=False)
    energy = settings().assign(file=str(rec))
    energy.to_parquet(tmp_path / "energy.parquet")
    events().to_parquet(tmp_path / "events.parquet")
    constants().to_csv(tmp_path / "constants.csv", index=False)
    pd.DataFrame(dict(step=[1, 1], time_s=[0.01, 0.04])).to_parquet(tmp_path / "truth.parquet")
    figures = {"fig2": [{"gamma": 0.9, "direction": "down"}],
               "detection": {"gamma": 0.9, "direction": "down", "start": 0.0, "duration": 0.1}}
    # a synthetic run, then real recordings (no ground truth: the rule's input is empty)
    for source, truth in (("synthetic", str(tmp_path / "truth.parquet")), ("real", [])):
        out = {k: [tmp_path / source / f"{k}.{ext}" for ext in ("png", "pdf")]
               for k in ("fig2", "fig3", "detection")}
        plots.make_figures(events=tmp_path / "events.parquet",
                           energy=tmp_path / "energy.parquet",
                           constants=tmp_path / "constants.csv", truth=truth, eps=EPS,
                           figures=figures, fig2_out=out["fig2"], fig3_out=out["fig3"],
                           detection_out=out["detection"])
        for png, pdf in out.values():
            assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            assert pdf.read_bytes()[:4] == b"%PDF"


def test_fig3_crosses_the_settings_whose_quality_is_not_ok():
    s = settings().assign(quality=["ok", "warn: lost fraction 3.0 % > 1 %", "ok",
                                   "warn: false rate 2.0 % > 1 %"])
    (ax,) = plots.fig3(s, constants(), EPS).axes
    (warn,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("quality: warn")]
    assert warn.get_label() == "quality: warn (2 of 4)"
    g, y = xy(warn)
    np.testing.assert_allclose(g, [0.9, 2.0])
    np.testing.assert_allclose(y, [6.0, 31.0])
    (ax,) = plots.fig3(s.assign(quality="ok"), constants(), EPS).axes
    assert not [ln for ln in ax.get_lines() if ln.get_label().startswith("quality")]
