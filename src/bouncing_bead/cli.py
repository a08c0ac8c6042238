"""The command line, for users who do not write Python: ``bouncing-bead`` (or
``python -m bouncing_bead``).

* ``bouncing-bead simulate --gamma 2 --eps 0.88``: one run of ``bouncing_bead.simulate``; prints
  its observables as aligned ``key value`` lines, or one JSON object with ``--json``.
* ``bouncing-bead impacts --gamma 2.5 --eps 0.6 --nu-c 1000 --out impacts.parquet``: every
  collision of one run after its transient (``bouncing_bead.impacts``), one row each.
* ``bouncing-bead analyse RECORDING --nu 60 --gamma 1.2 --mass 0.004``: the analysis of one
  recording (CSV or Parquet with columns ``time_s`` and ``signal``) as the workflow does it
  (``experiment.analyse.analyse_recording``): collision detection, energies by Eq. (5) and with
  the plate position, the locked mode.

Errors: argparse's own for malformed options; a ValueError of the package (a parameter out of
range, an unreadable recording) is printed as ``bouncing-bead: error: <message>`` with exit
status 2, without a traceback. A simulation that hits its event budget exits with status 1.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from . import defaults

PROG = "bouncing-bead"

DETECT_DEFAULTS = defaults.detect()
"""Detection parameters of ``analyse``: the defaults of the config's ``experiment.detect``
section, read from workflow/schemas/experiment.schema.yaml (``bouncing_bead.defaults``).
``--detect KEY=VALUE`` overrides one."""

SIM = defaults.simulation()
"""The defaults of ``simulate``: the config schema's ``simulation`` block, as the API's."""

INTEGER_DETECT_KEYS = ("n_harmonics", "inject_pulses", "pulse_polarity", "law_min_impacts",
                       "rail_min_samples")
"""Detection parameters that the schema types as integers."""

WORD_DETECT_VALUES = {"n_harmonics": {"auto": "auto"}, "pulse_polarity": {"auto": "auto"},
                      "template_frequency": {"null": None, "calibrate": None},
                      "template_decay": {"null": None, "calibrate": None}}
"""The words a detection parameter also takes (``--detect n_harmonics=auto``,
``--detect template_frequency=null``: calibrated from the recording)."""

SIMULATE_SHOWN = ("mean_H", "sem_H", "attractor", "period", "n_collisions", "stuck_fraction",
                  "n_sticks", "cycle_events", "cycle_periods", "periods_averaged", "status")
"""The observables that ``simulate`` prints as text (``--json`` gives them all)."""

SIMULATE_INPUTS = ("gamma", "eps", "nu_c", "n_periods", "n_transient", "seed", "cutoff",
                   "release_noise", "eps_noise", "extrapolate_cycles", "target_rel_se",
                   "max_periods", "plate_harmonics", "restitution", "restitution_b",
                   "gamma_peak", "initial_phase", "initial_h", "initial_v")
"""The inputs that ``simulate`` echoes as text before its observables."""

UNITS = {
    "gamma": "= A omega^2 / g", "target_rel_se": "nan: fixed length",
    "max_periods": "plate periods; nan: fixed length", "nu_c": "events per plate period",
    "n_periods": "plate periods",
    "n_transient": "plate periods", "cutoff": "1/omega", "release_noise": "rad",
    "initial_phase": "rad", "initial_h": "A", "initial_v": "A omega", "mean_H": "A",
    "sem_H": "A", "n_collisions": "in the window", "stuck_fraction": "of the window",
    "period": "plate periods", "cycle_periods": "plate periods",
    "periods_averaged": "plate periods", "plate_harmonics": "[k, amplitude (A), phase (rad)]",
    "restitution_b": "b of the viscoelastic law, dimensionless; 0: constant eps",
    "gamma_peak": "true peak acceleration / g",
}
"""Units (or what a count counts) of the fields ``simulate`` prints as text."""

ANALYSE_SHOWN = ("file", "sampling_rate", "duration_s", "n_detected", "noise_sigma",
                 "threshold", "mean_E_eq5_u", "mean_E_plate_u", "mean_E_eq5", "mean_E_plate",
                 "locked_k", "locked_fraction", "E_k_u", "ring_frequency", "ring_decay",
                 "calibration", "pulse_polarity", "n_harmonics", "detection_efficiency",
                 "false_rate", "n_spurious", "n_clipped_pulses", "eps_fit", "lost_fraction",
                 "mean_E_eq5_corrected_u", "quality")
"""The fields of a recording's analysis that ``analyse`` prints as text."""

