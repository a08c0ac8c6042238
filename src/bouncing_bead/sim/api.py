"""Public simulation API: initial conditions, the runs' parameter records, and the calls into
the kernels (``loop``). Input checks are in ``checks``, the interrupt runner in ``runner``,
what a run returns in ``results``."""

from __future__ import annotations

import itertools
import math
import os
from collections import namedtuple
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np

from .. import defaults
from ..seeds import INITIAL_STATE_STREAM
from . import impact_stats, loop, records
from .checks import (
    MAX_PERIODS,
    SIM,
    _count,
    _finite,
    _seed64,
    check_model,
    check_options,
    check_parameters,
    law_of,
)
from .plate import SINUSOID, Series, wrap_phase
from .plate_motion import PlateMotion
from .results import ATTRACTORS, EVENTS, STATUSES, SimulationResult, State, decode
from .runner import STOP, SimulationInterrupted, _call_kernel, _raise_if_stopped

TWO_PI = records.TWO_PI
DEFAULT_H0_RANGE = tuple(SIM["h0_range"])
OPTION_FIELDS = ("release_noise", "eps_noise", "extrapolate_cycles", "target_rel_se",
                 "max_periods")
"""How a run was made beside its point, length and cutoff: fields of SimulationResult and
columns of every table of runs (target_rel_se and max_periods NaN for a fixed length)."""
MODEL_KEYWORDS = {
    "release_noise": SIM["release_noise"],
    "eps_noise": SIM["eps_noise"],
    "plate_harmonics": tuple(SIM["plate_harmonics"]),
    "restitution": SIM["restitution"],
    "nu": SIM["nu"],
    "g": SIM["g"],
}
"""The model's keywords, with their defaults (the config schema's ``simulation`` block): every
call of the API that runs the model (``simulate``, ``simulate_columns``, ``simulate_many``,
``trajectory``) takes these and no other, checked once by ``model_keywords``."""
MODEL_OPTIONS = ("plate_harmonics", "restitution", "nu", "g")
"""The model's inputs among them (``checks.check_model``): the plate series and the impact law;
the other two are the regularisations (``checks.check_options``)."""

MODEL_DOC = """    release_noise : float
        Regularised release: each release of a stuck bead is delayed by a plate phase uniform
        in [0, release_noise] (radians, in [0, 1]), drawn from the run's stream; default 1e-3,
        the recommended value. 0 is the paper's deterministic release (an explicit choice),
        after which every stick leads to the same state, so that a run that sticks ends on one
        sticking cycle and runs from different seeds are not independent.
    eps_noise : float
        Another regularisation: each impact uses a restitution coefficient uniform in
        [eps - eps_noise, eps + eps_noise] (clipped to [0, 1]); 0 (default) for none.
    plate_harmonics : sequence of (k, amplitude, phase) or of {k, amplitude, phase}
        The plate's displacement beyond the fundamental: z(theta) = cos(theta) + sum a_k
        cos(k theta + phase_k), in units of the fundamental's amplitude A (k an integer >= 2,
        at most 8 of them, sum k^2 a_k < 1). Gamma stays the fundamental's peak acceleration;
        the result's ``gamma_peak`` is the series' true one. Empty (default): the sinusoid.
    restitution : mapping
        The impact law: {'law': 'constant'} (default; eps is the coefficient) or
        {'law': 'viscoelastic', 'u_ref': m/s or None}: eps(u) = 1 - gamma_1 u^(1/5) +
        (3/5) gamma_1^2 u^(2/5) of viscoelastic spheres (Ramirez et al. 1999), u the impact
        speed relative to the plate, anchored at eps(u_ref) = eps (u_ref None: the period-1
        impact speed of the sinusoid at constant eps). In the kernel's units, eps =
        1 - b (Gamma u)^(1/5) + (3/5) b^2 (Gamma u)^(2/5) with b = gamma_1 (g/omega)^(1/5)
        (the result's ``restitution_b``).
    nu, g : float
        Drive frequency (Hz; required by the viscoelastic law) and gravity (m/s^2, 9.81).
"""
"""The model's keywords as the docstrings of the API state them (``{model}`` there)."""


def model_keywords(where, given):
    """The model's keywords of a call (``given``, a dict), the missing ones at their defaults;
    TypeError naming an unknown one and the allowed ones."""
    unknown = sorted(set(given) - set(MODEL_KEYWORDS))
    if unknown:
        raise TypeError(f"{where}() got unexpected keyword argument(s) {unknown}; its model "
                        f"keywords are {list(MODEL_KEYWORDS)}")
    return {**MODEL_KEYWORDS, **given}


def _with_model_doc(func):
    """``func`` with the model's keywords stated in its docstring (``{model}``)."""
    func.__doc__ = func.__doc__.replace("    {model}\n", MODEL_DOC)
    return func
MODEL_FIELDS = ("plate_harmonics", "restitution", "restitution_b", "gamma_peak")
"""What model a run was made with, in fields of SimulationResult and columns of the tables of
runs: the plate series and the law (JSON), the law's parameter b at the run's eps (0 for a
constant eps), and the series' true peak acceleration Gamma max|z''| (Gamma on the sinusoid)."""


