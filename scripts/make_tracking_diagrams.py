#!/usr/bin/python3
"""Writes the tracking suite's diagrams, diagrams/tracking/*.json.

Each is the paper's cascade (its gains and vehicle, 1 kHz holds, RK4 at
1 ms) with a trajectory in place of the set point, rotors limited to 4 N
each through the saturating mixer (so a fast enough trajectory asks for
more than the vehicle has), the rigid-body plant, and the vehicle hovering
at rest at the trajectory's start point at t = 0:

  circle           1 m radius, 10 s per turn, the heading turning once in 40 s
  figure8          the figure-8 (1 m by 0.5 m, 10 s per loop), heading fixed
  min_snap_course  a closed minimum-snap loop through 7 waypoints in 3-D, heading varying
  yaw_spin         the circle with the heading spinning at 1 rev/s
  roll_flip        hovering at 2 m, a full roll flip in 0.6 s at t = 2 s, then recovery

Every trajectory's time_scale flies it faster (diagrams/sweeps/tracking_speed.json
sweeps it). Run it again after editing; the files it writes are committed,
and ctest's tracking_diagrams checks that they are what it writes.

Usage: scripts/make_tracking_diagrams.py [--check]
"""
import json
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "diagrams" / "tracking"

VEHICLE = {
    "mass_kg": 0.665,
    "inertia_kgm2": [[0.005, 0, 0], [0, 0.007, 0], [0, 0, 0.006]],
    "gravity_mps2": 9.81,
    "motor_time_constant_s": 0,
    "rotor_thrust_max_N": 4,
}


def cascade(description, reference, start_p, start_yaw_rad, duration_s, yaw_source="reference"):
    blocks = [reference]
    if yaw_source != "reference":
        blocks.append(yaw_source)
    yaw_from = "reference" if yaw_source == "reference" else yaw_source["name"]
    blocks += [
        {"name": "position_controller", "type": "position_controller",
         "params": {"kp_per_s2": [7, 7, 6], "kv_per_s": [4, 4, 4]}},
        {"name": "attitude_command", "type": "attitude_command",
         "params": {"thrust_mode": "project_z", "tracking_feedforward": True}},
        {"name": "metric", "type": "metric_decomposed_half_angle",
         "params": {"a_yaw": 0.5, "d_yaw": "sin"}},
        {"name": "attitude_controller", "type": "attitude_controller",
         "params": {"kR_per_s2": [120, 120, 30], "kw_per_s": [16, 16, 10],
                    "max_torque_norm_Nm": 50}},
        {"name": "thrust_hold", "type": "zero_order_hold", "params": {"size": 1, "period_s": 0.001}},
        {"name": "torque_hold", "type": "zero_order_hold", "params": {"size": 3, "period_s": 0.001}},
        {"name": "mixer", "type": "mixer", "params": {"mode": "saturated"}},
        {"name": "plant", "type": "rigid_body_quadrotor_plant",
         "params": {"initial_p_W": start_p,
                    "initial_R_WB": {"rpy_deg": [0, 0, round(math.degrees(start_yaw_rad), 12)]}}},
    ]
    return {
        "format": "roterr-diagram",
        "version": 1,
        "description": description + " The paper's cascade, gains and vehicle with rotors "
                       "limited to 4 N each (saturating mixer), 1 kHz holds, metric E by default, "
                       "rigid-body plant hovering at the start point at t = 0; written by "
                       "scripts/make_tracking_diagrams.py.",
        "vehicle": VEHICLE,
        "blocks": blocks,
        "connections": [
            ["reference.p_des_W", "position_controller.p_des_W"],
            ["reference.v_des_W", "position_controller.v_des_W"],
            ["reference.a_ref_W", "position_controller.a_ff_W"],
            ["plant.position_W", "position_controller.position_W"],
            ["plant.velocity_W", "position_controller.velocity_W"],
            ["position_controller.a_des_W", "attitude_command.a_des_W"],
            ["plant.R_WB", "attitude_command.R_WB"],
            [yaw_from + ".yaw_des", "attitude_command.yaw_des"],
            ["reference.j_ref_W", "attitude_command.j_ref_W"],
            ["reference.s_ref_W", "attitude_command.s_ref_W"],
            ["reference.a_ref_W", "attitude_command.a_ref_W"],
            ["plant.R_WB", "metric.R_WB"],
            ["attitude_command.R_WD", "metric.R_WD"],
            ["metric.e_R_B", "attitude_controller.e_R_B"],
            ["plant.w_B", "attitude_controller.w_B"],
            ["attitude_command.w_des_B", "attitude_controller.w_des_B"],
            ["attitude_command.alpha_des_B", "attitude_controller.alpha_des_B"],
            ["attitude_command.thrust_N", "thrust_hold.u"],
            ["attitude_controller.torque_Nm_B", "torque_hold.u"],
            ["thrust_hold.y", "mixer.thrust_N"],
            ["torque_hold.y", "mixer.torque_Nm_B"],
            ["mixer.rotor_thrust_cmd_N", "plant.rotor_thrust_cmd_N"],
        ],
        "simulation": {"duration_s": duration_s, "integrator": "rk4", "step_s": 0.001},
        "log": {
            "period_s": 0.01,
            "signals": [
                "plant.position_W",
                "plant.R_WB",
                "reference.p_des_W",
                "attitude_command.R_WD",
                {"from": "metric.e_R_B", "name": "e_R", "components": ["x", "y", "z"]},
                {"from": "thrust_hold.y", "name": "thrust_N"},
                "plant.rotor_thrust_N",
            ],
        },
    }


