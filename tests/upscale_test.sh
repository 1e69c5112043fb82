#!/bin/sh
# upscale_test.sh RDSPH — `rdsph upscale` against exact answers and an
# independent reference: solid slabs along the flux (tau = 1 exactly, 2D
# and 3D), two conducting phases in slabs across it (D_eff their harmonic
# mean), a straight pore (tau = 1); a sealed structure (no flux, nothing
# percolates) and an enclosed cavity (one closed pore of its volume); a
# disc's band area against 2 pi r; the same numbers on one thread and two;
# a tilted pore against tools/upscale-reference's SciPy finite-volume solve
# of the same image refined (skipped without SciPy); bad input.  TAP.
set -u
rdsph=$1
src=$(cd "$(dirname "$0")/.." && pwd)
. "$(dirname "$0")/tap.sh"
tap_plan 29
tap_tmp upscale
# val FILE AXIS KEY: a number from the JSON (null: inf; "missing" without the file or key)
val() { python3 -c "import json,sys; a=json.load(open('$1')); v=(a['axes']['$2'] if '$2' else a)['$3']; print('inf' if v is None else repr(v))" 2>/dev/null || echo missing; }
# near A B TOL: |A - B| <= TOL, A and B numbers
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { if (a !~ /^[-+0-9.eE]+$/ || b !~ /^[-+0-9.eE]+$/) exit 1; d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }
box2="domain: {min: [0, 0], max: [2, 1], boundaries: {x-: symmetry, x+: symmetry, y-: symmetry, y+: symmetry}}"
sp="species:\n  - {name: A, diffusivity: {pore: 1.0}, initial: 0}"
tail="time: {end: 1}\noutput: {file: o.h5, times: []}"

printf "dimension: 2\ndx: 0.0625\n$box2\nphases: [pore, solid]\ngeometry: [{shape: box, min: [-1, -1], max: [3, 0.25], phase: solid}]\n$sp\n$tail\n" > lay2.yaml
"$rdsph" upscale lay2.yaml -q -o lay2.json
rc=$?; t=$(val lay2.json x tortuosity_factor); e=$(val lay2.json "" porosity)
[ $rc -eq 0 ] && near "$t" 1 1e-7 && near "$e" 0.75 1e-12
ok $? "2D slab along the flux: tau_x = 1 to 1e-7 ($t), porosity 0.75 ($e)"
d=$(val lay2.json y flux); p=$(val lay2.json y percolating_fraction)
near "$d" 0 1e-12 && near "$p" 0 0
ok $? "2D slab: nothing crosses the solid along y (flux $d, percolating $p)"

printf "dimension: 3\ndx: 0.0625\ndomain: {min: [0, 0, 0], max: [1, 0.5, 0.5], boundaries: {x-: symmetry, x+: symmetry, y-: symmetry, y+: symmetry, z-: symmetry, z+: symmetry}}\nphases: [pore, solid]\ngeometry: [{shape: box, min: [-1, -1, -1], max: [3, 0.125, 3], phase: solid}]\n$sp\n$tail\n" > lay3.yaml
"$rdsph" upscale lay3.yaml -q --axes xz -o lay3.json
rc=$?; tx=$(val lay3.json x tortuosity_factor); tz=$(val lay3.json z tortuosity_factor)
[ $rc -eq 0 ] && near "$tx" 1 3e-7 && near "$tz" 1 3e-7
ok $? "3D slab along the flux: tau_x = $tx, tau_z = $tz (1 to 3e-7, the solve's tolerance 1e-7)"

