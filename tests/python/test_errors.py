"""pkmlab's errors from Python: the program's messages, as exceptions of the matching class."""

import pytest

import pkmlab
from conftest import CONFIGS, cli_error


def test_a_bad_configuration_gives_the_programs_message(exe, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((CONFIGS / "simulate_pbrc.toml").read_text().replace("[simulation]", "[simulation]\nspeed = 2", 1))
    message = cli_error(exe, "simulate", "--config", bad, "--out", tmp_path / "out")
    with pytest.raises(pkmlab.ConfigError) as e:
        pkmlab.simulate(bad)
    assert str(e.value) == message
    assert "unknown key 'simulation.speed'" in message


def test_a_value_out_of_range_names_the_field(exe, tmp_path):
    bad = tmp_path / "heavy.toml"
    bad.write_text((CONFIGS / "paper.toml").read_text().replace("m_p = 3.982", "m_p = -1.0"))
    message = cli_error(exe, "draw", "--config", bad, "--out", tmp_path / "out")
    with pytest.raises(pkmlab.ConfigError) as e:
        pkmlab.draw(bad, out=str(tmp_path / "out"))
    assert str(e.value) == message and "masses.m_p" in message
    with pytest.raises(pkmlab.ConfigError, match="masses.m_p"):
        pkmlab.draw({"masses": {"m_p": -1.0}}, out=str(tmp_path / "out"))
    assert not (tmp_path / "out").exists()


def test_an_unreachable_point_gives_the_programs_message(exe, tmp_path):
    message = cli_error(exe, "kinematics", "--config", CONFIGS / "paper.toml", "--point", 0, 5, 0)
    with pytest.raises(pkmlab.KinematicsError) as e:
        pkmlab.Machine("prc3").kinematics([0, 5, 0])
    assert str(e.value) == message
    assert isinstance(e.value, pkmlab.Error) and isinstance(e.value, RuntimeError)


def test_a_dict_with_a_value_toml_cannot_hold():
    with pytest.raises(pkmlab.Error, match="simulation.t_end"):
        pkmlab.simulate({"simulation": {"t_end": None}})
    with pytest.raises(pkmlab.Error, match="a file path"):
        pkmlab.simulate(3.0)
