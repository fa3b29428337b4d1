"""The plant registry: the one place a plant's name is compared.

A plant is what the loop servoes: a sensor (features with their measured noise), an actuator that moves the
camera by a screw (or none), and ground truth where one exists (for reports only). Every command that takes a
plant (``--sim``) asks this registry which plants serve it, and code that behaves differently per plant asks
the plant's entry what it decides (``entry.renders``, ``entry.has_arm``, ``entry.batched``, ...), never its
name. Adding a plant is adding an entry here, answering those questions, and naming the module that runs it
(``runner``: teach, servo, summary, recording, as :mod:`vs_lines.loop.run` asks).

This module imports the standard library and :mod:`vs_lines.errors` only, so that the kinematic path stays
importable without MuJoCo, Pinocchio, OpenCV or rerun.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Final

from vs_lines.errors import ScenarioError
from vs_lines.validation import did_you_mean

#: The commands that take a plant (or could): what :attr:`PlantEntry.serves` is made of.
COMMANDS: Final = ("run", "sweep", "weld", "calibrate", "snapshot", "track")

KINEMATIC: Final = "kinematic"  #: the ideal camera, numpy only
MUJOCO: Final = "mujoco"  #: the welding cell: rendered camera and arm (MuJoCo, Pinocchio, OpenCV)
REPLAY: Final = "replay"  #: recorded frames, no actuator


@dataclass(frozen=True)
class PlantEntry:
    """One plant: its name, what it serves and the facts the code decides on."""

    name: str
    doc: str  #: one line for ``--help``
    #: the module that runs it: ``run(scenario, request) -> RunOutcome`` (:mod:`vs_lines.loop.run`), imported
    #: by the runner only when the plant runs (a name here, so that the registry stays light)
    runner: str
    serves: tuple[str, ...]  #: the commands (of :data:`COMMANDS`) that take this plant
    #: why each command of :data:`COMMANDS` it does not serve refuses it (one sentence, with the fix)
    refusals: dict[str, str] = field(default_factory=dict, hash=False)
    actuated: bool = True  #: an actuator moves the camera by a screw (a replay has none)
    ground_truth: bool = True  #: the true camera and part poses are known (for reports, never for the law)
    #: the camera's images are rendered from a scene: ``--scene``, ``--imaging``, ``[imaging]``, ``--render``
    #: and the part's pose in the scene (``--placement-error``) apply
    renders: bool = False
    #: an arm carries the camera: ``--robot``, reachable starts, the TCP's error, self-occlusion by the arm
    has_arm: bool = False
    #: the kinematic robustness conditions apply: ``--condition`` perturbs its exact features, ``--unbounded``
    #: removes its image borders
    feature_conditions: bool = False
    #: a run writes its summary and recording by default (runs too slow to repeat for a file)
    keeps_outputs: bool = False
    #: runs simulated together in one numpy batch by :mod:`vs_lines.plants.kinematic_run` (a sweep's chunk); None:
    #: the plant servoes one run at a time, a few runs per worker process
    sweep_batch: int | None = None

    def __post_init__(self) -> None:
        unknown = sorted(set(self.serves) - set(COMMANDS))
        if unknown:
            raise ValueError(f"plant {self.name!r} serves unknown commands {unknown}")
        missing = [c for c in COMMANDS if c not in self.serves and c not in self.refusals]
        if missing:
            raise ValueError(f"plant {self.name!r} says no reason for not serving {missing}")

    @property
    def batched(self) -> bool:
        """Its runs go through the batched simulator (:func:`vs_lines.plants.kinematic_run.simulate`), many at once."""
        return self.sweep_batch is not None

    def serves_command(self, command: str) -> bool:
        """Whether ``command`` takes this plant."""
        return command in self.serves

    def refusal(self, command: str) -> str:
        """Why ``command`` does not take this plant (empty if it does)."""
        return "" if command in self.serves else self.refusals.get(command, f"{command} does not take it")


_TRACK = "track reads recorded frames (the replay plant): record with --record and track the recording"

#: The registered plants, by name, in the order ``--help`` lists them after the command's default.
PLANTS: Final = MappingProxyType({entry.name: entry for entry in (
    PlantEntry(
        KINEMATIC, "the ideal camera moved by the screw, exact features of the part's 3D lines (numpy only; fast, "
        "batched)", "vs_lines.loop.run_kinematic", serves=("run", "sweep"),
        refusals={
            "weld": "the kinematic plant has no arm or torch to weld with: weld in the cell, --sim mujoco",
            "calibrate": "the kinematic plant's ideal camera is exact: there is nothing to calibrate",
            "snapshot": "the kinematic plant renders no image: snapshots are of the cell",
            "track": _TRACK,
        },
        feature_conditions=True, sweep_batch=50),
    PlantEntry(
        MUJOCO, "the welding cell: the eye-in-hand camera rendered by MuJoCo, the arm through Pinocchio",
        "vs_lines.loop.run_cell", serves=("run", "sweep", "weld", "calibrate", "snapshot"), refusals={"track": _TRACK},
        renders=True, has_arm=True, keeps_outputs=True),
    PlantEntry(
        REPLAY, "recorded frames (images, a video, a vs-lines .rrd) fed to the vision and a law, no actuator",
        "vs_lines.loop.run_replay", serves=("track",),
        refusals={
            **dict.fromkeys(("run", "sweep", "weld"), "the replay plant has no actuator: run the vision and a law "
                            "on recorded frames with `vs-lines track SOURCE`"),
            "calibrate": "the replay plant has no arm to pose the target: calibrate the cell's camera, or a real "
                         "one with OpenCV",
            "snapshot": "the replay plant renders no image: snapshots are of the cell",
        },
        actuated=False, ground_truth=False),
)})

#: Each command's plant when ``--sim`` is not given.
DEFAULTS: Final = MappingProxyType({"run": MUJOCO, "sweep": KINEMATIC, "weld": MUJOCO, "calibrate": MUJOCO,
                                    "snapshot": MUJOCO, "track": REPLAY})


def names() -> tuple[str, ...]:
    """Every registered plant's name."""
    return tuple(PLANTS)


