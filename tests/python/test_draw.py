"""Pictures from Python: the same bytes as the program's, and a refused pose that writes
nothing."""

import json

import pytest

import pkmlab
from conftest import CONFIGS, run_cli


@pytest.mark.parametrize("config,machine", [("paper.toml", "prc3"), ("delta.toml", "delta")])
def test_draw_gives_the_programs_pictures(exe, tmp_path, config, machine):
    run_cli(exe, "draw", "--config", CONFIGS / config, "--trajectory", "--out", tmp_path / "cli")
    files = pkmlab.draw(CONFIGS / config, trajectory=True, out=str(tmp_path / "py"))
    names = sorted(p.split("/")[-1] for p in files)
    assert names == sorted([f"{machine}_home.png", f"{machine}_home.pdf", f"{machine}_trajectory.gif", "run.json"])
    for n in names:
        if n == "run.json":
            continue
        assert (tmp_path / "py" / n).read_bytes() == (tmp_path / "cli" / n).read_bytes(), n
    run = json.loads((tmp_path / "py" / "run.json").read_text())
    assert run["machine"] == machine
    assert {p["name"]: p["value"] for p in run["parameters"]} == pkmlab.Machine(machine).parameters


def test_a_pose_from_a_dict_and_a_refused_point(tmp_path):
    files = pkmlab.draw({"machine": {"type": "delta"}}, point=[0.1, 0.0, -0.9], out=str(tmp_path / "a"))
    assert any(f.endswith("delta_pose.png") for f in files)
    with pytest.raises(pkmlab.KinematicsError, match="unreachable"):
        pkmlab.draw({"machine": {"type": "delta"}}, point=[0.0, 0.0, -3.0], out=str(tmp_path / "b"))
    assert not (tmp_path / "b").exists()


@pytest.mark.parametrize("machine", [t["name"] for t in pkmlab.machine_types()
                                     if pkmlab.Machine(t["name"]).has_orientation])
def test_a_machine_with_orientation_is_refused_before_drawing(tmp_path, machine):
    """The pictures' study takes a point (x, y, z) and 3-DOF poses: a machine with orientation is
    refused with a message rather than drawn from a pose it cannot hold."""
    with pytest.raises(pkmlab.Error, match="orientation"):
        pkmlab.draw({"machine": {"type": machine}}, out=str(tmp_path / "h"))
    assert not (tmp_path / "h").exists()
