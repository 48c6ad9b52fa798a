#!/usr/bin/env bash
# Installs the Debian 12 packages crushlab needs, only those missing. Idempotent.
# Usage: bash scripts/deps.sh            (runs apt-get update first when something is missing)
set -euo pipefail
PKGS=(
  cmake g++ make pkg-config          # toolchain
  libeigen3-dev                      # small linear algebra (mesh geometry, fitting)
  libhwy-dev                         # Google Highway: vector kernels (contact and bond loops), one source for SSE2/AVX2/AVX-512
  libnlopt-dev                       # optimisation: the loop's emulator hyperparameters and joint fits (BOBYQA)
  libyaml-cpp-dev                    # scenario files
  nlohmann-json3-dev                 # results (summary.json)
  libcli11-dev                       # command line
  libfmt-dev                         # formatting
  libassimp-dev                      # triangle meshes (OBJ, STL, PLY, glTF)
  libgtest-dev libgmock-dev          # tests
  libbenchmark-dev                   # benchmarks
  libopenmpi-dev openmpi-bin         # campaigns across ranks (mpirun)
  gnuplot-nox                        # PNG plots of campaigns
  libosmesa6-dev                     # headless OpenGL (Mesa llvmpipe) for render/
  libopencv-dev                      # images, camera files, video (render/, imaging/)
  libpng-dev libjpeg-dev             # PNG and JPEG checked whole before OpenCV reads them: their warnings are errors (imaging/)
  opencv-doc python3-skimage         # real test photos: OpenCV's chessboards (left01-14.jpg), scikit-image's coins.png
  voro++-dev                         # radical Voronoi cells: the photo look's rock pieces (render/)
)
missing=()
for p in "${PKGS[@]}"; do
  [[ "$p" == \#* ]] && continue
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "crushlab: installing missing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
