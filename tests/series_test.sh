#!/bin/sh
# series_test.sh RDSPH CASES — the fine time series of an output
# (/series, output.series_every), against what is known exactly: the
# inflow through each fixed face of a steady linear profile (D dC/dx H t
# = 0.01 in, 0.01 out), two symmetric faces' equal shares, the shares
# summing to the booked inflow, one row per step (series_every: 0) or 1000
# by default, `rdsph series --interface`, a restarted run's series equal
# to the straight run's, compare's series.csv at the series' rows, and
# rdsph.read's .series.  TAP output.
set -u
rdsph=$1 cases=$2
pyd=$(cd "$(dirname "$0")/../tools/python" && pwd)
. "$(dirname "$0")/tap.sh"
tap_plan 13
tap_tmp series
py=/usr/bin/python3
if ! $py -c 'import numpy, h5py' 2>/dev/null; then
    tap_skip_rest "$py has no numpy/h5py (tools/setup installs them)"
    tap_done; exit
fi
col() { # FILE EXPR: EXPR over the series s (dict column -> array)
    $py - "$1" "$2" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r"); d = f["series"]
cols = [c.decode() if isinstance(c, bytes) else c for c in d.attrs["columns"]]
v = d[()]; s = {c: v[:, j] for j, c in enumerate(cols)}
print(eval(sys.argv[2]))
PY
}
cat > two.yaml <<'YAML'
dimension: 2
dx: 0.02
domain: {min: [0, 0], max: [1, 0.1], boundaries: {x-: {fixed: {A: 1}}, x+: {fixed: {A: 0}}}}
phases: [gas]
species: [{name: A, diffusivity: {gas: 0.1}, initial: "1 - x"}]
time: {end: 1}
output: {series_every: 0.01}
YAML
"$rdsph" run two.yaml -o two.h5 --quiet
# measured: 0.010000000000000326 and -0.009999999999998831
r=$(col two.h5 'int(abs(s["inflow:x-:A"][-1] - 0.01) < 1e-15 and abs(s["inflow:x+:A"][-1] + 0.01) < 3e-15)')
[ "$r" = 1 ]; ok $? "a steady linear profile: 0.01 in through x-, 0.01 out through x+ ($(col two.h5 '"%.17g %.17g" % (s["inflow:x-:A"][-1], s["inflow:x+:A"][-1])'))"
rows=$(col two.h5 'len(s["time"])')
[ "$rows" = 101 ]; ok $? "series_every 0.01 to t = 1: 101 rows, t = 0 included (got $rows)"
cat > sym.yaml <<'YAML'
dimension: 2
dx: 0.02
domain: {min: [0, 0], max: [1, 0.1], boundaries: {x-: {fixed: {A: 1}}, x+: {fixed: {A: 1}}}}
phases: [gas]
species: [{name: A, diffusivity: {gas: 0.1}, initial: 0}]
time: {end: 0.5}
output: {series_every: 0}
YAML
"$rdsph" run sym.yaml -o sym.h5 --quiet
r=$(col sym.h5 'int(np.max(np.abs(s["inflow:x-:A"] - s["inflow:x+:A"])) <= 1e-15 * s["inflow:A"][-1] and np.max(np.abs(s["inflow:x-:A"] + s["inflow:x+:A"] - s["inflow:A"])) <= 1e-15 * s["inflow:A"][-1])')
[ "$r" = 1 ]; ok $? "two symmetric faces take equal shares, summing to the booked inflow at every row"
steps=$("$rdsph" run sym.yaml -o sym2.h5 2>&1 | awk '/^done:/ {print $2}')
rows=$(col sym.h5 'len(s["time"]) - 1')
[ "$rows" = "$steps" ]; ok $? "series_every 0: a row every step ($rows rows after t = 0, $steps steps)"
# the annulus (a reservoir and a Robin wall): default 500 rows, --interface
"$rdsph" run "$cases/annulus-robin.yaml" -o ar.h5 --quiet --set time.end=5 --set time.dt=0.002
rows=$(col ar.h5 'len(s["time"])')
[ "$rows" -ge 500 ] && [ "$rows" -le 502 ]; ok $? "by default 500 rows to the end, whatever the outputs (got $rows)"
r=$(col ar.h5 'int(np.array_equal(s["inflow:outer:A"], s["inflow:A"]) and abs(s["bulk:A"][-1] + s["surface:A"][-1] - s["bulk:A"][0] - s["inflow:A"][-1]) < 1e-13 * s["bulk:A"][-1])')
[ "$r" = 1 ]; ok $? "one reservoir: its share is the booked inflow, and the series' balance closes"
out=$("$rdsph" series ar.h5 --interface wall | head -1)
[ "$out" = "time,step,surface:wall:A,uptake:wall:A,release:wall:A,surface_gain:wall:A,converted:wall:A" ]
ok $? "rdsph series --interface wall: that interface's columns ($out)"
out=$("$rdsph" series ar.h5 --outputs | wc -l)
[ "$out" = 6 ]; ok $? "rdsph series --outputs: a row per field output (header + 5: got $out lines)"
# restart: the continued series is the straight run's, row for row
"$rdsph" run "$cases/annulus-robin.yaml" -o r1.h5 --quiet --set time.end=1 --set 'output.times=[0.5, 1]' --set output.reference=null --set output.series_every=0.01
"$rdsph" run "$cases/annulus-robin.yaml" -o r2.h5 --quiet --set time.end=0.5 --set 'output.times=[0.5]' --set output.reference=null --set output.series_every=0.01
"$rdsph" run "$cases/annulus-robin.yaml" --restart r2.h5 --quiet --set time.end=1 --set 'output.times=[0.5, 1]' --set output.reference=null --set output.series_every=0.01 >/dev/null 2>&1
h5diff r1.h5 r2.h5 /series /series >/dev/null 2>&1
ok $? "a run raised from t = 0.5 to 1 by --restart has the straight run's series, bitwise ($(col r2.h5 'len(s["time"])') rows)"
# compare's series.csv follows the series
"$rdsph" compare "$cases/annulus-robin.yaml" -o cmp --quiet --variant 'a:interfaces.wall.parameters.K=0.5' --set time.end=1 --set 'output.times=[1]' --set output.reference=null --set output.series_every=0.01 >/dev/null 2>&1
lines=$(grep -c '^a,' cmp/series.csv)
[ "$lines" -ge 80 ]; ok $? "compare's series.csv: the series' rows (every step of 0.0117 here), not only the 2 outputs ($lines rows of variant a)"
if PYTHONPATH="$pyd" $py -c 'import rdsph, sys; s = rdsph.read("two.h5").series; sys.exit(not (len(s["time"]) == 101 and abs(s["inflow:x-:A"][-1] - 0.01) < 1e-15))'; then r=0; else r=1; fi
ok $r "rdsph.read(...).series reads it"
# a damaged /series: refused with one line, exit 2
for bad in cols back; do
    cp two.h5 bad_$bad.h5
    $py - bad_$bad.h5 $bad <<'PY'
import sys, h5py
f = h5py.File(sys.argv[1], "r+"); d = f["series"]
if sys.argv[2] == "cols":
    d.attrs["columns"] = ["time", "step"]
else:
    v = d[()]; v[5, 0] = -1; d[...] = v
PY
    out=$("$rdsph" series bad_$bad.h5 2>&1 >/dev/null); rc=$?
    lines=$(printf '%s\n' "$out" | wc -l)
    [ $rc -eq 2 ] && [ "$lines" -eq 1 ] && has "$out" "bad_$bad.h5"
    ok $? "a /series with $bad damaged is refused: exit $rc, one line ($out)"
done
tap_done
