"""01 - One trajectory with the plate: the bead's height and the plate's position against time.

A bead dropped from rest at h = 5 A onto the plate at Gamma = 2, eps = 0.88 (nu_c = 0): its
parabolic flights between impacts (Eq. 1), each impact the restitution law of Eq. (2), the
plate at z = cos(t + phi0) in units of its amplitude A. Built from ``bouncing_bead.trajectory``
(one row per event) by filling in the free flights between events.

Run:  uv run python examples/01_trajectory.py            (-> examples/output/01_trajectory.png)
      uv run python examples/01_trajectory.py --small --out /tmp/x
"""

import argparse
import math
from pathlib import Path

import numpy as np

import bouncing_bead as bb


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path(__file__).parent / "output")
    p.add_argument("--small", action="store_true", help="fewer collisions (for the tests)")
    p.add_argument("--gamma", type=float, default=2.0)
    p.add_argument("--eps", type=float, default=0.88)
    args = p.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    phase0 = 0.3
    ev = bb.trajectory(args.gamma, args.eps, h0=5.0, v0=0.0, phase0=phase0,
                       n_collisions=15 if args.small else 40)
    # the bead between events: h(t) = h_i + v_i (t - t_i) - (t - t_i)^2 / (2 Gamma), dimensionless
    times = np.concatenate([[0.0], ev["time"].to_numpy()])
    v_after = np.concatenate([[0.0], ev["v_after"].to_numpy()])
    h_at = np.concatenate([[5.0], np.cos(ev["time"].to_numpy() + phase0)])  # on the plate
    t_all, h_all = [], []
    for i in range(len(times) - 1):
        t = np.linspace(times[i], times[i + 1], 60)
        u = t - times[i]
        t_all.append(t)
        h_all.append(h_at[i] + v_after[i] * u - u**2 / (2 * args.gamma))
    t_all, h_all = np.concatenate(t_all), np.concatenate(h_all)
    from bouncing_bead.plots import style
    from bouncing_bead.plots._common import figsize, save

    with style():
        fig, ax = plt.subplots(figsize=figsize("double", aspect=0.42))
        _draw(ax, args, t_all, h_all, ev, phase0)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "01_trajectory.png"
    save(fig, [path])
    print(path)


def _draw(ax, args, t_all, h_all, ev, phase0):
    periods = t_all / (2 * math.pi)
    ax.plot(periods, np.cos(t_all + phase0), color="0.5", lw=1,
            label=r"plate $z = \cos(\omega t + \varphi_0)$")
    ax.plot(periods, h_all, color="C0", lw=1.2, label="bead $h(t)$")
    ax.plot(ev["time"] / (2 * math.pi), np.cos(ev["time"] + phase0), "o", ms=3, color="C1",
            label="impacts")
    ax.set_xlabel("time (plate periods)")
    ax.set_ylabel("height / $A$")
    ax.set_title(rf"One bead, $\Gamma$ = {args.gamma:g}, $\varepsilon$ = {args.eps:g}, dropped "
                 "from $h = 5A$")
    ax.legend(loc="upper right")


if __name__ == "__main__":
    main()
