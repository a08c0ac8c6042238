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
  # Regularised release. With the paper's deterministic release (release_noise: 0) every stick
  # leads to the same state, so a run that sticks ends on one cycle picked by round-off and the
  # seeds collapse onto it. Delaying each release by a phase uniform in [0, release_noise]
  # (radians) makes the replicates independent. The convergence study below
  # (results/tables/convergence.csv, docs/model.md "Sticking cycles") finds a plateau from 1e-5 to
  # 1e-1 rad, where the impact-noise form agrees; 1e-9 and 1e-7 are too small to decorrelate
  # a run within 1e5 periods. 1e-3 rad sits two decades inside the plateau on both sides, and is
  # 2.7 microseconds at 60 Hz, far below any lab's control of the release.
  release_noise: 1.0e-3
  eps_noise: 0.0            # the other regularisation (impact eps +- eps_noise), off by default
  extrapolate_cycles: true  # a run on an exact cycle adds the cycle's average for the rest
  # Adaptive length: each point (mean of n_seeds independent runs) aims at a relative standard
  # error of 0.5 %; a run goes on, batch by batch, from sweeps.*.n_periods up to max_periods.
  target_rel_se: 0.005
  max_periods: 1000000

# Parameter sweeps. Each (sweep, eps, nu_c) is one Snakemake job: a line of points over gamma,
# n_seeds initial conditions each. Adding an eps or a nu_c value adds only the new jobs.
sweeps:
  free:                     # Fig. 1 and the fit of Eq. (3): freely bouncing bead
    eps: [0.70, 0.75, 0.80, 0.85, 0.88, 0.90, 0.95]
    nu_c: [0.0]             # bead-bead collisions per plate period (nu_c / nu)
    gamma: {start: 0.8, stop: 3.0, step: 0.05}   # inclusive grid
    n_periods: 100000       # shortest run (paper, Fig. 1: 10^5 periods); longer to reach target_rel_se
    n_seeds: 8              # initial conditions per point (ensemble)
  collisions:               # Figs. 4-5 and the fits of Eqs. (7)-(8)
    eps: [0.70, 0.80, 0.88, 0.90, 0.95]
    nu_c: [0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.1}
    n_periods: 100000       # the paper does not say; as for Fig. 1
    n_seeds: 8
    # fixed length: Figs. 4-5 and Eqs. (7)-(8) need no 0.5 % points, and at nu_c ~ 0.003-0.01
    # the runs hop between attractors at each rare renewal, so an adaptive length would run to
    # its cap (see docs/development.md, Speed). Its nu_c = 0 runs are copied from the free sweep (same
    # points, seeds and physics, longer runs), not simulated again.
    simulation: {target_rel_se: null}
  deterministic:            # the paper's deterministic release, for comparison (sensitivity, cycles)
    eps: [0.70, 0.75, 0.80, 0.85, 0.88, 0.90, 0.95]
    nu_c: [0.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.05}   # the free sweep's points in the fit range
    n_periods: 100000
    n_seeds: 8
    simulation: {release_noise: 0.0, target_rel_se: null}
  limit:                    # the approach to nu_c -> infinity (b(nu_c), a*, renewal_limit.csv)
    eps: [0.70, 0.80, 0.88, 0.90, 0.95]
    nu_c: [30.0, 100.0, 300.0, 1000.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.5}   # coarse: at nu_c = 1000 a plate collision
                            # costs ~3000-8000 renewals (docs/development.md, Speed)
    n_periods: 5000         # shortest run; then adaptive up to max_periods
    n_seeds: 8
    # each point aims at 3 % (its runs at 0.5 x 3 % x sqrt(8), so the points land near 1.5 %)
    simulation: {target_rel_se: 0.03, max_periods: 200000}