# Waypoints of the minimum-snap course: a closed 3-D loop through 7
# points in 14 s (the last is the first), flown again and again.
COURSE_TIMES = [0, 2, 4, 6, 8, 11, 14]
COURSE_POINTS = [[0, 0, 1], [1.5, 0.5, 1.5], [2, 2, 2], [0.5, 2.5, 1.5],
                 [-1, 1.5, 1], [-1, 0, 1.5], [0, 0, 1]]
COURSE_YAWS = [0, 0.5, 1.5, 2.5, 3.0, 1.5, 0]


def diagrams():
    circle = {"name": "reference", "type": "circle_trajectory",
              "params": {"centre_W": [0, 0, 1], "radius_m": 1, "period_s": 10,
                         "heading": "turning", "yaw_rad": 0, "heading_period_s": 40,
                         "time_scale": 1}}
    yield "circle", cascade(
        "A 1 m circle at 1 m height, 10 s per turn, the heading turning once in 40 s "
        "(the decoupled-yaw comparison's circle).", circle, [1, 0, 1], 0, 20)
    eight = {"name": "reference", "type": "lissajous_trajectory",
             "params": {"centre_W": [0, 0, 1], "amplitudes_m": [1, 0.5, 0],
                        "frequencies_hz": [0.1, 0.2, 0], "phases_rad": [0, 0, 0],
                        "heading": "fixed", "yaw_rad": 0, "time_scale": 1}}
    yield "figure8", cascade(
        "A figure-8 through (0, 0, 1) m, 1 m by 0.5 m, 10 s per loop, heading fixed.",
        eight, [0, 0, 1], 0, 20)
    course = {"name": "reference", "type": "polynomial_trajectory",
              "params": {"times_s": COURSE_TIMES,
                         "positions_W": [c for p in COURSE_POINTS for c in p],
                         "yaws_rad": COURSE_YAWS, "interior": "free", "closed": True,
                         "time_scale": 1}}
    yield "min_snap_course", cascade(
        "A closed minimum-snap loop through 7 waypoints in 3-D (up to 2 m high), 14 s a lap "
        "and flown again and again, the heading turning to 3 rad and back.", course,
        COURSE_POINTS[0], 0, 20)
    spin = {"name": "yaw", "type": "yaw_spin",
            "params": {"yaw_rad": 0, "rate_radps": 2 * math.pi, "ramp_s": 1, "time_scale": 1}}
    plain_circle = json.loads(json.dumps(circle))
    plain_circle["params"]["heading"] = "fixed"
    yield "yaw_spin", cascade(
        "The 1 m circle (10 s per turn) with the heading spinning at 1 rev/s (reached "
        "after a 1 s ramp).", plain_circle, [1, 0, 1], 0, 20, yaw_source=spin)
    hover = {"name": "reference", "type": "setpoint_reference",
             "params": {"p_W": [0, 0, 2], "yaw_rad": 0}}
    flip = {"name": "flip", "type": "flip_maneuver",
            "params": {"t_start_s": 2, "duration_s": 0.6, "axis": "roll", "turns": 1,
                       "inverted_thrust_fraction": 0.1}}
    yield "roll_flip", with_flip(cascade(
        "Hovering at 2 m, a full roll flip in 0.6 s from t = 2 s (thrust down to a tenth of "
        "the weight upside down), then position control recovers.", hover, [0, 0, 2], 0, 6),
        flip)


def with_flip(d, flip):
    """The cascade with `flip` between the attitude command and the metric,
    the thrust hold and the attitude controller's feedforward inputs."""
    d["blocks"].insert(3, flip)
    rewired = {"metric.R_WD": "flip.R_WD", "thrust_hold.u": "flip.thrust_N",
               "attitude_controller.w_des_B": "flip.w_des_B",
               "attitude_controller.alpha_des_B": "flip.alpha_des_B"}
    connections = []
    for src, dst in d["connections"]:
        if dst in rewired:
            connections.append([rewired[dst], dst])
        else:
            connections.append([src, dst])
    connections += [
        ["attitude_command.R_WD", "flip.R_WD_in"],
        ["attitude_command.thrust_N", "flip.thrust_in_N"],
        ["attitude_command.w_des_B", "flip.w_des_in_B"],
        ["attitude_command.alpha_des_B", "flip.alpha_des_in_B"],
        ["plant.R_WB", "flip.R_WB"],
        ["reference.yaw_des", "flip.yaw_des"],
    ]
    d["connections"] = connections
    d["log"]["signals"] = [s if s != "attitude_command.R_WD" else "flip.R_WD"
                           for s in d["log"]["signals"]]
    return d


def main():
    check = "--check" in sys.argv[1:]
    stale = []
    OUT.mkdir(parents=True, exist_ok=True)
    for name, d in diagrams():
        text = json.dumps(d, indent=2) + "\n"
        path = OUT / f"{name}.json"
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path.relative_to(ROOT)))
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    if stale:
        print("not what scripts/make_tracking_diagrams.py writes (run it): " + ", ".join(stale))
        sys.exit(1)
    if check:
        print("diagrams/tracking: every file is what scripts/make_tracking_diagrams.py writes")


if __name__ == "__main__":
    main()
