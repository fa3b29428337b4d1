"""Every key is honoured by the simulator that runs it, or refused naming the key and the simulator: the
kinematic simulator refuses the cell's keys, the cell refuses `[control] translation_law` and `[laser]
enabled = false` (it runs eq 49 and always uses its laser); a key at its default value changes nothing and
passes."""

from __future__ import annotations

import pytest

from faults.harness import KINEMATIC, fingerprint, scenario_file, vs_lines


@pytest.mark.parametrize(("extra", "named"), [
    ('\n[imaging]\npreset = "harsh"\n[cell]\nlost_cycles = 3\n',
     ['[cell] lost_cycles = 3 is not used by --sim kinematic', '[imaging] preset = "harsh" is not used']),
    ('\n[robot]\nmodel = "ur10"\n', ['[robot] model = "ur10" is not used by --sim kinematic (only by --sim mujoco)']),
    ("\n[part]\nposition = [0.9, 0.5, 0.1]\n", ["[part] position = [0.9, 0.5, 0.1] is not used by --sim kinematic"]),
])
@pytest.mark.parametrize("command", [KINEMATIC, ("sweep", "--runs", "1", "--results", "r.jsonl")])
def test_the_kinematic_simulator_refuses_the_cells_keys(tmp_path, extra, named, command):
    """Cell-only keys given to a kinematic run or sweep: exit 2 naming each key and the simulator."""
    scenario_file(tmp_path, extra=extra)
    before = fingerprint(tmp_path)
    done = vs_lines(*command, "--scenario", "mine.toml", cwd=tmp_path)
    assert done.status == 2 and all(text in done.stderr for text in named), done.stderr
    assert fingerprint(tmp_path) == before


@pytest.mark.parametrize(("change", "named"), [
    (("[control]\n", '[control]\ntranslation_law = "depth_weighted"\n'),
     '[control] translation_law = "depth_weighted" is not used by --sim mujoco (only by --sim kinematic)'),
    (("[control]\n", "[laser]\nenabled = false\n[control]\n"), "[laser] enabled = false is not used by --sim mujoco"),
])
@pytest.mark.parametrize("command", [("run", "--render", "fast"), ("weld",)])
def test_the_cell_refuses_what_it_would_ignore(tmp_path, change, named, command):
    """`[control] translation_law = "depth_weighted"` or `[laser] enabled = false` in the cell: exit 2 naming
    the key, before the cell is built; nothing written."""
    path = scenario_file(tmp_path)
    path.write_text(path.read_text().replace(*change))
    before = fingerprint(tmp_path)
    done = vs_lines(*command, "--scenario", "mine.toml", cwd=tmp_path)
    assert done.status == 2 and named in done.stderr, done.stderr
    assert fingerprint(tmp_path) == before


def test_a_cell_key_at_its_default_passes_the_kinematic_simulator(tmp_path):
    """`[scene] preset = "clean"` (the default) changes nothing: the kinematic run goes ahead."""
    scenario_file(tmp_path, extra='\n[scene]\npreset = "clean"\n')
    done = vs_lines(*KINEMATIC, "--scenario", "mine.toml", cwd=tmp_path)
    assert done.status == 1 and done.summary()["steps"] == 50