MASS_FIELDS = ("mass", "energy_unit", "mean_E_eq5", "mean_E_plate", "mean_E_eq5_corrected")
"""Fields that depend on the bead's mass: unknown (null) when no mass is given."""

SIMULATE_OPTIONS = {
    "max_rows": "--max-rows", "gamma": "--gamma", "eps": "--eps", "nu_c": "--nu-c",
    "n_periods": "--periods",
    "n_transient": "--transient", "seed": "--seed", "cutoff": "--cutoff", "h0": "--h0",
    "v0": "--v0", "phase0": "--phase0", "release_noise": "--release-noise",
    "eps_noise": "--eps-noise", "target_rel_se": "--target-rel-se",
    "max_periods": "--max-periods", "max_events_per_period": "--max-events-per-period",
    "plate_harmonics": "--harmonic", "restitution": "--restitution", "nu": "--nu", "g": "--g",
}
"""The option of each ``simulate`` keyword, to name it in the package's error messages."""


# ------------------------------------------------------------------------------------------
# Option types
# ------------------------------------------------------------------------------------------
def _harmonic(text):
    """K,A,PHI of --harmonic: (int, float, float)."""
    parts = text.split(",")
    try:
        if len(parts) != 3:
            raise ValueError
        return (int(parts[0]), float(parts[1]), float(parts[2]))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected K,A,PHI (an integer order >= 2, an "
                                         f"amplitude and a phase), got {text!r}") from None


def _whole(minimum):
    def parse(text):
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and x.is_integer() and x >= minimum):
            raise argparse.ArgumentTypeError(f"must be a whole number >= {minimum}, got {text!r}")
        return int(x)

    parse.__name__ = "whole number"
    return parse


def _real(low=-math.inf, high=math.inf, low_open=False, high_open=False):
    lo = f"{'(' if low_open else '['}{low:g}"
    hi = f"{high:g}{')' if high_open else ']'}"
    allowed = f"a number in {lo}, {hi}"
    if math.isinf(high):
        allowed = f"a number {'>' if low_open else '>='} {low:g}"

    def parse(text):
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}") from None
        ok = (math.isfinite(x) and (x > low if low_open else x >= low)
              and (x < high if high_open else x <= high))
        if not ok:
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}")
        return x

    parse.__name__ = "number"
    return parse


_positive = _real(0.0, low_open=True)


def _default_text(v):
    return "null" if v is None else (v if isinstance(v, str) else f"{v:g}")


def _detect_setting(text):
    key, sep, value = text.partition("=")
    key = key.strip().replace("-", "_")
    if not sep or key not in DETECT_DEFAULTS:
        raise argparse.ArgumentTypeError(
            f"expected KEY=VALUE with KEY one of {', '.join(DETECT_DEFAULTS)}; got {text!r}")
    words = WORD_DETECT_VALUES.get(key, {})
    if value.strip().lower() in words:
        return key, words[value.strip().lower()]
    try:
        x = float(value)
    except ValueError:
        allowed = f" or one of {', '.join(words)}" if words else ""
        raise argparse.ArgumentTypeError(f"{key}: not a number{allowed}: {value!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{key}: must be finite, got {value!r}")
    if key in INTEGER_DETECT_KEYS:
        if not x.is_integer():
            raise argparse.ArgumentTypeError(f"{key}: must be a whole number, got {value!r}")
        x = int(x)
    return key, x