def model_fields(model, gamma, law_b):
    """The MODEL_FIELDS of a run at ``gamma`` with law parameter ``law_b``."""
    import json

    rows = [[k, a, phi] for k, a, phi in model.plate.harmonics if a > 0]
    return {"plate_harmonics": json.dumps(rows), "restitution": json.dumps(model.restitution),
            "restitution_b": float(law_b), "gamma_peak": gamma * model.peak}


class SimulationBudgetError(RuntimeError):
    """A run hit one of its bounds (events per period, steps of a root search) before its end."""


def initial_state(seed, *, h0=None, v0=None, phase0=None, h0_range=DEFAULT_H0_RANGE,
                  plate=None):
    """The starting state of a run: given values are kept, missing ones are drawn from ``seed``.

    Default draw: plate phase uniform in [0, 2 pi), height uniform in ``h0_range`` (units of A,
    default [1, 10], above the plate's crest), velocity 0 when the height is drawn (the bead is
    dropped from rest) and 0 when a height is given without a velocity. The draw uses its own
    stream (numpy's SeedSequence over (seed, 1)), apart from the kernel's bead-bead stream.
    ``plate``: a ``plate_motion.PlateMotion`` the bead must start above (default the sinusoid).
    """
    lo, hi = (_finite("h0_range[0]", h0_range[0]), _finite("h0_range[1]", h0_range[1]))
    if not -1.0 <= lo <= hi:
        raise ValueError(f"h0_range must satisfy -1 <= low <= high, got {h0_range!r}")
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), INITIAL_STATE_STREAM]))
    draw_phase, draw_h = rng.random(2)
    phase = TWO_PI * draw_phase if phase0 is None else _finite("phase0", phase0)
    h = lo + (hi - lo) * draw_h if h0 is None else _finite("h0", h0)
    v = 0.0 if v0 is None else _finite("v0", v0)
    z = _plate_at(plate, phase)
    if h < z - records.GAP_TOL:
        raise ValueError(
            f"h0 = {h!r} is below the plate, which is at z(phase0) = {z:.6g}; the bead must "
            "start at or above it"
        )
    return State(phase=float(wrap_phase(phase)), h=float(max(h, z)), v=float(v))


def _plate_at(plate, phase):
    """The plate's height at ``phase`` (``plate``: a ``PlateMotion``; None: the sinusoid)."""
    return (plate or PlateMotion()).state(phase)[0]


def _params_record(gamma, eps, nu_c, cutoff, n_transient, n_periods, state, max_events,
                   n_batches, seed, regularisation=None, adaptive=None, model=None):
    """One PARAMS record (an array of length 1) of a run.

    ``regularisation``: (release_noise, eps_noise, extrapolate_cycles), default none.
    ``adaptive``: (target_rel_se, max_periods) for an adaptive length, default fixed.
    ``model``: a ``checks.Model`` (plate series, impact law), default the paper's."""
    p = np.zeros(1, dtype=records.PARAMS)
    r = p[0]
    r["gamma"], r["eps"], r["nu_c"], r["cutoff"] = gamma, eps, nu_c, cutoff
    t_w = TWO_PI * n_transient
    r["t_window"] = t_w
    r["t_end"] = TWO_PI * (n_transient + n_periods)
    r["phase0"], r["h0"], r["v0"], r["stuck0"] = state.phase, state.h, state.v, state.stuck
    r["seed"] = np.uint64(seed)
    r["max_events"] = max_events
    r["n_batches"] = n_batches
    r["n_batches_max"] = n_batches
    r["batch_len"] = (r["t_end"] - t_w) / n_batches
    if regularisation is not None:
        r["release_noise"], r["eps_noise"], r["extrapolate_cycles"] = regularisation
    if adaptive is not None:
        target, max_periods = adaptive
        r["target_rel_se"] = target
        r["batch_len"] = TWO_PI * n_periods / n_batches
        r["n_batches_max"] = max(n_batches, math.ceil(max_periods * n_batches / n_periods - 1e-9))
        r["t_end"] = t_w + r["n_batches_max"] * r["batch_len"]
    if model is not None:
        r["harmonics"] = model.harm
        r["n_harmonics"] = model.n
        r["plate_crest"], r["plate_m2"], r["plate_m3"], r["plate_m4"] = model.bounds
        r["law"], r["law_b"] = law_of(model, eps)
    return p


def _event_budget(n_transient, n_periods, max_events_per_period):
    return int(max_events_per_period * (n_transient + n_periods)) + 1000


