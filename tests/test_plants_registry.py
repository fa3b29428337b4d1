"""The plant registry (vs_lines/plants): the plants each command takes, the reason for the others (exit 2),
an unknown plant named with the choices, and no plant's name compared anywhere else in vs_lines."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from vs_lines.cli import EXIT_BAD_INPUT, main
from vs_lines.config.scenario import ONLY_IN, load_scenario
from vs_lines.errors import ScenarioError
from vs_lines.plants import (
    COMMANDS,
    KINEMATIC,
    MUJOCO,
    PLANTS,
    REPLAY,
    check_serves,
    choices,
    default,
    names,
    plant,
    plants_help,
)

ROOT = Path(__file__).resolve().parents[1]
NO_ACTUATOR = "the replay plant has no actuator: run the vision and a law on recorded frames with `vs-lines track"


def test_the_three_plants_and_the_choices_of_each_command():
    """The contract's orders: `run --sim mujoco|kinematic` (default mujoco), `sweep --sim kinematic|mujoco`
    (default kinematic), weld only in the cell; replay only for track."""
    assert names() == (KINEMATIC, MUJOCO, REPLAY) == ("kinematic", "mujoco", "replay")
    assert choices("run") == ("mujoco", "kinematic") and default("run") == "mujoco"
    assert choices("sweep") == ("kinematic", "mujoco") and default("sweep") == "kinematic"
    assert choices("weld") == choices("calibrate") == choices("snapshot") == ("mujoco",)
    assert choices("track") == ("replay",)
    assert choices("run", renders=True) == choices("run", has_arm=True) == ("mujoco",)
    assert choices("sweep", batched=True) == ("kinematic",)


def test_every_plant_says_why_for_each_command_it_does_not_serve():
    """A reason in words for every command a plant refuses; the default of each command serves it."""
    for entry in PLANTS.values():
        for command in COMMANDS:
            assert entry.serves_command(command) or len(entry.refusal(command)) > 20, (entry.name, command)
    for command in COMMANDS:
        assert plant(default(command)).serves_command(command)
    assert plant(REPLAY).refusal("run").startswith(NO_ACTUATOR) and not plant(REPLAY).actuated


def test_the_facts_code_decides_on():
    """What the string compares decided: the cell renders and has an arm and keeps its outputs; the kinematic
    plant is batched (chunks of 50) and takes the robustness conditions; the replay has no ground truth."""
    kinematic, cell, replay = plant(KINEMATIC), plant(MUJOCO), plant(REPLAY)
    assert kinematic.batched and kinematic.sweep_batch == 50 and kinematic.feature_conditions
    assert not (kinematic.renders or kinematic.has_arm or kinematic.keeps_outputs)
    assert cell.renders and cell.has_arm and cell.keeps_outputs and not cell.batched and cell.ground_truth
    assert not (replay.ground_truth or replay.actuated or replay.batched)


def test_unknown_and_refused_plants_raise_the_input_error():
    """An unknown name: did-you-mean and the choices; a refused one: the reason and the choices."""
    with pytest.raises(ScenarioError, match=r"did you mean 'kinematic'\? valid: kinematic, mujoco, replay"):
        plant("kinematik")
    with pytest.raises(ScenarioError, match=r"run --sim replay: the replay plant has no actuator.*mujoco, kinematic"):
        check_serves("replay", "run")
    assert check_serves("kinematic", "sweep") is plant("kinematic")


@pytest.mark.parametrize(("argv", "reason"), [
    (["run", "--sim", "replay"], NO_ACTUATOR),
    (["sweep", "--sim", "replay"], NO_ACTUATOR),
    (["weld", "--sim", "replay"], NO_ACTUATOR),
    (["weld", "--sim", "kinematic"], "the kinematic plant has no arm or torch to weld with: weld in the cell, "
                                     "--sim mujoco"),
    (["track", "frames", "--results", "f.jsonl", "--sim", "mujoco"], "track reads recorded frames"),
    (["snapshot", "--sim", "kinematic"], "the kinematic plant renders no image"),
    (["calibrate", "--out", "c.yaml", "--sim", "replay"], "the replay plant has no arm to pose the target"),
])
def test_a_plant_the_command_does_not_take_exits_2_with_the_reason(capsys, argv, reason):
    """Before anything runs: exit 2, the registry's reason on stderr (not argparse's "invalid choice")."""
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == EXIT_BAD_INPUT and reason in err and "invalid choice" not in err, err


@pytest.mark.parametrize(("command", "named"), [("run", "mujoco, kinematic"), ("sweep", "kinematic, mujoco"),
                                                 ("weld", "mujoco")])
def test_an_unknown_plant_exits_2_naming_the_choices(capsys, command, named):
    """`--sim mujuco`: exit 2, did you mean 'mujoco', and the plants the command takes."""
    with pytest.raises(SystemExit) as info:
        main([command, "--sim", "mujuco"])
    err = capsys.readouterr().err
    assert info.value.code == EXIT_BAD_INPUT and f"did you mean 'mujoco'? valid: {named})" in err, err


def test_the_cli_help_comes_from_the_registry(capsys):
    """`run --help` shows `--sim {mujoco,kinematic}` and each plant's line, and why not replay."""
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = "".join(capsys.readouterr().out.split())  # argparse wraps lines, at hyphens too
    assert "--sim{mujoco,kinematic}" in out and "".join(plants_help("run").split()) in out


