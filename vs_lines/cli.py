"""The ``vs-lines`` console script. Exit status: 0 converged (or done), 1 ran but did not converge, 2 bad
input, 74 a write failed, 141 output pipe closed early (see :data:`EXIT_STATUS_HELP`)."""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import Any

from vs_lines import __version__
from vs_lines.config.key_table import value_text
from vs_lines.config.scenario import SCHEMA, Scenario, builtin_scenarios, load_scenario
from vs_lines.errors import OutputError, RecordingError, VsLinesError
from vs_lines.interrupt import exit_status, signal_name, signals_as_exceptions
from vs_lines.io import check_distinct, check_folder, check_output, dumps, write_json
from vs_lines.io.progress import SWEEPING, ProgressBar
from vs_lines.loop.run import CONTROLLERS, Frames, RunRequest, interrupted_summary, run
from vs_lines.plants import check_serves, choices, default, plant, plants_help
from vs_lines.record.viewing import Viewing, add_viewing_args, viewing_from_args
from vs_lines.settings import CALIBRATION_RENDER, RENDER
from vs_lines.status import NOT_WELDED, TRACKED
from vs_lines.studies.conditions import CONDITIONS
from vs_lines.validation import did_you_mean

EXIT_CONVERGED, EXIT_NOT_CONVERGED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_WRITE_FAILED = 74  #: EX_IOERR of sysexits.h: an output could not be written (the file is named)
EXIT_INTERRUPTED, EXIT_TERMINATED = 128 + 2, 128 + 15  #: 128 + SIGINT (Ctrl-C), 128 + SIGTERM
EXIT_CLOSED_PIPE = 128 + 13  #: 128 + SIGPIPE, what a shell reports for a writer whose reader went away
EXIT_STATUS_HELP = f"""exit status:
  {EXIT_CONVERGED:<3}  converged (run), every chosen seam welded (weld), the frames tracked (track), or the
       command completed (scenarios, sweep, report, snapshot, calibrate)
  {EXIT_NOT_CONVERGED:<3}  run: not converged (max_steps, lost_features, diverged, unreachable, ambiguous_view,
       accuracy_not_reached); weld: a chosen seam not welded, or the reach did not converge;
       track: the frames were not tracked (the summary's status and message say why)
  {EXIT_BAD_INPUT:<3}  bad input: an unknown option, a bad scenario or results file or value, an unwritable path
  {EXIT_WRITE_FAILED:<3}  an output could not be written (full disk, I/O error, read-only): the file is named
  {EXIT_INTERRUPTED:<3}  interrupted (Ctrl-C): the summary written, status interrupted; a sweep keeps its finished runs
  {EXIT_CLOSED_PIPE:<3}  the output pipe was closed early (e.g. `vs-lines scenarios | head -1`)
  {EXIT_TERMINATED:<3}  terminated (SIGTERM): as for Ctrl-C"""
DEFAULT_SCENARIO = "complex"
#: The extra of pyproject.toml that installs each optional import (`pip install vs-lines` is numpy alone).
EXTRAS = {"mujoco": "cell", "pinocchio": "cell", "example_robot_data": "cell", "cv2": "cell", "rerun": "record",
          "av": "replay", "rosbags": "replay", "matplotlib": "figures", "ray": "ray"}
CELL_SUMMARY, CELL_RECORDING = Path("vs-lines-run.json"), Path("vs-lines-run.rrd")  #: a cell run's defaults
WELD_SUMMARY, WELD_RECORDING = Path("vs-lines-weld.json"), Path("vs-lines-weld.rrd")  #: a weld's defaults


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    with signals_as_exceptions():
        try:
            return _main(argv)
        except KeyboardInterrupt as exc:  # before or after a run, or a second signal while one ends
            print(f"vs-lines: interrupted ({signal_name()})", file=sys.stderr)
            return exit_status(exc)


