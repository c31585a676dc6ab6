"""examples/python_design.py runs, prints what it computes and what docs/python.md shows."""
import os
import re
import subprocess
import sys

from conftest import ROOT


def test_example_script(bb, tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "python_design.py"), str(tmp_path / "plot.png")],
                       capture_output=True, text=True, cwd=tmp_path,
                       env={**os.environ, "PYTHONPATH": os.path.dirname(bb.__file__)})
    assert p.returncode == 0, p.stderr
    out = p.stdout
    d = bb.design()
    k = re.search(r"^LQR gain K = \[(.*)\]$", out, re.M)
    assert k, out
    got = [float(x) for x in k.group(1).split(",")]
    assert got == [float(f"{v:.6g}") for v in d["lqr"]["K"].ravel()]
    assert re.search(r"^Riccati residual \(NumPy\): [0-9.e+-]+ \(ok\)$", out, re.M), out
    assert re.search(r"^balance \(lqr, seed 1\): [0-9.]+ s simulated, fell: False$", out, re.M), out
    m = re.search(r"^max \|theta\| after release = ([0-9.e+-]+) rad$", out, re.M)
    assert m and 0 < float(m.group(1)) < 0.05, out
    # The step's characteristics from the telemetry equal summary.json's.
    py = re.search(r"^step-position: (rise time .*)$", out, re.M)
    js = re.search(r"^summary.json:  (rise time .*)$", out, re.M)
    assert py and js and py.group(1) == js.group(1), out
    assert ("plot: " in out) == os.path.exists(tmp_path / "plot.png")
    # docs/python.md shows this output: the first ```text block after "prints".
    doc = (ROOT / "docs" / "python.md").read_text()
    block = doc[doc.index("```text\n", doc.index("examples/python_design.py\n```")) + 8:]
    shown = block[:block.index("```")].splitlines()
    assert shown[-1] == "..."
    lines = out.splitlines()
    assert lines[:len(shown) - 1] == shown[:-1]
    assert len(lines) == len(shown)
