#!/usr/bin/env bash
# Set-up in one command: installs what is missing (Debian 12 packages), configures and builds
# IcePIC, then either runs the default scene on 2 MPI ranks (run) or the whole test suite (test).
# Idempotent: a second call only rebuilds what changed.
#   tools/setup.sh run [extra icepic options]
#   tools/setup.sh test [extra ctest options]
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-run}
shift || true
scene=options/ridging.opts

packages=(gcc pkg-config cmake ninja-build petsc-dev libpetsc3.18-dev-examples libhdf5-openmpi-dev hdf5-tools openmpi-bin
          libnetcdf-mpi-dev netcdf-bin
          python3 python3-numpy python3-h5py python3-matplotlib python3-venv python3-xarray python3-netcdf4 clang-format)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Open MPI refuses to run as root without these; CI and these machines run as root.
if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
export OMPI_MCA_rmaps_base_oversubscribe=1

[ -f build/build.ninja ] || cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build

case "$mode" in
  run)
    mkdir -p out
    echo "setup: running $scene on 2 ranks; output in out/"
    mpiexec -n 2 build/icepic -options_file "$scene" -output_prefix out/ridging -icepic_progress 800 "$@"
    ;;
  test)
    cd build
    ctest --output-on-failure -j 2 "$@"
    ;;
  *)
    echo "usage: tools/setup.sh run|test" >&2
    exit 2
    ;;
esac