# Is the nu_c = 0 limit well defined? <H_b> at a few points for each level of two
# regularisations (release delay, impact noise); the deterministic release is added.
convergence:
  points:
    - {eps: 0.70, gamma: 2.4}
    - {eps: 0.70, gamma: 1.6}
    - {eps: 0.80, gamma: 2.0}
    - {eps: 0.88, gamma: 2.4}
    - {eps: 0.88, gamma: 1.6}
    - {eps: 0.95, gamma: 2.0}
  release_noise: [1.0e-9, 1.0e-7, 1.0e-5, 1.0e-3, 1.0e-1]
  eps_noise: [1.0e-9, 1.0e-7, 1.0e-5, 1.0e-3]
  n_seeds: 16
  n_periods: 100000

# Fits. The paper does not state its fit ranges, its initial conditions or how coexisting
# attractors entered; these are our documented defaults, and `sensitivity` below measures how
# much each choice moves the constants.
fit:
  gamma_range: [1.0, 2.5]   # Gamma window of every line fit and of Eq. (3) (paper's Fig. 5 range)
  exclude_attractors: [periodic, stuck, sticking_cycle]   # runs left out of the ensemble
                            # averages at nu_c = 0. Eq. (3) describes the bead "experiencing a
                            # complicated motion" above Gamma_s, so runs locked on a periodic
                            # orbit, a (stable) sticking cycle, or stuck are left out; the
                            # variant "all attractors" below keeps them (see docs/choices.md)
  ensemble: mean            # statistic over the seeds at one point: mean or median
  weights: relative         # residuals of Eq. (3): relative (to the point's height) or absolute
  point_weights: runs       # each included run counts alike: a point weighs as many runs as enter
                            # it, from one on ("points": each point alike, from two runs on)
  n_bootstrap: 400          # bootstrap resamples of the seeds for the confidence intervals
  confidence: 0.95          # level of the reported interval [ci_low, ci_high]
  agreement_sigmas: 2.0     # verdict: agrees if |ours - paper| <= k * sqrt(se_ours^2 + err_paper^2)

# Alternative choices, each refitted without bootstrap, for the sensitivity table. Each entry
# overrides keys of `fit`.
sensitivity:
  - {name: "Gamma in [1.2, 2.5]", gamma_range: [1.2, 2.5]}
  - {name: "Gamma in [1.0, 2.0]", gamma_range: [1.0, 2.0]}
  - {name: "without eps = 0.70", exclude_eps: [0.70]}
  - {name: "all attractors", exclude_attractors: []}
  - {name: "all attractors, Gamma in [1.2, 2.5]", exclude_attractors: [], gamma_range: [1.2, 2.5]}
  - {name: "median over seeds", ensemble: median}
  - {name: "absolute residuals", weights: absolute}
  - {name: "each point alike", point_weights: points}
  # the paper's deterministic release, its runs counted as the first version did: short
  # sticking cycles (<= 512 events) as periodic orbits, long ones as "complicated motion"
  - {name: "deterministic release (the paper's model)", free_sweep: deterministic,
     exclude_attractors: [periodic, stuck], short_cycle_events: 513}

# Tests of the paper's nu_c > 0 statements and of the Fig. 3 thresholds (rules claims, thresholds).
claims:
  alpha: 0.05               # level of the chi^2 tests (b constant over nu_c; a nu_c at the limit)
  threshold_tolerance: 0.05 # a threshold is reproduced by an orbit bound within 0.05 in Gamma
                            # (half the ramp's step)
  threshold_variant: true   # and Fig. 3 of the synthetic experiment at the eps that reproduces
                            # the most of them (results/figures/fig3_threshold_eps.png)

# The Fig. 3 thresholds as orbit bounds of model variants (rule model_variants, issue 18):
# one drive harmonic at constant eps, the viscoelastic eps(u) anchored at the k = 1 impact
# speed (a steel bead on glass: eps_ref 0.80-0.96), and every harmonic with every anchor.
model_variants:
  eps: [0.80, 0.88]          # constant eps of the harmonic candidates (0.80: lock_k1's; 0.88: the fit's)
  harmonics: {orders: [2, 3], amplitudes: [0.01, 0.02, 0.03, 0.05], n_phases: 12}
  anchors: [0.80, 0.84, 0.88, 0.92, 0.96]
  combined: true
  gamma_max: 4.0