# slabs of D = 1 and 0.1 normal to x, 0.25 thick: D_eff = 2 / (1 + 10)
printf "dimension: 2\ndx: 0.0625\n$box2\nphases: [pore, solid]\ngeometry: [{shape: box, min: [0.25, -1], max: [0.5, 3], phase: solid}, {shape: box, min: [0.75, -1], max: [1, 3], phase: solid}, {shape: box, min: [1.25, -1], max: [1.5, 3], phase: solid}, {shape: box, min: [1.75, -1], max: [2, 3], phase: solid}]\nspecies:\n  - {name: A, diffusivity: {pore: 1.0, solid: 0.1}, initial: 0}\n$tail\n" > across.yaml
"$rdsph" upscale across.yaml -q --axes x -o across.json
rc=$?; d=$(val across.json x D_eff)
[ $rc -eq 0 ] && near "$d" 0.18181818181818 2e-7
ok $? "two phases in slabs across the flux: D_eff = $d, the harmonic mean 0.181818"

printf "dimension: 2\ndx: 0.0625\n$box2\nphases: [pore, solid]\ngeometry: [{shape: box, min: [-1, -1], max: [3, 0.375], phase: solid}, {shape: box, min: [-1, 0.625], max: [3, 3], phase: solid}]\n$sp\n$tail\n" > chan.yaml
"$rdsph" upscale chan.yaml -q --axes x -o chan.json
rc=$?; t=$(val chan.json x tortuosity_factor)
[ $rc -eq 0 ] && near "$t" 1 1e-7
ok $? "a straight pore 4 particles wide: tau = $t"

# a solid wall across x, and a cavity enclosed in solid
printf "dimension: 2\ndx: 0.0625\n$box2\nphases: [pore, solid]\ngeometry: [{shape: box, min: [0.9, -1], max: [1.1, 3], phase: solid}, {shape: box, min: [0.25, 0.25], max: [0.75, 0.75], phase: solid}, {shape: box, min: [0.375, 0.375], max: [0.625, 0.625], phase: pore}]\n$sp\n$tail\n" > sealed.yaml
out=$("$rdsph" upscale sealed.yaml -o sealed.json 2>&1); rc=$?
d=$(val sealed.json x flux); p=$(val sealed.json x percolating_fraction)
[ $rc -eq 0 ] && near "$d" 0 1e-12 && near "$p" 0 0
ok $? "a solid wall across the flux: flux $d, percolating $p, no error"
cv=$(python3 -c "import json; c=json.load(open('sealed.json'))['closed_pores']; print(c['count'], c['volume'])")
[ "$cv" = "1 0.0625" ]
ok $? "the enclosed cavity is one closed pore of volume 0.25^2 = 0.0625 ($cv)"
has "$out" "1 closed" >/dev/null
ok $? "the table names the closed pore"

# a disc's interface: its band's area against 2 pi r (0.12 % low at 15 particles a radius)
printf "dimension: 2\ndx: 0.02\ndomain: {min: [0, 0], max: [1, 1], boundaries: {x-: symmetry, x+: symmetry, y-: symmetry, y+: symmetry}}\nphases: [pore, solid]\ngeometry: [{shape: disk, center: [0.5, 0.5], radius: 0.3, phase: solid}]\n$sp\ninterfaces:\n  - {name: wall, phases: [pore, solid], model: langmuir, slots: {species: A}, parameters: {k1: 1.0, k2: 0.2, Gmax: 1.0}}\n$tail\n" > disc.yaml
"$rdsph" upscale disc.yaml -q -o disc.json
rc=$?; a=$(python3 -c "import json; print(json.load(open('disc.json'))['interfaces'][0]['area'])")
[ $rc -eq 0 ] && near "$a" 1.884955592 0.006
ok $? "the disc's specific surface area from its band: $a against 2 pi 0.3 = 1.884956"

# above the threads' threshold (32,768 particles): 40 x 40 x 24 with a sphere
printf "dimension: 3\ndx: 0.025\ndomain: {min: [0, 0, 0], max: [1, 1, 0.6], boundaries: {x-: symmetry, x+: symmetry, y-: symmetry, y+: symmetry, z-: symmetry, z+: symmetry}}\nphases: [pore, solid]\ngeometry: [{shape: sphere, center: [0.5, 0.4, 0.3], radius: 0.3, phase: solid}]\n$sp\n$tail\n" > sph.yaml
"$rdsph" upscale sph.yaml -q --no-surfaces --threads 1 -o t1.json && \
    "$rdsph" upscale sph.yaml -q --no-surfaces --threads 2 -o t2.json