def _prepare(gamma, eps, nu_c, cutoff, n_periods, n_transient, seed, h0, v0, phase0, state,
             n_batches, max_events_per_period, h0_range, options=None, model=None):
    """One run checked and made ready (a ``Prepared``). ``model``: the ``checks.Model`` when the
    caller has checked it (a batch of runs shares one); otherwise it is checked from the model's
    keys of ``options``."""
    options = dict(options or {})
    given = {k: options.pop(k) for k in MODEL_OPTIONS if k in options}
    if model is None:
        model = check_model(**given)
    gamma, eps, nu_c, cutoff = check_parameters(gamma, eps, nu_c, cutoff)
    n_periods = _count("n_periods", n_periods, 1, MAX_PERIODS)
    n_transient = _count("n_transient", n_transient, 0, MAX_PERIODS)
    n_batches = _count("n_batches", n_batches, 2, 10**6)
    seed = _seed64(seed)
    per = _finite("max_events_per_period", max_events_per_period)
    if not 1 <= per <= 10**5:
        raise ValueError(f"max_events_per_period must be in [1, 1e5], got {per:g}")
    if state is None:
        state = initial_state(seed, h0=h0, v0=v0, phase0=phase0, h0_range=h0_range,
                              plate=model.plate)
    elif not isinstance(state, State):
        raise ValueError(f"state must be a bouncing_bead.State, got {type(state).__name__}")
    elif not state.stuck and state.h < _plate_at(model.plate, state.phase) - records.GAP_TOL:
        raise ValueError(f"state.h = {state.h!r} is below the plate (z(phase) = "
                         f"{_plate_at(model.plate, state.phase):.6g})")
    regularisation, adaptive = check_options(**options, n_periods=n_periods)
    longest = n_periods if adaptive is None else adaptive[1]
    budget = _event_budget(n_transient, longest, per)
    rec = _params_record(gamma, eps, nu_c, cutoff, n_transient, n_periods, state, budget,
                         n_batches, seed, regularisation, adaptive, model)
    how = dict(zip(OPTION_FIELDS, regularisation + (adaptive or (None, None)), strict=True))
    how.update(model_fields(model, gamma, rec[0]["law_b"]))
    inputs = dict(gamma=gamma, eps=eps, nu_c=nu_c, seed=seed, n_periods=n_periods,
                  n_transient=n_transient, cutoff=cutoff, **how)
    return Prepared(rec, state, inputs, model)


Prepared = namedtuple("Prepared", ["params", "state", "inputs", "model"])
"""One run, checked and ready: its PARAMS record (an array of one), its initial state, its
inputs as ``SimulationResult`` records them (point, seed, lengths, OPTION_FIELDS,
MODEL_FIELDS), and its checked model (a ``checks.Model``)."""


def _result(run, out):
    """SimulationResult of the run ``run`` (a ``Prepared``) from its OBSERVABLES record array
    ``out`` (length 1)."""
    o = out[0]
    final = State(phase=float(o["final_phase"]), h=float(o["final_h"]), v=float(o["final_v"]),
                  stuck=bool(o["final_stuck"]), time=float(o["final_time"]))
    observables = {k: v[0].item() for k, v in decode(out).items()}
    return SimulationResult(**run.inputs, observables=observables, initial_state=run.state,
                            final_state=final)


def _budget_message(status, gamma, eps, nu_c, budget_note):
    return (
        f"simulation at gamma={float(gamma):g}, eps={float(eps):g}, nu_c={float(nu_c):g} "
        f"stopped early: {status} "
        f"({budget_note}). Chattering at eps close to 1 needs ~log(cutoff)/log(eps) collisions "
        "per cycle: raise max_events_per_period or the cutoff, or pass allow_incomplete=True"
    )


