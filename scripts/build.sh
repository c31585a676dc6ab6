#!/usr/bin/env bash
# Configures and builds balancebot into build/ (Release, warnings are errors).
# Arguments go to `cmake --build` (e.g. `--target balancebot`: the program
# alone, without the tests and benchmarks).
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR="$PWD"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" "$@"
