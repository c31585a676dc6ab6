"""sim: the same telemetry and summary as `balancebot sim` for the same scenario and seed."""
import csv
import json

import numpy as np
import pytest


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {name: np.array([float(r[i]) if r[i] != "" else np.nan for r in body]) for i, name in enumerate(header)}
    return header, cols


@pytest.mark.parametrize("args", [
    dict(scenario="balance", controller="lqr", seed=3, duration=4.0),
    dict(scenario="push", controller="pid", seed=7, duration=3.0, impulse=0.3, faults=["imu-dropout@1.5:0.1"]),
])
def test_sim_equals_the_program(bb, cli, tmp_path, args):
    cmd = ["sim", "--scenario", args["scenario"], "--controller", args["controller"], "--seed", args["seed"],
           "--duration", args["duration"], "--out", tmp_path, "--quiet"]
    if "impulse" in args:
        cmd += ["--impulse", args["impulse"]]
    for f in args.get("faults", []):
        cmd += ["--fault", f]
    cli(*cmd)
    run = bb.sim(**args)
    header, want = read_csv(tmp_path / "telemetry.csv")
    tel = run["telemetry"]
    # Same columns in the same order (the one column table), and the documented list.
    assert list(tel) == header
    assert [c["name"] for c in bb.telemetry_columns()] == header
    n = len(want["t"])
    assert n > 100
    for name in header:
        got = tel[name]
        assert got.dtype == np.float64 and got.shape == (n,), name
        # Shortest round-trip decimals in the CSV: equal to the last bit, NaN where empty.
        np.testing.assert_array_equal(got, want[name], err_msg=name)
    with open(tmp_path / "summary.json") as f:
        summary = json.load(f)
    # The file's summary also says where the files went; the rest is the same.
    del summary["outputs"]
    got = dict(run["summary"])
    assert "outputs" not in got
    assert got == summary


def test_sim_out_writes_the_run_files(bb, tmp_path):
    run = bb.sim("balance", seed=2, duration=1.0, out=tmp_path)
    assert (tmp_path / "telemetry.csv").exists() and (tmp_path / "config.yaml").exists()
    with open(tmp_path / "summary.json") as f:
        assert json.load(f) == run["summary"]
    mem = bb.sim("balance", seed=2, duration=1.0)
    for name, col in mem["telemetry"].items():
        np.testing.assert_array_equal(col, run["telemetry"][name], err_msg=name)


def test_scenarios_listed(bb, cli):
    names = [s["name"] for s in bb.scenarios()]
    listing = cli("sim", "--list").stdout
    for n in names:
        assert f"  {n}: " in listing
    assert "balance" in names and "square" in names
    # in Python's words: the keywords sim() takes, not the program's flags
    square = next(s for s in bb.scenarios() if s["name"] == "square")
    assert square["options"] == "side laps direction"
    assert "(side M, default 1; laps N" in square["description"]
    values = {"direction": "cw", "laps": 1}
    for s in bb.scenarios():
        assert "--" not in s["description"] and "{" not in s["description"], s
        for option in s["options"].split():  # each a keyword sim() takes for that scenario
            if option != "waypoints":  # (needs a file)
                bb.sim(s["name"], duration=0.0, **{option: values.get(option, 0.1)})


def test_sim_bad_options_raise_the_program_message_in_python_words(bb, cli, tmp_path):
    # The same message as the program's, each option named as the caller
    # spells it: the keyword here, the flag there.
    cases = [
        (dict(scenario="balanse"), ["--scenario", "balanse"], [("--scenario", "scenario")]),
        (dict(scenario="balance", side=0.5), ["--scenario", "balance", "--side", "0.5"], [("--side", "side")]),
        (dict(scenario="balance", faults=["nosuch@1"]), ["--scenario", "balance", "--fault", "nosuch@1"], [("--fault", "faults")]),
        (dict(scenario="balance", controller="mpc"), ["--scenario", "balance", "--controller", "mpc"], [("--controller", "controller")]),
        (dict(scenario="push", impulse=20.0), ["--scenario", "push", "--impulse", "20"], [("--impulse", "impulse")]),
        (dict(scenario="tilt-recovery", initial_tilt=2.0), ["--scenario", "tilt-recovery", "--initial-tilt", "2"],
         [("--initial-tilt", "initial_tilt")]),
        (dict(scenario="balance", duration=1e9), ["--scenario", "balance", "--duration", "1e9"],
         [("--duration", "duration"), ("--force", "force")]),
    ]
    for kwargs, argv, names in cases:
        with pytest.raises(bb.ScenarioError) as e:
            bb.sim(**kwargs)
        p = cli("sim", *argv, "--out", tmp_path / "x", check=False)
        assert p.returncode == 2, argv
        program = p.stderr.strip().removeprefix("balancebot: ")
        for flag, keyword in names:
            assert flag in program, (argv, program)
            program = program.replace(flag, keyword)
        assert str(e.value) == program, argv
        assert "--" not in str(e.value), str(e.value)
        assert isinstance(e.value, ValueError)


def test_sim_unwritable_out_raises(bb, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(bb.Error, match="cannot create the output directory"):
        bb.sim("balance", duration=0.5, out=blocker / "run")
    with pytest.raises(TypeError):
        bb.sim("balance", seed=-1)