# ------------------------------------------------------------------------------------------
# Public API
# ------------------------------------------------------------------------------------------
@_with_model_doc
def simulate(
    gamma,
    eps,
    *,
    n_periods=defaults.N_PERIODS,
    n_transient=SIM["n_transient"],
    nu_c=0.0,
    seed=0,
    cutoff=SIM["cutoff"],
    h0=None,
    v0=None,
    phase0=None,
    state=None,
    h0_range=DEFAULT_H0_RANGE,
    n_batches=SIM["n_batches"],
    max_events_per_period=SIM["max_events_per_period"],
    allow_incomplete=False,
    extrapolate_cycles=SIM["extrapolate_cycles"],
    target_rel_se=None,
    max_periods=None,
    record_events=0,
    **model,
) -> SimulationResult:
    """Simulate one bead on the plate and return its time-averaged observables.

    Every default is the workflow's: the config schema's ``simulation`` block
    (``bouncing_bead.defaults``), the regularised release included. The adaptive length
    (``target_rel_se``) stays opt-in: a single call has no point target, so it runs
    ``n_periods`` (default ``defaults.N_PERIODS`` = 10000) periods.

    Parameters
    ----------
    gamma : float
        Dimensionless peak plate acceleration Gamma = A omega^2 / g, > 0.
    eps : float
        Restitution coefficient of the bead-plate collisions, in [0, 1)  (Eq. 2).
    n_periods : int
        Plate periods over which the averages are taken, >= 1 (default 10000).
    n_transient : int
        Plate periods simulated first and left out of the averages, >= 0 (default 1000).
    nu_c : float
        Rate of the non-dissipative bead-bead collisions, in events per plate period (nu_c/nu
        of the paper), >= 0. Each keeps H_b and draws the phase and velocity anew (see
        ``renewal.renew`` for what is done when a draw puts the bead below the plate).
    seed : int
        Fixes the initial draw and the bead-bead events; same arguments, same bits.
    cutoff : float
        The bead sticks to the plate when the time between two bounces falls below it (units of
        1/omega; the paper's 1e-4). It leaves when Gamma cos(t + phi) = 1 with cos increasing;
        for Gamma <= 1 a stuck bead never leaves and the run ends with attractor 'stuck'.
    h0, v0, phase0 : float, optional
        Initial height (units of A, at or above the plate), velocity (units of A omega) and plate
        phase; missing ones are drawn from the seed (see ``initial_state``).
    state : State, optional
        Start from this state instead (e.g. the ``final_state`` of a previous run at another
        Gamma, for a ramp); h0, v0 and phase0 are then ignored.
    n_batches : int
        Batches of the window for the batch-means standard error ``sem_H``.
    max_events_per_period : float
        Bound on events (collisions, releases, bead-bead events) per simulated period; a run
        that hits it raises SimulationBudgetError unless allow_incomplete=True.
    extrapolate_cycles : bool
        Once the run is on an exact cycle (its events repeat to 1e-12 rad, or a release repeats
        bit for bit), measure one cycle and add its average for the whole cycles left, instead
        of simulating them; mean_H agrees with running to the end to ~1e-13. Default True.
    target_rel_se, max_periods : float, int, optional
        Adaptive length: after n_periods, the run goes on one batch (n_periods / n_batches
        periods) at a time until sem_H / mean_H <= target_rel_se, or max_periods.
    {model}
    record_events : int
        > 0: also return the run's events (collisions, sticks, releases, from t = 0) as
        ``events``, a DataFrame as ``trajectory`` gives; more than that many raise ValueError.

    Returns
    -------
    SimulationResult
        ``mean_H`` (time average of H_b = Gamma v^2/2 + h over the window, stuck intervals
        integrated exactly), ``sem_H`` (batch means), ``n_collisions`` and ``n_bead_events`` in
        the window, ``stuck_fraction`` of the window, ``attractor`` ('stuck', 'periodic' with
        ``period`` plate periods and ``n_bounces`` bounces per period, 'sticking_cycle' with
        ``cycle_events`` and ``cycle_periods``, or 'chaotic' when no period of up to 512 events
        repeats), ``n_sticks``, ``periods_averaged`` and ``periods_extrapolated``, ``status``
        and the ``final_state``. Every field of ``records.OBSERVABLES`` is an attribute.
    """
    options = dict(extrapolate_cycles=extrapolate_cycles, target_rel_se=target_rel_se,
                   max_periods=max_periods, **model_keywords("simulate", model))
    run = _prepare(gamma, eps, nu_c, cutoff, n_periods, n_transient, seed, h0, v0, phase0, state,
                   n_batches, max_events_per_period, h0_range, options)
    n_rec = _count("record_events", record_events, 0)
    out = np.zeros(1, dtype=records.OBSERVABLES)
    events = np.zeros(n_rec + 1 if n_rec else 0, dtype=records.EVENT)
    _call_kernel(lambda: _run_recorded(run.params, out, events, plate_of(run.params)))
    _raise_if_stopped(out)
    result = _result(run, out)
    if n_rec:
        if out[0]["n_recorded"] > n_rec:
            raise ValueError(f"record_events={n_rec} is too small: the run has more events; "
                             "raise it")
        result = replace(result, events=_events_frame(events[: int(out[0]["n_recorded"])]))
    if result.status != "ok" and not allow_incomplete:
        raise SimulationBudgetError(
            _budget_message(result.status, result.gamma, result.eps, result.nu_c,
                            f"max_events_per_period={max_events_per_period}")
        )
    return result


MAX_IMPACT_STATS = 10**12
"""Upper bound of ``impact_statistics`` (a count of collisions, far above any run's)."""

MAX_ROWS = defaults.MAX_ROWS

TABLE_DEFAULTS = {
    "nu_c": 0.0,
    "seed": 0,
    "n_transient": SIM["n_transient"],
    "cutoff": SIM["cutoff"],
}


