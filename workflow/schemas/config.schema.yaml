$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the bouncing-bead reproduction (config/config.yaml). Every key is described
  here; unknown keys are errors, so a misspelt key stops the workflow before any job runs.
type: object
additionalProperties: false
definitions:
  eps_list:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: number, minimum: 0, exclusiveMaximum: 1}
    description: restitution coefficients, each in [0, 1)
  gamma_grid:
    type: object
    additionalProperties: false
    description: inclusive grid start, start + step, ..., stop of the peak acceleration Gamma
    properties:
      start: {type: number, exclusiveMinimum: 0, description: first Gamma (> 0)}
      stop: {type: number, exclusiveMinimum: 0, description: last Gamma (>= start)}
      step: {type: number, exclusiveMinimum: 0, description: grid step (> 0)}
    required: [start, stop, step]
  gamma_range:
    type: array
    minItems: 2
    maxItems: 2
    items: {type: number, exclusiveMinimum: 0}
    description: "[low, high] window of Gamma used by the fits"
  sweep:
    type: object
    additionalProperties: false
    properties:
      eps: {$ref: "#/definitions/eps_list"}
      nu_c:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0}
        description: bead-bead collision rates in events per plate period (nu_c / nu), >= 0
      gamma: {$ref: "#/definitions/gamma_grid"}
      n_periods:
        type: integer
        minimum: 1
        description: >
          plate periods averaged per run; with simulation.target_rel_se the shortest run, which
          then goes on batch by batch until its target or simulation.max_periods
      n_seeds: {type: integer, minimum: 1, description: initial conditions per point}
      simulation:
        type: object
        additionalProperties: false
        description: this sweep's overrides of keys of `simulation`
        properties:
          release_noise: {$ref: "#/definitions/release_noise"}
          eps_noise: {$ref: "#/definitions/eps_noise"}
          extrapolate_cycles: {type: boolean, description: as simulation.extrapolate_cycles}
          target_rel_se: {$ref: "#/definitions/target_rel_se"}
          max_periods: {type: [integer, "null"], minimum: 1, description: as simulation.max_periods}
          impact_statistics: {$ref: "#/definitions/impact_statistics"}
    required: [eps, nu_c, gamma, n_periods, n_seeds]
  impact_statistics:
    type: integer
    minimum: 1
    description: >
      the first that many bead-plate collisions of each run's window enter its impact
      statistics (distributions and correlations at impact, results/tables/impact_statistics.csv,
      which every sweep feeds; the API's impact_statistics=0 keeps none)
  release_noise:
    type: number
    minimum: 0
    maximum: 1
    description: >
      each release of a stuck bead is delayed by a plate phase uniform in [0, release_noise]
      (radians); default 1e-3, the recommended regularised release (docs/model.md, "Sticking
      cycles"); 0 is the paper's deterministic release, an explicit choice
  eps_noise:
    type: number
    minimum: 0
    maximum: 0.1
    description: each impact uses a restitution coefficient uniform in eps +- eps_noise
  target_rel_se:
    type: [number, "null"]
    exclusiveMinimum: 0
    exclusiveMaximum: 1
    description: >
      relative standard error aimed at for each point (mean of n_seeds runs); each run goes on
      until its own batch-means error reaches target_rel_se sqrt(n_seeds); null: fixed length
  fit_choices:
    type: object
    additionalProperties: false
    properties:
      name: {type: string, description: label of a sensitivity variant}
      gamma_range: {$ref: "#/definitions/gamma_range"}
      exclude_attractors:
        type: array
        uniqueItems: true
        items: {enum: [chaotic, periodic, stuck, sticking_cycle, no_collision]}
        description: attractors whose runs are left out of the ensemble averages
      exclude_eps:
        type: array
        items: {type: number}
        description: restitution coefficients left out of the fits (default none)
      ensemble: {enum: [mean, median], description: statistic over the seeds of one point}
      free_sweep:
        enum: [free, deterministic]
        description: the nu_c = 0 sweep fitted for Eq. (3) (default free)
      short_cycle_events:
        type: integer
        minimum: 0
        description: >
          sticking cycles of fewer events count as periodic orbits (513: the first version's
          rule, whose period search found cycles of up to 512 events); default 0
      weights: {enum: [relative, absolute], description: residuals of the fit of Eq. (3)}
      point_weights:
        enum: [runs, points]
        description: >
          how the points of a fit count: runs (each included run alike, a point weighted by
          its included runs, from one on) or points (each point alike, from two included
          runs on)
      n_bootstrap: {type: integer, minimum: 2, description: bootstrap resamples of the seeds}
      confidence:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        description: level of the bootstrap intervals (ci_low, ci_high)
      agreement_sigmas:
        type: number
        exclusiveMinimum: 0
        description: >
          a constant agrees with the paper within this many combined errors,
          sqrt(se^2 + paper_error^2)
properties:
  seed:
    type: integer
    minimum: 0
    default: 0
    description: global seed mixed into every run's seed
  simulation:
    type: object
    additionalProperties: false
    default: {}
    description: >
      how every run is simulated (each sweep may override some keys in its own
      `simulation:`); the keys left out take the defaults below
    properties:
      n_transient: {type: integer, minimum: 0, default: 1000, description: periods discarded first}
      cutoff:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 6.283185307179586
        default: 1.0e-4
        description: >
          sticking cutoff (units 1/omega): a flight shorter than this ends in sticking; below
          2 pi = 6.283, one plate period, or every period-1 bounce would stick (paper: 1e-4)
      n_batches: {type: integer, minimum: 2, default: 20, description: batches for sem_H}
      h0_range:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, minimum: -1}
        default: [1.0, 10.0]
        description: initial heights drawn uniformly in [low, high] (units of A)
      max_events_per_period:
        type: number
        minimum: 1
        default: 2000
        description: >
          event budget of a run, per plate period (transient included): a run that needs more
          (a bead chattering without sticking) stops with its status saying so
      release_noise: {$ref: "#/definitions/release_noise", default: 1.0e-3}
      eps_noise: {$ref: "#/definitions/eps_noise", default: 0.0}
      extrapolate_cycles:
        type: boolean
        default: true
        description: >
          a run on an exact cycle measures one cycle and adds its average for the rest
          (mean_H agrees with simulating them to ~1e-12)
      target_rel_se: {$ref: "#/definitions/target_rel_se", default: 0.005}
      impact_statistics: {$ref: "#/definitions/impact_statistics", default: 20000}
      max_periods:
        type: [integer, "null"]
        minimum: 1
        default: 1000000
        description: cap of the adaptive run length (plate periods), required with target_rel_se
      plate_harmonics:
        type: array
        maxItems: 8
        default: []
        description: >
          the plate's displacement beyond the fundamental, z(theta) = cos(theta) + sum a_k
          cos(k theta + phase_k), in units of the fundamental's amplitude A; Gamma stays the
          fundamental's peak acceleration (the k-th harmonic adds k^2 a_k of it). Empty: the
          paper's sinusoid
        items:
          type: object
          additionalProperties: false
          required: [k, amplitude, phase]
          properties:
            k: {type: integer, minimum: 2, description: order of the harmonic}
            amplitude: {type: number, minimum: 0, description: displacement relative to the fundamental's}
            phase: {type: number, description: phase (radians)}
      restitution:
        type: object
        additionalProperties: false
        default: {law: constant}
        description: >
          the impact law: constant (the paper's eps) or viscoelastic, eps(u) = 1 - gamma_1
          u^(1/5) + (3/5) gamma_1^2 u^(2/5) of viscoelastic spheres (Ramirez, Poschel,
          Brilliantov and Schwager 1999), u the impact speed relative to the plate, anchored
          at each point's eps: eps(u_ref) = eps
        properties:
          law:
            enum: [constant, viscoelastic]
            default: constant
            description: "constant: the paper's eps; viscoelastic: eps(u) as above"
          u_ref:
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
            description: >
              reference impact speed (m/s) of the viscoelastic law; null: the period-1 impact
              speed on the sinusoid at constant eps, 2 pi g / ((1 + eps) omega)
      nu:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: drive frequency (Hz); required with the viscoelastic law (its physical units)
      g: {type: number, exclusiveMinimum: 0, default: 9.81, description: gravity (m/s^2)}
  sweeps:
    type: object
    description: >
      the simulation sweeps, each a grid of eps x nu_c x Gamma with n_seeds runs per point:
      free (nu_c = 0; Fig. 1, Eq. 3), collisions (nu_c > 0; Figs. 4-5, Eqs. 7-8), and the
      optional deterministic and limit sweeps
    additionalProperties: false
    properties:
      free:
        $ref: "#/definitions/sweep"
        description: the nu_c = 0 sweep (Fig. 1, the fit of Eq. 3)
      collisions:
        $ref: "#/definitions/sweep"
        description: >
          the sweep with bead-bead collisions (Figs. 4-5, the fits of Eqs. 7-8); its nu_c = 0
          runs are copied from the free sweep when their settings are the same
      deterministic:
        $ref: "#/definitions/sweep"
        description: >
          the nu_c = 0 sweep with the paper's deterministic release (sweeps.deterministic.
          simulation.release_noise: 0), for the sensitivity variant and the cycle table
      limit:
        $ref: "#/definitions/sweep"
        description: >
          large nu_c (beyond the collisions sweep) on a coarse Gamma grid: the approach to the
          nu_c -> infinity limit (rules renewal_limit and claims)
    required: [free, collisions]
  convergence:
    type: object
    additionalProperties: false
    default: {}
    description: >
      the convergence study of the regularised release (rule cycles); the keys left out take
      the defaults below (those of config/config.yaml)
    properties:
      points:
        type: array
        minItems: 1
        default:
          - {eps: 0.70, gamma: 2.4}
          - {eps: 0.70, gamma: 1.6}
          - {eps: 0.80, gamma: 2.0}
          - {eps: 0.88, gamma: 2.4}
          - {eps: 0.88, gamma: 1.6}
          - {eps: 0.95, gamma: 2.0}
        description: the (eps, Gamma) points of the study
        items:
          type: object
          additionalProperties: false
          properties:
            eps: {type: number, minimum: 0, exclusiveMaximum: 1, description: restitution coefficient}
            gamma: {type: number, exclusiveMinimum: 0, description: peak acceleration Gamma}
          required: [eps, gamma]
      release_noise:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        default: [1.0e-9, 1.0e-7, 1.0e-5, 1.0e-3, 1.0e-1]
        description: release delays studied (radians; 0, the deterministic release, is added)
      eps_noise:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 0.1}
        default: [1.0e-9, 1.0e-7, 1.0e-5, 1.0e-3]
        description: impact noises studied
      n_seeds: {type: integer, minimum: 2, default: 16, description: independent replicates per point}
      n_periods: {type: integer, minimum: 1, default: 100000, description: plate periods averaged per run}
  fit:
    type: object
    additionalProperties: false
    default: {}
    description: >
      the fit choices of the constants (Eqs. 3, 7, 8) and of their verdicts; the keys left out
      take the defaults below (those of config/config.yaml)
    properties:
      gamma_range: {$ref: "#/definitions/fit_choices/properties/gamma_range", default: [1.0, 2.5]}
      exclude_attractors:
        $ref: "#/definitions/fit_choices/properties/exclude_attractors"
        default: [periodic, stuck, sticking_cycle]
      exclude_eps: {$ref: "#/definitions/fit_choices/properties/exclude_eps"}
      ensemble: {$ref: "#/definitions/fit_choices/properties/ensemble", default: mean}
      free_sweep: {$ref: "#/definitions/fit_choices/properties/free_sweep"}
      short_cycle_events: {$ref: "#/definitions/fit_choices/properties/short_cycle_events"}
      weights: {$ref: "#/definitions/fit_choices/properties/weights", default: relative}
      point_weights: {$ref: "#/definitions/fit_choices/properties/point_weights", default: runs}
      n_bootstrap: {$ref: "#/definitions/fit_choices/properties/n_bootstrap", default: 400}
      confidence: {$ref: "#/definitions/fit_choices/properties/confidence", default: 0.95}
      agreement_sigmas: {$ref: "#/definitions/fit_choices/properties/agreement_sigmas", default: 2.0}
  sensitivity:
    type: array
    description: >
      variants of the fit choices, each refitting every constant (sensitivity.csv); each
      entry names itself and overrides keys of `fit`
    default: []
    items:
      allOf:
        - {$ref: "#/definitions/fit_choices"}
        - required: [name]
  claims:
    type: object
    additionalProperties: false
    description: tests of the paper's statements about nu_c > 0 and of the Fig. 3 thresholds
    default: {alpha: 0.05, threshold_tolerance: 0.05, threshold_variant: true}
    properties:
      alpha:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.05
        description: >
          level of the chi^2 tests (b constant over nu_c; a simulated nu_c consistent with the
          nu_c -> infinity limit)
      threshold_tolerance:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: >
          a Fig. 3 threshold is reproduced by an orbit bound within this much Gamma (default:
          half the ramp's step of 0.1)
      threshold_variant:
        type: boolean
        default: true
        description: >
          also run the synthetic experiment at the eps whose orbit bounds reproduce the most
          Fig. 3 thresholds (results/figures/fig3_threshold_eps.png); synthetic source only
  model_variants:
    type: object
    additionalProperties: false
    description: >
      the Fig. 3 thresholds as orbit bounds of model variants (rule model_variants, issue 18):
      a drive harmonic, the viscoelastic eps(u) of Ramirez et al. (1999), both
    default:
      eps: [0.88]
      harmonics: {orders: [2, 3], amplitudes: [0.01, 0.02, 0.03, 0.05], n_phases: 12}
      anchors: [0.80, 0.84, 0.88, 0.92, 0.96]
      combined: true
      gamma_max: 4.0
    properties:
      eps:
        $ref: "#/definitions/eps_list"
        default: [0.88]
        description: constant restitution of the sinusoid and harmonic candidates
      harmonics:
        type: object
        additionalProperties: false
        default: {orders: [2, 3], amplitudes: [0.01, 0.02, 0.03, 0.05], n_phases: 12}
        description: >
          one drive harmonic per candidate, z = cos(theta) + a cos(k theta + phi): every order,
          amplitude and phase 2 pi j / n_phases
        properties:
          orders:
            type: array
            uniqueItems: true
            items: {type: integer, minimum: 2}
            default: [2, 3]
            description: orders k of the harmonic
          amplitudes:
            type: array
            uniqueItems: true
            items: {type: number, exclusiveMinimum: 0}
            default: [0.01, 0.02, 0.03, 0.05]
            description: displacement amplitudes relative to the fundamental's (k^2 a < 1)
          n_phases:
            type: integer
            minimum: 1
            default: 12
            description: phases tried per order and amplitude
      anchors:
        type: array
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0.5833333333333334, maximum: 1}
        default: [0.80, 0.84, 0.88, 0.92, 0.96]
        description: >
          eps of the viscoelastic law at the period-1 impact speed of the sinusoid,
          2 pi / (1 + eps) g / omega (0.087 m/s at 60 Hz for eps = 0.88)
      combined: {type: boolean, default: true, description: also every harmonic with every anchor}
      gamma_max:
        type: number
        exclusiveMinimum: 0
        default: 4.0
        description: the orbits are followed up to this Gamma (a bound above it reads inf)
  bifurcation:
    type: object
    additionalProperties: false
    description: >
      the bifurcation diagram (rule bifurcation, workflow/rules/attractors.smk): runs of their
      own at nu_c = 0, each settled for n_transient plate periods and then recorded for its
      next n_impacts impacts (results/tables/bifurcation.parquet); their impact phases mod
      2 pi against Gamma, with the period-1 and period-2 orbits of sim/orbits.py overlaid
    default:
      eps: [0.88, 0.95]
      gamma: {start: 0.5, stop: 3.0, step: 0.01}
      n_seeds: 6
      n_transient: 2000
      n_impacts: 100
    properties:
      eps:
        $ref: "#/definitions/eps_list"
        default: [0.88, 0.95]
        description: restitution coefficients, one panel of the diagram each
      gamma:
        $ref: "#/definitions/gamma_grid"
        default: {start: 0.5, stop: 3.0, step: 0.01}
        description: the Gamma grid of the diagram (inclusive)
      n_seeds:
        type: integer
        minimum: 1
        default: 6
        description: >
          initial conditions per (eps, Gamma), seeds derived from the point (seeds.point_seed)
          as in the sweeps; several show coexisting attractors
      n_transient:
        type: integer
        minimum: 0
        default: 2000
        description: plate periods run and discarded before the impacts are recorded
      n_impacts:
        type: integer
        minimum: 1
        default: 100
        description: impacts recorded per run after the transient (releases are not impacts)
  impacts:
    type: object
    additionalProperties: false
    description: >
      the statistics at impact (rule impact_statistics, the claims C1-C3, the figures
      impact_pdfs, velocity_correlation and phase_memory); the runs' statistics themselves are
      set by simulation.impact_statistics
    default: {}
    properties:
      gamma:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        description: >
          Gamma of the three figures and of claim C3 (the simulated Gamma nearest it)
      eps:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.88
        description: eps of impact_pdfs (the simulated eps nearest it)
      pdf_nu_c:
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
        default: [0.0, 0.3, 3.0, 1000.0]
        description: the nu_c / nu drawn in impact_pdfs (those simulated at that eps and Gamma)
      correlation_nu_c:
        type: number
        exclusiveMinimum: 0
        default: 0.3
        description: the nu_c / nu > 0 drawn beside nu_c = 0 in velocity_correlation
      memory_level:
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: >
          claim C3: the phase memory corr(U_n, U_n+1) counts as that of the nu_c -> infinity
          limit once within this of it
  figures:
    type: object
    additionalProperties: false
    description: what the simulation figures draw
    properties:
      fig4_eps:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        description: the eps of Fig. 4
      fig5_eps: {$ref: "#/definitions/eps_list"}
      fig5_nu_c:
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
        description: the nu_c / nu of Fig. 5
    required: [fig4_eps, fig5_eps, fig5_nu_c]
  experiment:
    type: object
    default: {}
    description: synthetic-experiment branch, validated by experiment.schema.yaml
required: [sweeps, figures]
