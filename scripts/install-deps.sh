#!/usr/bin/env bash
# Installs the Debian packages balancebot needs to build, test and make its
# reports. Safe to run again: apt-get skips what is already installed.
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
)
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