@_with_model_doc
def simulate_columns(columns, *, threads=None, h0_range=DEFAULT_H0_RANGE,
                     n_batches=SIM["n_batches"],
                     max_events_per_period=SIM["max_events_per_period"], allow_incomplete=False,
                     extrapolate_cycles=SIM["extrapolate_cycles"], target_rel_se=None,
                     max_periods=None, impact_statistics=SIM["impact_statistics"],
                     progress=None, **model):
    """Like ``simulate_many``, on a mapping of equal-length columns, returning a dict of numpy
    arrays (no pandas: the workflow's simulation jobs need only numpy, numba and pyarrow).

    ``threads``: None uses ``default_threads()``, the CPUs this process may use; 1 runs the
    runs in turn in one call.
    ``progress``: a progress bar of finished runs (True, False, or None: in a terminal). Ctrl-C
    stops the runs within ~10 ms of work and raises SimulationInterrupted. The other keywords
    are as in ``simulate``, defaults included. The result records them: columns
    ``OPTION_FIELDS`` (release_noise, eps_noise, extrapolate_cycles, target_rel_se and
    max_periods, the last two NaN for a fixed length) and ``MODEL_FIELDS`` follow the input
    columns.

    ``impact_statistics``: the first that many collisions of each run's window (after its
    transient) enter its impact statistics, the columns ``impact_stats.COLUMNS`` (none for 0)
    (the lags and the histograms as 2-d arrays, one row per run; see ``sim.impact_stats``).
    An exact cycle's extrapolated collisions are not among them: with extrapolate_cycles,
    ``impact_n`` may be below ``n_collisions``.

    {model}
    """
    options = dict(extrapolate_cycles=extrapolate_cycles, target_rel_se=target_rel_se,
                   max_periods=max_periods, **model_keywords("simulate_columns", model))
    cols = _checked_columns(columns)
    n = len(cols["gamma"])
    params, states, hows = _column_params(cols, options, n_batches, max_events_per_period,
                                          h0_range)
    impact_statistics = _count("impact_statistics", impact_statistics, 0, MAX_IMPACT_STATS)
    params["impact_stats"] = impact_statistics
    out = np.zeros(n, dtype=records.OBSERVABLES)
    imp = np.zeros((n, impact_stats.N_SLOTS))
    done = np.zeros(n, dtype=np.uint8)
    if threads is not None:
        threads = _count("threads", threads, 1)

    def table():
        res = dict(cols)
        for key in OPTION_FIELDS + MODEL_FIELDS:
            values = [h[key] for h in hows]
            res[key] = (np.array(values, dtype=bool) if key == "extrapolate_cycles"
                        else np.array(values, dtype=str) if key in ("plate_harmonics",
                                                                     "restitution")
                        else np.array([math.nan if x is None else float(x) for x in values]))
        res["initial_phase"] = np.array([s.phase for s in states])
        res["initial_h"] = np.array([s.h for s in states])
        res["initial_v"] = np.array([s.v for s in states])
        res.update(decode(out))
        if impact_statistics:
            res.update(impact_stats.statistics(imp))
        return res

    try:
        _call_kernel(lambda: _run_params(params, out, imp, done, threads), n, done, progress)
        _raise_if_stopped(out)
    except SimulationInterrupted as err:
        # keep what finished: the rows of the runs that ended before the stop
        kept = np.flatnonzero(done == 1)
        err.partial = {k: np.asarray(v)[kept] for k, v in table().items()}
        raise
    res = table()
    bad = np.flatnonzero(res["status"] != "ok")
    if len(bad) and not allow_incomplete:
        i = bad[0]
        raise SimulationBudgetError(
            _budget_message(res["status"][i], res["gamma"][i], res["eps"][i], res["nu_c"][i],
                            f"{len(bad)} of {n} rows; max_events_per_period="
                            f"{max_events_per_period}")
        )
    return res


def _checked_columns(columns):
    """The columns of a table of runs as numpy arrays, the optional ones filled in from
    TABLE_DEFAULTS; ValueError naming a missing or misshapen column."""
    cols = {k: np.asarray(v) for k, v in dict(columns).items()}
    for key in ("gamma", "eps", "n_periods"):
        if key not in cols:
            raise ValueError(f"simulate_many: the table has no column {key!r} (required: "
                             "gamma, eps, n_periods)")
    n = len(cols["gamma"])
    for key, col in cols.items():
        if col.shape != (n,):
            raise ValueError(f"simulate_many: column {key!r} has shape {col.shape}, expected "
                             f"({n},) like 'gamma'")
    for key, value in TABLE_DEFAULTS.items():
        if key not in cols:
            cols[key] = np.full(n, value)
    return cols


def _column_params(cols, options, n_batches, max_events_per_period, h0_range):
    """(PARAMS records, initial states, how each run is made) of the rows of ``cols``."""
    n = len(cols["gamma"])
    try:
        check_options(**{k: v for k, v in options.items() if k not in MODEL_OPTIONS})
        model = check_model(**{k: options[k] for k in MODEL_OPTIONS})
    except ValueError as err:
        raise ValueError(f"simulate_many: {err}") from None

    def opt(key, i):
        if key not in cols:
            return None
        x = cols[key][i]
        return None if x is None or (isinstance(x, float) and math.isnan(x)) else x

    params = np.zeros(n, dtype=records.PARAMS)
    states, hows = [], []
    for i in range(n):
        try:
            run = _prepare(
                cols["gamma"][i], cols["eps"][i], cols["nu_c"][i], cols["cutoff"][i],
                cols["n_periods"][i], cols["n_transient"][i], int(cols["seed"][i]),
                opt("h0", i), opt("v0", i), opt("phase0", i), None,
                n_batches, max_events_per_period, h0_range, options, model,
            )
        except ValueError as err:
            raise ValueError(f"simulate_many: row {i}: {err}") from None
        params[i] = run.params[0]
        states.append(run.state)
        hows.append(run.inputs)
    return params, states, hows


