#!/usr/bin/env python3
"""The layers of CMakeLists.txt against the code and docs/architecture.md.

Each `bb_layer(NAME DEPS ... LIBS ...)` line declares a layer's project layers
and its third-party libraries. The build already refuses a project header a
layer does not declare (cmake/layers.cmake); this checks the rest:

  * every third-party header a layer's code includes comes from a library it
    declares, itself or through the layers it declares (as its project headers
    do); tests (and the test_*.hpp headers only they include) may add GoogleTest and their EXTRA layers, benchmarks Google
    Benchmark. A header this script does not know is an error, so a new
    dependency is declared here and in CMakeLists.txt at once.
  * docs/architecture.md's layer table has one row per layer whose "may use"
    column is the layer's DEPS, and its floor diagram (between the
    `layers:begin` and `layers:end` markers) is the one this script draws;
    README.md's layout lists every layer's folder.

  python3 tools/check_layers.py           check (exit 1 with every problem)
  python3 tools/check_layers.py --write   redraw the diagram in the document
"""
import argparse
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Third-party headers: include prefix -> the CMake target that provides it.
LIBRARIES = {
    "Eigen/": "Eigen3::Eigen",
    "unsupported/Eigen/": "Eigen3::Eigen",
    "nlohmann/": "nlohmann_json::nlohmann_json",
    "yaml-cpp/": "yaml-cpp",
    "boost/": "Boost::headers",
    "zstd.h": "PkgConfig::ZSTD",
    "gpiod.h": "PkgConfig::GPIOD",
    "mujoco/": "mujoco",
}
TEST_LIBRARIES = {"gtest/": "GTest", "gmock/": "GTest"}
BENCH_LIBRARIES = {"benchmark/": "benchmark"}
# The system's headers in folders (the C++ library's and the C and POSIX headers have none);
# a third-party header without a folder is named in LIBRARIES, which is looked up first.
SYSTEM_DIRS = {"sys", "linux", "arpa", "netinet", "net", "asm", "bits", "sanitizer"}

LAYER_RE = re.compile(r"^bb_layer\((\w+)\s+(.*)\)\s*$")
TESTS_RE = re.compile(r"^bb_layer_tests\((\w+)\s+(.*)\)\s*$")
INCLUDE_RE = re.compile(r"^\s*#\s*include\s*<([^>]+)>")


def read_layers():
    layers = {}
    extra, separate = {}, {}
    for line in (ROOT / "CMakeLists.txt").read_text().splitlines():
        m = LAYER_RE.match(line.strip())
        if m:
            words = m.group(2).split()
            deps, libs, mode = [], [], None
            for w in words:
                if w in ("DEPS", "LIBS"):
                    mode = w
                elif mode == "DEPS":
                    deps.append(w)
                elif mode == "LIBS":
                    libs.append(w)
            layers[m.group(1)] = {"deps": deps, "libs": libs}
            continue
        m = TESTS_RE.match(line.strip())
        if m:
            words = m.group(2).split()
            mode = None
            for w in words:
                if w in ("EXTRA", "SEPARATE"):
                    mode = w
                elif mode == "EXTRA":
                    extra.setdefault(m.group(1), []).append(w)
                elif mode == "SEPARATE":
                    separate.setdefault(m.group(1), []).append(w)
    return layers, extra, separate


def closure(layers, names):
    seen, stack = set(), list(names)
    while stack:
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        stack.extend(layers[n]["deps"])
    return seen


def library_of(header, table):
    for prefix, lib in table.items():
        if header == prefix or (prefix.endswith("/") and header.startswith(prefix)):
            return lib
    return None


