#!/bin/sh
# plot_test.sh RDSPH CASES — `rdsph plot` and the rdsph Python reader on
# outputs a user makes: 2D and 3D, one and two species, even and odd
# particle counts along every axis, a slab and spheres, an output with only
# t = 0, a species insoluble everywhere but on the surface.  Every run must
# draw a PNG; the hollow-cylinder reference is overlaid only when the output
# records it (and it agrees with C to 2 %); rdsph.read returns the fields
# by species and time and its bulk mass equals `rdsph series`.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 18
tap_tmp plot
py=${RDSPH_PYTHON:-/usr/bin/python3}
if ! "$py" -c 'import numpy, h5py, matplotlib' 2>/dev/null; then
    tap_skip_rest "$py has no numpy/h5py/matplotlib (tools/setup installs them)"
    tap_done; exit
fi
png() { [ -s "$1" ] && [ "$(head -c 8 "$1" | od -An -c | tr -d ' ')" = '211PNG\r\n032\n' ]; }
box3() { # box3 NAME HALF DX SPECIES-BLOCK INTERFACE-BLOCK
cat > "$1.yaml" <<YAML
description: $1
dimension: 3
dx: $3
domain: {min: [-$2, -$2, -$2], max: [$2, $2, $2]}
phases: [gas, solid]
geometry:
  - {shape: sphere, center: [0, 0, 0], radius: 0.45, phase: solid}
species:
$4
interfaces:
$5
time: {end: 0.02}
output: {file: $1.h5, every: 0.01}
YAML
}
one='  - {name: A, diffusivity: {gas: 1.0}, initial: 1.0}'
two='  - {name: oxy, diffusivity: {gas: 1.0}, initial: 1.0}
  - {name: chr, diffusivity: {gas: 1.0}, initial: 0.5}'
lang='  - {name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}'
comp='  - {name: w, phases: [gas, solid], model: competitive_langmuir, slots: {oxy: oxy, chr: chr}}'
box3 s3even 1.0 0.1 "$one" "$lang"          # 20 particles per axis
box3 s3odd 1.05 0.1 "$one" "$lang"          # 21
box3 c3odd 1.05 0.1 "$two" "$comp"
box3 c3even 1.0 0.1 "$two" "$comp"
for c in s3even s3odd c3odd c3even; do
    "$rdsph" run $c.yaml --quiet >/dev/null 2>&1; rc=$?
    out=$("$rdsph" plot $c.h5 -o $c.png 2>&1); prc=$?
    [ $rc -eq 0 ] && [ $prc -eq 0 ] && png $c.png && has "$out" "wrote $c.png"
    ok $? "3D $c: plot draws every species (run $rc, plot $prc)"
done
# 2D: the annulus with its reference, an odd count, two species, a slab
"$rdsph" run "$cases/annulus-robin.yaml" --set time.end=1 --set "output.times=[0.5, 1]" -o ar.h5 --quiet >/dev/null 2>&1
out=$("$rdsph" plot ar.h5 -o ar.png 2>&1); rc=$?
[ $rc -eq 0 ] && png ar.png && has "$out" "hollow-cylinder reference" \
  && printf '%s\n' "$out" | awk '/RMS difference/ { sub(/.*\(/, ""); if ($1 + 0 > 2) bad = 1; k++ } END { exit !(k == 2 && !bad) }'
ok $? "annulus-robin: the reference drawn, within 2 % at both times"
printf '%s\n' "$out" | grep 'RMS' | sed 's/^/# /'
"$rdsph" run "$cases/annulus-robin.yaml" --set time.end=0.5 --set interfaces.wall.model=langmuir \
    --set 'interfaces.wall.parameters={k1: 1, k2: 0.5, Gmax: 1}' --set output.reference=none --set "output.times=[0.5]" -o al.h5 --quiet >/dev/null 2>&1; rc=$?
out=$("$rdsph" plot al.h5 -o al.png 2>&1); prc=$?
[ $rc -eq 0 ] && [ $prc -eq 0 ] && png al.png && ! printf '%s' "$out" | grep -q reference
ok $? "a Langmuir wall on the annulus: no reference claimed (run $rc, plot $prc)"
out=$("$rdsph" run "$cases/annulus-robin.yaml" --set interfaces.wall.model=langmuir \
    --set 'interfaces.wall.parameters={k1: 1, k2: 0.5, Gmax: 1}' --dry-run 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "hollow-cylinder does not apply"
ok $? "output.reference that does not apply is refused (exit $rc)"
"$rdsph" run "$cases/annulus-robin.yaml" --set time.end=0.2 --set "output.times=[0.2]" --set 'domain.min=[-2.275, -2.275]' \
    --set 'domain.max=[2.275, 2.275]' -o odd.h5 --quiet >/dev/null 2>&1; rc=$?
"$rdsph" plot odd.h5 -o odd.png >/dev/null 2>&1; prc=$?
[ $rc -eq 0 ] && [ $prc -eq 0 ] && png odd.png
ok $? "2D with 91 particles per axis (run $rc, plot $prc)"
"$rdsph" run "$cases/competitive-adsorption.yaml" --set time.end=1 --set output.every=0.5 -o comp.h5 --quiet >/dev/null 2>&1
out=$("$rdsph" plot comp.h5 -o comp.png 2>&1); rc=$?
[ $rc -eq 0 ] && png comp.png && has "$out" "mean Gamma:oxy" && has "$out" "mean Gamma:chr"
ok $? "two species in 2D with the langmuir-kinetics reference"
cat > slab.yaml <<'YAML'
description: a slab
dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [1.0, 2.1], boundaries: {y+: {fixed: {A: 1}}}}
phases: [gas]
species:
  - {name: A, diffusivity: {gas: 1.0}, initial: 0.0}
