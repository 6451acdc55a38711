#!/usr/bin/env bash
# Installs everything sharpmesh needs to build, test and benchmark on Debian 12.
# Idempotent; apt-get only. Run as root.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(
  g++ cmake ninja-build pkg-config
  libeigen3-dev libtbb-dev libspdlog-dev libfmt-dev doctest-dev libcli11-dev
  libgmp-dev            # tests only: exact rational reference arithmetic
  tetgen                # benchmarks: the peer we compare against
  libcgal-dev           # benchmarks: optional CGAL Delaunay_triangulation_3 comparison
  valgrind              # benchmarks: callgrind instruction counts (valgrind/callgrind.h)
  gmsh python3-meshio   # tests: the written .msh/.mesh/.vtu files load in gmsh and meshio
  python3-vtk9          # tests: the .vtu loads in VTK's XML reader (the one ParaView uses)
  python3-dev pybind11-dev python3-pybind11  # the Python module (tools/python/)
  python3-numpy python3-pytest               # ... its arrays and its tests (tests/python/)
  python3-pip python3-venv                   # ... installing its wheel (docs/python.md)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "install-deps: all ${#packages[@]} packages present"
