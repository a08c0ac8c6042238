"""05 - Analysing one recording: a synthetic impact-sensor recording, its detected impacts and
the bead's energy from the flight times.

A bead at Gamma = 2, eps = 0.88, nu = 60 Hz (the paper's steel bead, D = 10 mm) is simulated
for one second (``experiment.generate.simulate_setting``); the synthetic sensor
(``experiment.sensor.sensor_signal``, the config's ``experiment.sensor`` settings: damped
ringing per impact, the plate's pickup, noise, a 16-bit converter) turns its impacts into a
recording, written as the lab's files are (``experiment.recordings.write_recording``). Then
the recording is analysed as ``bouncing-bead analyse RECORDING --nu 60 --gamma 2 --mass M``
would (``experiment.analyse.analyse_recording``: calibration, matched-filter detection, the
energies of Eqs. (4)-(5)), and the figure shows the signal with the true and detected impacts,
and the energy per flight against the simulation's true time average.

Run:  uv run python examples/05_analyse_recording.py
      (-> examples/output/05_analyse_recording.png)
      uv run python examples/05_analyse_recording.py --small --out /tmp/x
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np
import yaml

import bouncing_bead as bb
from bouncing_bead import defaults
from bouncing_bead.experiment.analyse import analyse_recording
from bouncing_bead.experiment.generate import simulate_setting
from bouncing_bead.experiment.recordings import write_recording
from bouncing_bead.experiment.sensor import sensor_signal
from bouncing_bead.units import bead_mass, energy_unit

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path(__file__).parent / "output")
    p.add_argument("--small", action="store_true", help="a shorter recording (for the tests)")
    args = p.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    experiment = yaml.safe_load((ROOT / "config/config.yaml").read_text())["experiment"]
    nu, eps, g, gamma = 60.0, 0.88, 9.81, 2.0
    duration = 0.5 if args.small else 2.0
    mass = bead_mass(0.010, 7800.0)
    settled = bb.simulate(gamma, eps, n_periods=200, seed=3).final_state
    truth_coll, truth, _ = simulate_setting(gamma, eps, nu, duration, settled, mass, g=g,
                                            release_noise=1e-3, seed=3)
    t, signal = sensor_signal(truth_coll["time_s"].to_numpy(), truth_coll["impulse_Ns"].to_numpy(),
                              gamma, nu, settled.phase, experiment["sensor"], duration,
                              np.random.default_rng(2003))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "recording.parquet"
        write_recording(t, signal, path)
        row = {"file": str(path), "nu": nu, "gamma": gamma, "mass": mass}
        events, setting = analyse_recording(row, 0, defaults.detect(), eps, g, seed=1)
    unit = energy_unit(mass, nu, g)
    print(f"{len(truth_coll)} true impacts, {setting['n_detected']} detected; <E> from the "
          f"flights (Eq. 5) {setting['mean_E_eq5_u']:.3f}, with the plate "
          f"{setting['mean_E_plate_u']:.3f}, true {truth['true_mean_E'] / unit:.3f} "
          "(units m g^2 / omega^2)")

    from bouncing_bead.plots import style
    from bouncing_bead.plots._common import save

    with style():
        fig = _draw(plt, t, signal, truth_coll, events, truth, setting, unit, gamma, eps, nu)
    args.out.mkdir(parents=True, exist_ok=True)
    out = args.out / "05_analyse_recording.png"
    save(fig, [out])
    print(out)


def _draw(plt, t, signal, truth_coll, events, truth, setting, unit, gamma, eps, nu):
    from bouncing_bead.plots._common import figsize

    fig, (ax, bx) = plt.subplots(2, 1, figsize=figsize("double", aspect=0.7))
    time_col, sig_col = t, signal
    ax.plot(time_col, sig_col, lw=0.4, color="0.3", label="recorded signal")
    lo, hi = float(np.min(sig_col)), float(np.max(sig_col))
    ax.vlines(truth_coll["time_s"], hi, hi + 0.15 * (hi - lo), color="C2", lw=1,
              label="true impacts")
    ax.vlines(events["time_s"], lo - 0.15 * (hi - lo), lo, color="C1", lw=1,
              label="detected")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("sensor (V)")
    ax.legend(loc="upper right", ncol=3)
    # E_plate: the energy of each flight from its duration and the plate's position (J)
    ok = events["E_plate"].notna()
    bx.plot(events.loc[ok, "time_s"], events.loc[ok, "E_plate"] / unit, "o", ms=3,
            color="C0", label="per flight (Eq. 5 with the plate)")
    bx.axhline(truth["true_mean_E"] / unit, color="C2", lw=1.2, label="true time average")
    bx.axhline(setting["mean_E_plate_u"], color="C0", ls="--", lw=1,
               label="time average of the flights")
    bx.set_xlabel("time (s)")
    bx.set_ylabel(r"$E / (m g^2/\omega^2)$")
    bx.legend()
    fig.suptitle(rf"One recording: $\Gamma$ = {gamma:g}, $\varepsilon$ = {eps:g}, "
                 rf"$\nu$ = {nu:g} Hz")
    return fig


if __name__ == "__main__":
    main()
