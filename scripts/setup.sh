#!/usr/bin/env bash
# Installs the Debian 12 packages colorsurf needs. Idempotent: installs only what is missing.
# Works as root or through sudo. Usage: scripts/setup.sh [--peers]
#   --peers  also the peer libraries the side-by-side benchmarks compare with (Open3D, PCL,
#            OpenMesh, CGAL: large; meshoptimizer; OpenCASCADE's modeling algorithms)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  clang libclang-rt-14-dev            # libFuzzer targets
  libeigen3-dev libtbb-dev nlohmann-json3-dev libcli11-dev libfmt-dev libnanoflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libassimp-dev                       # tests: our meshes must load in assimp
  libocct-data-exchange-dev           # tests: our IGES files must load in OpenCASCADE
  python3-ezdxf                       # tests: our DXF files must pass ezdxf's audit
  libstb-dev                          # PNG, JPG and BMP pictures
  libcgal-dev                         # the reconstruct step (header-only; unorganized clouds)
  libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri   # render/: OpenGL 3.3, EGL
  libglfw3-dev libimgui-dev           # colorsurf-view
  xvfb xauth                          # tests: the viewer's window on a virtual X server
  python3-pil                         # tests: our pictures must open in PIL
  libjs-three                         # report.html's 3D view (three.js, embedded at build time)
  chromium                            # tests: report.html in a headless browser
  dpkg-dev file                       # cpack -G DEB: dpkg-shlibdeps computes Depends
)
if [[ "${1:-}" == "--peers" ]]; then
  packages+=(libopen3d-dev libpcl-dev libopenmesh-dev libcgal-dev libmeshoptimizer-dev
             libocct-modeling-algorithms-dev   # B-spline fitting: GeomAPI_PointsToBSpline*
             f3d view3dscene                   # screenshots from the command line
             cloudcompare)                     # ICP, RANSAC, transforms side by side (its LAS test: when its build has LAS I/O)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "setup: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
