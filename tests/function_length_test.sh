#!/usr/bin/env bash
# No library function over 120 lines but those tools/check_function_length.py
# still lists, none grown; and on a copy of the tree, a new long function is
# refused by name.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 tools/check_function_length.py
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/tools" "$tmp/src"
cp tools/check_function_length.py "$tmp/tools/"
cp -r src/balancebot "$tmp/src/"
{
  echo 'namespace bb { int a_long_one(int x) {'
  for i in $(seq 1 125); do echo "  x += $i;"; done
  echo '  return x; } }'
} >>"$tmp/src/balancebot/core/text.cpp"
if out=$(python3 "$tmp/tools/check_function_length.py" 2>&1); then
  echo "FAIL: a 127-line function passed"; exit 1
fi
grep -q "src/balancebot/core/text.cpp:[0-9]*: a_long_one is 127 lines, over the limit of 120" <<<"$out" || { echo "FAIL: $out"; exit 1; }
echo "function_length_test: ok"
