"""What the kernel knows, by name: its codes, its tolerances, and the records it works on.

Dimensionless units, as in the paper: lengths in units of the vibration amplitude A, times in
units of 1/omega, gravity 1/Gamma. ``PARAMS``, ``OBSERVABLES`` and ``EVENT`` cross the kernel's
boundary (a row of the parameter table, a row of the output table, one recorded event). The
other records are the loop's own state, one per concern (``loop.run_point`` makes them):

=============  =================================================================================
``Bead``       the bead and the clock: plate phase, height, velocity, stuck, the elapsed time
``WINDOW``     the averaging window and what was counted in it
``HISTORY``    the last events, to classify the attractor and to find an exact cycle
``CYCLE``      the measurement of one exact cycle, whose average may then be extrapolated
``RELEASES``   release states and intervals (sticking cycles)
``RENEWALS``   the bead-bead events: their random stream and the time of the next one
=============  =================================================================================

A new observable is one field of OBSERVABLES, written once in ``loop.finish``; the wrappers
and the tables take it by name. A new time average or count is also one slot of the tally
(``TALLY_*``), added to in ``tally`` once per event kind.
"""

import math
from collections import namedtuple

import numpy as np

TWO_PI = 2.0 * math.pi
TWO_PI_INSIDE = 6.28
"""A bound below 2 pi far enough that x / TWO_PI rounds below 1 for every x under it: a phase
or a clock in (0, TWO_PI_INSIDE) needs no reduction (its floor(x / 2 pi) is 0 exactly)."""

# Event kinds written into the trajectory record and the attractor history.
KIND_NONE = -1  # a step that ends at its horizon (window boundary or bead-bead event)
KIND_COLLISION = 0
KIND_STICK = 1  # a collision after which the bead sticks (flight shorter than the cutoff)
KIND_RELEASE = 2  # a stuck bead leaves the plate
KIND_RENEWAL = 3  # a bead-bead event renewed the bead (recorded only, not in the history)

# Outcomes of a search along a flight or along the plate (``Search.found``).
SEARCH_FOUND = 0  # the root (a contact, a release) was found
SEARCH_NONE = 1  # there is none in the range searched (a release: the plate never lets go)
SEARCH_BUDGET = 2  # the search hit its bound on steps (MAX_ROOT_ITER)

# Attractor codes of the observables.
ATTRACTOR_CHAOTIC = 0  # no period found among the recorded events (chaotic, or longer period)
ATTRACTOR_PERIODIC = 1
ATTRACTOR_STUCK = 2  # stuck on the plate for good (Gamma <= 1)
ATTRACTOR_STICKING_CYCLE = 3  # an orbit that repeats through a stick and a release
ATTRACTOR_NO_COLLISION = 4  # no collision in the window: the bead never came down

# Status codes.
STATUS_OK = 0
STATUS_EVENT_BUDGET = 1  # the run hit its bound on events before reaching its end time
STATUS_ROOT_BUDGET = 2  # one root search hit its bound on iterations
STATUS_INTERRUPTED = 3  # the caller asked the run to stop (control[0] != 0)
STATUS_LAW_RANGE = 4  # an impact fell outside the range of the impact law (see restitution)

# Impact laws (PARAMS.law).
LAW_CONSTANT = 0  # eps, as in the paper
LAW_VISCOELASTIC = 1  # eps(u) of viscoelastic spheres, see ``restitution``

# --------------------------------------------------------------------------------------------
# Bounds and tolerances, each named once
# --------------------------------------------------------------------------------------------
CHECK_EVERY = 1 << 15
"""Events between two looks at the stop flag (~10 ms of work)."""
MAX_ROOT_ITER = 100_000
"""Bound on the steps of one root search (a grazing approach needs ~log steps, never this)."""
MAX_RENEWAL_TRIES = 1000
"""Bound on rejection draws of one bead-bead renewal (see ``renewal.renew``)."""
MAX_HARMONICS = 8
"""Plate harmonics a run can carry beside the fundamental (PARAMS.harmonics)."""