def test_the_library_refuses_a_plant_a_study_does_not_take():
    """SweepSpec and run_scenario ask the registry too (exit 2 from the CLI, ScenarioError from Python)."""
    from vs_lines.loop.run import run_scenario
    from vs_lines.studies.sweep import SweepSpec

    scenario = load_scenario("translation")
    with pytest.raises(ScenarioError, match="no actuator"):
        SweepSpec(scenario, sim=REPLAY)
    with pytest.raises(ScenarioError, match="run_scenario runs the batched simulator"):
        run_scenario(scenario, MUJOCO)
    with pytest.raises(ScenarioError, match="no such plant"):
        scenario.check_plant("kinematik")


def test_the_scenario_keys_one_plant_honours_are_keyed_by_registered_plants():
    assert set(ONLY_IN) <= set(names())


def test_the_registry_imports_nothing_heavy():
    """`import vs_lines.plants` loads none of MuJoCo, Pinocchio, OpenCV or rerun."""
    code = ("import sys, vs_lines.plants; heavy = {'mujoco', 'pinocchio', 'cv2', 'rerun'}; "
            "loaded = sorted(heavy & {m.split('.')[0] for m in sys.modules}); assert not loaded, loaded")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    subprocess.run([sys.executable, "-c", code], env=env, check=True, timeout=120)


#: Quoted "kinematic"/"mujoco" outside vs_lines/plants that are not plant names: MJCF's XML root tag, and the
#: cell's `driving = "physics" | "kinematic"` setting. (path relative to vs_lines/, a text on the line)
NOT_PLANT_NAMES = (
    ("model/arm.py", '"mujoco": read_mjcf_chain'),  # the root tag of an MJCF file
    ("model/mjcf.py", 'read_root(path, source, "mujoco"'),
    ("cell/assets.py", 'SubElement(root, "mujoco")'),
    ("settings.py", 'DRIVING = Spec("choice", "physics", choices=("physics", "kinematic"))'),
    ("cell/config.py", 'driving: Literal["physics", "kinematic"]'),
    ("cell/state.py", 'cell.config.driving == "kinematic"'),
    ("loop/setups.py", 'driving: Literal["physics", "kinematic"]'),
    ("cli.py", 'EXTRAS = {"mujoco": "cell"'),  # the module mujoco, which the cell extra installs
)
QUOTED_NAME = re.compile(r"""(["'])(kinematic|mujoco)\1""")


def test_no_plant_name_is_compared_outside_the_registry():
    """Only vs_lines/plants spells a plant's name; code elsewhere asks the registry (its names or an entry's
    properties). A quoted "kinematic" or "mujoco" elsewhere fails, unless it is one of NOT_PLANT_NAMES."""
    package = ROOT / "vs_lines"
    found = []
    for path in sorted(package.rglob("*.py")):
        relative = path.relative_to(package)
        if relative.parts[0] == "plants":
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if QUOTED_NAME.search(line) and not any(relative.as_posix() == where and text in line
                                                    for where, text in NOT_PLANT_NAMES):
                found.append(f"vs_lines/{relative}:{number}: {line.strip()}")
    assert not found, "plant names outside vs_lines/plants (ask the registry):\n" + "\n".join(found)


@pytest.mark.parametrize("name", names())
def test_each_plant_names_the_module_that_runs_it(name):
    """One runner for every plant: the registry names each plant's runner module, which exposes
    run(scenario, request) -> RunOutcome, the one signature vs_lines.loop.run.run calls."""
    import importlib
    import inspect

    module = importlib.import_module(plant(name).runner)
    assert list(inspect.signature(module.run).parameters) == ["scenario", "request"]


def test_the_runner_dispatches_through_the_registry(monkeypatch):
    """vs_lines.loop.run.run asks the registry which module runs the plant (and whether the command takes it):
    a plant's entry pointing elsewhere runs there; a plant the command does not take is refused with the
    registry's reason; the replay plant without frames says what it needs."""
    import dataclasses
    import types

    from vs_lines.errors import ReplayError
    from vs_lines.loop import run as runner
    from vs_lines.plants import registry

    scenario = load_scenario("translation")
    seen = []
    fake = types.ModuleType("fake_runner")
    fake.run = lambda scenario, request: seen.append((scenario.name, request.max_steps)) or "ran"  # type: ignore
    monkeypatch.setitem(sys.modules, "fake_runner", fake)
    entries = dict(registry.PLANTS)
    entries[KINEMATIC] = dataclasses.replace(entries[KINEMATIC], runner="fake_runner")
    monkeypatch.setattr(registry, "PLANTS", entries)
    assert runner.run(scenario, KINEMATIC, runner.RunRequest(max_steps=3)) == "ran"
    assert seen == [("translation", 3)]
    with pytest.raises(ScenarioError, match="no actuator"):
        runner.run(scenario, REPLAY)
    with pytest.raises(ReplayError, match="recorded frames"):
        runner.run(scenario, REPLAY, command="track")