# The bifurcation diagram (rule bifurcation, docs/attractors.md): runs of its own at nu_c = 0,
# each settled for n_transient periods, then its next n_impacts impacts recorded
# (results/tables/bifurcation.parquet); impact phase mod 2 pi against Gamma.
bifurcation:
  eps: [0.88, 0.95]         # one panel each
  gamma: {start: 0.5, stop: 3.0, step: 0.01}    # inclusive grid
  n_seeds: 6                # initial conditions per point (seeds from the point, as the sweeps')
  n_transient: 2000         # plate periods discarded before recording
  n_impacts: 100            # impacts recorded per run

# Figures (they read only the tables).
figures:
  fig4_eps: 0.88                       # eps of Fig. 4
  fig5_eps: [0.70, 0.88, 0.95]         # eps values shown in Fig. 5
  fig5_nu_c: [0.0, 0.03, 0.3, 3.0]     # nu_c values shown in Fig. 5

# Synthetic experiment (Figs. 2-3): see workflow/schemas/experiment.schema.yaml.
experiment:
  source: synthetic          # synthetic: simulate the ramp and record it; recordings: analyse `recordings` below
  seed: 2003                 # base seed of the sensor noise (per setting: derived with its step and Gamma)
  g: 9.81                    # gravity (m/s^2)
  nu: 60.0                   # drive frequency of the ramp (Hz), as in Figs. 2-3
  eps: 0.88                  # restitution coefficient (simulation; E_k, Gamma_k and Eq. (3) in fig3)
  bead:
    diameter: 0.010          # m (the paper's steel bead, D = 10 mm)
    density: 7800.0          # kg/m^3 (steel); mass = density pi D^3 / 6
  ramp:
    gamma_max: 3.0           # the ramp goes down from here ...
    gamma_min: 0.0           # ... to here, then back up
    step: 0.1                # Gamma step between settings (61 settings)
    gamma_floor: 0.05        # smallest Gamma simulated: the model is undefined at Gamma = 0
    duration: 8.0            # s recorded per setting (the paper's 8 s)
    wait: 0.5                # s run unrecorded after each change of amplitude
    settle: 2.0              # s run unrecorded at the first Gamma after the drop
    h0: 0.005                # m: the bead is dropped from rest this high above the plate's mean position
    kick_velocity: 0.1       # m/s given to a stuck bead at each new setting (a real bead is never at rest); 0 = pure model
    orbit_tolerance: 1.0e-3   # truth: labelled k = 1 when the collisions sit on its fixed point to this (rad, relative)
  sensor:
    sampling_rate: 60000.0   # Hz (the paper's 60 kHz)
    ring_frequency: 6000.0   # Hz: ringing of each collision pulse (damped sine)
    ring_decay: 1.5e-4       # s: decay time of the ringing
    gain: 500.0              # V per N s: pulse amplitude per unit impulse
    pickup_per_gamma: 0.3    # V per unit Gamma: pickup of the plate's vibration (its acceleration)
    pickup_harmonic2: 0.01   # relative second harmonic of the pickup (shaker distortion)
    noise_rms: 0.002         # V rms white noise
    adc_bits: 16             # converter resolution
    adc_range: 10.0          # V: the converter spans [-10, +10) V
    format: parquet          # file format of the synthetic recordings (parquet or csv)
    # realism (off here): drift_amplitude: 0.01, drift_frequency: 0.3, pickup_harmonics: [0.005],
    # ring2_amplitude: 0.3, ring2_frequency: 15000.0, ring2_decay: 1.0e-4, contact_time: 3.5e-5
    drift_amplitude: 0.0     # V: slow baseline drift (charge amplifier, thermal); 0 = off
    drift_frequency: 0.3     # Hz: its frequency
    pickup_harmonics: []     # relative amplitudes of the pickup's 3rd, 4th, ... harmonics
    ring2_amplitude: 0.0     # second ringing mode, relative to the first; 0 = off
    ring2_frequency: 15000.0 # Hz
    ring2_decay: 1.0e-4      # s
    contact_time: 0.0        # s: Hertz contact time at 1 m/s (weaker pulses from slow impacts); 0 = off
    hum_amplitude: 0.0        # V: mains hum (fault); 0 = off
    hum_frequency: 50.0       # Hz: mains frequency
    hum_harmonic3: 0.0        # relative 3rd harmonic of the hum
    random_walk: 0.0          # V after 1 s: random-walk baseline (fault); 0 = off
    glitch_count: 0           # single-sample electrical glitches per recording (fault)
    burst_count: 0            # short bursts of random signs per recording (fault)
    burst_samples: 3          # samples per burst
    glitch_amplitude: 0.0     # V: amplitude of a glitch's or burst's samples; 0 = off
  recordings: []             # source = recordings: [{file: ..., nu: 60, gamma: 1.2, direction: down, mass: 0.0041}, ...]
  detect:
    n_harmonics: auto        # harmonics of nu removed as vibration pickup: auto (significant ones of 1..20) or 1..n
    baseline_periods: 1.0    # baseline: running mean over 1 plate period, twice (0 = off)
    pulse_polarity: auto     # sign of the pulses' first lobe: auto, 1 or -1 (the other sign gives the false rate)
    inject_pulses: 400       # pulses injected per recording to measure the efficiency (0 = none)
    threshold_sigma: 6.0     # detection threshold, in units of the matched filter's noise rms
    dead_time: 1.0e-3        # s: minimum time between two detected collisions (> the ringing)
    template_frequency: null # Hz: ringing frequency of the matched filter; null = calibrated from the recordings
    template_decay: null     # s: ringing decay of the matched filter; null = calibrated
    template_decays: 6.0     # template length, in decay times
    pickup_polarity: 1       # +1: the signal rises with the plate's upward acceleration
    min_samples_per_period: 100  # reject recordings with fewer samples per plate period
    time_tolerance: 0.2      # time stamps within 0.2 sampling interval of the fitted uniform grid (rounded stamps pass)
    lock_tolerance: 0.02     # a flight is locked on k if |Delta_tau nu - k| < 0.02
    lock_fraction: 0.9       # a setting is locked on k if such flights cover 90% of the flight time
    match_tolerance: 2.0e-4  # s: scoring, a detection matches a true collision within this
    shape_pvalue: 1.0e-6       # shape test: noise alone rejects a true pulse this rarely (chi^2 of the ringing's fit)
    shape_mismatch: 0.5       # shape test: the template may leave this fraction of a pulse's energy unexplained
    law_z: 5.0                # impact law: a restitution residual this many robust sigmas off is suspect
    law_floor: 0.01           # impact law: smallest spread of its residuals (units of A omega)
    law_min_impacts: 20       # impact law: fewest impacts to fit eps from the recording (else no law test)
    rail_min_samples: 4       # saturation: the extreme value is a rail if this many samples share it
    clipped_limit: 0.01       # quality: warn above 1 % clipped pulses
    spurious_limit: 0.01      # quality: warn above 1 % candidates rejected as spurious
  figures:
    fig2:                    # settings shown in fig2 (the nearest to each Gamma in that direction)
      - {gamma: 2.5, direction: down}
      - {gamma: 1.5, direction: down}
      - {gamma: 0.9, direction: down}
      - {gamma: 0.9, direction: up}
      - {gamma: 0.5, direction: up}
    detection: {gamma: 1.5, direction: down, start: 1.0, duration: 0.1}  # stretch of raw signal drawn (s)
