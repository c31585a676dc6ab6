#!/usr/bin/env python3
"""Mutation check: do the tests fail when the code is wrong? (docs/testing.md)

Applies the source mutations of tools/mutants.txt one at a time to a scratch
copy of the tree (never to the tree itself), rebuilds it incrementally, runs
the fast suite, and prints the mutants the suite did not catch (survivors)
and the score: killed / (mutants that built and are not declared equivalent).

    python3 tools/mutation_check.py                 # every mutant
    python3 tools/mutation_check.py --only safety.tip_shift,io.csv_16_digits
    python3 tools/mutation_check.py --layer control --layer io
    python3 tools/mutation_check.py --list          # the mutants, nothing run
    python3 tools/mutation_check.py --check         # the list is current and covers every layer
    python3 tools/mutation_check.py --markdown out/mutation.md

The scratch copy lives in build-mutation/ (--scratch DIR): tree/ holds a copy
of every tracked and untracked-but-not-ignored file (plus the report's uPlot
files from web/report/node_modules), tree/build/ its Release build. Files are
copied only when their content differs, so a second run rebuilds only what
changed. A mutant is written into the copy and restored from the original
when it is done, whatever happens (exception, Ctrl-C, SIGTERM); a copy left
mutated by a killed run (SIGKILL) is put right by the next run's sync.

The fast suite (per mutant, stopping at the first failure, each part with a
timeout): the GoogleTest binary balancebot_tests in --shards parallel shards,
then the quick command-line tests of FAST_SCRIPTS. A mutant is
  killed       a test failed or timed out,
  survived     every test passed,
  stillborn    it did not compile (not counted; fix the list),
  build-timeout  its rebuild took longer than --build-timeout (not counted; run it again),
  equivalent   declared so in the list, with the reason (not run, not counted).
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Command-line tests in the fast suite: each a few seconds, together they check
# values the unit tests do not reach (the program's own wiring, generated docs
# that pin every parameter's default, the fixtures of the design and the
# telemetry of 21 runs).
FAST_SCRIPTS = [
    "tests/design_values_test.sh",
    "tests/odometry_paths_test.sh",
    "tests/square_metrics_test.sh",
    "tests/generated_files_test.sh",
    "tests/telemetry_fixtures_test.sh",
    "tests/design_cli_test.sh",
    "tests/odometry_cli_test.sh",
    "tests/scenario_defaults_test.sh",
]

# Command-line tests run, after the fast suite, only for the mutants of the
# layers they exercise: the robot's code path on simulated devices, whose
# start-up, supervisor and bad-input checks no unit test reaches (about 15 s).
LAYER_SCRIPTS = {
    "robot": ["tests/run_pil_test.sh", "tests/board_cli_test.sh"],
    "pil": ["tests/run_pil_test.sh"],
    "onboard": ["tests/run_pil_test.sh", "tests/service_pil_test.sh"],
    # A killed run's folder (SIGKILL in the middle of a run).
    "scenarios": ["tests/bad_input_test.sh"],
    # The Debian package: its dependencies, files and lintian (about 20-100 s).
    "cmake": ["tests/package_test.sh"],
}


class Mutant:
    def __init__(self, ident, op, path, line_no):
        self.id = ident
        self.op = op
        self.path = path
        self.line_no = line_no  # in the list file
        self.find = None
        self.replace = None
        self.equivalent = None
        self.note = None

    @property
    def layer(self):
        parts = Path(self.path).parts
        return parts[2] if len(parts) > 3 and parts[0] == "src" else parts[0]


OPERATORS = {"sign", "cmp", "drop", "const", "off-by-one"}


def parse_mutants(path):
    """The list format (tools/mutants.txt):
        @ ID OPERATOR FILE
        - exact text of the original (must occur exactly once in FILE)
        + its replacement
        = equivalent: why the mutant cannot change behaviour   (optional)
        # comment
    """
    mutants, cur = [], None
    for n, raw in enumerate(Path(path).read_text().splitlines(), 1):
        line = raw.rstrip("\n")
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        tag, rest = line[:2], line[2:]
        if line.startswith("@ "):
            fields = rest.split()
            if len(fields) != 3:
                raise SystemExit(f"{path}:{n}: expected '@ ID OPERATOR FILE'")
            if fields[1] not in OPERATORS:
                raise SystemExit(f"{path}:{n}: operator '{fields[1]}' is not one of {', '.join(sorted(OPERATORS))}")
            cur = Mutant(fields[0], fields[1], fields[2], n)
            mutants.append(cur)
        elif cur is None:
            raise SystemExit(f"{path}:{n}: text before the first '@' line")
        elif tag == "- ":
            cur.find = rest
        elif tag == "+ ":
            cur.replace = rest
        elif line.startswith("+"):  # "+" alone: replace by nothing (drop)
            cur.replace = ""
        elif tag == "= ":
            cur.equivalent = rest.removeprefix("equivalent:").strip()
        elif tag == "! ":
            cur.note = rest
        else:
            raise SystemExit(f"{path}:{n}: a line must start with '@ ', '- ', '+ ', '= ', '! ' or '#'")
    ids = set()
    for m in mutants:
        if m.find is None or m.replace is None:
            raise SystemExit(f"{path}:{m.line_no}: mutant {m.id} needs a '- ' and a '+ ' line")
        if m.id in ids:
            raise SystemExit(f"{path}:{m.line_no}: duplicate id {m.id}")
        ids.add(m.id)
    return mutants


def stale_mutants(mutants):
    """The mutants whose original text no longer occurs exactly once in their file."""
    stale = []
    for m in mutants:
        n = (ROOT / m.path).read_text().count(m.find) if (ROOT / m.path).exists() else 0
        if n != 1:
            stale.append(f"{m.id}: '{m.find}' occurs {n} times in {m.path}")
    return stale


def uncovered_layers(mutants):
    """Layers of src/balancebot/ (folders with a .cpp file) that no mutant touches."""
    layers = sorted(d.name for d in (ROOT / "src/balancebot").iterdir() if d.is_dir() and any(d.glob("*.cpp")))
    have = {m.layer for m in mutants}
    missing = [l for l in layers if l not in have]
    return [f"no mutant in the layer(s) {', '.join(missing)} of src/balancebot/"] if missing else []


def tree_files():
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                         capture_output=True, check=True).stdout.decode()
    files = [f for f in out.split("\0") if f and (ROOT / f).is_file()]
    uplot = ROOT / "web/report/node_modules/uplot/dist"
    if uplot.is_dir():
        files += [str(p.relative_to(ROOT)) for p in uplot.iterdir() if p.is_file()]
    return files


def sync(tree):
    """Copies the tree into the scratch copy where content differs; removes files no longer there."""
    tree.mkdir(parents=True, exist_ok=True)
    manifest = tree.parent / "manifest.json"
    old = set(json.loads(manifest.read_text())) if manifest.exists() else set()
    files = tree_files()
    copied = 0
    for f in files:
        src, dst = ROOT / f, tree / f
        data = src.read_bytes()
        if not dst.exists() or dst.read_bytes() != data:
            dst.parent.mkdir(parents=True, exist_ok=True)
            dst.write_bytes(data)
            shutil.copymode(src, dst)
            copied += 1
    for f in old - set(files):
        (tree / f).unlink(missing_ok=True)
    manifest.write_text(json.dumps(sorted(files)))
    return copied


CHILDREN = set()  # process groups of the commands running now (killed on a signal)


class Restorer:
    """Puts a mutated file back on exit, exception or signal (and stops the commands running)."""

    def __init__(self):
        self.path, self.data = None, None
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, self._on_signal)

    def arm(self, path, data):
        self.path, self.data = path, data

    def restore(self):
        if self.path is not None:
            self.path.write_bytes(self.data)
            self.path, self.data = None, None

    def _on_signal(self, signum, frame):
        for pid in list(CHILDREN):
            try:
                os.killpg(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.restore()
        print(f"\nmutation check: interrupted (signal {signum}); the scratch copy is restored", flush=True)
        os._exit(130)


def run(cmd, cwd, timeout, env=None, log=None):
    """Runs cmd in its own process group; returns (rc or 'timeout', seconds)."""
    t0 = time.monotonic()
    with open(log, "ab") if log else open(os.devnull, "wb") as out:
        p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        CHILDREN.add(p.pid)
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
            rc = "timeout"
        except BaseException:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
            raise
        finally:
            CHILDREN.discard(p.pid)
    return rc, time.monotonic() - t0


# Tests that measure wall-clock behaviour of threads (the live server's delivery
# within a deadline): under the load of a busy machine they can fail without a
# mutant. Left out of the fast suite; the full suite runs them.
GTEST_EXCLUDE = "LiveServer.*"


def gtest_cmd(binary):
    return [str(binary), "--gtest_brief=1", "--gtest_fail_fast", f"--gtest_filter=-{GTEST_EXCLUDE}"]


def gtest_shards(tree, build, shards, timeout, log):
    """balancebot_tests in parallel shards, stopping all at the first failure. A
    failing shard is run once more on its own: a mutant is killed only when it
    fails again (a test that failed only under load is not a kill)."""
    binary = build / "balancebot_tests"
    procs = []
    t0 = time.monotonic()
    with open(log, "ab") as out:
        for i in range(shards):
            env = dict(os.environ, GTEST_TOTAL_SHARDS=str(shards), GTEST_SHARD_INDEX=str(i))
            procs.append(subprocess.Popen(gtest_cmd(binary), cwd=tree, env=env,
                                          stdout=out, stderr=subprocess.STDOUT, start_new_session=True))
            CHILDREN.add(procs[-1].pid)
        result, failed_shard = 0, None
        try:
            pending = set(range(shards))
            while pending and result == 0:
                if time.monotonic() - t0 > timeout:
                    result = "timeout"
                    break
                for i in list(pending):
                    rc = procs[i].poll()
                    if rc is not None:
                        pending.discard(i)
                        if rc != 0 and result == 0:
                            result, failed_shard = rc, i
                time.sleep(0.05)
        finally:
            for p in procs:
                if p.poll() is None:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
                CHILDREN.discard(p.pid)
    if failed_shard is not None:
        out_note = f"\n----- shard {failed_shard} failed ({result}): run again alone\n".encode()
        with open(log, "ab") as f:
            f.write(out_note)
        env = dict(os.environ, GTEST_TOTAL_SHARDS=str(shards), GTEST_SHARD_INDEX=str(failed_shard))
        rc, _ = run(gtest_cmd(binary), tree, timeout, env=env, log=log)
        result = rc
    return result, time.monotonic() - t0


def fast_suite(tree, build, args, log, layer=None):
    """Returns (None, seconds) when everything passed, else (what failed, seconds).
    `layer`: the mutant's layer, whose LAYER_SCRIPTS run last ("*": all of them)."""
    t0 = time.monotonic()
    rc, _ = gtest_shards(tree, build, args.shards, args.test_timeout, log)
    if rc != 0:
        return f"balancebot_tests ({rc})", time.monotonic() - t0
    extra = sorted({x for v in LAYER_SCRIPTS.values() for x in v}) if layer == "*" else LAYER_SCRIPTS.get(layer, [])
    for script in FAST_SCRIPTS + extra:
        rc, _ = run(["bash", script, str(build / "balancebot")], tree, args.test_timeout, log=log)
        if rc != 0:
            return f"{Path(script).name} ({rc})", time.monotonic() - t0
    return None, time.monotonic() - t0


