#!/bin/sh
# viewers_test.sh RDSPH — the XDMF beside every output opens, with cells,
# in the viewers users have: meshio's time-series reader (Debian's
# python3-meshio) and ParaView's XDMF, Xdmf3ReaderS and Xdmf3ReaderT readers
# (pvpython, Debian's paraview), 2D and 3D, read from another directory
# (the HDF5 file is named relative to the XDMF's own directory).  A viewer
# that is not installed gives a SKIP line (tools/setup --viewers installs
# them).  TAP output, plan first.
set -u
rdsph=$1
. "$(dirname "$0")/tap.sh"
tap_plan 5
tap_tmp viewers
py=${RDSPH_PYTHON:-/usr/bin/python3}
mkdir out
for d in 2 3; do
    if [ $d = 2 ]; then dom="{min: [0, 0], max: [1, 1]}" geo="{shape: disk, center: [0.5, 0.5], radius: 0.2, phase: solid}"
    else dom="{min: [0, 0, 0], max: [1, 1, 1]}" geo="{shape: sphere, center: [0.5, 0.5, 0.5], radius: 0.3, phase: solid}"; fi
    cat > v$d.yaml <<YAML
description: the viewers' case, ${d}D
dimension: $d
dx: 0.1
domain: $dom
phases: [gas, solid]
geometry: [$geo]
species: [{name: A, diffusivity: {gas: 1.0}, initial: "1 + x"}]
interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]
time: {end: 0.002}
output: {file: out/v$d.h5, every: 0.001}
YAML
    "$rdsph" run v$d.yaml --quiet >/dev/null 2>&1
done
[ -f out/v2.xmf ] && [ -f out/v3.xmf ]
ok $? "2D and 3D outputs with their XDMF"
cd / || exit 1
if "$py" -c 'import meshio' 2>/dev/null; then
    out=$("$py" - "$tmp/out" <<'PY' 2>&1
import sys
import h5py
import meshio
import numpy as np
for d, n in ((2, 100), (3, 1000)):
    with meshio.xdmf.TimeSeriesReader(f"{sys.argv[1]}/v{d}.xmf") as r:
        pts, cells = r.read_points_cells()
        t, pd, _ = r.read_data(r.num_steps - 1)
    with h5py.File(f"{sys.argv[1]}/v{d}.h5", "r") as f:
        last = sorted(f["steps"])[-1]
        c = f["steps"][last]["C/A"][:]
    assert pts.shape == (n, 3) and cells[0].type == "vertex" and len(cells[0].data) == n, (pts.shape, cells)
    assert np.array_equal(pd["C:A"], c) and abs(t - 0.002) < 1e-12
    print(f"# {d}D: {len(pts)} points, {len(cells[0].data)} vertex cells, C:A at t = {t:g} as in the file")
PY
)
    rc=$?; printf '%s\n' "$out" | grep '^#'; [ $rc -eq 0 ] || printf '%s\n' "$out" | sed 's/^/# /'
    ok $rc "meshio's TimeSeriesReader reads points, cells and fields (2D, 3D; from another directory)"
else
    n=$((n+1)); echo "ok $n # SKIP python3-meshio is not installed (tools/setup --viewers)"
fi
if command -v pvpython >/dev/null 2>&1; then
    cat > "$tmp/pv.py" <<'PY'
import sys
from paraview import simple as pv
for d in (2, 3):
    path = f"{sys.argv[1]}/v{d}.xmf"
    for name in ("XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT"):
        r = getattr(pv, name)(**({"FileNames": [path]} if name == "XDMFReader" else {"FileName": [path]}))
        r.UpdatePipeline(time=0.002)
        i = r.GetDataInformation()
        print(f"{d} {name} {i.GetNumberOfPoints()} {i.GetNumberOfCells()} {len(r.TimestepValues)}")
PY
    out=$(timeout 300 pvpython "$tmp/pv.py" "$tmp/out" 2>/dev/null | grep -E '^[23] ')
    printf '%s\n' "$out" | sed 's/^/# /'
    bad=$(printf '%s\n' "$out" | awk '($1 == 2 && ($3 != 100 || $4 != 100)) || ($1 == 3 && ($3 != 1000 || $4 != 1000)) || $5 != 3' | wc -l)
    [ "$(printf '%s\n' "$out" | wc -l)" -eq 6 ] && [ "$bad" -eq 0 ]
    ok $? "ParaView's XDMF, Xdmf3ReaderS and Xdmf3ReaderT readers: every particle a cell, three times (2D, 3D)"
    cp "$tmp/out/v2.h5" "$tmp/old.h5"
    "$py" -c "import h5py; f = h5py.File('$tmp/old.h5', 'a'); del f['particles/vertex']" 2>/dev/null
    # the same output as rdsph wrote it before the cells: a Topology without a DataItem
    sed 's/ NodesPerElement="1"><DataItem[^<]*<\/DataItem><\/Topology>/\/>/; s/v2.h5/old.h5/g' "$tmp/out/v2.xmf" > "$tmp/old.xmf"
    grep -q 'NumberOfElements="100"/>' "$tmp/old.xmf"
    ok $? "the XDMF of an older output (its Topology without a DataItem) made for comparison"
    out=$(timeout 300 pvpython - "$tmp" <<'PY' 2>/dev/null | grep '^old'
import sys
from paraview import simple as pv
r = pv.Xdmf3ReaderS(FileName=[sys.argv[1] + "/old.xmf"]); r.UpdatePipeline()
print("old", r.GetDataInformation().GetNumberOfCells())
PY
)
    [ "$out" = "old 0" ]
    ok $? "and it is what showed a blank view: Xdmf3ReaderS finds 0 cells in it ($out), 100 in the new one"
else
    for t in readers old blank; do n=$((n+1)); echo "ok $n # SKIP ParaView (pvpython) is not installed (tools/setup --viewers)"; done
fi
tap_done
