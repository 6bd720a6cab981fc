"""The ``autovoyage`` command line.

Exit status: 0 on success, 1 on bad input, a failed check, a diverged voyage or an error of
the system (a full disk: one line ``autovoyage: error: ...`` on stderr), 2 on bad usage
(argparse), 130 on SIGINT and 143 on SIGTERM (a voyage writes what was simulated first,
marked ``"interrupted": true``).

Results folders (``--out``) are checked before any work and replaced as a whole when the
run ends (:mod:`autovoyage.outputs`): complete, or absent.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from autovoyage.errors import AutoVoyageError, InputError, NoPathError
from autovoyage.resources import data_dir

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="autovoyage",
        description="Autonomous transit of the CSAD model ship: planning, path generation, "
        "control and simulation through generated C.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    demo = sub.add_parser("demo", help="run the default voyage and write its plots and summary")
    demo.add_argument("--out", type=Path, default=Path("out/demo"), help="results folder")
    demo.add_argument("--backend", choices=("c", "casadi"), default="c")
    _output_options(demo)
    demo.set_defaults(run=_cmd_demo)

    simulate = sub.add_parser("simulate", help="run the voyage of a scenario file")
    simulate.add_argument("scenario", type=Path, metavar="SCENARIO.toml")
    simulate.add_argument("--out", type=Path, default=Path("out/simulate"), help="results folder")
    simulate.add_argument("--backend", choices=("c", "casadi"), default="c",
                          help="generated C (default) or CasADi step by step")  # fmt: skip
    simulate.add_argument("--allocator", choices=("daqp", "osqp"), default=None,
                          help="the allocation's QP solver (default: the scenario's "
                               "[thrusters] solver, else daqp)")  # fmt: skip
    simulate.add_argument("--gains", type=Path, default=None, metavar="GAINS.toml",
                          help="gains file ([backstepping], [pid], [observer] tables)")  # fmt: skip
    _output_options(simulate)
    simulate.set_defaults(run=_cmd_simulate)

    from autovoyage.tuning.command import add_parser as add_tune

    add_tune(sub)  # autovoyage tune

    openwater = sub.add_parser("open-water", help="open-water manoeuvre of CSAD, no controller")
    openwater.add_argument("--out", type=Path, default=Path("out/open-water"))
    openwater.add_argument("--duration", type=float, default=120.0, help="simulated time (s)")
    openwater.add_argument("--backend", choices=("c", "c-step", "casadi"), default="c")
    openwater.set_defaults(run=_cmd_open_water)

    plan = sub.add_parser(
        "plan", help="plan a global route on a GeoJSON map",
        description="Plan a global route. On an RFC 7946 map (lon/lat) --start and --goal are "
        "LON,LAT in degrees; on a map with \"autovoyage:frame\": \"local_ned\" they are "
        "X,Y in metres (north, east).",
    )  # fmt: skip
    # "--start -5,5": a negative pair is a value, not an option (argparse only knows plain
    # negative numbers such as -5 or -.5 as values).
    plan._negative_number_matcher = re.compile(r"^-\d+$|^-\d*\.\d+$|^-[\d.eE+-]*,")
    plan.add_argument("map", type=Path, metavar="MAP.geojson",
                      help="map: RFC 7946 lon/lat, or local NED metres with the frame member")
    plan.add_argument("--start", type=_point_arg, required=True, metavar="X,Y|LON,LAT",
                      help="point of departure p0 (m north, east; or lon, lat in deg)")
    plan.add_argument("--goal", type=_point_arg, required=True, metavar="X,Y|LON,LAT",
                      help="destination pt (m north, east; or lon, lat in deg)")
    plan.add_argument("--clearance", type=float, default=1.0, help="clearance to obstacles (m)")
    plan.add_argument("--out", type=Path, default=Path("out/plan"), help="results folder")
    plan.add_argument("--json", action="store_true", help="also print route.json to stdout")
    plan.set_defaults(run=_cmd_plan)

    from autovoyage.colregs.command import add_parser as add_encounters

    add_encounters(sub)  # autovoyage encounters (issue 13)

    from autovoyage.sweep.command import add_parser as add_sweep

    add_sweep(sub)  # autovoyage sweep (issue 18); Dask is imported only when it runs

    codegen = sub.add_parser(
        "codegen", help="write the C of every symbolic function into generated/"
    )
    codegen.add_argument(
        "--out", type=Path, default=None, help="folder of the generated C (default: generated/)"
    )
    codegen.add_argument(
        "--check", action="store_true",
        help="regenerate into a temporary folder and fail, naming stale files, if --out differs",
    )  # fmt: skip
    codegen.set_defaults(run=_cmd_codegen)
    return parser


def _output_options(p: argparse.ArgumentParser) -> None:
    """The options of a voyage's results: the trajectory's format, plots or none."""
    p.add_argument("--format", choices=("csv", "parquet", "npz"), default="csv",
                   dest="trajectory_format",
                   help="trajectory file: trajectory.csv (default), .parquet (pyarrow) or "
                        ".npz")  # fmt: skip
    p.add_argument("--no-plots", dest="plots", action="store_false",
                   help="write summary.json and the trajectory only (no map.png, "
                        "timeseries.png)")  # fmt: skip
    p.add_argument("--animate", nargs="?", const="gif", choices=("gif", "mp4"), default=None,
                   help="also write animation.gif (default) or animation.mp4 (needs ffmpeg): "
                        "hulls, path, other vessels and the BINN landscape at each decision")


def _point_arg(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y (two numbers), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"expected two finite numbers, got {text!r}")
    return x, y


CLEARANCE_MIN, CLEARANCE_MAX = 1e-6, 1e6  # [m] the clearance `plan` accepts


def _check_backend(plots: bool) -> None:
    """Refuse, before any work, a MPLBACKEND that matplotlib does not know (plots need it)."""
    name = os.environ.get("MPLBACKEND")
    if not plots or not name:
        return
    try:  # matplotlib checks MPLBACKEND when it is imported
        from matplotlib import rcsetup

        rcsetup.validate_backend(name)
    except ValueError:
        raise InputError(f"MPLBACKEND={name!r} is not a matplotlib backend (the plots are "
                         "written with 'Agg'; unset it or set MPLBACKEND=Agg)") from None


def _plan_point(world, point: tuple[float, float], option: str):  # noqa: ANN001, ANN202
    """Return ``point`` in the map's frame: projected from lon/lat on a geographic map."""
    if world.projection is None:
        return point
    lon, lat = point
    if not (-180.0 <= lon <= 180.0 and -90.0 <= lat <= 90.0):
        raise InputError(
            f"`{option}` = {lon:g},{lat:g} is not LON,LAT in degrees; the map is geographic "
            "(RFC 7946)"
        )
    return tuple(world.projection.to_ned([lon, lat]))


