#!/bin/sh
# writers_test.sh RDSPH PLUGIN_DIR — an output has one writer, and a
# restart continues only what it should: a second run on an output being
# written is refused at once (exit 2, naming the first run's pid) and the
# first run's file is untouched; a lock left by a killed run does not
# block; a restart after an input changed (the voxel image, the plugin) is
# refused naming the input; a restart from an output whose counters are
# damaged (a NaN or negative time, a fractional step, NaN multirate
# counters) is refused naming the attribute.  TAP output.
set -u
rdsph=$1 pl=$2
. "$(dirname "$0")/tap.sh"
tap_plan 15
tap_tmp writers
py=/usr/bin/python3
# a 2D case on a raw voxel image (a solid block), with a plugin by path
$py -c "
import sys
nx = ny = 40
b = bytearray(nx * ny)
for y in range(12, 28):
    for x in range(12, 28):
        b[y * nx + x] = 1
open('img.raw', 'wb').write(bytes(b))
"
cp "$pl/langmuir.so" my.so
cat > w.yaml <<YAML
dimension: 2
dx: 0.025
domain: {min: [0, 0], max: [1, 1], boundaries: {x-: {fixed: {A: 1}}}}
phases: [gas, solid]
geometry: [{shape: image, file: img.raw, dims: [40, 40], phase: solid}]
species: [{name: A, diffusivity: {gas: 1}, initial: 0}]
interfaces: [{name: w, phases: [gas, solid], model: $tmp/my.so, slots: {species: A}}]
time: {end: 0.05}
output: {times: [0.025, 0.05]}
YAML
# one writer: the first run holds the lock while it writes
"$rdsph" run w.yaml -o a.h5 --set time.end=40 --set 'output={every: 0.5}' >log1 2>&1 &
pid=$!
i=0
while [ $i -lt 600 ] && ! { [ -s a.h5.lock ] && [ -s a.h5 ]; }; do sleep 0.05; i=$((i+1)); done
out=$("$rdsph" run w.yaml -o a.h5 2>&1); rc=$?
r=0; [ $rc -eq 2 ] || r=1
has "$out" "a.h5: error: another rdsph run is writing this output (pid $pid" || r=1
ok $r "a second run on an output being written is refused, naming the writer (exit $rc)"
out=$("$rdsph" run w.yaml --restart a.h5 --set time.end=50 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "another rdsph run is writing this output (pid $pid"
ok $? "... and so is a restart from it (exit $rc)"
kill -TERM $pid 2>/dev/null
wait $pid; rc=$?
r=0; [ $rc -eq 143 ] || r=1
last=$($py -c "import h5py; f = h5py.File('a.h5', 'r'); k = sorted(f['steps']); print(len(k), 'complete' in f['steps'][k[-1]].attrs)" 2>&1)
case "$last" in *True) ;; *) r=1; echo "# $last" ;; esac
[ -e a.h5.lock ] && { r=1; echo "# the lock file was left"; }
ok $r "the first run is untouched: stopped by SIGTERM, its last output whole ($last), lock removed"
# a lock file left by a run killed with SIGKILL does not block
"$rdsph" run w.yaml -o k.h5 --set time.end=40 --set 'output={every: 0.5}' >/dev/null 2>&1 &
pid=$!
i=0
while [ $i -lt 600 ] && ! [ -s k.h5.lock ]; do sleep 0.05; i=$((i+1)); done
kill -KILL $pid; wait $pid 2>/dev/null
[ -e k.h5.lock ]; l=$?
out=$("$rdsph" run w.yaml -o k.h5 2>&1); rc=$?
[ $l -eq 0 ] && [ $rc -eq 0 ] && ! [ -e k.h5.lock ]
ok $? "the lock of a run killed with SIGKILL does not block the next run (exit $rc)"
# restarts after an input changed
"$rdsph" run w.yaml -o b.h5 >/dev/null 2>&1
cp b.h5 b0.h5
out=$("$rdsph" run w.yaml --restart b.h5 --set time.end=0.075 --set 'output.times=[0.025, 0.05, 0.075]' 2>&1); rc=$?
ok $rc "a restart on unchanged inputs continues (exit $rc)"
cp b0.h5 b.h5
$py -c "
b = bytearray(open('img.raw', 'rb').read()); b[5] = 1
open('img.raw', 'wb').write(bytes(b))"
out=$("$rdsph" run w.yaml --restart b.h5 --set time.end=0.075 2>&1); rc=$?
r=0; [ $rc -eq 2 ] || r=1
has "$out" "cannot restart from it: the image 'img.raw' of geometry[0] has changed since the output was written (1600 bytes, content hash" || r=1
ok $r "a restart after the image was edited is refused, naming it (exit $rc)"
cmp -s b.h5 b0.h5; ok $? "... and the output is left as it was"
"$rdsph" run w.yaml -o b.h5 >/dev/null 2>&1
printf 'x' >> my.so
out=$("$rdsph" run w.yaml --restart b.h5 --set time.end=0.075 2>&1); rc=$?
r=0; [ $rc -eq 2 ] || r=1
has "$out" "the plugin '$tmp/my.so' of w has changed since the output was written" || r=1
ok $r "a restart after the plugin changed is refused, naming it (exit $rc)"
cp "$pl/langmuir.so" my.so
# the same inputs reached by another path: a restart from another directory
mkdir -p proj && cp w.yaml img.raw proj/
"$rdsph" run proj/w.yaml -o p.h5 >/dev/null 2>&1
out=$(cd proj && "$rdsph" run w.yaml --restart ../p.h5 --set time.end=0.075 --set 'output.times=[0.025, 0.05, 0.075]' 2>&1); rc=$?
ok $rc "a restart from another directory (the image by another path, unchanged) continues (exit $rc)"
# what sits where the lock file goes is left alone unless it is a lock file
echo important > important.txt
ln -s important.txt l.h5.lock
out=$("$rdsph" run w.yaml -o l.h5 2>&1); rc=$?
r=0; [ $rc -eq 2 ] || r=1
has "$out" "l.h5.lock exists and is not a lock file rdsph wrote" || r=1
[ "$(cat important.txt)" = important ] && [ -L l.h5.lock ] && ! [ -e l.h5 ] || r=1
ok $r "a symbolic link where the lock goes: refused (exit $rc), the file it points to untouched"
cp w.yaml k2.h5.lock
out=$("$rdsph" run w.yaml -o k2.h5 2>&1); rc=$?
[ $rc -eq 2 ] && cmp -s w.yaml k2.h5.lock
ok $? "a file of other content where the lock goes (a case named OUT.h5.lock): refused, kept"
# damaged counters
"$rdsph" run w.yaml -o c.h5 >/dev/null 2>&1
damage() { # NAME ATTR VALUE FRAGMENT
    cp c.h5 "$1.h5"
    $py -c "
import h5py, numpy as np, sys
f = h5py.File('$1.h5', 'r+'); g = f['steps'][sorted(f['steps'])[-1]]
v = np.array(g.attrs['$2'], dtype=float); v[...] = $3
g.attrs['$2'] = v" || { ok 1 "damage $1"; return; }
    out=$("$rdsph" run w.yaml --restart "$1.h5" --set time.end=0.075 2>&1); rc=$?
    r=0; [ $rc -eq 2 ] || r=1
    has "$out" "$4" || r=1
    ok $r "a restart from an output with $2 = $3 is refused (exit $rc)"
}
damage nan time "float('nan')" "cannot restart from output 2: its attribute 'time' is nan (a finite time >= 0)"
damage neg time -1 "its attribute 'time' is -1"
damage frac step 2.5 "its attribute 'step' is 2.5 (a whole number >= 0)"
damage inflow inflow "float('inf')" "the inflow or initial mass of species 'A' is not finite"
tap_done
