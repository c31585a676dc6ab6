#!/usr/bin/env bash
# The layers: tools/check_layers.py holds the code's third-party headers and
# docs/architecture.md to CMakeLists.txt. Then it must refuse what it is for:
# a layer including a library it does not declare, and a document row that
# disagrees with the build (both on a copy of the tree).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 tools/check_layers.py
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/tools" "$tmp/docs" "$tmp/src"
cp tools/check_layers.py "$tmp/tools/"
cp CMakeLists.txt README.md "$tmp/"
cp docs/architecture.md "$tmp/docs/"
cp -r src/balancebot "$tmp/src/"
# planning declares no yaml-cpp.
echo '#include <yaml-cpp/yaml.h>' >> "$tmp/src/balancebot/planning/rtr.cpp"
if out=$(python3 "$tmp/tools/check_layers.py" 2>&1); then
  echo "FAIL: an undeclared yaml-cpp in planning passed"; exit 1
fi
grep -q "src/balancebot/planning/rtr.cpp:.*<yaml-cpp/yaml.h>: from yaml-cpp, which layer planning does not declare" <<<"$out" || { echo "FAIL: $out"; exit 1; }
cp src/balancebot/planning/rtr.cpp "$tmp/src/balancebot/planning/rtr.cpp"
# The document says robot uses config.
sed -i 's/^| `robot` | core, hal, params |/| `robot` | core, hal, config |/' "$tmp/docs/architecture.md"
if out=$(python3 "$tmp/tools/check_layers.py" 2>&1); then
  echo "FAIL: a wrong 'may use' row passed"; exit 1
fi
grep -q "layer robot may use 'core, hal, config' in the table, 'core, hal, params' in CMakeLists.txt" <<<"$out" || { echo "FAIL: $out"; exit 1; }
echo "layers_test: ok"