def _cmd_plan(args: argparse.Namespace) -> int:
    from autovoyage.planning import GlobalPlanner, load_geojson
    from autovoyage.planning.global_.plot import plot_route

    from autovoyage.outputs import results_folder

    if not (math.isfinite(args.clearance) and CLEARANCE_MIN <= args.clearance <= CLEARANCE_MAX):
        raise InputError(f"`--clearance` must be from {CLEARANCE_MIN:g} to {CLEARANCE_MAX:g} m, "
                         f"got {args.clearance:g}")  # fmt: skip
    if args.start == args.goal:
        raise InputError(f"`--start` and `--goal` are the same point {args.start}")
    _check_backend(True)
    with results_folder(args.out, "plan", owned=("route.json", "route.png")) as folder:
        world = load_geojson(args.map)
        p0 = _plan_point(world, args.start, "--start")
        pt = _plan_point(world, args.goal, "--goal")
        t0 = time.perf_counter()
        planner = GlobalPlanner(world, args.clearance)  # roadmap from the cache if it has it
        route = planner.plan(p0, pt)
        result = route.to_json(world.projection)
        result["plan_time_s"] = time.perf_counter() - t0  # roadmap included
        text = json.dumps(result, indent=2, allow_nan=False)
        (folder.path / "route.json").write_text(text + "\n")
        plot_route(planner, route, folder.path / "route.png")
    if args.json:
        print(json.dumps(result, allow_nan=False))
    else:
        clear = "no land" if result["clearance"] is None else f"{route.clearance:.2f} m"
        print(
            f"route of {len(route.waypoints)} waypoints, {route.length:.2f} m, clearance "
            f"{clear}, planned in {result['plan_time_s'] * 1e3:.1f} ms; "
            f"wrote {args.out}/route.json and route.png"
        )
    return 0