def _main(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    try:
        status = int(args.command(args))
        sys.stdout.flush()  # here, not at exit, so that a closed pipe is caught below
        return status
    except OutputError as exc:
        if isinstance(exc, RecordingError) and exc.closed_pipe:
            return _closed_pipe()
        print(f"vs-lines: error: {exc}", file=sys.stderr)
        return EXIT_WRITE_FAILED
    except VsLinesError as exc:
        print(f"vs-lines: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ModuleNotFoundError as exc:
        extra = EXTRAS.get((exc.name or "").split(".")[0])
        if extra is None:
            raise
        print(f"vs-lines: error: this needs {exc.name}, which vs-lines installs with its {extra!r} extra: "
              f'pip install "vs-lines[{extra}]" (or "vs-lines[all]")', file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        return _closed_pipe()


def _closed_pipe() -> int:
    """The reader of stdout went away (``| head``): stop quietly, without a traceback at interpreter exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())  # the final flush of the unwritten buffer then goes nowhere
    os.close(devnull)
    return EXIT_CLOSED_PIPE


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="vs-lines", description="Visual servoing from lines (Andreff et al.).",
                                     epilog=EXIT_STATUS_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(required=True, metavar="COMMAND")
    for add in (_add_run, _add_weld, _add_scenarios, _add_sweep, _add_report, _add_snapshot, _add_calibrate,
                _add_track):
        add(commands)
    return parser


def _add_run(commands: Any) -> None:
    """`vs-lines run`: servo one scenario."""
    run = commands.add_parser("run", help="servo one scenario and print its JSON summary")
    run.add_argument("--scenario", default=DEFAULT_SCENARIO, help="built-in name or TOML path (default: %(default)s)")
    _add_sim(run, "run")
    _override(run, "--render", "cell", "render")
    run.add_argument("--controller", type=_law, choices=CONTROLLERS, default="plucker",
                     help="control law (default: %(default)s): " + _laws_help())
    _override(run, "--activation", "control", "activation")
    run.add_argument("--summary", type=Path, default=None,
                     help=f"also write the JSON summary to this file (default in the cell: {CELL_SUMMARY})")
    run.add_argument("--max-steps", type=_positive_int, help="override the scenario's step budget")
    run.add_argument("--seed", type=_seed, default=0, help="random seed, recorded in the summary (the built-in "
                     "scenarios are deterministic)")
    add_viewing_args(run, f"default in the cell: {CELL_RECORDING}; a kinematic run records only when asked")
    _add_requirement_args(run)
    _override(run, "--scene", "scene", "preset")
    _override(run, "--imaging", "imaging", "preset")
    _override(run, "--calibration", "camera", "calibration", metavar="FILE.yaml")
    _override(run, "--robot", "robot", "model", metavar="NAME|PATH")
    run.set_defaults(command=_run)


def _add_weld(commands: Any) -> None:
    """`vs-lines weld`: reach the junction, then weld the seams."""
    weld = commands.add_parser("weld", help="reach the junction, then weld the seams from the images; prints the "
                               "JSON summary with its `seams`")
    weld.add_argument("--scenario", default=DEFAULT_SCENARIO, help="built-in name or TOML path (default: %(default)s)")
    _add_sim(weld, "weld")
    _override(weld, "--render", "cell", "render")
    weld.add_argument("--controller", type=_law, choices=CONTROLLERS, default="plucker", help="law of the reach phase")
    _override(weld, "--activation", "control", "activation")
    weld.add_argument("--summary", type=Path, default=None, help=f"also write the JSON summary to this file "
                      f"(default: {WELD_SUMMARY})")
    weld.add_argument("--max-steps", type=_positive_int, help="override the reach phase's step budget")
    weld.add_argument("--seed", type=_seed, default=0, help="random seed, recorded in the summary")
    add_viewing_args(weld, f"default: {WELD_RECORDING}: the part, the true seams, the beads and the errors")
    _override(weld, "--scene", "scene", "preset")
    _override(weld, "--imaging", "imaging", "preset")
    _override(weld, "--calibration", "camera", "calibration", metavar="FILE.yaml")
    _override(weld, "--robot", "robot", "model", metavar="NAME|PATH")
    _add_requirement_args(weld)
    weld.add_argument("--speed", type=float, default=10.0, metavar="MM_S", help="travel speed [mm/s] (default: "
                      "%(default)s)")
    weld.add_argument("--seams", default="x,y,z", help="the seams to weld, in order (default: %(default)s)")
    weld.add_argument("--playback", choices=("vision", "cad"), default="vision",
                      help="weld from the images, or play the nominal (CAD) seams back (default: %(default)s)")
    weld.add_argument("--placement-error", "--part-offset", dest="part_offset", type=_metres_degrees,
                      default=(0.0, 0.0), metavar="M,DEG", help="the part stands M [m] and DEG [deg] off its "
                      "nominal pose (shifted on its table, turned about the vertical), unknown to the robot "
                      "(default: 0,0; --part-offset is the old name)")
    weld.set_defaults(command=_weld)


def _add_scenarios(commands: Any) -> None:
    """`vs-lines scenarios`: list the built-in scenarios."""
    scenarios = commands.add_parser("scenarios", help="list the built-in scenarios")
    scenarios.set_defaults(command=_scenarios)


def _add_sweep(commands: Any) -> None:
    """`vs-lines sweep`: seeded Monte-Carlo studies."""
    sweep = commands.add_parser("sweep", help="seeded Monte-Carlo study; ends with a JSON summary line")
    sweep.add_argument("--scenario", default=DEFAULT_SCENARIO, help="taught pose and settings (default: %(default)s)")
    sweep.add_argument("--runs", type=_positive_int, default=100, help="runs per controller (default: %(default)s)")
    sweep.add_argument("--seed", type=_seed, default=0, help="seed of the initial poses (default: %(default)s)")
    sweep.add_argument("--max-translation", type=float, default=0.3, help="[m] (default: %(default)s)")
    sweep.add_argument("--min-rotation-deg", type=float, default=0.0,
                       help="[deg] smallest initial rotation, for hard sets (default: %(default)s)")
    sweep.add_argument("--max-rotation-deg", type=float, default=60.0, help="[deg] (default: %(default)s)")
    sweep.add_argument("--placement-error", "--part-placement-error", dest="part_placement_error",
                       type=_metres_degrees, default=(0.0, 0.0), metavar="M,DEG",
                       help="--sim mujoco: each run's part stands up to M [m] and DEG [deg] from where the cell "
                       "and the taught image put it, unknown to the robot (default: 0,0; "
                       "--part-placement-error is the old name)")
    sweep.add_argument("--controller", action="append", type=_law, choices=CONTROLLERS,
                       help="law to sweep; repeat for several (default: plucker)")
    _add_sim(sweep, "sweep")
    _override(sweep, "--scene", "scene", "preset")
    _add_requirement_args(sweep)
    sweep.add_argument("--unbounded", action="store_true", help="no image borders (for very large rotations)")
    sweep.add_argument("--condition", default="nominal", help="robustness condition of the kinematic simulator: "
                       + ", ".join(CONDITIONS).replace("%", "%%"))
    _override(sweep, "--imaging", "imaging", "preset")
    _override(sweep, "--calibration", "camera", "calibration", metavar="FILE.yaml")
    sweep.add_argument("--workers", type=_positive_int, help="parallel processes (default: one per CPU)")
    sweep.add_argument("--backend", choices=("local", "ray"), default="local",
                       help="local worker processes, or Ray tasks (RAY_ADDRESS or a local Ray instance)")
    sweep.add_argument("--results", type=Path, default=Path("vs-lines-sweep.jsonl"),
                       help="JSON-lines results, appended; an interrupted sweep resumes (default: %(default)s)")
    sweep.set_defaults(command=_sweep)


def _add_report(commands: Any) -> None:
    """`vs-lines report`: a sweep's tables and plots."""
    report = commands.add_parser("report", help="markdown tables (stdout) and plots (--out) of a sweep's results")
    report.add_argument("results", type=Path, metavar="RESULTS.jsonl", help="a results file of `vs-lines sweep`")
    report.add_argument("--out", type=Path, default=None,
                        help="also draw comparison.png into this folder (needs matplotlib: vs-lines[figures])")
    report.set_defaults(command=_report)


def _add_snapshot(commands: Any) -> None:
    """`vs-lines snapshot`: the cell's two pictures."""
    snapshot = commands.add_parser("snapshot", help="write camera.png (eye-in-hand view) and cell.png (overview)")
    snapshot.add_argument("--out", type=Path, default=Path("."), help="output folder (default: %(default)s)")
    snapshot.add_argument("--scenario", default=None, help="built-in name or TOML path: its cell, seen from its "
                          "taught pose (default: the built-in cell from its default view)")
    scene = SCHEMA["scene"]["preset"]
    snapshot.add_argument("--scene", choices=scene.choices, default=None,
                          help=f"[scene] preset (default: the scenario's, else {scene.default})")
    _add_sim(snapshot, "snapshot")
    snapshot.set_defaults(command=_snapshot)


def _add_calibrate(commands: Any) -> None:
    """`vs-lines calibrate`: the cell camera's calibration."""
    calibrate = commands.add_parser("calibrate", help="calibrate the cell's camera (intrinsics, distortion, mount) "
                                    "from images of a chessboard; ends with a JSON line of its errors")
    calibrate.add_argument("--out", type=Path, required=True, metavar="FILE.yaml",
                           help="the calibration, OpenCV FileStorage YAML ([camera] calibration reads it)")
    calibrate.add_argument("--scenario", default=DEFAULT_SCENARIO, help="the cell's camera: its [camera] and "
                           "[imaging] (default: %(default)s)")
    calibrate.add_argument("--views", type=_positive_int, default=20,
                           help="arm poses that must see the board, 15-30 (default: %(default)s)")
    calibrate.add_argument("--render", choices=RENDER.choices, default=CALIBRATION_RENDER,
                           help="render profile (default: %(default)s, whose stills give the most accurate corners)")
    calibrate.add_argument("--seed", type=_seed, default=0, help="seed of the camera's noise (default: %(default)s)")
    _add_sim(calibrate, "calibrate")
    calibrate.set_defaults(command=_calibrate)


def _add_track(commands: Any) -> None:
    """`vs-lines track SOURCE`: the replay plant."""
    track = commands.add_parser("track", help="run the vision and a law on recorded frames, without a robot (the "
                                "first step with a real camera); one results line per frame")
    track.add_argument("source", type=Path, metavar="SOURCE", help="a folder of images, a video file, a .rrd of "
                       "`vs-lines run --record` or a ROS 2 bag (folder, .db3 or .mcap)")
    track.add_argument("--results", type=Path, required=True, metavar="FRAMES.jsonl",
                       help="one JSON line per frame: frame, status, screw, pose, accuracy (written afresh)")
    track.add_argument("--summary", type=Path, metavar="TRACK.json", help="also write the JSON summary here")
    track.add_argument("--record", type=Path, metavar="OUT.rrd", help="record the replay (rerun)")
    track.add_argument("--taught", type=Path, metavar="IMAGE", help="the taught image (default: the one a .rrd "
                       "carries, else the first frame)")
    track.add_argument("--calibration", type=Path, metavar="FILE.yaml", help="the camera: an OpenCV FileStorage "
                       "or ROS CameraInfo YAML (default: a .rrd's own, else the scenario's [camera])")
    track.add_argument("--scenario", default=DEFAULT_SCENARIO, help="the part, the laser and the law's gains "
                       "(default: %(default)s)")
    track.add_argument("--controller", type=_law, choices=CONTROLLERS, default="plucker",
                       help="law (default: %(default)s)")
    track.add_argument("--topic", help="a ROS 2 bag's image topic (needed when it has several)")
    _add_sim(track, "track")
    track.set_defaults(command=_track)


def _add_sim(parser: argparse.ArgumentParser, command: str) -> None:
    """``--sim``: the plants of the registry (:mod:`vs_lines.plants`) that serve ``command``, its default first;
    a registered plant that does not serve it exits 2 with the registry's reason, an unknown one naming the
    choices."""
    def sim(name: str) -> str:
        try:
            return check_serves(name, command).name
        except VsLinesError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parser.add_argument("--sim", type=sim, default=default(command), metavar="{" + ",".join(choices(command)) + "}",
                        help=plants_help(command))


def _laws_help() -> str:
    from vs_lines.control.laws import LAWS

    return "; ".join(f"{name}: {spec.description}" for name, spec in LAWS.items())


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


#: Seeds go to numpy, and to OpenCV's 32-bit generator: 0 ≤ seed ≤ 2³¹ − 1.
MAX_SEED = 2**31 - 1


def _seed(text: str) -> int:
    """A seed: an integer in [0, :data:`MAX_SEED`]; argparse reports anything else as a usage error (exit 2)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer seed in [0, {MAX_SEED}], got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"expected an integer seed in [0, {MAX_SEED}], got {value}")
    return value


def _add_requirement_args(parser: argparse.ArgumentParser) -> None:
    """--require-mm and --require-deg: the scenario's [control] required_accuracy_mm and _deg."""
    _override(parser, "--require-mm", "control", "required_accuracy_mm", metavar="MM", type=float)
    _override(parser, "--require-deg", "control", "required_accuracy_deg", metavar="DEG", type=float)


def _override(parser: argparse.ArgumentParser, flag: str, section: str, key: str, **options: Any) -> None:
    """``flag``: this run's [section] key, in place of the scenario's; its choices, unit and meaning from the
    key's one declaration (:data:`vs_lines.config.scenario.SCHEMA`), its value checked there too."""
    declared = SCHEMA[section][key]
    unit = f" [{declared.unit}]" if declared.unit else ""
    default = "none" if declared.default is None else value_text(declared.default)
    text = (f"[{section}] {key}{unit} for this run: {declared.doc} (default: the scenario's; the built-in "
            f"default is {default})")
    parser.add_argument(flag, choices=declared.choices or None, help=text.replace("%", "%%"), **options)


def _law(name: str) -> str:
    """A registered law's name; argparse reports another as a usage error (exit 2) with a did-you-mean."""
    if name not in CONTROLLERS:
        raise argparse.ArgumentTypeError(f"{name!r}: not a law{did_you_mean(name, CONTROLLERS)}")
    return name


def _metres_degrees(text: str) -> tuple[float, float]:
    """``M,DEG`` → (M, DEG); argparse reports a bad value as a usage error (exit 2)."""
    try:
        metres, degrees = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected M,DEG, e.g. 0.05,5") from None
    if not (math.isfinite(metres) and math.isfinite(degrees)):
        raise argparse.ArgumentTypeError(f"{text!r}: expected two finite numbers M,DEG, e.g. 0.05,5")
    return metres, degrees


#: The options only a plant that renders (a camera) or has an arm takes: the property it needs, and why.
_CELL_ONLY = {"--scene": ("renders", "the scene is the cell's"),
              "--imaging": ("renders", "the image formation is the cell camera's"),
              "--calibration": ("renders", "the calibration is the cell camera's"),
              "--robot": ("has_arm", "the arm is the cell's")}


def _check_plant_takes(command: str, sim: str, given: dict[str, Any]) -> None:
    """Bad input (VsLinesError) where an option of :data:`_CELL_ONLY` is given to a plant without what it
    needs, naming the option and the plants that take it."""
    entry = plant(sim)
    for flag, value in given.items():
        needs, whose = _CELL_ONLY[flag]
        if value is not None and not getattr(entry, needs):
            raise VsLinesError(f"{flag} {value}: {whose}; use --sim " + " or ".join(choices(command, **{needs: True})))


def _run(args: argparse.Namespace) -> int:
    entry = plant(args.sim)
    _check_plant_takes("run", args.sim, {"--scene": args.scene, "--imaging": args.imaging,
                                         "--calibration": args.calibration, "--robot": args.robot})
    summary_path = args.summary or (CELL_SUMMARY if entry.keeps_outputs else None)
    viewing = viewing_from_args(args, CELL_RECORDING if entry.keeps_outputs else None)
    scenario = load_scenario(args.scenario).replace(scene=args.scene, imaging=args.imaging, robot=args.robot,
                                                    calibration=args.calibration, require_mm=args.require_mm,
                                                    require_deg=args.require_deg)
    _check_outputs(scenario, {"--summary": summary_path, "--record": _recording(viewing)})
    if viewing is not None:
        viewing.check_reachable()
    bar = ProgressBar(f"{scenario.name} ({args.sim})")
    request = RunRequest(args.controller, args.activation, args.max_steps, args.seed, args.render, viewing,
                         progress=bar, on_phase=bar.phase)
    try:
        summary = run(scenario, args.sim, request).summary
    except RecordingError as error:  # the run ended but its recording failed: the summary still goes out
        if error.summary is not None:
            _deliver(error.summary, summary_path, viewing)
        raise
    except KeyboardInterrupt:  # building or teaching (the loop itself ends as interrupted): say so, then exit
        _deliver(interrupted_summary(scenario, args.sim, request, bar.current.name), summary_path, viewing)
        raise
    finally:
        bar.close()
    _deliver(summary, summary_path, viewing)
    _say_what_was_written(summary_path, viewing)
    if viewing is not None and viewing.mode == "serve":
        from vs_lines.record import keep_serving  # imports rerun, which is already serving

        keep_serving(_notice)
    return _run_status(summary["status"])


def _run_status(status: str) -> int:
    """A run's exit status: 0 converged, 128 + the signal when interrupted, else 1."""
    if status == "interrupted":
        return exit_status()
    return EXIT_CONVERGED if status == "converged" else EXIT_NOT_CONVERGED


def _recording(viewing: Viewing | None) -> Path | None:
    """The recording file a viewing writes (None: none, or a live viewer)."""
    return viewing.path if viewing is not None and viewing.mode == "file" else None


def _check_outputs(scenario: Scenario, outputs: dict[str, Path | None]) -> None:
    """Before anything runs: each output writable, none on an input of the run nor on another output."""
    for option, path in outputs.items():
        check_output(path, option)
    check_distinct(outputs, scenario.input_files())


def _deliver(summary: dict[str, Any], summary_path: Path | None, viewing: Viewing | None) -> None:
    """Write the summary to its file and print it (on stderr when the recording streams to stdout); printed
    even when the file could not be written, so the run's result is never lost."""
    live_stdout = viewing is not None and viewing.mode == "stdout"
    try:
        if summary_path is not None:
            write_json(summary_path, summary)
    finally:
        print(dumps(summary), file=sys.stderr if live_stdout else sys.stdout)


def _say_what_was_written(summary_path: Path | None, viewing: Viewing | None) -> None:
    """One line on stderr: the files (and viewers) a run wrote to."""
    said = ([f"wrote {summary_path} (summary)"] if summary_path is not None else []) + (
        [viewing.describe()] if viewing is not None else [])
    if said:
        _notice("; ".join(said))


def _notice(text: str) -> None:
    print(f"vs-lines: {text}", file=sys.stderr, flush=True)


def _weld(args: argparse.Namespace) -> int:
    from vs_lines.studies.weld import WeldSettings, run_weld  # imports MuJoCo, Pinocchio and OpenCV: only here

    summary_path = args.summary or WELD_SUMMARY
    viewing = viewing_from_args(args, WELD_RECORDING)
    settings = WeldSettings(speed_m_s=args.speed / 1e3, seams=tuple(args.seams.split(",")), playback=args.playback,
                            part_offset=args.part_offset)
    scenario = load_scenario(args.scenario).replace(scene=args.scene, imaging=args.imaging, robot=args.robot,
                                                    calibration=args.calibration, require_mm=args.require_mm,
                                                    require_deg=args.require_deg)
    _check_outputs(scenario, {"--summary": summary_path, "--record": _recording(viewing)})
    request = RunRequest(args.controller, args.activation, args.max_steps, args.seed, args.render, viewing)
    try:
        summary = run_weld(scenario, settings, request).summary
    except RecordingError as error:  # the weld ended, its recording failed: its figures still go out
        if error.summary is not None:
            _deliver(error.summary, summary_path, viewing)
        raise
    except KeyboardInterrupt:  # outside the servo loops (which end as interrupted): building, teaching, moving
        summary = interrupted_summary(scenario, args.sim, request, "building the cell, teaching or moving to a seam")
        summary.update(seams=[{"seam": name, "status": NOT_WELDED, "message": "interrupted"}
                              for name in settings.seams], welded=False)
        _deliver(summary, summary_path, viewing)
        raise
    _deliver(summary, summary_path, viewing)
    _say_what_was_written(summary_path, viewing)
    if summary["status"] == "interrupted":
        return exit_status()
    return EXIT_CONVERGED if summary["welded"] else EXIT_NOT_CONVERGED


def _scenarios(args: argparse.Namespace) -> int:
    scenarios = builtin_scenarios()
    width = max(map(len, scenarios))
    for name, path in scenarios.items():
        print(f"{name:<{width}}  {load_scenario(path).description}")
    return EXIT_CONVERGED


def _sweep(args: argparse.Namespace) -> int:
    from vs_lines.studies.sweep import SweepSpec, balanced_chunk, sweep

    _check_plant_takes("sweep", args.sim, {"--scene": args.scene, "--calibration": args.calibration})
    scenario = load_scenario(args.scenario).replace(scene=args.scene, calibration=args.calibration,
                                                    require_mm=args.require_mm, require_deg=args.require_deg)
    check_output(args.results, "--results", regular=True)
    check_distinct({"--results": args.results}, scenario.input_files())
    workers = args.workers or os.cpu_count() or 1
    spec = SweepSpec(scenario, tuple(args.controller or ("plucker",)), args.runs, args.seed,
                     args.max_translation, args.max_rotation_deg, args.unbounded,
                     chunk=plant(args.sim).sweep_batch or balanced_chunk(args.runs, workers),
                     sim=args.sim, condition=args.condition,
                     imaging=args.imaging, min_rotation_deg=args.min_rotation_deg,
                     part_placement_error=args.part_placement_error)
    bar = ProgressBar(f"sweep {spec.scenario.name} ({spec.sim})")
    bar.phase(SWEEPING)
    try:
        summary = sweep(spec, args.results, args.workers, progress=bar, backend=args.backend)
    except KeyboardInterrupt:
        _notice(f"interrupted: the finished runs are in {args.results}; the same command resumes the sweep")
        raise
    finally:
        bar.close()
    print(dumps(summary))
    return EXIT_CONVERGED


def _report(args: argparse.Namespace) -> int:
    from vs_lines.studies.report import write_report

    check_folder(args.out, "--out")
    for path in write_report(args.results, args.out, print):
        _notice(f"wrote {path}")
    return EXIT_CONVERGED


def _snapshot(args: argparse.Namespace) -> int:
    check_folder(args.out, "--out")
    from vs_lines.loop.setups import cell_config
    from vs_lines.studies.snapshot import write_snapshots  # imports MuJoCo and Pinocchio: only here

    if args.scenario is None:
        written = write_snapshots(args.out, scene=args.scene)
    else:
        scenario = load_scenario(args.scenario).replace(scene=args.scene)
        written = write_snapshots(args.out, cell_config(scenario), T_part_camera=scenario.desired_pose())
    for path in written.values():
        print(path)
    return EXIT_CONVERGED


def _calibrate(args: argparse.Namespace) -> int:
    from vs_lines.studies.calibrate import calibrate  # MuJoCo, Pinocchio and OpenCV: only here
    from vs_lines.vision.calibration_file import write_calibration

    scenario = load_scenario(args.scenario)
    _check_outputs(scenario, {"--out": args.out})
    outcome = calibrate(scenario, args.views, profile=args.render, seed=args.seed)
    write_calibration(args.out, outcome.calibration)
    fx, fy, cx, cy = outcome.calibration.pinhole
    print(dumps({"out": str(args.out), "views": outcome.views, "poses_tried": outcome.tried,
                      "rms_px": outcome.rms_px, "fx": fx, "fy": fy, "cx": cx, "cy": cy, **outcome.errors}))
    return EXIT_CONVERGED


def _track(args: argparse.Namespace) -> int:
    from vs_lines.vision.calibration_file import read_calibration  # OpenCV: only here

    scenario = load_scenario(args.scenario)
    inputs = {"SOURCE": args.source, "--taught": args.taught, "--calibration": args.calibration}
    outputs = {"--results": args.results, "--summary": args.summary, "--record": args.record}
    for option, path in outputs.items():
        check_output(path, option)
    check_distinct(outputs, {**inputs, **scenario.input_files()})
    calibration = read_calibration(args.calibration) if args.calibration is not None else None
    frames = Frames(args.source, args.taught, calibration, args.topic, args.results)
    bar = ProgressBar(f"track {args.source.name}")
    request = RunRequest(args.controller, record=args.record, frames=frames,
                         progress=lambda done, total: bar(done, total or done))
    try:
        summary = run(scenario, args.sim, request, command="track").summary
    finally:
        bar.close()
    if summary["status"] == "interrupted":
        summary["message"] = f"interrupted ({signal_name()}) after {summary['frames']} frames: those are kept"
    _deliver(summary, args.summary, None)
    _say_what_was_written(args.summary, None)
    if summary["status"] == "interrupted":
        return exit_status()
    return EXIT_CONVERGED if summary["status"] == TRACKED else EXIT_NOT_CONVERGED


if __name__ == "__main__":
    sys.exit(main())
