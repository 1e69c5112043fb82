#!/bin/sh
# walls_fem_test.sh RDSPH WALL_STUDY — curved walls (two off-centre discs,
# Robin/Langmuir and no-flux) against the stored finite-element reference
# (tools/fem-reference, tests/data/fem-discs): rdsph's RMS and maximum
# errors at dx = 0.01 within 2.5 x what it measures, and the RMS order from
# dx = 0.02 to 0.01 at least 1.6 (second order: 1.81-2.05); the same for two
# spheres in 3D (dx = 0.05, 0.025) against an axisymmetric reference
# (tests/data/fem-spheres).  Needs Debian's
# python3-numpy and python3-h5py (tools/setup installs them).
py=/usr/bin/python3
if ! "$py" -c 'import numpy, h5py' 2>/dev/null; then
    echo "1..0 # SKIP /usr/bin/python3 with numpy and h5py is missing (tools/setup)"
    exit 0
fi
d=$(mktemp -d) || exit 1
trap 'rm -rf "$d"' EXIT
OMP_NUM_THREADS=1 "$py" "$2" "$1" --check "$d"