NO_EVENTS = np.empty(0, dtype=records.EVENT)
"""The event record of runs that keep none (the kernel writes nothing into it)."""


def _run_recorded(params, out, events, plate):
    """One run (``params``, ``out``: arrays of one record) with its event record ``events``
    through the kernel's entry point (``loop.run_rows``), keeping no impact statistics
    (PARAMS.impact_stats = 0)."""
    loop.run_rows(params, out, np.zeros((1, impact_stats.N_SLOTS)), STOP,
                  np.zeros(1, dtype=np.uint8), plate, events)


def plate_of(params):
    """The plate of the runs ``params`` (PARAMS records) as the kernel's entry points take it:
    ``plate.SINUSOID``, or a ``plate.Series`` of their harmonics and bounds, which one call of
    the kernel shares (every run of one ``simulate_columns`` call has the same model)."""
    n = params["n_harmonics"]
    if not n.any():
        return SINUSOID
    first = params[0]
    same = ["harmonics", "n_harmonics", "plate_crest", "plate_m2", "plate_m3", "plate_m4"]
    if not all(np.all(params[key] == first[key]) for key in same):
        raise ValueError("the runs of one kernel call must share their plate harmonics")
    return Series(harm=np.ascontiguousarray(first["harmonics"]), n=int(first["n_harmonics"]),
                  crest=float(first["plate_crest"]), trough=-float(first["plate_crest"]),
                  m2=float(first["plate_m2"]), m3=float(first["plate_m3"]),
                  m4=float(first["plate_m4"]))