GAP_TOL = 1e-12
"""Absolute tolerance (units of A) of the gap bead-plate: a gap at most this is a contact, and
a state above the plate must clear it by more."""
GAP_REL_TOL = 1e-15
"""Relative part of the contact tolerance: times the size of the terms of the gap (their
rounding), added to GAP_TOL."""
TAKEOFF_TOL = 1e-13
"""Relative speed bead-plate (units of A omega) below which a bead on the plate moves with it."""
RELEASE_TOL = 1e-12
"""Slack on Gamma cos(theta) >= 1 for a bead on the plate moving with it to count as released
(its acceleration then exceeds the plate's downward one)."""
PERIOD_TOL = 1e-6
"""Phase and time tolerance (radians) for two events to count as the same point of an orbit."""
EXACT_TOL = 1e-12
"""Phase tolerance (radians) for an orbit to count as converged onto an exact cycle, whose
average may then be extrapolated (see ``loop.run_point``)."""
NOISE_TOL_FACTOR = 10.0
"""With a regularisation of size x, events repeat (a perturbed stable orbit) if they agree to
NOISE_TOL_FACTOR * x (radians)."""

HIST_LEN = 1024
"""Events kept to classify the attractor (periods of up to HIST_LEN // 2 events are found)."""
N_PATTERN = 16
"""Release intervals compared to recognise a sticking cycle under a noisy release."""
N_RELEASES = 64
"""Release states kept to recognise a sticking cycle (a release state seen before)."""

# The tally: what a window (and a cycle being measured) holds, one slot each (see ``tally``).
TALLY_H = 0  # integral of H_b over time (units A / omega)
TALLY_FLIGHT = 1  # time in flight (1/omega)
TALLY_STUCK = 2  # time stuck on the plate (1/omega)
TALLY_COLLISIONS = 3  # bead-plate collisions, sticks included
TALLY_STICKS = 4  # collisions after which the bead stuck
TALLY_RENEWALS = 5  # bead-bead events
TALLY_REJECTED = 6  # of those, renewals that found no state above the plate
N_TALLY = 7
WINDOW_ROW = 0  # the tally's rows (a float64 array of shape (2, N_TALLY)): the window,
CYCLE_ROW = 1  # and the cycle being measured

# --------------------------------------------------------------------------------------------
# What crosses the kernel boundary
# --------------------------------------------------------------------------------------------
PARAMS = np.dtype(
    [
        ("gamma", np.float64),  # Gamma = A omega^2 / g
        ("eps", np.float64),  # restitution coefficient (Eq. 2), the constant law
        ("nu_c", np.float64),  # bead-bead events per plate period
        ("cutoff", np.float64),  # sticking cutoff on the time between two bounces (1/omega)
        ("t_window", np.float64),  # start of the averaging window (elapsed time, 1/omega)
        ("t_end", np.float64),  # end of the run
        ("phase0", np.float64),  # initial plate phase t + phi
        ("h0", np.float64),  # initial height (A)
        ("v0", np.float64),  # initial velocity (A omega)
        ("stuck0", np.bool_),  # the bead starts resting on the plate
        ("seed", np.uint64),  # seed of the run's random stream (bead-bead events)
        ("max_events", np.int64),  # bound on the events of the run
        ("n_batches", np.int64),  # batches of the window before the run may stop
        ("n_batches_max", np.int64),  # batches of the longest window (= n_batches: fixed length)
        ("batch_len", np.float64),  # length of one batch (1/omega)
        ("target_rel_se", np.float64),  # > 0: stop once sem_H / mean_H is below it
        ("release_noise", np.float64),  # each release delayed by U[0, release_noise] (radians)
        ("eps_noise", np.float64),  # each impact uses eps + U[-eps_noise, eps_noise]
        ("extrapolate_cycles", np.bool_),  # an exact cycle may end the run early (see run_point)
        ("event_by_event", np.bool_),  # no run of renewals at once (loop.glide): tests only
        ("no_turns", np.bool_),  # every plate state computed at its phase (NO_TURNS, no
                                 # sinusoid.turn): tests only
        ("record_stop", np.int64),  # > 0: stop after that many recorded collisions
        ("record_from", np.float64),  # events are recorded from this elapsed time on
        ("impact_stats", np.int64),  # the first that many collisions of the window enter the
                                     # impact statistics (impact_stats), 0: none
        ("law", np.int64),  # LAW_* code of the impact law
        ("law_b", np.float64),  # its parameter: b of the viscoelastic law (restitution)
        ("n_harmonics", np.int64),  # plate harmonics in use (0: the plain sinusoid)
        ("harmonics", np.float64, (MAX_HARMONICS, 3)),  # rows (k, a_k, phi_k), see plate
        ("plate_crest", np.float64),  # the series' bounds (plate_motion.plate_bounds), once per run
        ("plate_m2", np.float64),
        ("plate_m3", np.float64),
        ("plate_m4", np.float64),
    ],
    align=True,
)
"""One run's parameters (a row of the parameter table)."""

