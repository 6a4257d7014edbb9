#!/usr/bin/env bash
# dati's one entry point for a fresh Debian 12 machine (run as root, or with sudo available).
#
#   bash tools/setup.sh run    install what is missing, build, run the main job on the embedded default input
#   bash tools/setup.sh test   install what is missing (also python3-paraview, slurm-wlm, munge), build, run ctest
#   bash tools/setup.sh deps   only install the Debian packages
#   bash tools/setup.sh build  install and build (build/release)
#
# Environment: DATI_BUILD_DIR (default build/release), DATI_JOBS (default: number of cores).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${DATI_BUILD_DIR:-$here/build/release}"
jobs="${DATI_JOBS:-$(nproc)}"

packages=(
  cmake g++ make pkg-config git
  libeigen3-dev libboost-program-options-dev libhdf5-dev libsuitesparse-dev liblapack-dev libopenblas-dev
  nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev libxxhash-dev procps
  python3 python3-h5py python3-matplotlib python3-numpy
  clang libclang-rt-14-dev
)
# Only for `test`: ParaView's Python modules, for the test that opens the .xmf file in ParaView's
# XDMF readers (tests/xdmf_paraview_test.py; it reports itself skipped without them).
# Slurm's daemons, client commands and MUNGE, for the test that runs a study as a job array on a
# single-node cluster it starts itself in a temporary directory (tests/slurm_study_test.sh; skipped
# without them).
test_packages=(
  python3-paraview
  slurm-wlm munge
)

# install_deps [PACKAGE...]: the packages above and the ones named, those not installed yet.
install_deps() {
  local missing=()
  for p in "${packages[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all Debian packages present"
    return
  fi
  echo "setup: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  # munge's, slurmctld's and slurmd's maintainer scripts start their daemons through invoke-rc.d
  # (munged with the key the postinst generates) when the init system lets them. The tests start
  # their own daemons and nothing may be left running, so during the install a policy-rc.d that
  # exits 101 (action forbidden) denies every start; it is removed afterwards. A policy-rc.d that is
  # already there (containers ship one) is left as it is.
  local policy=/usr/sbin/policy-rc.d own_policy=""
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\n# tools/setup.sh: no service starts while packages are installed\nexit 101\n' |
      $sudo tee "$policy" >/dev/null
    $sudo chmod 755 "$policy"
    own_policy=1
    # shellcheck disable=SC2064 # the paths are fixed now
    trap "$sudo rm -f $policy" EXIT
  fi
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  if [ -n "$own_policy" ]; then
    $sudo rm -f "$policy"
    trap - EXIT
  fi
}

build() {
  cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DDATI_WERROR=ON
  cmake --build "$build_dir" -j "$jobs"
}

case "${1:-}" in
  deps) install_deps ;;
  build) install_deps; build ;;
  run)
    install_deps; build
    cd "$here"
    "$build_dir/dati" run --output.file=dati.h5 --output.summary=dati-summary.json
    echo "setup: results in $here/dati.h5 and $here/dati-summary.json"
    ;;
  test)
    install_deps "${test_packages[@]}"; build
    OPENBLAS_NUM_THREADS=1 ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
    ;;
  *)
    sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