time: {end: 0.01}
output: {file: slab.h5}
YAML
"$rdsph" run slab.yaml --quiet >/dev/null 2>&1; rc=$?
"$rdsph" plot slab.h5 -o slab.png >/dev/null 2>&1; prc=$?
ax=$("$py" -c 'import h5py,sys; print(h5py.File(sys.argv[1])["/"].attrs["natural_axis"].decode())' slab.h5)
[ $rc -eq 0 ] && [ $prc -eq 0 ] && png slab.png && [ "$ax" = y ]
ok $? "a slab fixed at y+: natural axis $ax, drawn (run $rc, plot $prc)"
# a surface-only species (insoluble in every phase), and an output of t = 0 only
cat > surf.yaml <<'YAML'
description: surface only
dimension: 2
dx: 0.05
domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}
phases: [out, in]
geometry:
  - {shape: disk, center: [0, 0], radius: 1.0, phase: in}
species:
  - {name: A, diffusivity: {out: 0}, initial: 0, surface_diffusivity: 0.1, initial_surface: "1 + 0.5*cos(theta)"}
interfaces:
  - {name: c, phases: [out, in], model: noflux, slots: {species: A}}
time: {end: 0.1}
output: {file: surf.h5}
YAML
"$rdsph" run surf.yaml --quiet >/dev/null 2>&1; rc=$?
"$rdsph" plot surf.h5 -o surf.png --time 0 >/dev/null 2>&1; prc=$?
[ $rc -eq 0 ] && [ $prc -eq 0 ] && png surf.png
ok $? "a species only on the surface, drawn at t = 0 (run $rc, plot $prc)"
out=$("$rdsph" plot ar.h5 --field C:B 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "no species 'B'"
ok $? "an unknown field: exit 2 naming the species"
out=$("$rdsph" plot missing.h5 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "No such file or directory"
ok $? "a missing file: exit 2 with the reason"
# the reader: arrays by species and time; bulk mass as rdsph series has it
# (the source tree's, beside the cases, wherever the build directory is;
# else the installed one)
pyd=$cases/../tools/python
[ -d "$pyd" ] || pyd=$(dirname "$rdsph")/../share/rdsph/python
"$rdsph" series c3odd.h5 --outputs > series.csv
PYTHONPATH=$pyd "$py" - c3odd.h5 series.csv <<'PY'
import sys, numpy as np, rdsph
out = rdsph.read(sys.argv[1])
assert out.dim == 3 and out.species == ["oxy", "chr"] and out.phases == ["gas", "solid"], (out.dim, out.species)
N = len(out.phase)
assert out.C["oxy"].shape == (len(out.times), N) and out.G["chr"].shape == (len(out.times), N)
assert np.allclose(out.times, out.file["output_times"][:])
rows = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1, ndmin=2)
for i, sp in enumerate(out.species):
    bulk = (out.C[sp] * out.volume[sp]).sum(axis=1)
    assert np.allclose(bulk, rows[:, 1 + 3 * i], rtol=1e-12), (bulk, rows[:, 1 + 3 * i])
    bal = np.array([out.attrs(k)["balance_error"][i] for k in range(len(out.times))])
    assert np.all(np.abs(bal) < 1e-12), bal
assert out.file["steps/000001/C/oxy"].attrs["units"] == b"mass/length^3"
assert out.interfaces["w"]["model"] == "competitive_langmuir"
print("# reader ok")
PY
ok $? "rdsph.read: fields by species and time, tables, units; bulk mass equals rdsph series"

# lattice maps are images: a block of pixels a particle, 32^2 to 1024^2
cat > img.yaml <<'YAML'
description: a varying field for the image check
dimension: 2
dx: 0.03125
domain: {min: [0, 0], max: [1, 1], boundaries: {x-: {fixed: {A: 1.0}}}}
phases: [gas, solid]
geometry:
  - {shape: disk, center: [0.6, 0.5], radius: 0.2, phase: solid}
species:
  - {name: A, diffusivity: {gas: 1.0}, initial: "0.5 + 0.2*sin(6*y)"}
interfaces:
  - {name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}
time: {end: 0.000002}
output: {file: img.h5, every: 0.000001}
YAML
for size in 32 256 1024; do
    "$rdsph" run img.yaml --quiet --set "dx=$(awk "BEGIN {print 1 / $size}")" >/dev/null 2>&1; rc=$?
    out=$("$py" "$(dirname "$0")/plot_image_check.py" img.h5 img$size.png "$pyd" 2>&1); prc=$?
    printf '%s\n' "$out" | grep '^#'
    [ $rc -eq 0 ] && [ $prc -eq 0 ]
    ok $? "a $size x $size lattice is drawn as an image: sample particles have their value's colour, no gaps between neighbours (run $rc, check $prc)"
done
# a field constant to round-off is drawn as one colour, said in the title
out=$("$py" -c "
import sys; sys.path.insert(0, '$pyd')
import numpy as np, rdsph.plot as p
lo, hi, c = p.color_limits(np.array([0.1, 0.1 + 1.5e-15, 0.1 - 1.5e-15]))
lo2, hi2, c2 = p.color_limits(np.array([0.1, 0.2]))
print(c, lo < 0.1 < hi, abs(hi - lo - 0.002) < 1e-12, c2, lo2, hi2)" 2>&1)
[ "$out" = "True True True False 0.1 0.2" ]
ok $? "a field constant to round-off (0.1 +- 1.5e-15) gets a window of 1 % about it; a varying one its range ($out)"
tap_done