OBSERVABLES = np.dtype(
    [
        ("mean_H", np.float64),  # time average of H_b over the window
        ("sem_H", np.float64),  # its batch-means standard error
        ("n_collisions", np.int64),  # bead-plate collisions in the window
        ("n_bead_events", np.int64),  # bead-bead events in the window
        ("n_rejected_renewals", np.int64),  # of those, renewals that found no state above the plate
        ("stuck_fraction", np.float64),  # share of the window spent stuck on the plate
        ("flight_fraction", np.float64),  # share of the window spent in flight
        ("attractor", np.int64),  # ATTRACTOR_* code
        ("period", np.int64),  # plate periods of the orbit (periodic runs), else 0
        ("n_bounces", np.int64),  # collisions per orbit period (periodic runs), else 0
        ("status", np.int64),  # STATUS_* code
        ("n_sticks", np.int64),  # times the bead stuck on the plate in the window
        ("cycle_events", np.float64),  # events of one sticking cycle, NaN without one
        ("cycle_periods", np.float64),  # plate periods of one sticking cycle, NaN without one
        ("periods_averaged", np.float64),  # length of the window (plate periods)
        ("periods_extrapolated", np.float64),  # of those, covered by an exact cycle's average
        ("final_phase", np.float64),  # final state: plate phase, height, velocity, stuck
        ("final_h", np.float64),
        ("final_v", np.float64),
        ("final_stuck", np.bool_),
        ("final_time", np.float64),  # elapsed time at the end of the run (1/omega)
        ("n_recorded", np.int64),  # events written into the event record
    ]
)
"""One run's results (a row of the output table)."""

INTERNAL_FIELDS = ("final_time", "n_recorded")
"""Fields of OBSERVABLES that the wrappers use but do not put in the tables of runs."""

EVENT = np.dtype(
    [
        ("time", np.float64),  # elapsed time of the event (1/omega)
        ("phase", np.float64),  # plate phase, reduced to [0, 2 pi)
        ("v_before", np.float64),  # bead velocity just before ...
        ("v_after", np.float64),  # ... and just after the event
        ("kind", np.int64),  # KIND_* code
    ]
)
"""One event of a recorded trajectory."""

# --------------------------------------------------------------------------------------------
# The loop's state
# --------------------------------------------------------------------------------------------
Bead = namedtuple("Bead", ["theta", "h", "v", "stuck", "n_per", "frac", "start", "cut",
                           "stuck_left"])
"""The bead and the clock, the loop's hot state (a tuple, so that it lives in registers; the
steps return a new one, built by keyword or by ``loop.bead_with``):

* theta: plate phase t + phi, reduced to [0, 2 pi); h, v: height (A) and velocity (A omega);
  stuck: resting on the plate;
* n_per, frac: the elapsed time TWO_PI * n_per + frac, kept as whole plate periods and a reduced
  remainder so that neither loses precision over 10**7 periods;
* start: the contact search of this flight may start there (``plate.flight_start``);
* cut: flight time since the last bounce or release (what the sticking cutoff is on);
* stuck_left: time left on the plate (a noisy release)."""

Search = namedtuple("Search", ["found", "s", "steps", "z", "vp", "turns"])
"""What a search along a flight (the first contact) or along the plate (the release) gives:
``found`` (SEARCH_*), the time s to the root (the end of the range searched if there is none;
+inf for a release that never comes), the steps it took, and for a contact the plate's position
z and velocity vp there, from the evaluation that found it (NaN otherwise), and how many times
that evaluation and the ones before it were carried from a known state rather than computed at
their own phase (``turns``: 0 where it was computed, see ``sinusoid.contact``)."""

