#!/usr/bin/env bash
# The documents cannot drift from the program: every ```console block of
# README.md and docs/*.md is run and its shown output compared with what the
# current build prints.
#
# In a block, a line starting with "$ " is a command (run by bash in a fresh
# scratch directory per block, with `balancebot` meaning the build under test
# and the repository's examples/ and config/ reachable as ./examples and
# ./config); the lines after it, up to the next command or the end of the
# block, are its expected output (stdout and stderr). A line "..." stands for
# any number of lines. A block whose first line is "# not run" is shown only.
#
#   docs_examples_test.sh BIN             every document (README.md, docs/*.md)
#   docs_examples_test.sh BIN DOC...      only these (ctest runs one per document)
# BB_DOCS_TIMES=1 prints each block's wall time (to find the slow ones).
# BB_DOCS_UPDATE=1 writes the current output into the document in place of a
# shown output that differs (never where the shown output has a "..." line:
# those are reported as usual), for a deliberate change; review the diff.
set -uo pipefail
BIN=$(realpath "$1")
shift
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin"
ln -s "$BIN" "$tmp/bin/balancebot"
export PATH="$tmp/bin:$PATH"

# match EXPECTED ACTUAL: 0 when ACTUAL matches EXPECTED ("..." = any lines).
match() {
  python3 - "$1" "$2" <<'PY'
import sys
exp = open(sys.argv[1]).read().split("\n")
act = open(sys.argv[2]).read().split("\n")
while exp and exp[-1] == "": exp.pop()
while act and act[-1] == "": act.pop()
def m(i, j):
    if i == len(exp): return j == len(act)
    if exp[i] == "...":
        return any(m(i + 1, k) for k in range(j, len(act) + 1))
    return j < len(act) and exp[i].rstrip() == act[j].rstrip() and m(i + 1, j + 1)
sys.exit(0 if m(0, 0) else 1)
PY
}

blocks=0 commands=0 failed=0 updates=0
docs=("$@")
((${#docs[@]})) || docs=(README.md docs/*.md)
for doc in "${docs[@]}"; do
  [[ -f $doc ]] || { echo "docs_examples_test: no document $doc" >&2; exit 2; }
  # Split the document into console blocks: block N -> $tmp/blocks/<doc>.<N>
  rm -rf "$tmp/blocks"; mkdir -p "$tmp/blocks"
  awk -v out="$tmp/blocks/b" '
    /^```console[[:space:]]*$/ { n++; inb = 1; start = NR; print start > (out n ".line"); next }
    /^```/ && inb { inb = 0; next }
    inb { print > (out n) }' "$doc"
  for b in "$tmp"/blocks/b[0-9]*; do
    [[ "$b" == *.line ]] && continue
    [[ -f "$b" ]] || continue
    line=$(cat "$b.line")
    head -1 "$b" | grep -q '^# not run' && continue
    blocks=$((blocks + 1))
    work="$tmp/work"; rm -rf "$work"; mkdir -p "$work"
    ln -s "$ROOT/examples" "$work/examples"; ln -s "$ROOT/config" "$work/config"; ln -s "$ROOT/tools" "$work/tools"
    # Commands and their expected output.
    n=0 t0=$EPOCHREALTIME
    while IFS= read -r l || [[ -n "$l" ]]; do
      if [[ "$l" == '$ '* ]]; then
        n=$((n + 1)); printf '%s\n' "${l#\$ }" > "$tmp/cmd$n"; : > "$tmp/exp$n"
      elif ((n > 0)); then
        printf '%s\n' "$l" >> "$tmp/exp$n"
      fi
    done < "$b"
    for ((i = 1; i <= n; i++)); do
      commands=$((commands + 1))
      (cd "$work" && bash -o pipefail "$tmp/cmd$i" > "$tmp/act" 2>&1)
      if ! match "$tmp/exp$i" "$tmp/act"; then
        if [[ ${BB_DOCS_UPDATE:-0} == 1 ]] && ! grep -qx '\.\.\.' "$tmp/exp$i"; then
          updates=$((updates + 1))
          cp "$tmp/act" "$tmp/upd.$line.$i"
          continue
        fi
        failed=$((failed + 1))
        echo "FAIL $doc:$line: \$ $(cat "$tmp/cmd$i")"
        diff <(cat "$tmp/exp$i") <(cat "$tmp/act") | head -20
      fi
    done
    rm -f "$tmp"/cmd* "$tmp"/exp*
    [[ ${BB_DOCS_TIMES:-0} == 1 ]] && awk -v a="$t0" -v b="$EPOCHREALTIME" -v w="$doc:$line" 'BEGIN { printf "time %6.2f s  %s\n", b - a, w }'
  done
  if compgen -G "$tmp/upd.*" > /dev/null; then
    # Rewrite the document: the output of command i of the block opened at line L is upd.L.i.
    python3 - "$doc" "$tmp" <<'PY'
import glob, os, sys
doc, tmp = sys.argv[1], sys.argv[2]
lines = open(doc).read().split("\n")
upd = {}
for p in glob.glob(os.path.join(tmp, "upd.*")):
    _, l, i = os.path.basename(p).split(".")
    upd[(int(l), int(i))] = open(p).read().rstrip("\n").split("\n")
out, k = [], 0
while k < len(lines):
    out.append(lines[k])
    if lines[k].rstrip() == "```console":
        start, k, n, skip = k + 1, k + 1, 0, False
        while k < len(lines) and not lines[k].startswith("```"):
            l = lines[k]
            if l.startswith("$ "):
                n += 1
                out.append(l)
                skip = (start, n) in upd
                if skip: out.extend(x for x in upd[(start, n)] if True)
            elif not skip:
                out.append(l)
            k += 1
        continue
    k += 1
open(doc, "w").write("\n".join(out))
PY
    echo "updated $doc: $(ls "$tmp"/upd.* | wc -l) outputs"
    rm -f "$tmp"/upd.*
  fi
done
echo "documented examples: $((commands - failed - updates)) passed, $updates updated, $failed failed ($blocks blocks)"
[[ $failed -eq 0 && $commands -gt 0 ]]