# ------------------------------------------------------------------------------------------
# The parser
# ------------------------------------------------------------------------------------------
def _run_options(parser, periods_help):
    """The options of one run of the model that ``simulate`` and ``impacts`` share."""
    parser.add_argument("--gamma", type=_positive, required=True,
                        help="dimensionless peak plate acceleration Gamma = A omega^2 / g (> 0)")
    parser.add_argument("--eps", type=_real(0.0, 1.0, high_open=True), required=True,
                        help="restitution coefficient of the bead-plate collisions, in [0, 1)")
    parser.add_argument("--periods", type=_whole(1), default=defaults.N_PERIODS, metavar="N",
                        help=periods_help)
    parser.add_argument("--transient", type=_whole(0), default=SIM["n_transient"], metavar="N",
                        help="plate periods simulated first and discarded (default: "
                        "%(default)s)")
    parser.add_argument("--nu-c", type=_real(0.0), default=0.0, metavar="X",
                        help="bead-bead collisions per plate period, nu_c/nu (default: 0)")
    parser.add_argument("--seed", type=_whole(0), default=0, metavar="S",
                        help="seed of the initial state and of the random events (default: 0)")
    parser.add_argument("--cutoff", type=_positive, default=SIM["cutoff"], metavar="X",
                        help="sticking cutoff on the time between bounces, units 1/omega "
                        "(default: %(default)g, the paper's)")
    parser.add_argument("--release-noise", type=_real(0.0, 1.0), default=SIM["release_noise"],
                        metavar="X",
                        help="regularised release: delay each release of a stuck bead by a "
                        "phase uniform in [0, X] rad, X in [0, 1] (default: %(default)g, as the "
                        "workflow; 0 is the paper's deterministic release)")
    parser.add_argument("--eps-noise", type=_real(0.0, 0.1), default=SIM["eps_noise"],
                        metavar="X", help="each impact's eps uniform in eps +- X, X in "
                        "[0, 0.1] (default: %(default)g)")
    parser.add_argument("--max-events-per-period", type=_real(1.0),
                        default=SIM["max_events_per_period"], metavar="X",
                        help="event budget per simulated period (default: %(default)g)")
    model = parser.add_argument_group(
        "model", "the plate's motion and the impact law (default: the paper's sinusoid and "
        "constant eps, as the workflow's simulation.plate_harmonics and .restitution)")
    model.add_argument("--harmonic", type=_harmonic, action="append", default=[],
                       metavar="K,A,PHI", dest="plate_harmonics",
                       help="a plate harmonic: order K >= 2, displacement A relative to the "
                       "fundamental's, phase PHI (rad); repeat for several")
    model.add_argument("--restitution", choices=["constant", "viscoelastic"],
                       default=SIM["restitution"]["law"],
                       help="impact law (default: %(default)s); viscoelastic: eps(u) of "
                       "viscoelastic spheres, anchored at eps(u_ref) = --eps")
    model.add_argument("--u-ref", type=_positive, metavar="M_PER_S",
                       help="reference impact speed (m/s) of the viscoelastic law (default: the "
                       "period-1 impact speed of the sinusoid)")
    model.add_argument("--nu", type=_positive, default=SIM["nu"], metavar="HZ",
                       help="drive frequency (Hz), required with --restitution viscoelastic")
    model.add_argument("--g", type=_positive, default=SIM["g"], metavar="M_PER_S2",
                       help="gravity (m/s^2, default: %(default)g)")
    start = parser.add_argument_group(
        "initial state", "missing values are drawn from the seed (phase uniform, height "
        "uniform in [1, 10] A, at rest)")
    start.add_argument("--h0", type=_real(), metavar="H", help="initial height (units of A)")
    start.add_argument("--v0", type=_real(), metavar="V",
                       help="initial velocity (units of A omega)")
    start.add_argument("--phase0", type=_real(), metavar="PHI",
                       help="initial plate phase (radians)")


def _model_options(args):
    """The model's keywords of ``simulate`` and ``impacts`` from the parsed options."""
    if args.u_ref is not None and args.restitution != "viscoelastic":
        raise CommandError("argument --u-ref: only with --restitution viscoelastic", 2)
    return dict(plate_harmonics=args.plate_harmonics,
                restitution={"law": args.restitution} if args.u_ref is None else
                {"law": args.restitution, "u_ref": args.u_ref}, nu=args.nu, g=args.g)


def _package_error(err):
    """A ValueError of the package as a CommandError naming the option it is about."""
    msg = str(err)
    option = SIMULATE_OPTIONS.get(msg.split(" ", 1)[0])
    return CommandError(f"{option}: {msg}" if option else msg, 2)


