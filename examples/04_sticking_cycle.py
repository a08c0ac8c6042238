"""04 - A sticking cycle and its release under noise: deterministic vs release_noise.

At Gamma = 1.65, eps = 0.60 the bead chatters down onto the plate, sticks, and is released
where the plate's acceleration falls through -g (Gamma cos = 1). With the paper's
deterministic release (release_noise = 0) every stick leads to the same state, so the run
repeats one sticking cycle exactly (here 50 events over 16 plate periods); with the
regularised release (each release delayed by a phase uniform in [0, release_noise]) the same
state leaves the cycle: the releases no longer repeat and the run wanders (chaotic). The
figure shows the impact phases against the impact number and the plate periods between
releases, for both, from the same settled state.

Run:  uv run python examples/04_sticking_cycle.py        (-> examples/output/04_sticking_cycle.png)
      uv run python examples/04_sticking_cycle.py --small --out /tmp/x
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
    p.add_argument("--noise", type=float, default=1e-3, help="release_noise (rad) of the "
                   "noisy run (default 1e-3, the workflow's)")
    args = p.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gamma, eps, n = 1.65, 0.60, 300 if args.small else 1500
    # settle on the deterministic release's sticking cycle
    r = bb.simulate(gamma, eps, n_periods=5000, seed=1, release_noise=0.0)
    print(f"deterministic: attractor {r.attractor}, cycle of {r.cycle_events} events over "
          f"{r.cycle_periods} plate periods")
    s = r.final_state
    from bouncing_bead.plots import style
    from bouncing_bead.plots._common import save

    with style():
        fig = _draw(plt, bb, gamma, eps, n, s, args)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "04_sticking_cycle.png"
    save(fig, [path])
    print(path)


def _draw(plt, bb, gamma, eps, n, s, args):
    from bouncing_bead.plots._common import figsize

    fig, (ax, bx) = plt.subplots(1, 2, figsize=figsize("double", aspect=0.4))
    # then go on from that state with each release law
    for noise, colour, name in ((0.0, "C0", "deterministic release"),
                                (args.noise, "C1", f"release delay up to {args.noise:g} rad")):
        ev = bb.trajectory(gamma, eps, h0=s.h, v0=s.v, phase0=s.phase, stuck=s.stuck,
                           n_collisions=n, release_noise=noise, seed=11)
        imp = ev[ev["event"] != "release"]
        ax.plot(np.arange(len(imp)), imp["phase"], ".", ms=2, color=colour, label=name)
        rel = ev.loc[ev["event"] == "release", "time"].to_numpy() / (2 * math.pi)
        bx.plot(np.arange(1, len(rel)), np.diff(rel), "o-", ms=3, lw=0.8, color=colour,
                label=name)
    ax.set_xlabel("impact number")
    ax.set_ylabel(r"impact phase mod $2\pi$")
    ax.legend(markerscale=3)
    bx.set_xlabel("release number")
    bx.set_ylabel("plate periods between releases")
    bx.legend()
    fig.suptitle(rf"Sticking cycle at $\Gamma$ = {gamma:g}, $\varepsilon$ = {eps:g}")
    return fig


if __name__ == "__main__":
    main()