a1=$(val t1.json x D_eff); a2=$(val t2.json x D_eff); b1=$(val t1.json z D_eff); b2=$(val t2.json z D_eff)
[ "$a1" != missing ] && [ "$a1" = "$a2" ] && [ "$b1" = "$b2" ]
ok $? "38,400 particles on one thread and two: D_eff bitwise the same (x $a1, $a2; z $b1, $b2)"

mkdir maps && "$rdsph" upscale chan.yaml -q --axes x --no-surfaces --field maps > /dev/null
[ -s maps/upscale-x.h5 ] && grep -q "upscale-x.h5" maps/upscale-x.xmf
ok $? "--field writes the steady state for ParaView (maps/upscale-x.h5 and .xmf)"

# the tilted pore against the finite-volume reference of the same image
if /usr/bin/python3 -c "import numpy, scipy, h5py" 2>/dev/null; then
    ref=$(cd "$tmp" && /usr/bin/python3 "$src/tools/upscale-reference" --rdsph "$rdsph" --dim 2 \
        --n 32 --structures tilted --refine 1,2,4,8 --ppv 1,2 2>&1)
    r=$(/usr/bin/python3 -c "
import json; r = json.load(open('out/upscale-reference/results.json'))[0]
lim = r['fv_limit']; e1 = r['rdsph']['1'] / lim - 1; e2 = r['rdsph']['2'] / lim - 1
print(lim, e1, e2, r['fv_order'])" 2>/dev/null)
    set -- $r
    [ $# -eq 4 ] && near "$2" 0 0.08 && near "$3" 0 0.026
    ok $? "tilted pore: rdsph at 1 and 2 particles a voxel within 8 % and 2.6 % of the refined finite-volume tau ${1:-?} (measured ${2:-?}, ${3:-?})"
    [ $# -eq 4 ] && awk -v a="$2" -v b="$3" 'BEGIN { exit !(a / b >= 2.2) }'
    ok $? "tilted pore: the error falls at least 2.2 times a halving (order ${4:-?} for the reference's own)"
    # diagonal stripes of D = 1 and 0.1 with periodic sides, against the
    # finite-volume solve of the same image with periodic sides
    /usr/bin/python3 -c "
import numpy as np
x, y = np.meshgrid(np.arange(64), np.arange(64), indexing='ij')
np.ascontiguousarray((((x + y) // 8) % 2).astype(np.uint8).T).tofile('diag.raw')"
    printf "dimension: 2\ndx: 1\ndomain: {min: [0, 0], max: [64, 64], boundaries: {x-: symmetry, x+: symmetry, y-: symmetry, y+: symmetry}}\nphases: [a, b]\ngeometry: [{shape: image, file: diag.raw, format: raw, dims: [64, 64], dtype: uint8, phase: b}]\nspecies:\n  - {name: A, diffusivity: {a: 1.0, b: 0.1}, initial: 0}\n$tail\n" > diag.yaml
    "$rdsph" upscale diag.yaml -q --periodic -o diag.json && "$rdsph" upscale diag.yaml -q -o diagm.json
    r=$(/usr/bin/python3 -c "
import importlib.machinery, importlib.util, json, numpy as np
ld = importlib.machinery.SourceFileLoader('ur', '$src/tools/upscale-reference')
sp = importlib.util.spec_from_loader('ur', ld); ur = importlib.util.module_from_spec(sp); ld.exec_module(ur)
x, y = np.meshgrid(np.arange(64), np.arange(64), indexing='ij')
img = (((x + y) // 8) % 2).astype(np.uint8)
lxx, _ = ur.richardson([1, 2, 4], [ur.fv_column_periodic(img, k, 0.1)[0] for k in (1, 2, 4)])
a = json.load(open('diag.json'))['axes']; m = json.load(open('diagm.json'))['axes']
print(a['x']['D_eff'] / lxx - 1, a['x']['D_eff'] - a['y']['D_eff'], a['x']['D_eff'] - m['x']['D_eff'], lxx)" 2>&1)
    set -- $r
    [ $# -eq 4 ] && near "$1" 0 0.065
    ok $? "periodic diagonal stripes: D_xx within 6.5 % of the finite-volume limit ${4:-?} (measured ${1:-?})"
    [ $# -eq 4 ] && near "$2" 0 1e-9
    ok $? "periodic diagonal stripes: D_xx = D_yy, as the pattern is symmetric (${2:-?})"
    [ $# -eq 4 ] && awk -v d="$3" 'BEGIN { exit !(d > 0.03) }'
    ok $? "periodic sides carry the stripes' flux that mirrors turn back: D_xx higher by ${3:-?}"
    # periodic faces in a run: the mode cos(2 pi x) cos(4 pi y) decays at
    # D |k|^2 (second order in dx), and is the same as with mirrors (it is
    # symmetric about the faces)
    per="dimension: 2\ndx: DX\ndomain: {min: [0, 0], max: [1, 0.5], boundaries: {x-: KIND, x+: KIND, y-: KIND, y+: KIND}}\nphases: [g]\nspecies:\n  - {name: A, diffusivity: {g: 1.0}, initial: \"1 + cos(2*pi*x) * cos(4*pi*y)\"}\ntime: {end: 0.02, dt: 2e-6}\noutput: {file: per.h5, times: [0.01, 0.02]}\n"
    for d in 0.03125 0.015625; do
        printf "$per" | sed "s/DX/$d/; s/KIND/periodic/g" > per$d.yaml
        "$rdsph" run per$d.yaml -q -o per$d.h5 > /dev/null
    done
    printf "$per" | sed "s/DX/0.03125/; s/KIND/symmetry/g" > sym.yaml
    "$rdsph" run sym.yaml -q -o sym.h5 > /dev/null
    r=$(/usr/bin/python3 -c "
import h5py, numpy as np
e = []
for d in ('0.03125', '0.015625'):
    f = h5py.File('per' + d + '.h5'); x = f['particles/position'][:]
    w = np.cos(2 * np.pi * x[:, 0]) * np.cos(4 * np.pi * x[:, 1]); st = sorted(f['steps'])
    a = [(f['steps'][s]['C/A'][:] * w).sum() / (w * w).sum() for s in st]
    e.append(np.log(a[1] / a[2]) / 0.01 / ((2 * np.pi) ** 2 + (4 * np.pi) ** 2) - 1)
a, b = h5py.File('per0.03125.h5'), h5py.File('sym.h5'); s = sorted(a['steps'])[-1]
print(e[0], e[1], np.log2(e[0] / e[1]), np.abs(a['steps'][s]['C/A'][:] - b['steps'][s]['C/A'][:]).max())" 2>&1)
    set -- $r
    [ $# -eq 4 ] && near "$1" 0 0.057 && near "$2" 0 0.014 && awk -v p="$3" 'BEGIN { exit !(p > 1.8) }'
    ok $? "periodic faces: the mode decays at D |k|^2 to ${1:-?} and ${2:-?} (order ${3:-?})"
    [ $# -eq 4 ] && near "$4" 0 1e-13
    ok $? "periodic faces: a mode symmetric about them runs as with mirrors (max difference ${4:-?})"
else
    for k in 1 2 3 4 5 6 7; do
        n=$((n+1)); echo "ok $n # SKIP no SciPy or h5py (/usr/bin/python3 with python3-scipy, -h5py) for the reference"
    done
fi

# the uptake of a Langmuir disc fed from a face, run to saturation: its
# capacity is the specific area times Gamma_eq(C = 1) = k1 Gmax / (k1 + k2)
printf "dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [2, 1], boundaries: {x-: {fixed: {A: 1}}, x+: no-flux, y-: symmetry, y+: symmetry}}\nphases: [pore, solid]\ngeometry: [{shape: disk, center: [1, 0.5], radius: 0.3, phase: solid}]\nspecies:\n  - {name: A, diffusivity: {pore: 1.0}, initial: 0, surface_diffusivity: 0.1}\ninterfaces:\n  - {name: wall, phases: [pore, solid], model: langmuir, slots: {species: A}, parameters: {k1: 1.0, k2: 0.2, Gmax: 1.0}}\ntime: {end: 40}\noutput: {file: o.h5, times: []}\n" > uptake.yaml
"$rdsph" upscale uptake.yaml -q --axes x --uptake -o uptake.json
r=$(python3 -c "
import json; a = json.load(open('uptake.json')); u = a['uptake']['with_surface_diffusion']
eq = a['interfaces'][0]['specific_area'] * 1.0 / 1.2
print(eq, u['surface'][-1], u['capacity'], u['rate'], a['uptake']['without_surface_diffusion']['rate'])")
set -- $r
[ $# -eq 5 ] && near "$2" "$1" 3e-5 && near "$3" "$1" 0.01
ok $? "uptake to saturation: q(T) = ${2:-?} and the fitted capacity ${3:-?} against a_s Gamma_eq = ${1:-?}"
[ $# -eq 5 ] && awk -v a="$4" -v b="$5" 'BEGIN { exit !(a > b && a < 1.2 * b) }'
ok $? "surface diffusion speeds the uptake a little: rate ${4:-?} with it, ${5:-?} without"

out=$("$rdsph" upscale lay2.yaml --species B 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "--species 'B'" && has "$out" "'A'"
ok $? "an unknown species: exit 2 naming it and the species there are"
out=$("$rdsph" upscale lay2.yaml --axes z 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "no z axis"
ok $? "--axes z on a 2D case: exit 2"
out=$("$rdsph" upscale lay2.yaml --tolerance abc 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "--tolerance"
ok $? "a bad --tolerance: exit 2 naming the option"
out=$("$rdsph" upscale lay2.yaml --axes xq 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "'xyz'"
ok $? "a bad letter in --axes: exit 2 with what is allowed"
out=$("$rdsph" upscale sph.yaml --axes x --no-surfaces --iterations 1 --tolerance 1e-12 2>&1); rc=$?
[ $rc -eq 3 ] && has "$out" "residual" && has "$out" "iterations"
ok $? "a solve that does not converge: exit 3 with the residual reached"
sed 's/diffusivity: {pore: 1.0}/diffusivity: {solid: 1.0}/' lay2.yaml > insol.yaml
out=$("$rdsph" upscale insol.yaml --set 'geometry=[]' 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "does not diffuse"
ok $? "a species that diffuses nowhere: exit 2 naming it"
printf 'dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [1, 1], boundaries: {x-: periodic, x+: symmetry}}\nphases: [g]\nspecies:\n  - {name: A, diffusivity: {g: 1.0}, initial: 0}\ntime: {end: 1}\noutput: {file: o.h5, times: []}\n' > unpaired.yaml
out=$("$rdsph" run unpaired.yaml 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "unpaired.yaml:3:" && has "$out" "both be periodic"
ok $? "a periodic face without its opposite: exit 2 at the file's line"
out=$("$rdsph" run disc.yaml --set 'domain.boundaries={x-: periodic, x+: periodic}' 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "without interfaces"
ok $? "periodic faces with an interface: exit 2 (the band takes the frame as mirrors)"
out=$("$rdsph" upscale lay2.yaml --set dx=0.25 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "at least 6"
ok $? "an axis of 4 particles: exit 2 (the fluxes need 6)"
tap_done