def build_parser():
    from . import __version__

    parser = argparse.ArgumentParser(
        prog=PROG,
        description="A single bead bouncing on a vibrating plate: the reproduction of "
        "Geminard & Laroche, Phys. Rev. E 68, 031305 (2003). Simulate one run of the model, or "
        "analyse one impact-sensor recording.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sim = sub.add_parser(
        "simulate", help="simulate the bead at one (Gamma, eps) and print its observables",
        description="Event-driven simulation of the bead (bouncing_bead.simulate): time "
        "averages over --periods plate periods after --transient ones. Units: heights in A, "
        "velocities in A omega, energies H_b = Gamma v^2/2 + h in A, phases in radians.",
    )
    _run_options(sim, "plate periods averaged over (default: %(default)s; the paper: 1e5)")
    sim.add_argument("--extrapolate-cycles", action=argparse.BooleanOptionalAction,
                     default=SIM["extrapolate_cycles"],
                     help="on an exact cycle, measure one cycle and add its average for the "
                     "rest (default: %(default)s)")
    sim.add_argument("--target-rel-se", type=_real(0.0, 1.0, True, True), metavar="X",
                     help="adaptive length: go on past --periods until sem_H/mean_H <= X "
                     "(needs --max-periods)")
    sim.add_argument("--max-periods", type=_whole(1), metavar="N",
                     help="cap of the adaptive length")
    sim.add_argument("--allow-incomplete", action="store_true",
                     help="report a run that hit its event budget instead of failing")
    sim.add_argument("--json", action="store_true",
                     help="print one JSON object: the inputs and every observable")
    sim.set_defaults(func=run_simulate)

    imp = sub.add_parser(
        "impacts", help="every bead-plate collision of one run, after its transient, to a "
        "parquet file",
        description="The collisions of one run of the model after its transient "
        "(bouncing_bead.impacts), one row each: time (1/omega), phase (plate phase, plate at "
        "z = cos(phase)), plate_velocity and the bead's v_before, v_after (units of A omega), "
        "renewed (a bead-bead event since the previous impact), stuck. The file's metadata "
        "holds the run's inputs.",
    )
    _run_options(imp, "plate periods whose collisions are written (default: %(default)s)")
    imp.add_argument("--out", required=True, metavar="FILE.parquet",
                     help="the parquet file to write (atomically; refused if it exists, "
                     "unless --force)")
    imp.add_argument("--force", action="store_true", help="overwrite --out")
    imp.add_argument("--max-rows", type=_whole(1), default=defaults.MAX_ROWS, metavar="N",
                     help="bound on the events (collisions, releases, renewals) recorded, "
                     "40 bytes each (default: %(default)s); a run with more fails, naming it")
    imp.set_defaults(func=run_impacts)

    ana = sub.add_parser(
        "analyse", aliases=["analyze"],
        help="detect the collisions in one recording and compute the energies",
        description="Analyse one impact-sensor recording (CSV or Parquet with columns time_s "
        "(s, uniformly sampled) and signal (V)) as the workflow does: remove the vibration "
        "pickup, detect the collision pulses with a matched filter, compute the energies of "
        "the flights by Eq. (5) and with the plate position, and the mode the bead is locked "
        "on. Energies with the suffix _u are in units of m g^2 / omega^2 and need no mass; "
        "those in J need --mass, or --diameter and --density.",
    )
    ana.add_argument("recording", metavar="RECORDING", help="the recording (.csv or .parquet)")
    ana.add_argument("--nu", type=_positive, required=True, help="drive frequency (Hz, > 0)")
    ana.add_argument("--gamma", type=_real(0.0), required=True,
                     help="peak acceleration Gamma of the setting (>= 0)")
    ana.add_argument("--mass", type=_positive, metavar="KG", help="bead mass (kg)")
    ana.add_argument("--diameter", type=_positive, metavar="M", help="bead diameter (m)")
    ana.add_argument("--density", type=_positive, metavar="KG_M3", help="bead density (kg/m^3)")
    ana.add_argument("--eps", type=_real(0.0, 1.0, high_open=True), default=0.88,
                     help="restitution coefficient, for E_k of Eq. (6) and the impact law of "
                     "the lost-collision test (default: 0.88)")
    ana.add_argument("--g", type=_positive, default=None, metavar="G",
                     help="acceleration of gravity (m/s^2, default: 9.81)")
    ana.add_argument("--detect", type=_detect_setting, action="append", default=[],
                     metavar="KEY=VALUE",
                     help="override a detection parameter (repeatable); keys and defaults: "
                     + ", ".join(f"{k}={_default_text(v)}" for k, v in DETECT_DEFAULTS.items()))
    ana.add_argument("--seed", type=_whole(0), default=2003,
                     help="seed of the injected pulses that measure the detection efficiency "
                     "(default: 2003, the config's experiment.seed)")
    ana.add_argument("--events", metavar="PATH",
                     help="also write the detected collisions and their flights (.csv or "
                     ".parquet)")
    ana.add_argument("--json", action="store_true",
                     help="print one JSON object: every field of the analysis")
    ana.set_defaults(func=run_analyse)

    chk = sub.add_parser(
        "check-config", help="check a workflow config file before running it",
        description="Check a config file as the workflow does before any job: YAML syntax "
        "(naming the line and column), the schemas, and the checks across keys. Run it in the "
        "repository (it reads workflow/schemas/); prints 'ok' or the error.",
    )
    chk.add_argument("config", metavar="CONFIG", help="the YAML file given to --configfile")
    chk.add_argument("--schemas", default="workflow/schemas", metavar="DIR",
                     help="the directory of the schemas (default: workflow/schemas)")
    chk.set_defaults(func=run_check_config)
    return parser


