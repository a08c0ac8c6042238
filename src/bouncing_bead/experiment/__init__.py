"""The paper's experiment (Figs. 2-3): a steel bead on a plate vibrated at nu, its collisions
recorded by an impact sensor, their flight times turned into energies by Eqs. (4) and (5).

Rooms, in the order of the workflow (each imports only those above it, and ``units``):

* ``recordings``: the recording and manifest files, read and checked, and the table writer;
* ``sensor``: the synthetic impact sensor's signal of a setting;
* ``generate``: the synthetic Gamma ramp (``run_ramp``), simulated with ``bouncing_bead.sim``,
  its recordings, manifest and ground truth;
* ``signal``: the detector's signal chain, read in chunks (windows and running baseline, the
  plate's pickup, the matched filter and sub-sample timing, the ``Detector`` of one recording);
* ``calibrate``: the sensor's ringing (frequency, decay) from the recording's own pulses;
* ``detect``: collision times in a recording (threshold, dead time, side-lobe veto, both
  polarities, the wrong-sign false-detection count; the passes, ``detect_in_chunks``);
* ``efficiency``: inject and recover, the detection efficiency measured on the recording;
* ``energy``: Eqs. (4)-(5), the plate-corrected energies (cf. Eq. 6), the locked mode, and the
  flights that hide a missed collision (``lost_impacts``);
* ``consistency``, ``screen``: the screening of every detection (issue 17): the impact law
  with the recording's own restitution and its spurious/missed repairs; the converter's rails
  and clipped pulses, the shape test, and all tests together (``screen_detections``);
* ``analyse``: a manifest's recordings through ``calibrate``, ``detect``, ``efficiency`` and
  ``energy`` (``run_analysis``), with a quality verdict per recording, reading no ground
  truth;
* ``score``: the analysis against the ground truth, the ramp's thresholds (``run_scoring``);
* ``variant``: the whole synthetic chain at once, for a variant of the config
  (``run_variant``: Fig. 3 at the eps that the Fig. 3 thresholds imply).

The physical units (bead mass, amplitude A = Gamma g / omega^2, m g^2 / omega^2) are in
``bouncing_bead.units``.
"""

import importlib

# Each name is imported from its room at first use, not with the package: the Snakefile needs
# only ``generate.recording_paths`` to plan a run, and the detector's rooms import scipy's
# signal, optimize and stats (~1.5 s at every Snakemake start, ``-n`` included).
_HOME = {
    "run_analysis": "analyse",
    "gamma_ramp": "generate",
    "recording_name": "generate",
    "recording_paths": "generate",
    "run_ramp": "generate",
    "read_recording": "recordings",
    "write_manifest": "recordings",
    "run_scoring": "score",
    "run_variant": "variant",
}


def __getattr__(name):
    if name in _HOME:
        value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "gamma_ramp",
    "read_recording",
    "recording_name",
    "recording_paths",
    "run_analysis",
    "run_ramp",
    "run_scoring",
    "run_variant",
    "write_manifest",
]