def check_includes(layers, extra, separate):
    problems = []
    for name in layers:
        folder = ROOT / "src" / "balancebot" / name
        own = closure(layers, [name])
        libs = {lib for n in own for lib in layers[n]["libs"]}
        test_libs = libs | {lib for n in closure(layers, [name] + extra.get(name, [])) for lib in layers[n]["libs"]}
        for path in sorted(folder.glob("*.[ch]pp")):
            if path.name in separate.get(name, []):
                continue  # a test program of its own, linked in CMakeLists.txt
            # Tests and the headers only tests include (test_*.hpp) may use GoogleTest.
            is_test = path.name.endswith("_test.cpp") or (path.name.startswith("test_") and path.suffix == ".hpp")
            is_bench = path.name.endswith("_bench.cpp")
            allowed = test_libs if is_test or is_bench else libs
            for no, line in enumerate(path.read_text().splitlines(), 1):
                m = INCLUDE_RE.match(line)
                if not m:
                    continue
                header = m.group(1)
                where = f"{path.relative_to(ROOT)}:{no}: <{header}>"
                if is_test and library_of(header, TEST_LIBRARIES):
                    continue
                if is_bench and library_of(header, BENCH_LIBRARIES):
                    continue
                lib = library_of(header, LIBRARIES)
                if lib is None:
                    if "/" not in header or header.split("/")[0] in SYSTEM_DIRS:
                        continue  # the C++ library, a C or POSIX header
                    problems.append(f"{where}: a header tools/check_layers.py does not know; name its library in LIBRARIES")
                    continue
                if lib not in allowed:
                    problems.append(f"{where}: from {lib}, which layer {name} does not declare (LIBS in CMakeLists.txt, itself or below)")
    return problems


def floors(layers):
    level = {}

    def of(n):
        if n not in level:
            level[n] = 0 if not layers[n]["deps"] else 1 + max(of(d) for d in layers[n]["deps"])
        return level[n]

    for n in layers:
        of(n)
    return level


def diagram(layers):
    level = floors(layers)
    top = max(level.values())
    lines = ["```", "floor  layers (each uses only layers on floors below it)"]
    for f in range(top, -1, -1):
        names = [n for n in layers if level[n] == f]
        lines.append(f"{f:>5}  " + "  ".join(names))
    lines.append("```")
    return "\n".join(lines)


def check_doc(layers, write):
    path = ROOT / "docs" / "architecture.md"
    text = path.read_text()
    problems = []
    begin, end = "<!-- layers:begin (tools/check_layers.py --write) -->", "<!-- layers:end -->"
    if begin not in text or end not in text:
        return [f"{path.relative_to(ROOT)}: the markers {begin} and {end} are missing"]
    i, j = text.index(begin) + len(begin), text.index(end)
    drawn = "\n" + diagram(layers) + "\n"
    if text[i:j] != drawn:
        if write:
            text = text[:i] + drawn + text[j:]
            path.write_text(text)
        else:
            problems.append(f"{path.relative_to(ROOT)}: the floor diagram differs from CMakeLists.txt's layers (run tools/check_layers.py --write)")
    rows = {}
    for no, line in enumerate(text.splitlines(), 1):
        m = re.match(r"^\| `(\w+)` \| ([^|]*) \|", line)
        if m and m.group(1) in layers:
            rows[m.group(1)] = (no, m.group(2).strip())
    for name, spec in layers.items():
        if name not in rows:
            problems.append(f"{path.relative_to(ROOT)}: no row for layer {name} in the layer table")
            continue
        no, may_use = rows[name]
        want = ", ".join(spec["deps"]) or "—"
        if may_use != want:
            problems.append(f"{path.relative_to(ROOT)}:{no}: layer {name} may use '{may_use}' in the table, '{want}' in CMakeLists.txt")
    readme = (ROOT / "README.md").read_text()
    for name in layers:
        if f"src/balancebot/{name}/" not in readme:
            problems.append(f"README.md: the layout does not list src/balancebot/{name}/")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="redraw the floor diagram of docs/architecture.md")
    args = ap.parse_args()
    layers, extra, separate = read_layers()
    problems = check_includes(layers, extra, separate) + check_doc(layers, args.write)
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        return 1
    print(f"layers: {len(layers)} layers, their third-party headers and docs/architecture.md agree with CMakeLists.txt")
    return 0


if __name__ == "__main__":
    sys.exit(main())
