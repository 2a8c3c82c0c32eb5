#!/usr/bin/env bash
# grains set-up: installs the Debian packages the project needs (idempotent), builds, and runs.
#
#   ./setup.sh demo    install, build (release), run the built-in two-grain collision with every
#                      method and write its HDF5 files under build/demo/
#   ./setup.sh test    install, build release and ASan+UBSan, run every test under both, and
#                      `grains validate --quick`
#   ./setup.sh build   install and build the release tree only
#   ./setup.sh deps    install the packages only
set -euo pipefail
cd "$(dirname "$0")"

# Build and run dependencies; python3-h5py and python3-matplotlib serve the post-processing
# scripts under /usr/bin/python3.
PACKAGES=(
  build-essential cmake ninja-build pkg-config clang-format
  libeigen3-dev libsuitesparse-dev libboost-graph-dev libhdf5-dev
  catch2 libtomlplusplus-dev libcli11-dev libfclib-dev
  python3-h5py python3-matplotlib
)

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}" >&2
    as_root apt-get update -q
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      "${missing[@]}"
  fi
}

# build PRESET [TARGET ...]: configure and build the preset (all its targets, or those named).
build() {
  local preset=$1
  shift
  cmake --preset "$preset" >/dev/null
  if [ $# -gt 0 ]; then
    cmake --build --preset "$preset" -j "$(nproc)" --target "$@"
  else
    cmake --build --preset "$preset" -j "$(nproc)"
  fi
}

# Every C++ file of the repository must be formatted by the committed .clang-format.
format_check() {
  local files
  files=$(git ls-files '*.cpp' '*.hpp' 2>/dev/null || true)
  if [ -n "$files" ]; then
    # shellcheck disable=SC2086
    clang-format --dry-run -Werror $files
  fi
}

case "${1:-}" in
  deps)
    deps ;;
  build)
    deps; build release ;;
  demo)
    deps; build release
    mkdir -p build/demo
    build/release/grains demo --out build/demo ;;
  test)
    deps
    format_check
    build release grains grains_tests  # the programs the tests run; bench/ is built by build and demo
    ctest --preset release
    # The validation cases' quick variants with their report (exit 3 if a check fails).
    build/release/grains validate --quick --out build/release/validate-quick
    build asan
    ctest --preset asan ;;
  *)
    sed -n '2,10p' "$0" >&2
    exit 1 ;;
esac
