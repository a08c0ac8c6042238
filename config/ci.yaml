# Reduced configuration for CI and the end-to-end tests: the same workflow, a few points.
# Given with --configfile, it replaces config/config.yaml (it is not merged onto it); keys not
# given here take the defaults of workflow/schemas/config.schema.yaml.
seed: 7

simulation:
  n_transient: 100
  cutoff: 1.0e-4
  n_batches: 10
  h0_range: [1.0, 10.0]
  max_events_per_period: 2000
  release_noise: 1.0e-3
  eps_noise: 0.0
  extrapolate_cycles: true
  target_rel_se: 0.02
  max_periods: 12000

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
    n_periods: 3000         # as the free sweep: its nu_c = 0 runs are copied from there
    n_seeds: 3
  deterministic:
    eps: [0.80, 0.90]
    nu_c: [0.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.5}
    n_periods: 3000
    n_seeds: 3
    simulation: {release_noise: 0.0, target_rel_se: null}
  limit:
    eps: [0.80, 0.90]
    nu_c: [30.0, 300.0]
    gamma: {start: 1.0, stop: 2.5, step: 0.5}
    n_periods: 1000
    n_seeds: 3
    simulation: {target_rel_se: 0.1, max_periods: 5000}

convergence:
  points:
    - {eps: 0.70, gamma: 2.4}
    - {eps: 0.88, gamma: 1.6}
  release_noise: [1.0e-7, 1.0e-3]
  eps_noise: [1.0e-7, 1.0e-3]
  n_seeds: 3
  n_periods: 2000

fit:
  gamma_range: [1.0, 2.5]
  exclude_attractors: [periodic, stuck, sticking_cycle]
  ensemble: mean
  weights: relative
  n_bootstrap: 20
  confidence: 0.95
  agreement_sigmas: 2.0

sensitivity:
  - {name: "all attractors", exclude_attractors: []}
  - {name: "median over seeds", ensemble: median}
  - {name: "each point alike", point_weights: points}
  # the paper's deterministic release, its runs counted as the first version did: short
  # sticking cycles (<= 512 events) as periodic orbits, long ones as "complicated motion"
  - {name: "deterministic release (the paper's model)", free_sweep: deterministic,
     exclude_attractors: [periodic, stuck], short_cycle_events: 513}

claims:
  alpha: 0.05
  threshold_tolerance: 0.05
  threshold_variant: true

model_variants:
  eps: [0.88]
  harmonics: {orders: [2, 3], amplitudes: [0.05], n_phases: 4}
  anchors: [0.88]
  combined: true
  gamma_max: 4.0

bifurcation:                # the bifurcation diagram (rule bifurcation): a small grid
  eps: [0.88, 0.95]
  gamma: {start: 0.5, stop: 3.0, step: 0.25}
  n_seeds: 2
  n_transient: 500
  n_impacts: 32

figures:
  fig4_eps: 0.80
  fig5_eps: [0.80, 0.90]
  fig5_nu_c: [0.0, 1.0]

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
    step: 0.5                # Gamma step between settings (13 settings)
    gamma_floor: 0.05        # smallest Gamma simulated: the model is undefined at Gamma = 0
    duration: 0.5            # s recorded per setting (CI: short)
    wait: 0.2                # s run unrecorded after each change of amplitude
    settle: 0.5              # s run unrecorded at the first Gamma after the drop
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
    detection: {gamma: 1.5, direction: down, start: 0.1, duration: 0.1}  # stretch of raw signal drawn (s)