# ------------------------------------------------------------------------------------------
# Output
# ------------------------------------------------------------------------------------------
def _plain(x):
    """A JSON-ready Python value: numpy scalars unwrapped, NaN and infinities as None."""
    if hasattr(x, "item"):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _text(x):
    if x is None:
        return "nan"
    if isinstance(x, float):
        return repr(x)  # the shortest string that reads back as the same double
    return str(x)


def _rounded(x):
    if isinstance(x, float):
        return "nan" if not math.isfinite(x) else f"{x:.6g}"
    return _text(x)


def emit(record, keys, as_json, out=None, units=None, sections=None):
    """Print ``record`` (a dict): one JSON object of all of it, or ``keys`` as aligned lines.

    With ``units`` (field -> unit), the text has numbers rounded to 6 significant digits and
    each line ends with the field's unit; ``sections`` ([(title, keys)]) prints titled groups
    of lines instead of ``keys``. JSON keeps every digit."""
    out = out or sys.stdout
    plain = {k: _plain(v) for k, v in record.items()}
    if as_json:
        out.write(json.dumps(plain, allow_nan=False) + "\n")
        return
    groups = sections or [(None, keys)]
    width = max(len(k) for _, ks in groups for k in ks)
    for title, ks in groups:
        if title:
            out.write(f"# {title}\n")
        for k in ks:
            if units is None:
                out.write(f"{k:<{width}}  {_text(plain[k])}\n")
                continue
            unit = f"  ({units[k]})" if k in units else ""
            out.write(f"{k:<{width}}  {_rounded(plain[k])}{unit}".rstrip() + "\n")


# ------------------------------------------------------------------------------------------
# Commands
# ------------------------------------------------------------------------------------------
class CommandError(Exception):
    """A failure to report as ``bouncing-bead: error: <message>`` with an exit status."""

    def __init__(self, message, status):
        super().__init__(message)
        self.status = status


def run_check_config(args):
    from pathlib import Path

    from .pipeline import check_config_file

    if not (Path(args.schemas) / "config.schema.yaml").is_file():
        raise CommandError(f"--schemas: no config.schema.yaml in {args.schemas!r}; run this in "
                           "the repository, or name the directory", 2)
    from .pipeline import config_warnings

    try:
        config = check_config_file(args.config, args.schemas)
    except ValueError as err:
        raise CommandError(str(err), 2) from None
    warnings = config_warnings(config)
    for w in warnings:
        print(f"warning: {w}")
    print(f"{args.config}: ok" + (f", with {len(warnings)} warning(s)" if warnings else ""))


def run_simulate(args):
    from .sim.api import SimulationBudgetError, simulate

    if (args.target_rel_se is None) != (args.max_periods is None):
        raise CommandError("arguments --target-rel-se and --max-periods go together (the "
                           "adaptive length and its cap)", 2)
    kw = dict(n_periods=args.periods, n_transient=args.transient, nu_c=args.nu_c,
              seed=args.seed, cutoff=args.cutoff, h0=args.h0, v0=args.v0, phase0=args.phase0,
              release_noise=args.release_noise, eps_noise=args.eps_noise,
              extrapolate_cycles=args.extrapolate_cycles, target_rel_se=args.target_rel_se,
              max_periods=args.max_periods, max_events_per_period=args.max_events_per_period,
              allow_incomplete=args.allow_incomplete, **_model_options(args))
    try:
        r = simulate(args.gamma, args.eps, **kw)
    except SimulationBudgetError as err:
        raise CommandError(f"{err} (options --max-events-per-period, --cutoff, "
                           "--allow-incomplete)", 1) from None
    except ValueError as err:
        raise _package_error(err) from None
    inputs = dict(gamma=r.gamma, eps=r.eps, nu_c=r.nu_c, n_periods=r.n_periods,
                  n_transient=r.n_transient, seed=r.seed, cutoff=r.cutoff,
                  release_noise=r.release_noise, eps_noise=r.eps_noise,
                  extrapolate_cycles=r.extrapolate_cycles, target_rel_se=r.target_rel_se,
                  max_periods=r.max_periods, plate_harmonics=r.plate_harmonics,
                  restitution=r.restitution, restitution_b=r.restitution_b,
                  gamma_peak=r.gamma_peak, initial_phase=r.initial_state.phase,
                  initial_h=r.initial_state.h, initial_v=r.initial_state.v)
    emit({**inputs, **r.observables}, SIMULATE_SHOWN, args.json, units=UNITS,
         sections=[("inputs", SIMULATE_INPUTS), ("observables", SIMULATE_SHOWN)])


