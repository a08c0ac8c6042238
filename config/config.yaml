# Full reproduction of Geminard & Laroche, PRE 68, 031305 (2003). Every key is validated by
# workflow/schemas/config.schema.yaml (which also holds the defaults and the allowed ranges).
# `uv run snakemake -j2` uses this file; `--configfile config/ci.yaml` the reduced one.

# Global seed: every run's seed is derived from (seed, eps, gamma, nu_c, replicate) with
# numpy's SeedSequence, so the same point gives the same numbers whatever job runs it.
seed: 20030915

# Settings shared by every simulation run (dimensionless units: A, 1/omega).
simulation:
  n_transient: 1000         # plate periods simulated and discarded before averaging
  cutoff: 1.0e-4            # sticking cutoff on the time between bounces (paper: 1e-4)
  n_batches: 20             # batches of the window for the batch-means error of one run
  h0_range: [1.0, 10.0]     # initial height drawn uniformly here (units of A), dropped from rest,
                            # plate phase uniform: the paper does not state its initial conditions
  max_events_per_period: 2000   # bound on events per period; a run that hits it fails loudly

# Parameter sweeps. Each (sweep, eps, nu_c) is one Snakemake job: a line of points over gamma,
# n_seeds initial conditions each. Adding an eps or a nu_c value adds only the new jobs.
sweeps:
  free:                     # Fig. 1 and the fit of Eq. (3): freely bouncing bead
    eps: [0.70, 0.75, 0.80, 0.85, 0.88, 0.90, 0.95]
    nu_c: [0.0]             # bead-bead collisions per plate period (nu_c / nu)
    gamma: {start: 0.8, stop: 3.0, step: 0.05}   # inclusive grid
    n_periods: 100000       # periods averaged per run (paper, Fig. 1: 10^5)
    n_seeds: 8              # initial conditions per point (ensemble)
  collisions:               # Figs. 4-5 and the fits of Eqs. (7)-(8)
    eps: [0.70, 0.80, 0.88, 0.90, 0.95]
    nu_c: [0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.1}
    n_periods: 50000        # the paper does not say; half of Fig. 1's keeps the run short
    n_seeds: 8

# Fits. The paper does not state its fit ranges, its initial conditions or how coexisting
# attractors entered; these are our documented defaults, and `sensitivity` below measures how
# much each choice moves the constants.
fit:
  gamma_range: [1.0, 2.5]   # Gamma window of every line fit and of Eq. (3) (paper's Fig. 5 range)
  exclude_attractors: []    # attractors left out of the ensemble (e.g. [periodic, stuck])
  ensemble: mean            # statistic over the seeds at one point: mean or median
  weights: relative         # residuals of Eq. (3): relative (each point counts alike) or absolute
  n_bootstrap: 400          # bootstrap resamples of the seeds for the confidence intervals
  confidence: 0.95          # level of the reported interval [ci_low, ci_high]
  agreement_sigmas: 2.0     # verdict: agrees if |ours - paper| <= k * sqrt(se_ours^2 + err_paper^2)

# Alternative choices, each refitted without bootstrap, for the sensitivity table. Each entry
# overrides keys of `fit`.
sensitivity:
  - {name: "Gamma in [1.2, 2.5]", gamma_range: [1.2, 2.5]}
  - {name: "Gamma in [1.0, 2.0]", gamma_range: [1.0, 2.0]}
  - {name: "Gamma in [0.9, 2.5]", gamma_range: [0.9, 2.5]}
  - {name: "chaotic runs only", exclude_attractors: [periodic, stuck]}
  - {name: "median over seeds", ensemble: median}
  - {name: "absolute residuals", weights: absolute}

# Figures (they read only the tables).
figures:
  fig4_eps: 0.88                       # eps of Fig. 4
  fig5_eps: [0.70, 0.88, 0.95]         # eps values shown in Fig. 5
  fig5_nu_c: [0.0, 0.03, 0.3, 3.0]     # nu_c values shown in Fig. 5

# Synthetic experiment (Figs. 2-3): see workflow/schemas/experiment.schema.yaml.
experiment: {}