def build_cmd(build, jobs):
    return ["cmake", "--build", str(build), "-j", str(jobs), "--target", "balancebot_tests", "balancebot"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mutants", default=str(ROOT / "tools/mutants.txt"), help="the list of mutants")
    ap.add_argument("--scratch", default=str(ROOT / "build-mutation"), help="scratch directory (copy and its build)")
    ap.add_argument("--only", default="", help="comma-separated mutant ids")
    ap.add_argument("--layer", action="append", default=[], help="only mutants of this layer (repeatable)")
    ap.add_argument("--list", action="store_true", help="list the mutants and stop")
    ap.add_argument("--check", action="store_true",
                    help="check the list only (every text found exactly once, every layer covered); build and run nothing")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2, help="build jobs")
    ap.add_argument("--shards", type=int, default=2, help="parallel shards of balancebot_tests")
    ap.add_argument("--build-timeout", type=float, default=2400.0, help="seconds per incremental build (a header mutant rebuilds most of the tree)")
    ap.add_argument("--test-timeout", type=float, default=0.0,
                    help="seconds per part of the fast suite (default: 4 x its time on the unmutated tree, at least 60)")
    ap.add_argument("--linker", default="lld", help="linker of the scratch build (-fuse-ld=...; '' for the default)")
    ap.add_argument("--markdown", default="", help="also write the results as a markdown table to this file")
    ap.add_argument("--skip-baseline", action="store_true", help="do not run the fast suite on the unmutated copy first")
    args = ap.parse_args()

    mutants = parse_mutants(args.mutants)
    if args.only:
        wanted = set(args.only.split(","))
        unknown = wanted - {m.id for m in mutants}
        if unknown:
            raise SystemExit("unknown mutant id(s): " + ", ".join(sorted(unknown)))
        mutants = [m for m in mutants if m.id in wanted]
    if args.layer:
        mutants = [m for m in mutants if m.layer in args.layer]
    if args.list:
        for m in mutants:
            eq = f"   [equivalent: {m.equivalent}]" if m.equivalent else ""
            print(f"{m.id:32} {m.op:10} {m.path}{eq}\n    - {m.find}\n    + {m.replace}")
        return 0

    # Every mutant's text must still be in the tree, exactly once.
    stale = stale_mutants(mutants)
    if stale:
        print("mutation check: stale mutants (update tools/mutants.txt):\n  " + "\n  ".join(stale))
        return 2
    if args.check:
        problems = uncovered_layers(mutants) if not (args.only or args.layer) else []
        if problems:
            print("mutation check: " + "; ".join(problems))
            return 2
        n_eq = sum(1 for m in mutants if m.equivalent)
        print(f"mutation check: the list is current: {len(mutants)} mutants ({n_eq} declared equivalent), "
              f"each text found exactly once, every layer covered")
        return 0

    scratch = Path(args.scratch).resolve()
    tree, build = scratch / "tree", scratch / "tree" / "build"
    log = scratch / "mutation.log"
    scratch.mkdir(parents=True, exist_ok=True)
    log.write_bytes(b"")
    restorer = Restorer()
    env = dict(os.environ, CCACHE_BASEDIR=str(tree))
    t_start = time.monotonic()
    copied = sync(tree)
    print(f"mutation check: {len(mutants)} mutants; scratch copy {tree} ({copied} files updated)", flush=True)
    configure = ["cmake", "-S", str(tree), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release", "-DBB_UNITY_BUILD=OFF"]
    # Every mutant relinks the test binary and the program: lld links them several times faster than bfd.
    if args.linker and shutil.which("ld." + args.linker):
        configure.append(f"-DCMAKE_EXE_LINKER_FLAGS=-fuse-ld={args.linker}")
    rc, _ = run(configure, tree, args.build_timeout, env, log)
    if rc != 0:
        print(f"mutation check: configuring the copy failed ({rc}); see {log}")
        return 2
    rc, secs = run(build_cmd(build, args.jobs), tree, 4 * args.build_timeout, env, log)
    if rc != 0:
        print(f"mutation check: the unmutated copy does not build ({rc}); see {log}")
        return 2
    print(f"  unmutated build: {secs:.0f} s", flush=True)
    if not args.test_timeout:
        args.test_timeout = 600.0
    if not args.skip_baseline:
        failed, secs = fast_suite(tree, build, args, log, layer="*")
        if failed:
            print(f"mutation check: the fast suite fails on the unmutated copy: {failed}; see {log}")
            return 2
        print(f"  fast suite on the unmutated copy: {secs:.0f} s", flush=True)
        args.test_timeout = max(60.0, 4.0 * secs)

    results = []
    for i, m in enumerate(mutants, 1):
        head = f"[{i}/{len(mutants)}] {m.id:30} {m.op:10}"
        if m.equivalent:
            results.append(dict(id=m.id, op=m.op, layer=m.layer, path=m.path, status="equivalent", why=m.equivalent))
            print(f"{head} equivalent (not run): {m.equivalent}", flush=True)
            continue
        target = tree / m.path
        original = target.read_bytes()
        text = original.decode()
        t0 = time.monotonic()
        restorer.arm(target, original)
        try:
            target.write_bytes(text.replace(m.find, m.replace, 1).encode())
            with open(log, "ab") as f:
                f.write(f"\n===== mutant {m.id}: {m.path}\n- {m.find}\n+ {m.replace}\n".encode())
            rc, build_s = run(build_cmd(build, args.jobs), tree, args.build_timeout, env, log)
            if rc == "timeout":
                status, why, test_s = "build-timeout", f"build longer than {args.build_timeout:.0f} s", 0.0
            elif rc != 0:
                status, why, test_s = "stillborn", f"build {rc}", 0.0
            else:
                failed, test_s = fast_suite(tree, build, args, log, layer=m.layer)
                status, why = ("killed", failed) if failed else ("survived", "")
        finally:
            restorer.restore()
        total = time.monotonic() - t0
        results.append(dict(id=m.id, op=m.op, layer=m.layer, path=m.path, status=status, why=why, build_s=round(build_s, 1),
                            test_s=round(test_s, 1), total_s=round(total, 1), find=m.find, replace=m.replace))
        print(f"{head} {status:9} {why:40} build {build_s:5.0f} s, tests {test_s:5.0f} s", flush=True)
    # Rebuild the restored copy so that the next run starts from the unmutated objects.
    run(build_cmd(build, args.jobs), tree, args.build_timeout, env, log)

    counted = [r for r in results if r["status"] in ("killed", "survived")]
    killed = [r for r in counted if r["status"] == "killed"]
    survivors = [r for r in counted if r["status"] == "survived"]
    stillborn = [r for r in results if r["status"] == "stillborn"]
    build_timeouts = [r for r in results if r["status"] == "build-timeout"]
    equivalent = [r for r in results if r["status"] == "equivalent"]
    run_times = [r["total_s"] for r in results if "total_s" in r]
    score = 100.0 * len(killed) / len(counted) if counted else 0.0
    print()
    print(f"mutation score: {len(killed)}/{len(counted)} killed = {score:.1f} %  "
          f"({len(equivalent)} declared equivalent, {len(stillborn)} stillborn)")
    if run_times:
        print(f"time per mutant: mean {sum(run_times) / len(run_times):.0f} s, max {max(run_times):.0f} s; "
              f"whole run {(time.monotonic() - t_start) / 60:.1f} min")
    layers = sorted({m.layer for m in mutants})
    print("mutants per layer: " + ", ".join(f"{l} {sum(1 for m in mutants if m.layer == l)}" for l in layers))
    if survivors:
        print("survivors:")
        for r in survivors:
            print(f"  {r['id']} ({r['op']}, {r['path']}): '{r['find']}' -> '{r['replace']}'")
    if stillborn:
        print("stillborn (did not compile; fix the list): " + ", ".join(r["id"] for r in stillborn))
    if build_timeouts:
        print("not measured (build timed out; run again with a larger --build-timeout): " +
              ", ".join(r["id"] for r in build_timeouts))
    (scratch / "results.json").write_text(json.dumps(results, indent=1))
    if args.markdown:
        lines = ["| mutant | operator | layer | result | caught by | build s | tests s |", "|---|---|---|---|---|---:|---:|"]
        for r in results:
            lines.append(f"| `{r['id']}` | {r['op']} | {r['layer']} | {r['status']} | {r.get('why', '')} | "
                         f"{r.get('build_s', '')} | {r.get('test_s', '')} |")
        lines.append("")
        lines.append(f"Score: {len(killed)}/{len(counted)} = {score:.1f} % ({len(equivalent)} declared equivalent, "
                     f"{len(stillborn)} stillborn).")
        Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
        Path(args.markdown).write_text("\n".join(lines) + "\n")
    return 1 if survivors or stillborn or build_timeouts else 0


if __name__ == "__main__":
    sys.exit(main())
