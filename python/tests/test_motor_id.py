"""motor_id: the same document as `balancebot motor-id --json` on a bench log.

The project commits no motor log: the log is the simulated bench run the
motor-id docs use (sim --scenario motor-test), made here by the program."""
import json

import pytest


@pytest.fixture(scope="module")
def bench(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    cli("sim", "--scenario", "motor-test", "--seed", 4, "--set", "bench.motor.hold_s=2", "--out", out, "--quiet")
    with open(out / "summary.json") as f:
        truth = json.load(f)["motor_test"]["motors"]
    return out, truth


@pytest.mark.parametrize("side,extra", [("left", {}), ("right", {"coulomb": True, "settle": 0.3})])
def test_motor_id_equals_the_program(bb, cli_json, bench, side, extra):
    out, truth = bench
    log = out / f"motor_{side}.csv"
    r_ohm = truth[side]["true"]["resistance_ohm"]
    argv = ["motor-id", "--input", log, "--resistance", r_ohm, "--side", side]
    if extra.get("coulomb"):
        argv.append("--coulomb")
    if "settle" in extra:
        argv += ["--settle", extra["settle"]]
    want = cli_json(*argv)
    got = bb.motor_id(str(log), resistance=r_ohm, side=side, **extra)
    assert got == want
    # And it identifies the simulated motor (2 %, as tests/motor_id_test.sh).
    assert got["K"]["value"] == pytest.approx(truth[side]["true"]["torque_constant_nm_per_a"], rel=0.02)
    assert got["config"][f"motors.{side}.resistance_ohm"] == r_ohm


def test_motor_id_bad_input_raises_the_program_message(bb, cli, bench, tmp_path):
    out, _ = bench
    log = out / "motor_left.csv"
    with pytest.raises(ValueError) as e:
        bb.motor_id(log, resistance=-6)
    p = cli("motor-id", "--input", log, "--resistance", -6, check=False)
    # the program's message, the option named as each caller spells it
    assert p.returncode == 2 and p.stderr.strip() == f"balancebot: {e.value}".replace("resistance:", "--resistance:", 1)
    assert str(e.value) == "resistance: the coil resistance must be a finite number > 0, got -6"
    with pytest.raises(ValueError, match="^side: must be left or right"):
        bb.motor_id(log, resistance=6, side="middle")
    with pytest.raises(ValueError, match="^settle: must be a finite number >= 0"):
        bb.motor_id(log, resistance=6, settle=-1)
    # A log with a non-finite value: file and line named.
    lines = log.read_text().splitlines()
    fields = lines[9].split(",")
    fields[-1] = "nan"
    lines[9] = ",".join(fields)
    bad = tmp_path / "nan.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(bb.MeasurementError) as e:
        bb.motor_id(bad, resistance=6)
    assert "nan.csv:10: column 'encoder': not a finite number" in str(e.value)
    p = cli("motor-id", "--input", bad, "--resistance", 6, check=False)
    assert p.returncode == 2 and p.stderr.strip() == f"balancebot: motor-id: {e.value}"
    with pytest.raises(bb.MeasurementError, match="cannot open|No such file|not found"):
        bb.motor_id(tmp_path / "missing.csv", resistance=6)