def _cmd_codegen(args: argparse.Namespace) -> int:
    from autovoyage.codegen import check_generated, write_generated
    from autovoyage.codegen.generate import default_generated_dir

    out = args.out or default_generated_dir()
    if out.exists() and not out.is_dir():
        raise InputError(f"`--out` {out} is a file, not a folder")
    if args.check:
        stale = check_generated(out)
        if stale:
            print(
                f"autovoyage: error: {len(stale)} stale file(s) in {out}: {', '.join(stale)}; "
                "run `autovoyage codegen`",
                file=sys.stderr,
            )
            return 1
        print(f"{out} is in sync with autovoyage/symbolic")
        return 0
    manifest = write_generated(out)
    print(f"wrote {len(manifest['functions'])} functions to {out}")
    return 0


DEFAULT_SCENARIO = data_dir("scenarios") / "complete_fig9_7.toml"


def _run_voyage(args: argparse.Namespace, scenario_path: Path, command: str) -> int:
    import dataclasses

    from autovoyage.beside import Helper
    from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
    from autovoyage.interrupts import Interrupted, deferred, exit_status, signal_name, signal_of
    from autovoyage.outputs import results_folder
    from autovoyage.sim.report import OUTPUT_FILES, PLOT_MODULES, write_outputs
    from autovoyage.sim.scenario import load_scenario
    from autovoyage.sim.voyage import simulate_voyage

    out, stopped = args.out, None
    _check_backend(args.plots or args.animate is not None)
    if args.animate is not None:  # mp4 needs ffmpeg: known before the voyage, not after it
        from autovoyage.sim.animate import check_format

        check_format(args.animate)
    with results_folder(out, command, owned=OUTPUT_FILES) as folder:  # checked before work
        scn = load_scenario(scenario_path)
        if getattr(args, "allocator", None) is not None:
            scn = dataclasses.replace(scn, allocator=args.allocator)
        kw = {}
        if getattr(args, "gains", None) is not None:
            kw = {"backstepping": BacksteppingGains.from_toml(args.gains),
                  "pid": PIDGains.from_toml(args.gains),
                  "observer": ObserverGains.from_toml(args.gains)}  # fmt: skip
        # the plots' child, forked now: it imports matplotlib while the voyage runs
        plotter = Helper(PLOT_MODULES) if args.plots else contextlib.nullcontext()
        with plotter as helper:
            try:
                result = simulate_voyage(scn, backend=args.backend,
                                         record_landscapes=args.animate is not None, **kw)
            except Interrupted as exc:  # what was simulated is written, marked interrupted
                result, stopped = exc.partial, exc
            if result.t.size == 1 and result.reason.startswith("cannot proceed: "):
                # no way out of the start: no path exists (bad input), not a voyage to report
                raise NoPathError(f"{scn.name}: {result.reason.removeprefix('cannot proceed: ')}")
            try:
                with deferred():  # a signal now waits until the results are whole and in place
                    summary = write_outputs(result, folder.path, plots=args.plots,
                                            trajectory_format=args.trajectory_format,
                                            animation=args.animate, helper=helper)  # fmt: skip
                    folder.commit()
            except KeyboardInterrupt as exc:
                if not folder.committed:  # a second signal: the writing was abandoned
                    raise
                stopped = stopped or exc  # held back until the results were in place
    files = ", ".join(["summary.json", f"trajectory.{args.trajectory_format}"]
                      + (["map.png", "timeseries.png"] if args.plots else [])
                      + ([f"animation.{args.animate}"] if args.animate else []))  # fmt: skip
    if stopped is not None:
        what = (result.reason + "; wrote what was simulated" if result.interrupted else
                f"interrupted by {signal_name(signal_of(stopped))} while writing; the results "
                "are complete")  # fmt: skip
        print(f"autovoyage: error: {what} in {out}", file=sys.stderr)
        return exit_status(stopped)
    if result.diverged:
        print(f"autovoyage: error: {scn.name}: the voyage {result.reason}; wrote the record "
              f"up to there to {out}", file=sys.stderr)  # fmt: skip
        return 1
    rtf = summary["real_time_factor"]
    cross = summary["max_cross_track_error_m"]
    contact = "; CONTACT: the hull touched an obstacle or vessel" if summary["contact"] else ""
    if "full_scale" in summary:  # a Froude-scaled voyage
        fs = summary["full_scale"]
        contact += (f"; full scale 1:{fs['scale']:g}: {fs['path_length_m'] / 1e3:.1f} km in "
                    f"{fs['sim_time_s'] / 3600:.2f} h")  # fmt: skip
    print(
        f"{scn.name}: {summary['reason']} after {summary['sim_time_s']:.1f} s simulated in "
        f"{summary['wall_time_s']:.2f} s ({'n/a' if rtf is None else f'{rtf:,.0f}x'} real "
        f"time, {args.backend}); max cross-track "
        f"{'n/a' if cross is None else f'{cross:.3f} m'}{contact}; wrote {out}/: {files}"
    )
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    return _run_voyage(args, DEFAULT_SCENARIO, "demo")


