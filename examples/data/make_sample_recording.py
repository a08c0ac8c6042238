"""Write the sample recording of examples/data/ and its ground truth, from the project's own
synthetic generator (the workflow's synthetic experiment, one setting of it):

* ``sample_recording.parquet``: 4 s of an impact sensor at 60 kHz (columns ``time_s``,
  ``signal``), the format a lab's recording has (docs/experiment.md, "Your own recordings");
* ``sample_impacts.csv``: the true impact times (``time_s``, s, the recording's clock) and
  their impulses;
* ``sample_truth.json``: the setting (nu, Gamma, eps, the bead's mass, the seeds) and the true
  time-averaged energy <E> of the bead over the recording.

The setting: the paper's steel bead (D = 10 mm, 7800 kg/m^3) at nu = 60 Hz, Gamma = 2.0,
eps = 0.88 (chaotic motion), settled for 200 plate periods at nu_c = 0
(``bouncing_bead.simulate``, seed 3), then recorded for 4 s
(``experiment.generate.simulate_setting``, the workflow's regularised release 1e-3, seed 3),
through the sensor of config/config.yaml's ``experiment.sensor``
(``experiment.sensor.sensor_signal``, noise seed 2003). The files are committed; this script
is how they were made, and a rerun gives the same files.

Run:  uv run python examples/data/make_sample_recording.py
"""

import json
import shutil
from pathlib import Path

import numpy as np
import yaml

import bouncing_bead as bb
from bouncing_bead.experiment.generate import simulate_setting
from bouncing_bead.experiment.recordings import write_recording
from bouncing_bead.experiment.sensor import sensor_signal
from bouncing_bead.io import RECORDS
from bouncing_bead.units import bead_mass, energy_unit

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SETTING = {"nu": 60.0, "gamma": 2.0, "eps": 0.88, "g": 9.81, "diameter": 0.010,
           "density": 7800.0, "duration_s": 4.0, "settle_periods": 200, "release_noise": 1e-3,
           "simulation_seed": 3, "noise_seed": 2003}


def main():
    s = SETTING
    sensor = yaml.safe_load((ROOT / "config/config.yaml").read_text())["experiment"]["sensor"]
    mass = bead_mass(s["diameter"], s["density"])
    settled = bb.simulate(s["gamma"], s["eps"], n_periods=s["settle_periods"],
                          seed=s["simulation_seed"]).final_state
    impacts, truth, _ = simulate_setting(s["gamma"], s["eps"], s["nu"], s["duration_s"], settled,
                                         mass, g=s["g"], release_noise=s["release_noise"],
                                         seed=s["simulation_seed"])
    t, signal = sensor_signal(impacts["time_s"].to_numpy(), impacts["impulse_Ns"].to_numpy(),
                              s["gamma"], s["nu"], settled.phase, sensor, s["duration_s"],
                              np.random.default_rng(s["noise_seed"]))
    write_recording(t, signal, HERE / "sample_recording.parquet")
    impacts[["time_s", "impulse_Ns", "event"]].to_csv(HERE / "sample_impacts.csv", index=False,
                                                       float_format="%.9g")
    unit = energy_unit(mass, s["nu"], s["g"])
    out = {**s, "mass": mass, "sensor": sensor,
           "n_impacts": int(len(impacts)),
           "n_collisions": int((impacts["event"] == "collision").sum()),
           "attractor": str(truth["attractor"]),
           "true_mean_E": float(truth["true_mean_E"]),
           "true_mean_E_u": float(truth["true_mean_E"] / unit),
           "energy_unit": float(unit)}
    (HERE / "sample_truth.json").write_text(json.dumps(out, indent=2) + "\n")
    # the writer's record of the file (io.RECORDS: the workflow's check of its tables) is no
    # part of the sample
    shutil.rmtree(HERE / RECORDS, ignore_errors=True)
    for name in ("sample_recording.parquet", "sample_impacts.csv", "sample_truth.json"):
        print(f"{HERE / name}: {(HERE / name).stat().st_size} bytes")


if __name__ == "__main__":
    main()
