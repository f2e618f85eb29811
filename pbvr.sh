#!/usr/bin/env bash
# pbvr's one entry point on a fresh Debian 12 machine:
#   ./pbvr.sh setup   install every Debian package the build and the tests need (idempotent)
#   ./pbvr.sh setup --mfem
#                     the same, and MFEM's serial C++ library (the PyPI wheel mfem, in a venv in
#                     .deps/mfem) for examples/mfem, which build and test then include
#   ./pbvr.sh build   configure and build into build/ (the CLI is build/bin/pbvr)
#   ./pbvr.sh demo    build, then run the main job on shipped data and print where the output is
#   ./pbvr.sh test    build with warnings as errors and run the whole suite, then again under
#                     AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
JOBS="${PBVR_JOBS:-$(nproc)}"
DATA="${PBVR_DATA_DIR:-$ROOT/examples/data}"

PACKAGES=(
  cmake ninja-build g++ pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools glslang-tools
  libglm-dev libopenvdb-dev libboost-dev libopenexr-dev libtbb-dev zlib1g-dev
  libpugixml-dev nlohmann-json3-dev libgtest-dev
  libopenmpi-dev openmpi-bin gfortran
  python3-vtk9 python3-numpy python3-matplotlib
  xvfb  # a display for VTK in docs/compare_vtk.py
  bsdutils  # script(1): a terminal for the CLI's progress test
)
# setup --mfem: the wheel's C++ library only (mfem/external/ser: headers, libmfem.so, CMake
# package). Pinned: examples/mfem is written against this MFEM.
MFEM_VERSION=4.10.0.1
MFEM_VENV="$ROOT/.deps/mfem"
MFEM_PACKAGES=(python3-venv)

log() { printf 'pbvr.sh: %s\n' "$*" >&2; }

# missing_packages PACKAGE...
missing_packages() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || printf '%s\n' "$p"
  done
}

# install_packages PACKAGE...: apt-get installs those not installed yet.
install_packages() {
  local missing
  missing="$(missing_packages "$@")"
  [[ -z "$missing" ]] && return 0
  # shellcheck disable=SC2086
  local list="$(echo $missing)"
  local sudo=()
  if [[ "$(id -u)" -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      log "missing packages: $list"
      log "run as root: apt-get update && apt-get install -y $list"
      exit 1
    fi
  fi
  log "installing: $list"
  local logfile
  logfile="$(mktemp /tmp/pbvr-setup.XXXXXX.log)"
  if ! { "${sudo[@]}" apt-get update -qq && DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends $list; } >"$logfile" 2>&1; then
    tail -n 30 "$logfile" >&2
    log "package installation failed (full log: $logfile)"
    exit 1
  fi
  rm -f "$logfile"
}

# MFEM from PyPI into a venv (Debian's own Python refuses pip installs, PEP 668). --no-deps: the
# Python module's numpy, scipy and numba are not needed for the C++ library.
setup_mfem() {
  local installed
  installed="$("$MFEM_VENV/bin/pip" show mfem 2>/dev/null | sed -n 's/^Version: //p')" || true
  [[ "$installed" == "$MFEM_VERSION" ]] && return 0
  log "installing MFEM $MFEM_VERSION (PyPI wheel, about 100 MB) into $MFEM_VENV"
  local logfile
  logfile="$(mktemp /tmp/pbvr-setup-mfem.XXXXXX.log)"
  if ! { python3 -m venv "$MFEM_VENV" &&
         "$MFEM_VENV/bin/pip" install -q --disable-pip-version-check --no-deps "mfem==$MFEM_VERSION"; } >"$logfile" 2>&1; then
    tail -n 30 "$logfile" >&2
    log "MFEM installation failed (full log: $logfile)"
    exit 1
  fi
  rm -f "$logfile"
}

# cmd_setup [--mfem]
cmd_setup() {
  case "${1:-}" in
    "") install_packages "${PACKAGES[@]}" ;;
    --mfem)
      install_packages "${PACKAGES[@]}" "${MFEM_PACKAGES[@]}"
      setup_mfem
      ;;
    *)
      echo "usage: ./pbvr.sh setup [--mfem]" >&2
      exit 2
      ;;
  esac
}

# configure_and_build DIR [cmake args...]
configure_and_build() {
  local dir="$1"
  shift
  cmd_setup
  if [[ ! -f "$dir/build.ninja" ]]; then
    cmake -S "$ROOT" -B "$dir" -G Ninja -DPBVR_DATA_DIR="$DATA" "$@" >/dev/null
  else
    cmake "$dir" -DPBVR_DATA_DIR="$DATA" "$@" >/dev/null
  fi
  cmake --build "$dir" -j "$JOBS"
}

