#!/usr/bin/env bash
# Builds isph (Release) into ./build of the repository: installs missing Debian packages,
# configures once, then compiles what changed. Safe to run again and again.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"

"$repo/tools/deps.sh"

# Configure when there is no cache yet, or when it was made for another build type;
# otherwise `make` re-runs CMake by itself whenever a CMakeLists.txt changed.
cache=build/CMakeCache.txt
if [[ ! -f "$cache" ]] || ! grep -qx 'CMAKE_BUILD_TYPE:STRING=Release' "$cache"; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build -- -j"$(getconf _NPROCESSORS_ONLN)"