def run_impacts(args):
    from pathlib import Path

    from . import __version__
    from .io import write_parquet
    from .sim.api import SimulationBudgetError, impacts

    out = Path(args.out)
    if out.suffix != ".parquet":
        raise CommandError(f"argument --out: {args.out!r} must end in .parquet", 2)
    if out.exists() and not args.force:
        raise CommandError(f"argument --out: {args.out!r} exists; remove it or pass --force", 2)
    if not out.parent.is_dir():
        raise CommandError(f"argument --out: no directory {str(out.parent)!r}", 2)
    kw = dict(nu_c=args.nu_c, n_periods=args.periods, n_transient=args.transient,
              seed=args.seed, cutoff=args.cutoff, h0=args.h0, v0=args.v0, phase0=args.phase0,
              release_noise=args.release_noise, eps_noise=args.eps_noise,
              max_events_per_period=args.max_events_per_period, max_rows=args.max_rows,
              **_model_options(args))
    try:
        rows = impacts(args.gamma, args.eps, **kw)
    except SimulationBudgetError as err:
        raise CommandError(f"{err} (options --max-events-per-period, --cutoff)", 1) from None
    except ValueError as err:
        if "max_rows=" in str(err):
            raise CommandError(f"--max-rows: {err}", 2) from None
        raise _package_error(err) from None
    made_from = {"bouncing_bead_version": __version__, "command": "impacts",
                 "inputs": json.dumps({"gamma": args.gamma, "eps": args.eps, **kw},
                                      default=str)}
    write_parquet(rows, str(out), made_from)
    print(f"{len(rows)} impacts ({int(rows['renewed'].sum())} after a renewal, "
          f"{int(rows['stuck'].sum())} sticks) -> {out}")


def run_analyse(args):
    from .experiment.analyse import analyse_recording
    from .units import G

    row = {"file": args.recording, "nu": args.nu, "gamma": args.gamma}
    has_mass = True
    if args.mass is not None:
        if args.diameter is not None or args.density is not None:
            raise CommandError("argument --mass: give --mass, or --diameter and --density, "
                               "not both", 2)
        row["mass"] = args.mass
    elif args.diameter is not None or args.density is not None:
        if args.diameter is None or args.density is None:
            raise CommandError("arguments --diameter and --density go together (or give "
                               "--mass)", 2)
        row["diameter"], row["density"] = args.diameter, args.density
    else:
        # without a mass the energies in m g^2/omega^2 (suffix _u) are still known, as they do
        # not depend on it; those in J are reported as unknown
        has_mass = False
        row["mass"] = 1.0
    params = dict(DETECT_DEFAULTS)
    params.update(dict(args.detect))
    g = G if args.g is None else args.g
    try:
        events, setting = analyse_recording(row, 0, params, args.eps, g, seed=args.seed)
    except ValueError as err:
        raise CommandError(str(err), 2) from None
    if not has_mass:
        setting.update({k: math.nan for k in MASS_FIELDS})
        events = events.drop(columns=[c for c in ("E_eq4", "E_plate") if c in events])
    if args.events:
        from .experiment.recordings import write_table

        try:
            write_table(events, args.events)
        except OSError as err:
            raise CommandError(f"argument --events: cannot write {args.events!r}: {err}",
                               2) from None
    setting.pop("step", None)
    setting.pop("direction", None)
    emit(setting, ANALYSE_SHOWN, args.json)


def main(argv=None):
    """Entry point of ``bouncing-bead``; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except CommandError as err:
        sys.stderr.write(f"{PROG}: error: {err}\n")
        return err.status
    except BrokenPipeError:  # e.g. piped into `head`
        return 0
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
