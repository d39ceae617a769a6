"""Run in a fresh Python process by test_plant_state.py: restore a serialized FMU state
into a new plant instance and continue the simulation.

Usage: python state_worker.py '<json: unzipdir, state_file, mode, schedule, t_start, t_end, h>'
Prints JSON {"restored": outputs right after setFMUstate, "rows": outputs at t_start and after each step}.
"""

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from fmpy import read_model_description  # noqa: E402

from fmu_util import Plant, run_loop  # noqa: E402


def main():
    args = json.loads(sys.argv[1])
    md = read_model_description(args["unzipdir"], validate=False)
    p = Plant(args["unzipdir"], md, name="restored")
    if args["mode"] == "after_init":
        p.init()
    elif args["mode"] != "after_instantiate":
        raise SystemExit("unknown mode " + args["mode"])
    with open(args["state_file"], "rb") as f:
        data = f.read()
    state = p.fmu.deSerializeFMUstate(data)
    p.fmu.setFMUstate(state)
    p.fmu.freeFMUstate(state)
    restored = p.outputs()
    schedule = [tuple(x) for x in args["schedule"]]
    _, rows = run_loop(p, schedule, args["t_start"], args["t_end"], args["h"])
    # json writes floats with repr(), which round-trips them exactly
    print(json.dumps({"restored": restored, "rows": rows.tolist()}))
    p.free()


if __name__ == "__main__":
    main()
