"""The synthetic experiment of a variant of the config, in one call: generate the ramp,
analyse its recordings, score them, exactly as the workflow's experiment rules do for the
default (``generate.run_ramp``, ``analyse.run_analysis``, ``score.run_scoring``), with the
intermediate files under a directory of the variant's own, so that nothing of the default is
overwritten or reused.
"""

from __future__ import annotations

from .analyse import run_analysis
from .generate import recording_paths, run_ramp
from .score import run_scoring


def run_variant(*, config, directory, release_noise, events_out, energy_out, thresholds_out,
                provenance=None):
    """Run the ``experiment`` config section ``config`` (a variant) end to end: recordings,
    manifest, truth and analysis under ``directory``; the tables to ``events_out``,
    ``energy_out`` and ``thresholds_out``. Returns the paths of the truth (collisions,
    settings), for the figures."""
    truth = (f"{directory}/truth/collisions.parquet", f"{directory}/truth/settings.parquet")
    manifest = f"{directory}/recordings.csv"
    run_ramp(config=config, recordings=recording_paths(config, directory), manifest=manifest,
             truth_collisions=truth[0], truth_settings=truth[1], release_noise=release_noise)
    events = f"{directory}/analysis/events.parquet"
    settings = f"{directory}/analysis/settings.parquet"
    run_analysis(manifest=manifest, params=config["detect"], eps=config["eps"], g=config["g"],
                 events=events, settings=settings, seed=config["seed"],
                 injections=f"{directory}/analysis/injections.parquet")
    run_scoring(events=events, settings=settings, truth_collisions=truth[0],
                truth_settings=truth[1], params=config["detect"],
                gain=config["sensor"]["gain"], g=config["g"], events_out=events_out,
                energy_out=energy_out, thresholds_out=thresholds_out, provenance=provenance)
    return truth
