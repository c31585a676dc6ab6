"""Bad configurations raise balancebot.ConfigError (a ValueError) with the program's message."""
import pytest


def expect_same(bb, cli, call, argv):
    with pytest.raises(bb.ConfigError) as e:
        call()
    p = cli(*argv, check=False)
    assert p.returncode == 2, argv
    assert p.stderr.strip() == f"balancebot: {e.value}", argv
    assert isinstance(e.value, ValueError) and isinstance(e.value, bb.Error)
    return e.value


def test_bad_config_file_names_file_line_and_key(bb, cli, tmp_path):
    cfg = tmp_path / "robot.yaml"
    cfg.write_text("robot:\n  body_mass_kg: -1\n")
    err = expect_same(bb, cli, lambda: bb.design(config=cfg), ["design", "--config", cfg])
    assert f"{cfg}:2" in str(err) and "robot.body_mass_kg" in str(err)
    issue = err.issues[0]
    assert issue["source"] == str(cfg) and issue["line"] == 2 and issue["key"] == "robot.body_mass_kg" and issue["reason"]


def test_unknown_key_and_bad_override(bb, cli):
    err = expect_same(bb, cli, lambda: bb.linear_model(sets=["robot.body_mass=1"]), ["design", "--set", "robot.body_mass=1"])
    assert "robot.body_mass" in str(err)
    expect_same(bb, cli, lambda: bb.config_yaml(sets=["control.dt_s=abc"]), ["config", "--set", "control.dt_s=abc"])
    expect_same(bb, cli, lambda: bb.sim("balance", sets=["control.dt_s=-1"]), ["sim", "--scenario", "balance", "--set", "control.dt_s=-1"])


def test_missing_and_malformed_files(bb, cli, tmp_path):
    expect_same(bb, cli, lambda: bb.design(config=tmp_path / "none.yaml"), ["design", "--config", tmp_path / "none.yaml"])
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: [1, 2\n")
    expect_same(bb, cli, lambda: bb.design(config=bad), ["design", "--config", bad])


def test_config_yaml_equals_the_program(bb, cli):
    assert bb.config_yaml(sets=["control.dt_s=0.005"]) == cli("config", "--set", "control.dt_s=0.005").stdout