NO_TURNS = -1
"""``turns`` that makes a plate's contact search compute every state at its own phase, never
rotate one (``sinusoid.contact``; ``PARAMS.no_turns``, tests)."""

Step = namedtuple("Step", ["status", "s", "kind", "big_h", "bead", "z", "vp", "turns"])
"""One move of the loop (``loop.advance``): STATUS_OK or the status that ends the run, the time
moved, the KIND_* of the event that ends it (KIND_NONE at its horizon), H_b of the flight (0 for
a stuck bead), the bead moved with the clock, and the plate's position and velocity at a
collision (NaN otherwise) with their ``Search.turns``."""

Landing = namedtuple("Landing", ["status", "kind", "v_in", "bead"])
"""The event applied (``loop.land``): STATUS_OK or STATUS_LAW_RANGE, the event (a collision may
become a stick), the bead's velocity just before it, and the bead after it."""

WINDOW = np.dtype(
    [
        ("t_stop", np.float64),  # the window ends there (moves on for an adaptive length)
        ("extrapolated", np.float64),  # plate periods added from an exact cycle's average
        ("n_rec", np.int64),  # events written into the event record, and collisions among them
        ("n_rec_coll", np.int64),
        ("tally", np.float64, (2, N_TALLY)),  # the window's and the cycle's (``tally``)
    ],
    align=True,
)
"""The averaging window (its batches are an array of their own) and what was counted in it.
The tally lives here so that the loop holds it as a view into this record: an array of its
own is reference-counted (numba's NRT, an atomic operation) each time an inlined step receives
it, which made a renewal 1.3x and a collision 1.15x as costly."""

HISTORY = np.dtype(
    [
        ("theta", np.float64, (HIST_LEN,)),  # ring buffer of the last events in the window
        ("t", np.float64, (HIST_LEN,)),
        ("kind", np.int64, (HIST_LEN,)),
        ("n", np.int64),  # events written (the buffer holds the last HIST_LEN)
        ("n_kind", np.int64),  # events (collisions, sticks, releases) so far, in the window or not
    ],
    align=True,
)
"""The last events, from which the attractor is classified and an exact cycle is found."""

CYCLE_IDLE = 0  # CYCLE.mode: no cycle measured yet
CYCLE_MEASURING = 1  # one cycle being measured
CYCLE_DONE = 2  # measured (and extrapolated if it closed)

CYCLE = np.dtype(
    [
        ("mode", np.int64),  # CYCLE_*
        ("p", np.int64),  # events of the cycle
        ("q", np.int64),  # plate periods of the cycle
        ("left", np.int64),  # events left to measure
        ("theta", np.float64),  # plate phase where the measurement started
    ],
    align=True,
)
"""One exact cycle being measured, so that its average may then stand for whole cycles."""

RELEASES = np.dtype(
    [
        ("theta", np.float64, (N_RELEASES,)),  # release states seen (deterministic release)
        ("t", np.float64, (N_RELEASES,)),
        ("ev", np.int64, (N_RELEASES,)),
        ("coll", np.int64, (N_RELEASES,)),
        ("n", np.int64),
        ("ring_ev", np.int64, (N_PATTERN + 1,)),  # events and periods at the last releases
        ("ring_per", np.int64, (N_PATTERN + 1,)),
        ("n_ring", np.int64),
        ("cycle_events", np.int64),  # the sticking cycle a repeated release state found
        ("cycle_periods", np.int64),
        ("cycle_bounces", np.int64),
    ],
    align=True,
)
"""Release states and intervals, from which a sticking cycle is recognised."""

RENEWALS = np.dtype(
    [
        ("rng", np.uint64, (4,)),  # xoshiro256** state of the run's stream (see rng)
        ("rate", np.float64),  # bead-bead events per unit time
        ("t_event", np.float64),  # elapsed time of the next one (inf: none)
    ],
    align=True,
)
"""The bead-bead events and the run's random stream (which the regularisations draw from)."""
