#!/usr/bin/env bash
# The mutation check's list (tools/mutants.txt) is current: every mutant's
# original text occurs exactly once in its file and every layer of
# src/balancebot/ has a mutant; a stale or malformed list is refused with
# exit 2 and names the mutant. Builds and runs nothing ($1 is not used).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

out=$(python3 tools/mutation_check.py --check) || fail "the list is not current: $out"
grep -q "the list is current" <<<"$out" || fail "unexpected output: $out"

# A mutant whose text is not in its file is stale: exit 2, named.
cp tools/mutants.txt "$tmp/stale.txt"
printf '\n@ core.not_there const src/balancebot/core/filters.cpp\n- this text is in no file\n+ x\n' >>"$tmp/stale.txt"
set +e
out=$(python3 tools/mutation_check.py --check --mutants "$tmp/stale.txt" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] || fail "a stale mutant gave exit $rc, not 2: $out"
grep -q "core.not_there: 'this text is in no file' occurs 0 times in src/balancebot/core/filters.cpp" <<<"$out" || fail "stale message: $out"

# A list without a layer's mutants does not cover the tree: exit 2, the layer named.
python3 - "$tmp/no_sweep.txt" <<'PY'
import sys, re
text = open("tools/mutants.txt").read()
blocks = re.split(r"\n(?=@ )", text)
open(sys.argv[1], "w").write("\n".join(b for b in blocks if " src/balancebot/sweep/" not in b.splitlines()[0]) + "\n")
PY
set +e
out=$(python3 tools/mutation_check.py --check --mutants "$tmp/no_sweep.txt" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] || fail "a list without the sweep layer gave exit $rc, not 2: $out"
grep -q "no mutant in the layer(s) sweep of src/balancebot/" <<<"$out" || fail "coverage message: $out"

# An unknown operator is refused with the line.
printf '@ core.x twist src/balancebot/core/filters.cpp\n- a\n+ b\n' >"$tmp/op.txt"
set +e
out=$(python3 tools/mutation_check.py --check --mutants "$tmp/op.txt" 2>&1); rc=$?
set -e
[ "$rc" != 0 ] || fail "an unknown operator was accepted"
grep -q "op.txt:1: operator 'twist' is not one of" <<<"$out" || fail "operator message: $out"
echo "mutants_list: ok"
