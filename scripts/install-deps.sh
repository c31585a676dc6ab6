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
  nlohmann-json3-dev     # summary.json, --json output, MCAP messages
  libgtest-dev libgmock-dev  # unit tests
  libbenchmark-dev       # benchmarks
  jq                     # command-line tests read --json output and summary.json
  chromium               # headless browser for the report's end-to-end test
  clang libclang-rt-14-dev  # libFuzzer and clang's sanitizer runtimes (scripts/fuzz.sh)
)
# Node.js and npm build and test the HTML report (web/report/). The machine may
# already have them from another source (e.g. nodesource's nodejs, which bundles
# npm and conflicts with Debian's npm package): ask apt only for what is missing.
command -v node >/dev/null 2>&1 || PACKAGES+=(nodejs)
command -v npm >/dev/null 2>&1 || PACKAGES+=(npm)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "all build dependencies present"
fi

# The report's npm packages: uPlot (compiled into the program), @mcap/core and
# playwright-core (tests; playwright drives Debian's /usr/bin/chromium and
# never downloads a browser).
WEB="$(cd "$(dirname "$0")/.." && pwd)/web/report"
if [[ -f "$WEB/node_modules/.package-lock.json" && "$WEB/node_modules/.package-lock.json" -nt "$WEB/package-lock.json" ]] &&
   (cd "$WEB" && npm ls --all >/dev/null 2>&1); then
  echo "web/report npm packages present"
else
  echo "installing web/report npm packages (npm ci)"
  (cd "$WEB" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund)
fi
