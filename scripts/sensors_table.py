"""The README's table of the case study with sensors: the 60 s case study (command 50 m, the
controller's defaults) through the three-FMU loop plant -> sensors -> controller -> plant, for each
sensors parameter set, vehicle (forward-plane, stern-plane) with and without the fin servo, and
master/step (GS 10 ms, GS 50 ms, Jacobi 10 ms); per run max |y_e - 50| over 50-60 s (the true depth),
the std of delta_e over 50-60 s, the fin command rate's p99 and max after 10 s, sign reversals/s
(auv_fmu.metrics.judge_run). Prints a Markdown table.

Usage: .venv/bin/python scripts/sensors_table.py [--sets sensors-typical,sensors-noisy] [--seed N] [--no-servo-runs]
"""

import argparse
import sys

from auv_fmu import metrics as mt
from auv_fmu.defaults import CASE_STUDY_CONTROLLER, CASE_STUDY_PLANT, FIN_SERVO, VEHICLES, Y_CMD
from auv_fmu.master import CONTROLLER_PREFIX, PLANT_PREFIX, closed_loop
from auv_fmu.util import default_controller_fmu, default_plant_fmu, default_sensors_fmu, parameter_set
from auv_fmu.util import sensors_parameters

SCENARIOS = (("GS 10 ms", "gauss-seidel", 0.01), ("GS 50 ms", "gauss-seidel", 0.05), ("Jacobi 10 ms", "jacobi", 0.01))
RECORD = [PLANT_PREFIX + "y_e", PLANT_PREFIX + "theta", CONTROLLER_PREFIX + "delta_e"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sets", default="sensors-typical,sensors-noisy")
    ap.add_argument("--seed", type=int, help="the sensors' seed (default: the FMU's)")
    ap.add_argument("--no-servo-runs", action="store_true", help="also the runs without the fin servo")
    args = ap.parse_args(argv)
    plant, ctrl, sens = default_plant_fmu(), default_controller_fmu(), default_sensors_fmu()
    servo = parameter_set(plant, FIN_SERVO)
    print("| sensors | vehicle | master, h | max \\|y_e − 50\\|, 50-60 s | δ_e std, 50-60 s | fin rate p99 after 10 s "
          "| max fin rate after 10 s | reversals/s, 50-60 s |")
    print("|---|---|---|---|---|---|---|---|")
    for set_name in args.sets.split(","):
        start = dict(sensors_parameters(set_name, sens))
        if args.seed is not None:
            start["seed"] = args.seed
        for vehicle, set_of_vehicle in VEHICLES.items():
            for with_servo in ((True, False) if args.no_servo_runs else (True,)):
                plant_start = dict(CASE_STUDY_PLANT, **parameter_set(plant, set_of_vehicle),
                                   **(servo if with_servo else {}))
                for label, master, step in SCENARIOS:
                    r = closed_loop(plant, ctrl, step=step, master=master, plant_start=plant_start,
                                    controller_start=CASE_STUDY_CONTROLLER, sensors=sens, sensors_start=start,
                                    record=RECORD)
                    f = mt.judge_run(r["time"], r[RECORD[0]], r[RECORD[1]], r[RECORD[2]], Y_CMD)
                    print(f"| {set_name} | {vehicle}{' + servo' if with_servo else ''} | {label} | {f.max_err:.3f} m "
                          f"| {f.delta_e_std_deg:.3f} deg | {f.rate_p99_deg_s:.1f} deg/s | {f.max_rate_deg_s:.0f} deg/s "
                          f"| {f.reversals_per_s:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