def _cmd_simulate(args: argparse.Namespace) -> int:
    return _run_voyage(args, args.scenario, "simulate")


OPEN_WATER_MAX_S = 2e4
"""Longest open-water manoeuvre [s]: 1e6 steps of 0.02 s, about 150 MB of inputs and states."""


def _cmd_open_water(args: argparse.Namespace) -> int:
    import numpy as np

    from autovoyage.outputs import results_folder
    from autovoyage.sim import default_manoeuvre, plot_open_water, simulate_open_water

    dt = 0.02
    shortest = 3 * dt  # the manoeuvre covers at least three steps
    if not (np.isfinite(args.duration) and shortest <= args.duration <= OPEN_WATER_MAX_S):
        raise InputError(f"`--duration` must be a time from {shortest:g} to "
                         f"{OPEN_WATER_MAX_S:g} s (three steps of {dt:g} s at least; the "
                         "manoeuvre's inputs and states are held in memory), got "
                         f"{args.duration:g}")  # fmt: skip
    with results_folder(args.out, "open-water", owned=("open_water.png", "summary.json")) as f:
        U = default_manoeuvre(args.duration, dt)
        start = time.perf_counter()
        result = simulate_open_water(np.zeros(6), U, dt=dt, backend=args.backend)
        wall = time.perf_counter() - start
        plot_open_water(result, f.path / "open_water.png")
        x = result.x
        summary = {
            "scenario": "open-water manoeuvre: ahead, crab to starboard, stop",
            "backend": args.backend,
            "steps": int(U.shape[1]),
            "sim_time_s": float(result.t[-1]),
            "wall_time_s": wall,
            "final_state": dict(zip(("x", "y", "psi", "u", "v", "r"), x[:, -1].tolist(),
                                    strict=True)),  # fmt: skip
            "max_speed_m_s": float(np.max(np.hypot(x[3], x[4]))),
        }
        (f.path / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(
        f"simulated {summary['sim_time_s']:.0f} s in {wall * 1e3:.1f} ms "
        f"({summary['sim_time_s'] / wall:,.0f}x real time); wrote {args.out}/open_water.png "
        "and summary.json"
    )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success, 1 on bad input (one line on stderr), 2 on bad usage (from argparse).
    """
    # The command line only writes files: a non-interactive backend unless the user set one
    # (chosen here, when the command runs, never when the package is imported).
    os.environ.setdefault("MPLBACKEND", "Agg")
    from autovoyage.interrupts import exit_status, signal_name, signal_of, terminate_as_interrupt

    parser = _parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # recorded by `tune`
    try:
        with terminate_as_interrupt():  # SIGTERM ends a run as Ctrl-C does
            return int(args.run(args))
    except AutoVoyageError as exc:
        if args.debug:
            raise
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"autovoyage: error: {message}", file=sys.stderr)
        return 1
    except OSError as exc:  # the environment (a full disk, a permission), not a bug
        if args.debug:
            raise
        print(f"autovoyage: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:  # before anything could be kept (see _run_voyage)
        if args.debug:
            raise
        print(f"\nautovoyage: error: interrupted by {signal_name(signal_of(exc))}; no results "
              "written", file=sys.stderr)  # fmt: skip
        return exit_status(exc)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
