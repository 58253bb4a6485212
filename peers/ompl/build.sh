#!/usr/bin/env bash
# Installs OMPL (Debian's libompl-dev, 1.5.2 on bookworm) if it is missing, then builds covplan's
# side of the harness (covplan-peer, a static library) and the C++ program build/ompl_peer.
# usage: peers/ompl/build.sh [--debug]   (--debug: an unoptimised covplan-peer, quicker to
# build, for smoke tests; its timings mean nothing)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
profile=release
if [ "${1:-}" = "--debug" ]; then profile=debug; fi

if ! dpkg -s libompl-dev >/dev/null 2>&1 || ! command -v g++ >/dev/null; then
    sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo=sudo; fi
    echo "== installing libompl-dev and g++ from Debian's packages"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libompl-dev g++ >/dev/null
fi

echo "== covplan-peer (covplan behind a C interface)"
cargo build --quiet $([ "$profile" = release ] && echo --release) \
    --manifest-path "$here/covplan-peer/Cargo.toml"

echo "== ompl_peer"
mkdir -p "$here/build"
# pkg-config's ompl.pc in Debian's package names a missing directory and ODE; libompl
# brings its own Boost libraries, so these flags are all it takes.
g++ -std=c++17 -O2 -Wall -Wextra -Werror -I/usr/include/ompl-1.5 -I/usr/include/eigen3 \
    "$here/ompl_peer.cpp" -o "$here/build/ompl_peer" \
    "$here/covplan-peer/target/$profile/libcovplan_peer.a" \
    -lompl -lpthread -ldl -lm
echo "built $here/build/ompl_peer"