def plant(name: str) -> PlantEntry:
    """The entry of the plant ``name``.

    Raises:
        ScenarioError: an unknown name, naming the plants (and the nearest, if one is near).
    """
    try:
        return PLANTS[name]
    except (KeyError, TypeError):
        raise ScenarioError(f"--sim {name!r}: no such plant{did_you_mean(str(name), names())}") from None


def default(command: str) -> str:
    """The plant ``command`` uses when none is given."""
    return DEFAULTS[_command(command)]


def choices(command: str, **properties: bool) -> tuple[str, ...]:
    """The plants that serve ``command``, its default first, then in registry order; with ``properties``
    (``renders=True``), only those whose entry has them."""
    first = default(command)
    served = [e.name for e in PLANTS.values() if e.serves_command(command)
              and all(getattr(e, key) == value for key, value in properties.items())]
    return tuple(([first] if first in served else []) + [name for name in served if name != first])


def check_serves(name: str, command: str) -> PlantEntry:
    """The entry of ``name`` if ``command`` takes that plant.

    Raises:
        ScenarioError: an unknown plant (naming the choices), or one that does not serve ``command`` (with
            the reason in words); the CLI exits 2.
    """
    try:
        entry = plant(name)
    except ScenarioError:
        raise ScenarioError(f"{command} --sim {name!r}: no such plant"
                            f"{did_you_mean(str(name), choices(command))}") from None
    if not entry.serves_command(command):
        raise ScenarioError(f"{command} --sim {name}: {entry.refusal(command)}"
                            f" (plants for {command}: {', '.join(choices(command)) or 'none'})")
    return entry


def plants_help(command: str) -> str:
    """``--sim``'s help text for ``command``: each plant it takes with its one line, and the others' reason."""
    served = "; ".join(f"{name}{' (default)' if name == default(command) else ''}: {PLANTS[name].doc}"
                       for name in choices(command))
    refused = "; ".join(f"not {e.name}: {e.refusal(command)}" for e in PLANTS.values()
                        if not e.serves_command(command))
    return f"plant: {served}" + (f" ({refused})" if refused else "")


def _command(command: str) -> str:
    if command not in COMMANDS:
        raise ValueError(f"{command!r} is not a command that takes a plant ({', '.join(COMMANDS)})")
    return command
