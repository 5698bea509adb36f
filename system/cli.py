"""Command line of the co-simulation master.

    python -m system run NAME [--stop-time T] [--step H] [--algorithm jacobi|gauss-seidel]
                              [--out DIR] [--set inst.var=value ...] [--case N]
    python -m system validate          # fmpy's validate_fmu on every FMU in fmus/
    python -m system list              # the systems in system/systems/
    python -m system export NAME --ssp FILE.ssp
    python -m system campaign NAME --runs N [--seed S] [--vary INST.PARAM=DIST ...] [--scheduler ADDRESS]
                                   [--workers K] [--serial] [--out DIR] [--stop-time T] [--step H]

NAME is a system of system/systems/ or the path of a .toml, .ssd or .ssp
file. Expected errors (bad description, wiring, FMU fault) print one message
naming the culprit and exit non-zero, without a traceback: 2 for a bad
description or wiring, 3 for an FMU fault, 130 for Ctrl-C, 1 for validation
problems.
"""
import argparse
import json
import logging
import sys
from pathlib import Path

import system
from system import scenarios
from system.algorithms import ALGORITHMS
from system.description import FMU_FOLDER, parse_value
from system.errors import DescriptionError, FmuFault, Interrupted, WiringError


def build_parser():
    parser = argparse.ArgumentParser(prog="python -m system", description="FMI 2.0 co-simulation master")
    parser.add_argument("-v", "--verbose", action="store_true", help="show FMU log messages (INFO)")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a system")
    run.add_argument("name", help="system name or .toml/.ssd/.ssp path")
    run.add_argument("--stop-time", type=float)
    run.add_argument("--step", type=float, help="base communication step")
    run.add_argument("--algorithm", choices=sorted(ALGORITHMS))
    run.add_argument("--out", type=Path, help="output folder (default: out/NAME)")
    run.add_argument("--set", action="append", default=[], metavar="INST.VAR=VALUE", help="bind a parameter")
    run.add_argument("--case", help="scenario variant (see the system's scenario module)")
    commands.add_parser("validate", help="validate every FMU in fmus/")
    commands.add_parser("list", help="list the systems")
    export = commands.add_parser("export", help="export a system as SSP")
    export.add_argument("name")
    export.add_argument("--ssp", type=Path, required=True, help="archive to write")
    campaign = commands.add_parser("campaign", help="many runs with perturbed parameters, on Dask")
    campaign.add_argument("name", help="system name or .toml/.ssd/.ssp path")
    campaign.add_argument("--runs", type=int, required=True)
    campaign.add_argument("--seed", type=int, default=0)
    campaign.add_argument("--vary", action="append", default=[], metavar="INST.PARAM=DIST",
                          help="e.g. plant.base.mass=normal(100,5), controller.*.mass=scale(uniform(0.9,1.1))")
    campaign.add_argument("--scheduler", help="address of an existing Dask scheduler (default: a local cluster)")
    campaign.add_argument("--workers", type=int, default=2, help="worker processes of the local cluster")
    campaign.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    campaign.add_argument("--out", type=Path, help="output folder (default: out/NAME-campaign)")
    campaign.add_argument("--stop-time", type=float)
    campaign.add_argument("--step", type=float, help="base communication step")
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s")
    try:
        commands = {"run": cmd_run, "validate": cmd_validate, "list": cmd_list, "export": cmd_export,
                    "campaign": cmd_campaign}
        return commands[args.command](args)
    except (DescriptionError, WiringError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except Interrupted as err:
        print(f"{err}; results kept", file=sys.stderr)
        return 130
    except FmuFault as err:
        print(f"FMU fault: {err}", file=sys.stderr)
        out = getattr(getattr(err, "result", None), "out_dir", None)
        if out is not None:
            print(f"results up to t={err.time:.9g} kept in {out}", file=sys.stderr)
        return 3


def cmd_run(args):
    description = system.load_system(args.name)
    overrides = {"stop_time": args.stop_time, "step": args.step, "algorithm": args.algorithm}
    if args.case is not None:
        variant = scenarios.variant(description.scenario, args.case)
        description = description.with_overrides(variant.get("parameters", {}))
        for key in ("stop_time", "step", "algorithm"):
            overrides[key] = overrides[key] if overrides[key] is not None else variant.get(key)
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep:
            raise DescriptionError(f"--set {item!r}: expected INST.VAR=VALUE")
        description.set_parameter(name.strip(), parse_value(value))
    out = args.out or Path("out") / (description.name + (f"-case{args.case}" if args.case else ""))
    result = system.run(description, out_dir=out, progress=True, **overrides)
    s = result.summary
    print(f"{description.name}: {s['status']}, {s['steps']} steps to t={s['end_time']:.9g} "
          f"in {s['wall_time']:.3f} s (real-time factor {s['real_time_factor']:.3g}); results in {out}")
    if "metrics" in s:
        print(json.dumps(s["metrics"], indent=2, default=str))
    return 0


def cmd_validate(args):
    from fmpy.validation import validate_fmu
    paths = sorted(FMU_FOLDER.glob("*.fmu"))
    if not paths:
        print(f"no FMUs in {FMU_FOLDER}")
        return 0
    failed = 0
    for path in paths:
        problems = validate_fmu(str(path))
        failed += bool(problems)
        print(f"{path.name}: {'ok' if not problems else f'{len(problems)} problem(s)'}")
        for problem in problems:
            print(f"  - {problem}")
    return 1 if failed else 0


def cmd_list(args):
    for name in system.list_systems():
        try:
            description = system.load_system(name)
            detail = f"{len(description.elements)} instances, stop {description.defaultExperiment.stopTime:g} s"
        except DescriptionError as err:
            detail = f"unreadable: {err}"
        print(f"{name:20s} {detail}")
    return 0


def cmd_export(args):
    from system.ssp_export import export_ssp
    description = system.load_system(args.name)
    path = export_ssp(description, args.ssp)
    print(f"wrote {path} ({len(description.elements)} components)")
    return 0


def cmd_campaign(args):
    from system.campaign import campaign
    if not args.verbose:   # the Dask client logs every connection at INFO
        logging.getLogger("distributed").setLevel(logging.WARNING)
    if args.runs < 1:
        raise DescriptionError(f"--runs must be >= 1, got {args.runs}")
    description = system.load_system(args.name)
    out = args.out or Path("out") / f"{description.name}-campaign"
    table = campaign(description, args.runs, args.vary, seed=args.seed, client=args.scheduler, workers=args.workers,
                     serial=args.serial, stop_time=args.stop_time, step=args.step, out_dir=out, progress=True)
    failed = sum(row["status"] != "ok" for row in table.rows)
    state = "interrupted: " if table.interrupted else ""
    print(f"{description.name} campaign: {state}{len(table.rows)} of {args.runs} runs done, {failed} failed; "
          f"table and plots in {out}")
    return 130 if table.interrupted else 0
