#!/usr/bin/env python3
"""No library function longer than 120 lines (src/balancebot, tests and benchmarks aside).

Function extents come from Universal Ctags (--fields=+ne: start and end line).
A function still over the limit, while one is being split, is listed in
STILL_LONG with the length it has; it may shrink, never grow, and one at or
under the limit must leave the list (an error says so). The list is empty.

  python3 tools/check_function_length.py      exit 1 with every problem
"""
import json
import pathlib
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
LIMIT = 120
# path:function -> its length today (lines, first to last).
STILL_LONG: dict = {}


def functions():
    ctags = shutil.which("ctags")
    if not ctags:
        sys.exit("check_function_length: ctags not found (Debian: universal-ctags, scripts/install-deps.sh)")
    out = subprocess.run([ctags, "-R", "--languages=C++", "--c++-kinds=f", "--fields=+ne", "--output-format=json", "-o", "-",
                          "src/balancebot"], cwd=ROOT, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        t = json.loads(line)
        if "end" not in t or t["path"].endswith(("_test.cpp", "_bench.cpp")):
            continue
        yield t["path"], t["name"], t["line"], t["end"] - t["line"] + 1


def main():
    problems = []
    seen = set()
    for path, name, line, length in functions():
        key = f"{path}:{name}"
        if key in STILL_LONG:
            seen.add(key)
            if length > STILL_LONG[key]:
                problems.append(f"{path}:{line}: {name} is {length} lines, longer than its {STILL_LONG[key]} of the list: split it, do not grow it")
            elif length <= LIMIT:
                problems.append(f"{path}:{line}: {name} is {length} lines now, within the limit: remove it from STILL_LONG")
        elif length > LIMIT:
            problems.append(f"{path}:{line}: {name} is {length} lines, over the limit of {LIMIT}: split it into named stages")
    for key in sorted(set(STILL_LONG) - seen):
        problems.append(f"{key}: in STILL_LONG but no longer found: remove it")
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        return 1
    if STILL_LONG:
        print(f"function length: every library function is within {LIMIT} lines but the {len(STILL_LONG)} still listed, none of them grown")
    else:
        print(f"function length: every library function is within {LIMIT} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
