#!/usr/bin/env python3
"""Names a unity build could resolve differently from a file-by-file build.

The unity build (cmake/layers.cmake, BB_UNITY_BUILD) compiles a target's
sources several to a translation unit. A name a file keeps to itself (in an
anonymous namespace, or `static` at namespace scope) is then seen by the files
after it in the batch. Two definitions with one signature do not compile, but
two overloads do, and so does a file's own name that hides a header's: an
unqualified call inside an anonymous namespace finds the file's name first and
stops looking, so another file's call in the same batch can silently reach it
(`driven(left, right)` of one test was called where another meant
`driven(duty, volts)` of a header, and the plant's tests failed only in the
unity build). The compiler cannot see this; this check does:

  * a name kept to one file is kept to that file alone within its target
    (a layer's library, its tests, its benchmarks, the program);
  * and is not a name a project header declares at namespace scope.

Macros, TEST bodies and class members are not names at namespace scope and are
not counted. Uses universal-ctags (scripts/install-deps.sh).

  python3 tools/check_unity_names.py      check (exit 1 listing every clash)
"""
import collections
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
KINDS = "fvsctgu"  # functions, variables, structs, classes, typedefs, enums, unions
IGNORED = {"TEST", "TEST_F", "TEST_P", "TYPED_TEST", "INSTANTIATE_TEST_SUITE_P", "BENCHMARK", "BENCHMARK_CAPTURE", "main"}


def tags(paths):
    """(file, name, scope, line, is_file_local) for every namespace-scope definition."""
    out = subprocess.run(
        ["ctags", f"--c++-kinds={KINDS}", "--fields=+nsZKF", "--extras=-q", "-o", "-", *map(str, paths)],
        check=True, capture_output=True, text=True, cwd=ROOT).stdout
    for line in out.splitlines():
        if line.startswith("!_"):
            continue
        parts = line.split("\t")
        name, path = parts[0], parts[1]
        fields = dict(p.split(":", 1) for p in parts[3:] if ":" in p)
        scope = fields.get("scope", "")
        kind = fields.get("kind", "")
        if scope and not scope.startswith("namespace:"):
            continue  # a member, or a local of a function
        ns = scope[len("namespace:"):] if scope else ""
        anonymous = "__anon" in ns
        static = kind in ("function", "variable") and "file" in fields and not anonymous
        yield path, name, re.sub(r"__anon\w+", "{anonymous}", ns), int(fields.get("line", 0)), anonymous or static


def groups():
    """Each target's sources, as cmake/layers.cmake and CMakeLists.txt make them."""
    for layer in sorted((ROOT / "src/balancebot").iterdir()):
        if not layer.is_dir():
            continue
        files = sorted(layer.glob("*.cpp"))
        for kind in ("test", "bench"):
            yield f"bb_{layer.name}_{kind}s", [f for f in files if f.name.endswith(f"_{kind}.cpp")]
        yield f"bb_{layer.name}", [f for f in files if not re.search(r"_(test|bench)\.cpp$", f.name)]
    yield "balancebot", sorted((ROOT / "apps").glob("*.cpp"))


def main():
    headers = sorted((ROOT / "src/balancebot").glob("*/*.hpp")) + sorted((ROOT / "apps").glob("*.hpp"))
    declared = collections.defaultdict(list)
    for path, name, _, line, local in tags(headers):
        if not local and name not in IGNORED:
            declared[name].append(f"{path}:{line}")
    problems = []
    for target, files in groups():
        if len(files) < 2:
            continue
        kept = collections.defaultdict(list)
        for path, name, ns, line, local in tags(files):
            if local and name not in IGNORED:
                kept[name].append((path, line, ns))
        for name, places in sorted(kept.items()):
            where = ", ".join(f"{p}:{l}" for p, l, _ in places)
            if len({p for p, _, _ in places}) > 1:
                problems.append(f"{target}: '{name}' is kept to its file in more than one file: {where}")
            if name in declared:
                problems.append(f"{target}: '{name}' kept to its file ({where}) hides the header's ({declared[name][0]})")
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"check_unity_names: {len(problems)} name(s) a unity batch could resolve to another file's (rename them after their file)",
              file=sys.stderr)
        return 1
    print("check_unity_names: every name kept to a file is its own within its target")
    return 0


if __name__ == "__main__":
    sys.exit(main())
