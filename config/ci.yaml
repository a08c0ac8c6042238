# Reduced configuration for CI and the end-to-end tests: the same workflow, a few points.
# Keys not given here take the defaults of workflow/schemas/config.schema.yaml.
seed: 7

simulation:
  n_transient: 100
  cutoff: 1.0e-4
  n_batches: 10
  h0_range: [1.0, 10.0]
  max_events_per_period: 2000

sweeps:
  free:
    eps: [0.80, 0.90]
    nu_c: [0.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.25}
    n_periods: 3000
    n_seeds: 3
  collisions:
    eps: [0.80, 0.90]
    nu_c: [0.0, 0.1, 1.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.5}
    n_periods: 2000
    n_seeds: 3

fit:
  gamma_range: [1.0, 2.5]
  exclude_attractors: []
  ensemble: mean
  weights: relative
  n_bootstrap: 20
  confidence: 0.95
  agreement_sigmas: 2.0

sensitivity:
  - {name: "chaotic runs only", exclude_attractors: [periodic, stuck]}
  - {name: "median over seeds", ensemble: median}

figures:
  fig4_eps: 0.80
  fig5_eps: [0.80, 0.90]
  fig5_nu_c: [0.0, 1.0]

experiment: {}