def default_threads():
    """The threads a call with ``threads=None`` runs: the CPUs this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _run_params(params, out, imp, done, threads):
    """Run the kernel over ``params`` into ``out`` and ``imp``: in one call for one thread or
    one run, else from ``threads`` threads (None: ``default_threads``) that take the runs one
    at a time, in order (points differ in cost), each run a call of its own. A kernel call
    releases the GIL, so the threads run in parallel; each run seeds its own generator, so the
    numbers are those of one call. The parallel runtime of numba (``prange``) would give the
    same, for a second compile of the whole loop (~9 s per cache)."""
    n = params.shape[0]
    if n == 0:
        return
    plate = plate_of(params)
    workers = min(n, threads or default_threads())
    if workers == 1:
        loop.run_rows(params, out, imp, STOP, done, plate, NO_EVENTS)
        return
    order = itertools.count()  # its next() is atomic: each run is taken by one thread

    def worker():
        for _ in range(n):
            i = next(order)
            if i >= n:
                return
            loop.run_rows(params[i:i + 1], out[i:i + 1], imp[i:i + 1], STOP, done[i:i + 1],
                          plate, NO_EVENTS)

    with ThreadPoolExecutor(workers, thread_name_prefix="bouncing_bead") as pool:
        for running in [pool.submit(worker) for _ in range(workers)]:
            running.result()  # a worker's error, raised here


@_with_model_doc
def simulate_many(table, *, threads=None, **kwargs):
    """Run many parameter points at once, in parallel over points (one thread per run at a
    time).

    ``table`` is a DataFrame (or a mapping of equal-length columns) with columns gamma, eps,
    n_periods and optionally nu_c, seed, n_transient, cutoff (defaults as in ``simulate``) and
    h0, v0, phase0 (NaN or missing: drawn from the seed as in ``simulate``). Every row gives the
    same numbers as ``simulate`` called with the same values, whatever the number of threads
    (``threads``: None for ``default_threads()``, the CPUs this process may use; 1 runs them
    in turn in one call). The keywords h0_range, n_batches, max_events_per_period,
    allow_incomplete, extrapolate_cycles, target_rel_se, max_periods and the model's (below)
    are as in ``simulate``; ``progress`` as in ``simulate_columns``.

    {model}
    Returns a DataFrame, one row per input row: the input columns; how the runs were made
    (``OPTION_FIELDS``: release_noise, eps_noise, extrapolate_cycles, target_rel_se,
    max_periods; ``MODEL_FIELDS``: plate_harmonics, restitution, restitution_b, gamma_peak);
    the initial state (initial_phase, initial_h, initial_v); then every observable of
    ``simulate`` (``results.TABLE_FIELDS``: mean_H, sem_H, n_collisions, n_bead_events,
    n_rejected_renewals, stuck_fraction, flight_fraction, attractor, period, n_bounces, status,
    n_sticks, cycle_events, cycle_periods, periods_averaged, periods_extrapolated, and the
    final state final_phase, final_h, final_v, final_stuck).
    """
    import pandas as pd

    if isinstance(table, pd.DataFrame):
        table = {k: table[k].to_numpy() for k in table.columns}
    try:
        return pd.DataFrame(_one_dimensional(simulate_columns(table, threads=threads, **kwargs)))
    except SimulationInterrupted as err:
        if err.partial is not None:
            err.partial = pd.DataFrame(_one_dimensional(err.partial))
        raise


def _one_dimensional(columns):
    """The columns with each 2-d array (lags, histograms) as an object column of its rows."""
    out = {}
    for key, col in columns.items():
        if np.ndim(col) == 2:
            rows = np.empty(len(col), dtype=object)
            rows[:] = list(col)
            col = rows
        out[key] = col
    return out


@_with_model_doc
def trajectory(gamma, eps, *, h0, v0, phase0, n_collisions, cutoff=SIM["cutoff"], t_max=None,
               stuck=False, seed=0, nu_c=0.0, max_rows=MAX_ROWS, **model):
    """The first collisions of a bead that starts at t = 0 at height h0 with velocity v0, the
    plate at phase phase0 (dimensionless units), with bead-bead renewals at rate ``nu_c`` per
    plate period (0: none).

    Stops after ``n_collisions`` collisions or at time ``t_max`` (units of 1/omega), whichever
    comes first. With ``stuck=True`` the bead starts resting on the plate (h0 and v0 ignored).

    Returns a DataFrame with one row per event: ``time``, plate ``phase`` (t + phi reduced to
    [0, 2 pi)), ``v_before`` and ``v_after`` (bead velocity just before and after), ``event``
    ('collision'; 'stick' for a collision after which the bead sticks, the flight having been
    shorter than the cutoff; 'release' when a stuck bead leaves the plate; 'renewal' where a
    bead-bead event renewed the bead's phase and velocity, ``v_before`` and ``v_after`` its
    velocity before and after) and ``stuck`` (the bead is on the plate after the event). At most
    ``max_rows`` events (ValueError beyond, naming it: the memory is what the rows take,
    40 bytes each). The model's keywords are those of ``simulate``, with
    the same defaults (the regularised release: pass ``release_noise=0`` for the paper's exact,
    deterministic one); the noises are drawn from ``seed``'s stream.

    {model}
    """
    keywords = model_keywords("trajectory", model)
    model = check_model(**{k: keywords[k] for k in MODEL_OPTIONS})
    # every event is wanted: no cycle is extrapolated
    regularisation, _ = check_options(keywords["release_noise"], keywords["eps_noise"],
                                      extrapolate_cycles=False)
    seed = _seed64(seed)
    gamma, eps, nu_c, cutoff = check_parameters(gamma, eps, nu_c, cutoff)
    n_collisions = _count("n_collisions", n_collisions, 1)
    max_rows = _count("max_rows", max_rows, 1)
    if t_max is None:
        t_max = 1e9
    t_max = _finite("t_max", t_max)
    if t_max <= 0:
        raise ValueError(f"t_max must be > 0, got {t_max!r}")
    phase0 = _finite("phase0", phase0)
    if stuck:
        z, vp = model.plate.state(phase0)
        state = State(phase=float(wrap_phase(phase0)), h=z, v=vp, stuck=True)
    else:
        state = initial_state(0, h0=h0, v0=v0, phase0=phase0, plate=model.plate)
    budget = 4 * n_collisions + 16
    if nu_c > 0:  # the renewals up to t_max too (t_max defaults to 1e9: bounded by max_rows)
        budget += max_rows
    rec = _params_record(gamma, eps, nu_c, cutoff, 0, 1, state, budget, 2, seed, regularisation,
                         model=model)
    rec[0]["t_end"] = t_max
    rec[0]["record_stop"] = n_collisions
    rows = 2 * n_collisions + 2 if nu_c == 0 else max_rows + 1
    events = np.zeros(rows, dtype=records.EVENT)
    out = np.zeros(1, dtype=records.OBSERVABLES)
    _call_kernel(lambda: _run_recorded(rec, out, events, plate_of(rec)))
    _raise_if_stopped(out)
    n_rec = int(out[0]["n_recorded"])
    if nu_c > 0 and n_rec > max_rows:  # the cause, also where the event budget ran out
        raise ValueError(f"trajectory: more than max_rows={max_rows} events before the "
                         f"{n_collisions}th collision; raise max_rows or lower n_collisions")
    if out[0]["status"] != records.STATUS_OK:
        raise SimulationBudgetError(
            f"trajectory at gamma={gamma!r}, eps={eps!r} stopped early: "
            f"{STATUSES[int(out[0]['status'])]}"
        )
    return _events_frame(events[:n_rec])


@_with_model_doc
def impacts(gamma, eps, *, nu_c=0.0, n_periods=defaults.N_PERIODS,
            n_transient=SIM["n_transient"], seed=0, cutoff=SIM["cutoff"], h0=None, v0=None,
            phase0=None, state=None, h0_range=DEFAULT_H0_RANGE,
            max_events_per_period=SIM["max_events_per_period"], max_rows=MAX_ROWS, **model):
    """Every bead-plate collision of a run after its transient, one row each.

    The run is ``simulate``'s with the same arguments and defaults (the release noise
    included), without cycle extrapolation (every collision is simulated): its window holds
    ``simulate(...).n_collisions`` collisions, and these are they.

    Columns:

    * ``time``: elapsed time (units of 1/omega) from the start of the run;
    * ``phase``: the plate phase theta = omega t + phi in [0, 2 pi), the plate at
      z = cos(theta) (theta = 0 at the top of its stroke; it moves up fastest at 3 pi / 2);
    * ``plate_velocity``: the plate's dz/dt at the impact, in units of A omega (-sin(theta) on
      the sinusoid, in [-1, 1]);
    * ``v_before``, ``v_after``: the bead's velocity just before and after (units of A omega);
    * ``renewed``: a bead-bead event renewed the bead since the previous impact (or since the
      window's start, for the first);
    * ``stuck``: the bead sticks after this impact (its flight was shorter than the cutoff).

    The run records its collisions, releases and renewals after the transient, 40 bytes each,
    at most ``max_rows`` of them (ValueError beyond, naming it): the memory is what the rows
    ask for, and the user bounds it.

    {model}
    """
    import pandas as pd

    options = dict(extrapolate_cycles=False, target_rel_se=None, max_periods=None,
                   **model_keywords("impacts", model))
    max_rows = _count("max_rows", max_rows, 1)
    run = _prepare(gamma, eps, nu_c, cutoff, n_periods, n_transient, seed, h0, v0, phase0, state,
                   2, max_events_per_period, h0_range, options)
    run.params[0]["record_from"] = run.params[0]["t_window"]
    out = np.zeros(1, dtype=records.OBSERVABLES)
    events = np.zeros(max_rows + 1, dtype=records.EVENT)
    _call_kernel(lambda: _run_recorded(run.params, out, events, plate_of(run.params)))
    _raise_if_stopped(out)
    status = STATUSES[int(out[0]["status"])]
    if status != "ok":
        raise SimulationBudgetError(_budget_message(status, gamma, eps, nu_c,
                                                    f"max_events_per_period="
                                                    f"{max_events_per_period}"))
    n_rec = int(out[0]["n_recorded"])
    if n_rec > max_rows:
        raise ValueError(f"impacts: the run's window holds more than max_rows={max_rows} "
                         "events (collisions, releases, renewals); raise max_rows or lower "
                         "n_periods")
    ev = events[:n_rec]
    kinds = ev["kind"]
    hit = (kinds == records.KIND_COLLISION) | (kinds == records.KIND_STICK)
    renewals = np.cumsum(kinds == records.KIND_RENEWAL)[hit]
    renewed = np.diff(np.concatenate([[0], renewals])) > 0
    phase = ev["phase"][hit]
    plate = run.model.plate
    velocity = -np.sin(phase) if plate.is_sinusoid else np.asarray(plate.dz(phase), float)
    return pd.DataFrame({
        "time": ev["time"][hit], "phase": phase, "plate_velocity": velocity,
        "v_before": ev["v_before"][hit], "v_after": ev["v_after"][hit], "renewed": renewed,
        "stuck": kinds[hit] == records.KIND_STICK,
    })


def repeat_since(events, since, tolerance=records.PERIOD_TOL, release_noise=0.0):
    """The simulator's label of the end of a run (``attractors.classify``: a periodic orbit, a
    sticking cycle, or chaotic where no repeat is found), taken over the events that a run
    recorded from elapsed time ``since`` (1/omega) on: the last ``records.HIST_LEN`` of its
    collisions, sticks and releases there, each repeat to ``tolerance`` (rad; the run's own,
    ``records.PERIOD_TOL``, by default). A run's own label looks at its last events whatever
    came before them; this one leaves out a transient that the run's window holds.
    ``events``: the table of ``simulate(..., record_events=...)``; ``release_noise``: the run's
    (a noisy release widens the tolerance of a repeat as in the run).

    Returns (attractor, period): the label and the orbit's plate periods (0 if chaotic)."""
    from .attractors import classify

    codes = {name: code for code, name in EVENTS.items()}
    late = events[(events["time"] >= since) & (events["event"] != "renewal")]
    late = late.iloc[-records.HIST_LEN:]
    kind = np.array([codes[str(e)] for e in late["event"]], dtype=np.int64)
    theta = np.ascontiguousarray(late["phase"].to_numpy(np.float64))
    t = np.ascontiguousarray(late["time"].to_numpy(np.float64))
    attractor, period, _, _ = classify(False, theta, t, kind, len(kind), float(release_noise),
                                       0.0, float(tolerance))
    return ATTRACTORS[int(attractor)], int(period)


def _events_frame(ev):
    """The DataFrame of an array of EVENT records (see ``trajectory``)."""
    import pandas as pd

    kinds = ev["kind"]
    return pd.DataFrame(
        {
            "time": ev["time"],
            "phase": ev["phase"],
            "v_before": ev["v_before"],
            "v_after": ev["v_after"],
            "event": pd.Categorical([EVENTS[int(k)] for k in kinds],
                                    categories=list(EVENTS.values())),
            "stuck": kinds == records.KIND_STICK,
        }
    )
