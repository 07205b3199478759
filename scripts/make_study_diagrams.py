#!/usr/bin/python3
"""Writes the realism study's diagrams and sweep files from the paper's.

For each of the paper's three experiments (diagrams/paper/*.json) and each
condition below, writes diagrams/studies/<experiment>_<condition>.json: the
paper's diagram with the condition's blocks wired in or vehicle settings
changed, and diagrams/sweeps/realism/<experiment>_<condition>.json: a sweep
over every metric (and 20 seeds where the condition is random) on the
rigid-body plant. Run it again after editing a paper file; the files it
writes are committed.

  ideal       the paper's own diagram, for comparison
  motors      rotor-speed motors with a 30 ms time constant
  saturation  thrust-to-weight 2.0 and the saturating mixer
  wind        3 m/s wind along +x with turbulence, through rotor drag
  noisy       noisy state estimate, 5 ms from measurement to command
  all         all four together

Usage: scripts/make_study_diagrams.py
"""
import copy
import json
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXPERIMENTS = ["exp1_direction_change", "exp2_yaw_step", "exp3_diagonal"]
METRICS = ["A", "B", "C", "D", "E", "F", "G", "ZYX"]
SEEDS = 20
CONTROLLER_INPUTS = {"position_W", "velocity_W", "R_WB", "w_B"}


def motors(d):
    d["vehicle"]["motor_model"] = "rotor_speed"
    d["vehicle"]["motor_time_constant_s"] = 0.03
    # The paper's vehicle has no rotor limit (its total thrust is clipped
    # at 200 N): 50 N per rotor keeps this condition about the motors'
    # dynamics. Rotor speeds stay >= 0, so no rotor pushes down.
    d["vehicle"]["rotor_thrust_max_N"] = 50
    # The mixer of such a vehicle commands rotor speeds.
    for c in d["connections"]:
        if c == ["mixer.rotor_thrust_cmd_N", "plant.rotor_thrust_cmd_N"]:
            c[:] = ["mixer.rotor_speed_cmd_radps", "plant.rotor_speed_cmd_radps"]
    d["description"] += (" Condition: rotor-speed motors, 30 ms time constant (the mixer "
                         "commands rotor speeds, sqrt(T / k); each speed lags its command; "
                         "thrust k omega^2, between 0 and 50 N).")


def saturation(d):
    d["vehicle"]["thrust_to_weight"] = 2.0
    block(d, "mixer")["params"]["mode"] = "saturated"
    d["description"] += (" Condition: thrust-to-weight 2.0 (each rotor at most 2 m g / 4) "
                         "and the saturating mixer (roll/pitch first, then thrust, then yaw).")


def wind(d):
    d["blocks"].insert(len(d["blocks"]) - 1, {
        "name": "wind", "type": "wind",
        "params": {"mean_W": [3, 0, 0], "turbulence_stddev_mps": [0.75, 0.75, 0.375],
                   "length_scale_m": [50, 50, 10], "seed": 0}})
    d["blocks"].insert(len(d["blocks"]) - 1, {
        "name": "drag", "type": "rotor_drag", "params": {"drag_Ns_per_m_B": [0.3, 0.3, 0.05]}})
    d["connections"] += [["plant.velocity_W", "drag.velocity_W"], ["plant.R_WB", "drag.R_WB"],
                         ["wind.wind_W", "drag.wind_W"],
                         ["drag.force_N_W", "plant.external_force_N_W"]]
    d["description"] += (" Condition: 3 m/s wind along +x with turbulence (0.75, 0.75, "
                         "0.375 m/s, length scales 50, 50, 10 m) acting through rotor drag "
                         "(0.3, 0.3, 0.05 N s/m in the body frame).")


def noisy(d):
    d["blocks"].insert(len(d["blocks"]) - 1, {
        "name": "estimate", "type": "state_estimate",
        "params": {"position_stddev_m": 0.01, "velocity_stddev_mps": 0.02,
                   "attitude_stddev_rad": 0.005, "rate_stddev_radps": 0.01,
                   "period_s": 0.001, "delay_steps": 4, "seed": 0}})
    for c in d["connections"]:
        src, dst = c
        block_name, port = src.split(".")
        if block_name == "plant" and port in CONTROLLER_INPUTS and not dst.startswith("drag."):
            c[0] = "estimate." + port
    d["connections"] += [[f"plant.{p}", f"estimate.{p}"] for p in sorted(CONTROLLER_INPUTS)]
    d["description"] += (" Condition: the controllers see a state estimate with Gaussian "
                         "noise (position 0.01 m, velocity 0.02 m/s, attitude 0.005 rad, body "
                         "rate 0.01 rad/s) sampled at 1 kHz, 5 ms from measurement to the "
                         "motor command (4 samples of delay in the estimate plus the "
                         "controller's hold).")


def everything(d):
    for f in (motors, saturation, wind, noisy):
        f(d)


def ideal(d):
    d["description"] += " Condition: ideal, the paper's own (for comparison)."


CONDITIONS = {"ideal": (ideal, []), "motors": (motors, []), "saturation": (saturation, []),
              "wind": (wind, ["wind.seed"]), "noisy": (noisy, ["estimate.seed"]),
              "all": (everything, ["wind.seed", "estimate.seed"])}


def block(d, name):
    return next(b for b in d["blocks"] if b["name"] == name)


def main():
    studies = ROOT / "diagrams/studies"
    sweeps = ROOT / "diagrams/sweeps/realism"
    studies.mkdir(parents=True, exist_ok=True)
    sweeps.mkdir(parents=True, exist_ok=True)
    for exp in EXPERIMENTS:
        paper = json.loads((ROOT / f"diagrams/paper/{exp}.json").read_text())
        paper["$schema"] = "../../docs/diagram.schema.json"
        for cond, (edit, seed_paths) in CONDITIONS.items():
            d = copy.deepcopy(paper)
            d = {"$schema": d.pop("$schema"), **d}
            edit(d)
            (studies / f"{exp}_{cond}.json").write_text(json.dumps(d, indent=2) + "\n")
            axes = [{"path": "metric.type", "values": METRICS}]
            if seed_paths:
                axes.append({"path": seed_paths if len(seed_paths) > 1 else seed_paths[0],
                             "name": "seed",
                             "values": list(range(SEEDS))})
            sweep = {
                "$schema": "../../../docs/sweep.schema.json",
                "format": "roterr-sweep", "version": 1,
                "description": f"The realism study: {exp} under '{cond}', every metric"
                               + (f", {SEEDS} seeds" if seed_paths else "")
                               + ", rigid-body plant (docs/robustness.md).",
                "base": f"../../studies/{exp}_{cond}.json",
                "set": {"plant.type": "rigid_body_quadrotor_plant"},
                "axes": axes,
                "combine": "product",
            }
            (sweeps / f"{exp}_{cond}.json").write_text(json.dumps(sweep, indent=2) + "\n")
    print(f"wrote {len(EXPERIMENTS) * len(CONDITIONS)} diagrams to {studies} and the sweeps to "
          f"{sweeps}")


if __name__ == "__main__":
    main()
