"""Run in a fresh Python process by test_plant_state.py: restore a serialized FMU state
into a new plant instance and continue the simulation.

Usage: python state_worker.py '<json: unzipdir, state_file, mode, schedule, t_start, t_end, h>'
Prints JSON {"restored": outputs right after setFMUstate, "rows": outputs at t_start and after each step}.
"""

import json
import sys

from fmpy import read_model_description

from auv_fmu import Slave
from fmu_util import outputs, run_loop  # this file's directory is sys.path[0] when it runs as a script


def main():
    args = json.loads(sys.argv[1])
    md = read_model_description(args["unzipdir"], validate=False)
    p = Slave(args["unzipdir"], md, instance_name="restored", role="plant")
    if args["mode"] == "after_init":
        p.initialize()
    elif args["mode"] != "after_instantiate":
        raise SystemExit("unknown mode " + args["mode"])
    with open(args["state_file"], "rb") as f:
        data = f.read()
    state = p.fmu.deSerializeFMUstate(data)
    p.fmu.setFMUstate(state)
    p.fmu.freeFMUstate(state)
    restored = outputs(p)
    schedule = [tuple(x) for x in args["schedule"]]
    _, rows = run_loop(p, schedule, args["t_start"], args["t_end"], args["h"])
    # json writes floats with repr(), which round-trips them exactly
    print(json.dumps({"restored": restored, "rows": rows.tolist()}))
    p.free()


if __name__ == "__main__":
    main()
