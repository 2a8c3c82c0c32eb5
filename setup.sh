#!/usr/bin/env bash
# grains set-up: installs the Debian packages the project needs (idempotent), builds, and runs.
#
#   ./setup.sh demo    install, build (release), run the built-in two-grain collision with every
#                      method, then a small plane shear compared by md and cd (build/demo/)
#   ./setup.sh test    install, build release and ASan+UBSan, run every test under both,
#                      `grains validate --quick`, then a fixed run of each fuzz target
#   ./setup.sh build   install and build the release tree only
#   ./setup.sh fuzz [SECONDS]  build the fuzz targets, run each for SECONDS (default 300)
#   ./setup.sh deps    install the packages only
set -euo pipefail
cd "$(dirname "$0")"

# Build and run dependencies; python3-h5py and python3-matplotlib serve the post-processing
# scripts under /usr/bin/python3; clang (libFuzzer and the sanitizer runtimes in
# libclang-rt-14-dev, OpenMP in libomp-14-dev) builds the fuzz targets.
PACKAGES=(
  build-essential cmake ninja-build pkg-config clang-format
  libeigen3-dev libsuitesparse-dev libboost-graph-dev libhdf5-dev
  catch2 libtomlplusplus-dev libcli11-dev libfclib-dev
  python3-h5py python3-matplotlib
  clang clang-14 libclang-rt-14-dev libomp-14-dev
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

# fuzz SECONDS|ci [OPTION…]: builds the fuzz targets (build/fuzz), replays the committed regression
# inputs (fuzz/regressions/<target>/), then runs each target for SECONDS (ci: a fixed count of
# executions from seed 1) on a corpus seeded from the
# repository's scene files, FCLib problems and fuzz/corpus/ (docs/fuzzing.md). Findings are
# written to build/fuzz/findings/ and fail the command. Further libFuzzer options follow.
fuzz() {
  local seconds=$1
  shift
  build fuzz
  local corpus=build/fuzz/corpus findings=build/fuzz/findings
  mkdir -p "$corpus/scene" "$corpus/files" "$findings"
  local f
  while IFS= read -r f; do
    cp "$f" "$corpus/scene/${f//\//_}"
  done < <(find problems validation fuzz/corpus/scene -name '*.toml' | sort)
  for f in validation/fclib/*.hdf5 fuzz/corpus/files/*; do
    cp "$f" "$corpus/files/${f//\//_}"
  done
  # Scenes: 8 KiB hold every construct of the format (deeper nesting is refused by the reader's
  # pre-scan, core/scene_limits.hpp), larger inputs only slow the runs; run files and FCLib
  # problems: up to 256 KiB, the seeds' size.
  local -A max_len=([scene]=8192 [files]=262144)
  # HDF5 allocates sizes read from the file and handles a failed malloc, as glibc's returns
  # NULL for an impossible size: ASan's allocator is asked to do the same.
  local -x ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
  local -x LSAN_OPTIONS=suppressions=fuzz/lsan.supp
  local -x UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  local target program
  for target in scene files; do
    program=build/fuzz/fuzz/grains_fuzz_$target
    local options=(-max_len="${max_len[$target]}" -timeout=10 -rss_limit_mb=2048
                   -artifact_prefix="$findings/$target-" -print_final_stats=1)
    local regressions=(fuzz/regressions/"$target"/*)
    if [ -e "${regressions[0]}" ]; then
      "$program" "${options[@]}" "${regressions[@]}"
    fi
    local budget=(-max_total_time="$seconds")
    if [ "$seconds" = ci ]; then
      # A fixed count of executions from a fixed seed: the same mutations at every CI run of
      # the same code. A fixed time let the count vary with the machine's speed, and a longer
      # run reached a known crash inside HDF5 1.10.8 (docs/fuzzing.md, open findings).
      local -A ci_runs=([scene]=40000 [files]=1000)
      budget=(-runs="${ci_runs[$target]}" -seed=1)
    fi
    "$program" "${options[@]}" "$@" "${budget[@]}" "$corpus/$target"
  done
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
    ctest --preset asan
    # A fixed seed and count: the same mutations at every CI run, so that a failure is a
    # regression of the code, not the luck of the draw (the deeper `fuzz` command draws its
    # seed).
    fuzz ci ;;
  fuzz)
    deps; fuzz "${2:-300}" ;;
  *)
    sed -n '2,11p' "$0" >&2
    exit 1 ;;
esac
