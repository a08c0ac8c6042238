$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  The `experiment:` section of the config: the synthetic experiment of Figs. 2-3 (a Gamma ramp
  recorded by a simulated impact sensor), or a user's own recordings, and their analysis.
  Physical quantities in SI units. Unknown keys are errors.
type: object
additionalProperties: false
properties:
  source:
    type: string
    enum: [synthetic, recordings]
    default: synthetic
    description: >
      synthetic: simulate the ramp and record it (results/experiment/); recordings: analyse
      the files listed under `recordings` instead (no ground truth, no scores).
  model_line:
    enum: [fit, paper, none, null]
    default: null
    description: >
      what Fig. 3 draws beside the data: fit (Eq. (3) with the constants fitted to the nu_c = 0
      sweep, results/tables/constants_free.csv, and the paper's, dotted), paper (the paper's
      constants only: no simulation sweep is run), none; null (default): fit for the synthetic
      source, paper for recordings
  seed:
    type: integer
    minimum: 0
    default: 2003
    description: base seed of the sensor noise (each setting's seed derives from it, its ramp step and Gamma)
  g:
    type: number
    exclusiveMinimum: 0
    default: 9.81
    description: acceleration of gravity (m/s^2)
  nu:
    type: number
    exclusiveMinimum: 0
    default: 60.0
    description: drive frequency of the synthetic ramp (Hz; the paper's Figs. 2-3 use 60)
  eps:
    type: number
    minimum: 0
    exclusiveMaximum: 1
    default: 0.88
    description: restitution coefficient of the simulated bead, and the eps of E_k, Gamma_k (Eq. 6) and Eq. (3) in fig3
  bead:
    type: object
    additionalProperties: false
    default: {}
    description: the simulated bead (its mass follows from diameter and density)
    properties:
      diameter: {type: number, exclusiveMinimum: 0, default: 0.010, description: "bead diameter (m)"}
      density: {type: number, exclusiveMinimum: 0, default: 7800.0, description: "bead density (kg/m^3; steel)"}
  ramp:
    type: object
    additionalProperties: false
    default: {}
    description: the Gamma ramp of Fig. 3, a down-sweep then an up-sweep, the state carried over
    properties:
      gamma_max: {type: number, exclusiveMinimum: 0, default: 3.0, description: "first (and last) Gamma of the ramp"}
      gamma_min: {type: number, minimum: 0, default: 0.0, description: "turning point of the ramp"}
      step: {type: number, exclusiveMinimum: 0, default: 0.1, description: "Gamma step between settings"}
      gamma_floor: {type: number, exclusiveMinimum: 0, default: 0.05, description: "smallest Gamma simulated (the model is undefined at Gamma = 0)"}
      duration: {type: number, exclusiveMinimum: 0, default: 8.0, description: "recording time per setting (s); duration x nu must be whole"}
      wait: {type: number, minimum: 0, default: 0.5, description: "unrecorded time after each change of amplitude (s)"}
      settle: {type: number, minimum: 0, default: 2.0, description: "unrecorded time at the first Gamma after the drop (s)"}
      h0: {type: number, exclusiveMinimum: 0, default: 0.005, description: "drop height above the plate's mean position (m), from rest"}
      orbit_tolerance: {type: number, exclusiveMinimum: 0, default: 1.0e-3, description: "ground truth: a setting is labelled periodic (orbit_k = 1) when every collision of the second half of its recording is at the k = 1 fixed point of the exact map to this tolerance (plate phase in rad, take-off velocity relative); and on another orbit when the events of that half repeat to it where the simulator found no repeat over the whole recording"}
      kick_velocity: {type: number, minimum: 0, default: 0.1, description: "upward velocity (m/s, relative to the plate) given to a stuck bead at each new setting; 0 = the pure model"}
  sensor:
    type: object
    additionalProperties: false
    default: {}
    description: the simulated impact sensor and converter
    properties:
      sampling_rate: {type: number, exclusiveMinimum: 0, default: 60000.0, description: "samples per second (Hz)"}
      ring_frequency: {type: number, exclusiveMinimum: 0, default: 6000.0, description: "frequency of the ringing of each pulse (Hz)"}
      ring_decay: {type: number, exclusiveMinimum: 0, default: 1.5e-4, description: "decay time of the ringing (s)"}
      gain: {type: number, exclusiveMinimum: 0, default: 500.0, description: "pulse amplitude per unit impulse (V per N s)"}
      pickup_per_gamma: {type: number, minimum: 0, default: 0.3, description: "amplitude of the plate-vibration pickup per unit Gamma (V)"}
      pickup_harmonic2: {type: number, minimum: 0, default: 0.01, description: "relative amplitude of the pickup's second harmonic"}
      noise_rms: {type: number, minimum: 0, default: 0.002, description: "white noise (V rms)"}
      adc_bits: {type: integer, minimum: 8, maximum: 24, default: 16, description: "converter resolution (bits)"}
      adc_range: {type: number, exclusiveMinimum: 0, default: 10.0, description: "converter range: it spans [-range, +range) V and clips outside"}
      format: {type: string, enum: [parquet, csv], default: parquet, description: "file format of the synthetic recordings"}
      drift_amplitude: {type: number, minimum: 0, default: 0.0, description: "realism: amplitude of a slow baseline drift (V; 0 = off)"}
      drift_frequency: {type: number, exclusiveMinimum: 0, default: 0.3, description: "realism: frequency of the baseline drift (Hz)"}
      pickup_harmonics: {type: array, items: {type: number, minimum: 0}, default: [], description: "realism: relative amplitudes of the pickup's 3rd, 4th, ... harmonics"}
      ring2_amplitude: {type: number, minimum: 0, default: 0.0, description: "realism: amplitude of a second ringing mode, relative to the first (0 = off)"}
      ring2_frequency: {type: number, exclusiveMinimum: 0, default: 15000.0, description: "realism: frequency of the second ringing mode (Hz)"}
      ring2_decay: {type: number, exclusiveMinimum: 0, default: 1.0e-4, description: "realism: decay time of the second ringing mode (s)"}
      hum_amplitude: {type: number, minimum: 0, default: 0.0, description: "fault: mains hum amplitude (V; 0 = off)"}
      hum_frequency: {type: number, exclusiveMinimum: 0, default: 50.0, description: "fault: mains frequency (Hz; not a harmonic of the drive)"}
      hum_harmonic3: {type: number, minimum: 0, default: 0.0, description: "fault: the hum's 3rd harmonic, relative to it"}
      random_walk: {type: number, minimum: 0, default: 0.0, description: "fault: random-walk baseline, its rms excursion after 1 s (V; 0 = off)"}
      glitch_count: {type: integer, minimum: 0, default: 0, description: "fault: single-sample electrical glitches per recording, of random sign and time"}
      burst_count: {type: integer, minimum: 0, default: 0, description: "fault: short bursts per recording (burst_samples samples of random signs)"}
      burst_samples: {type: integer, minimum: 1, default: 3, description: "fault: samples of a burst"}
      glitch_amplitude: {type: number, minimum: 0, default: 0.0, description: "fault: amplitude of a glitch's or a burst's samples (V; 0 = off)"}
      contact_time: {type: number, minimum: 0, default: 0.0, description: "realism: Hertz contact time at an impact speed of 1 m/s (s; t_c ~ v^-1/5; ~3.5e-5 for a 10 mm steel bead on steel); a pulse rings with the contact force's spectrum at ring_frequency, so slow impacts (low Gamma) give weaker pulses; 0 = instantaneous impulses"}
  recordings:
    type: array
    default: []
    description: with source = recordings, the user's files and their settings (one entry per file)
    items:
      type: object
      additionalProperties: false
      required: [file, nu, gamma]
      properties:
        file: {type: string, description: "CSV or Parquet file with columns time_s and signal, uniformly sampled"}
        nu: {type: number, exclusiveMinimum: 0, description: "drive frequency (Hz)"}
        gamma: {type: number, minimum: 0, description: "peak acceleration of the setting"}
        direction: {type: string, enum: [down, up, none], description: "sweep direction (fig3 symbols; thresholds)"}
        mass: {type: number, exclusiveMinimum: 0, description: "bead mass (kg), or give diameter and density"}
        diameter: {type: number, exclusiveMinimum: 0, description: "bead diameter (m)"}
        density: {type: number, exclusiveMinimum: 0, description: "bead density (kg/m^3)"}
  detect:
    type: object
    additionalProperties: false
    default: {}
    description: analysis of the recordings (reads no ground truth)
    properties:
      n_harmonics:
        oneOf:
          - {type: integer, minimum: 1}
          - {type: string, enum: [auto]}
        default: auto
        description: "harmonics of nu removed as vibration pickup: auto (those of 1..20, below 0.45 fs, whose fitted amplitude exceeds 5 standard errors; the fundamental always) or 1..n"
      baseline_periods: {type: number, minimum: 0, default: 1.0, description: "baseline removal: the signal less its running mean over this many plate periods, taken twice (a triangle of twice the width: zero response at every harmonic of nu, corner ~0.3 nu / baseline_periods, far below the ring frequency); 0 = off"}
      pulse_polarity:
        oneOf:
          - {type: integer, enum: [-1, 1]}
          - {type: string, enum: [auto]}
        default: auto
        description: "sign of the collision pulses' first lobe: auto (the sign whose detections are the larger), 1 or -1; the other sign measures the false-detection rate"
      inject_pulses: {type: integer, minimum: 0, default: 400, description: "pulses injected per recording to measure the detection efficiency (inject and recover; 0 = none): a quarter at the median detected amplitude, a quarter drawn from the detected amplitudes, half log-uniform over 1/4..4 x the threshold amplitude; seeded from experiment.seed and the file name"}
      threshold_sigma: {type: number, exclusiveMinimum: 0, default: 6.0, description: "detection threshold in units of the matched filter's noise rms"}
      dead_time: {type: number, exclusiveMinimum: 0, default: 1.0e-3, description: "minimum time between two detected collisions (s)"}
      template_frequency: {type: ["number", "null"], exclusiveMinimum: 0, default: null, description: "ringing frequency of the matched filter (Hz); null: calibrated from the recordings' strongest isolated pulses (with template_decay: set both to override the calibration)"}
      template_decay: {type: ["number", "null"], exclusiveMinimum: 0, default: null, description: "ringing decay time of the matched filter (s); null: calibrated"}
      template_decays: {type: number, exclusiveMinimum: 0, default: 6.0, description: "template length in decay times"}
      pickup_polarity: {type: number, enum: [-1, 1], default: 1, description: "+1 if the signal rises with the plate's upward acceleration (sets the plate phase)"}
      min_samples_per_period: {type: number, exclusiveMinimum: 0, default: 100, description: "reject recordings sampled at fewer samples per plate period 1/nu"}
      time_tolerance: {type: number, exclusiveMinimum: 0, default: 0.2, description: "largest distance of a time stamp from the uniform grid fitted to time_s (least squares against the row), in sampling intervals: rounded stamps are accepted (60 kHz to 1 us: 0.03), a recording further off is rejected as not uniformly sampled"}
      lock_tolerance: {type: number, exclusiveMinimum: 0, default: 0.02, description: "a flight is locked on k if |Delta_tau nu - k| < this"}
      lock_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.9, description: "a setting is locked on k if such flights cover this fraction of the flight time"}
      match_tolerance: {type: number, exclusiveMinimum: 0, default: 2.0e-4, description: "scoring: a detection matches a true collision within this time (s)"}
      shape_pvalue: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 1.0e-6, description: "shape test of every detection (and injection): the probability that noise alone rejects a true pulse; the chi^2 of the ringing's fit (with a constant and a slope) over the template's span, with dof = samples - 4, must stay below chi2.isf(shape_pvalue, dof) + shape_mismatch x the fitted pulse energy / sigma^2"}
      shape_mismatch: {type: number, minimum: 0, default: 0.5, description: "shape test: the largest fraction of a pulse's energy that the template may leave unexplained (a real sensor's second mode, contact shaping, the calibration's error); a single-sample glitch leaves most of its energy unexplained"}
      law_z: {type: number, exclusiveMinimum: 0, default: 5.0, description: "impact-law test: an impact whose restitution residual is more than this many robust standard deviations from the recording's own fitted law is suspect (then repaired as spurious or missed, or counted)"}
      law_floor: {type: number, exclusiveMinimum: 0, default: 0.01, description: "impact-law test: the smallest robust spread of the law's velocity residuals, in units of the plate's peak velocity A omega (the timing and plate-phase precision)"}
      law_min_impacts: {type: integer, minimum: 3, default: 20, description: "impact-law test: fewest well-conditioned impacts to fit the restitution from the recording; fewer: no law test, the lost-impact correction uses experiment.eps"}
      rail_min_samples: {type: integer, minimum: 2, default: 4, description: "saturation: the recording's largest (smallest) value is a converter rail if at least this many samples equal it"}
      clipped_limit: {type: number, minimum: 0, maximum: 1, default: 0.01, description: "quality: warn when more than this fraction of the accepted pulses is clipped (amplitudes biased; left out of the calibration and of the amplitude-based estimates)"}
      spurious_limit: {type: number, minimum: 0, maximum: 1, default: 0.01, description: "quality: warn when more than this fraction of the candidate detections is rejected as spurious (shape or impact-law test)"}
  figures:
    type: object
    additionalProperties: false
    default: {}
    description: what fig2 and the detection figure show
    properties:
      fig2:
        type: array
        description: settings shown in fig2, each the one nearest to gamma in that sweep direction
        default:
          - {gamma: 2.5, direction: down}
          - {gamma: 1.5, direction: down}
          - {gamma: 0.9, direction: down}
          - {gamma: 0.9, direction: up}
          - {gamma: 0.5, direction: up}
        items:
          type: object
          additionalProperties: false
          required: [gamma, direction]
          properties:
            gamma: {type: number, description: "Gamma of the setting"}
            direction: {type: string, enum: [down, up, none], description: "its sweep direction"}
      detection:
        type: object
        additionalProperties: false
        description: the stretch of raw signal drawn in the detection figure
        default: {gamma: 1.5, direction: down, start: 1.0, duration: 0.1}
        properties:
          gamma: {type: number, description: "setting nearest to this Gamma"}
          direction: {type: string, enum: [down, up, none], description: "in this sweep direction"}
          start: {type: number, minimum: 0, description: "start of the stretch (s)"}
          duration: {type: number, exclusiveMinimum: 0, description: "length of the stretch (s)"}
        required: [gamma, direction, start, duration]