cmd_build() { configure_and_build "$ROOT/build" -DCMAKE_BUILD_TYPE=Release "$@"; }

cmd_demo() {
  cmd_build
  local out="$ROOT/out/demo"
  mkdir -p "$out"
  local pbvr="$ROOT/build/bin/pbvr"
  local mesh="$DATA/vtk/bluntfin_tets.vtu"
  "$pbvr" info "$mesh"
  echo
  # The oracle: the exact emission-absorption integral (CPU ray caster).
  "$pbvr" reference "$mesh" --field Density --tf viridis --size 512x512 -o "$out/bluntfin_reference.exr" --force
  "$pbvr" reference "$mesh" --field Density --tf viridis --size 512x512 -o "$out/bluntfin_reference.png" --force
  # Process 1 (node particles) on Vulkan, with a TF change: one setup, two images.
  "$pbvr" render "$mesh" --field Density --tf viridis --tf "cool to warm" --size 512x512 --mode node \
    --repetitions 64 --seed 1 -o "$out/bluntfin_node.exr" --report "$out/bluntfin_node.json" --force
  "$pbvr" render "$mesh" --field Density --tf viridis --tf "cool to warm" --size 512x512 --mode node \
    --repetitions 64 --seed 1 -o "$out/bluntfin_node.png" --force
  echo -n "node image (R = 64) against the reference: "
  "$pbvr" compare "$out/bluntfin_node_0.exr" "$out/bluntfin_reference.exr"
  # A mixed-cell MFEM time step (its elements share no nodes; node mode merges them).
  "$pbvr" render "$DATA/mfem/fichera16/heat.pvd" --step 4 --field T --size 512x512 --repetitions 32 \
    --eye 3,2.5,4 -o "$out/fichera16_step20_node.png" --force
  # In situ: a heat solver renders every step through libpbvr; after step 10 it rewrites its TF
  # file (write, rename) and pbvr re-renders that step at once (steering).
  "$ROOT/build/bin/pbvr_heat" --out "$out/heat" --steps 20 --tf-change-at 10 --force
  # The saved MFEM series again, through the same adaptor code (replay).
  "$pbvr" replay "$DATA/mfem/fichera16/heat.pvd" --field T --size 256x256 --repetitions 16 --eye 3,2.5,4 \
    -o "$out/fichera16_replay" --force
  # MFEM's own solver on the same mesh, in situ (built after ./pbvr.sh setup --mfem).
  local mfem_heat="$ROOT/build/bin/pbvr_heat_mfem"
  [[ -x "$mfem_heat" ]] && "$mfem_heat" --out "$out/heat_mfem" --force
  echo
  echo "demo output in $out:"
  echo "  bluntfin_reference.png / .exr      the reference integral (PNG is sRGB-encoded, EXR linear RGBA + Z)"
  echo "  bluntfin_node_0.png, _1.png (.exr)  node particles, R = 64, before and after the TF change"
  echo "  bluntfin_node.json                  per-phase times and particle counts of that render"
  echo "  fichera16_step20_node.png           the last MFEM time step, node particles"
  echo "  heat/pbvr.cdb/                      the in-situ run: image/pbvr_0000NN.png per step, pbvr_000010_tf1.png"
  echo "                                      (the steering re-render), data.csv (Cinema index); heat/pbvr_log.jsonl"
  echo "  fichera16_replay/pbvr.cdb/          every MFEM step replayed through the adaptor"
  [[ -x "$mfem_heat" ]] && echo "  heat_mfem/pbvr.cdb/                 MFEM's heat equation (example 16) rendered in situ"
  return 0
}

cmd_test() {
  configure_and_build "$ROOT/build" -DCMAKE_BUILD_TYPE=Release -DPBVR_WERROR=ON
  ctest --test-dir "$ROOT/build" --output-on-failure -j "$JOBS" --timeout 600
  configure_and_build "$ROOT/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPBVR_WERROR=ON -DPBVR_SANITIZE=ON
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir "$ROOT/build-asan" --output-on-failure -j "$JOBS" --timeout 900 -LE no_sanitizer
}

case "${1:-}" in
  setup) shift; cmd_setup "$@" ;;
  build) shift; cmd_build "$@" ;;
  demo) cmd_demo ;;
  test) cmd_test ;;
  *)
    echo "usage: ./pbvr.sh setup [--mfem]|build|demo|test" >&2
    exit 2
    ;;
esac
