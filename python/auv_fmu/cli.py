"""The command line: `auv-fmu SUBCOMMAND [options]` or `python -m auv_fmu SUBCOMMAND [options]`.
Each subcommand is a module's main(argv); `auv-fmu SUBCOMMAND --help` shows its options."""

import importlib
import sys

COMMANDS = {
    "case-study": ("case_study", "the paper's case study: closed-loop dive to 50 m, CSV, figures, summary"),
    "doublet": ("doublet", "the plant's open-loop response to a depth-plane doublet"),
    "mission": ("mission", "mission profile: depth commands 50, 20, 80 m over 180 s, both vehicles, CSV, figure"),
    "monte-carlo": ("monte_carlo", "Monte Carlo robustness study on Dask (random vehicles)"),
    "check": ("check", "co-simulation check of any plant and controller FMU (CI, JUnit XML)"),
    "bench-cosim": ("bench_cosim", "wall time per step of the closed loop through the master"),
}


def usage():
    lines = ["usage: auv-fmu SUBCOMMAND [options]   (or python -m auv_fmu SUBCOMMAND ...)", "", "subcommands:"]
    lines += [f"  {name:<12} {text}" for name, (_, text) in COMMANDS.items()]
    lines += ["", "auv-fmu SUBCOMMAND --help shows the options of one."]
    return "\n".join(lines)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"auv-fmu: unknown subcommand {name!r}\n\n{usage()}", file=sys.stderr)
        return 2
    module = importlib.import_module(f"auv_fmu.{COMMANDS[name][0]}")
    return module.main(rest, prog=f"auv-fmu {name}")
