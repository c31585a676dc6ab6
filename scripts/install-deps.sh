#!/usr/bin/env bash
# Installs the Debian packages balancebot needs to build, test and make its
# reports, then the report's npm packages (web/report/package-lock.json) with
# `npm ci`. Safe to run again: apt-get skips what is already installed and npm
# runs only when node_modules does not match the lock file.
set -euo pipefail
PACKAGES=(
  build-essential cmake ccache pkg-config
  libeigen3-dev          # linear algebra (model, DARE, filters)
  libyaml-cpp-dev        # robot configuration files
  libcli11-dev           # command line
  libgpiod-dev           # GPIO character device (robot backend: IMU data-ready, motors, buttons)
  nlohmann-json3-dev     # summary.json, --json output, MCAP messages
  libzstd-dev            # zstd-compressed MCAP chunks (writer and reader)
  libboost-dev           # Boost.Beast/Asio (header-only): the live server (docs/live.md)
  libgtest-dev libgmock-dev  # unit tests
  libmujoco-dev          # MuJoCo: the physics engine the simulated plant is checked against (docs/mujoco.md)
  libbenchmark-dev       # benchmarks
  jq                     # command-line tests read --json output and summary.json
  universal-ctags        # function extents for tools/check_function_length.py
  python3-dev pybind11-dev python3-pybind11  # the Python module (python/, docs/python.md): headers, pybind11
  python3-numpy python3-pytest  # the module's arrays and its tests (run with /usr/bin/python3)
  chromium               # headless browser for the report's end-to-end test
  clang libclang-rt-14-dev  # libFuzzer and clang's sanitizer runtimes (scripts/fuzz.sh)
  help2man lintian       # the Debian packages' man pages, and their check (scripts/package.sh, docs/install.md)
)
# Node.js and npm build and test the HTML report (web/report/). The machine may
# already have them from another source (e.g. nodesource's nodejs, which bundles
# npm and conflicts with Debian's npm package): ask apt only for what is missing.
command -v node >/dev/null 2>&1 || PACKAGES+=(nodejs)
command -v npm >/dev/null 2>&1 || PACKAGES+=(npm)
# Debian's python3 runs the checks inside the command-line tests, the documents'
# example check (tests/docs_examples_test.sh) and tools/recovery_bound.py
# (PyYAML); the tests put it first on their PATH (CMakeLists.txt).
PACKAGES+=(python3 python3-yaml)
# A package counts as present only in the machine's own architecture (or
# "all"): a cross-build's :armhf -dev package of the same name (one that is
# not co-installable) does not serve the native build.
native=$(dpkg --print-architecture)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status} ${Architecture}\n' "$p" 2>/dev/null |
    grep -Eq "^install ok installed ($native|all)$" || missing+=("$p:$native")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "all build dependencies present"
fi

# The report's npm packages: uPlot (compiled into the program), @foxglove/schemas
# (the source of the committed Foxglove JSON schemas, scripts/foxglove-schemas.mjs),
# @mcap/core, fzstd and playwright-core (tests; playwright drives Debian's
# /usr/bin/chromium and never downloads a browser).
# The live server's test client, web/live/package-lock.json: @foxglove/ws-protocol
# and ws (tests only; the live page itself uses web/report's uPlot).
for WEB in "$(cd "$(dirname "$0")/.." && pwd)/web/report" "$(cd "$(dirname "$0")/.." && pwd)/web/live"; do
  name="web/$(basename "$WEB")"
  if [[ -f "$WEB/node_modules/.package-lock.json" && "$WEB/node_modules/.package-lock.json" -nt "$WEB/package-lock.json" ]] &&
     (cd "$WEB" && npm ls --all >/dev/null 2>&1); then
    echo "$name npm packages present"
  else
    echo "installing $name npm packages (npm ci)"
    (cd "$WEB" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund)
  fi
done
