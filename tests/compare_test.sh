#!/bin/sh
# compare_test.sh RDSPH CASES — `rdsph compare` as a user runs it: the
# variants of cases/compare-wall-models.yaml share one geometry (counted),
# each output is bitwise the output of `rdsph run --set` with the same
# settings, the summary holds one row per variant with the Neumann wall's
# flux equal to q0 times the wall's length; a variant that changes dx is
# built on its own; bad variants stop before anything is written, with the
# position of the bad value; an interrupted compare leaves the finished
# variants complete.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 16
tap_tmp compare
case=$cases/compare-wall-models.yaml

out=$("$rdsph" compare "$case" -o walls 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "geometry built once for 3 variants (1 lattice and phase-map builds, 1 interface-band builds in all)"
ok $? "three wall models share one lattice, phase map and band (counted)"
[ -f walls/robin.h5 ] && [ -f walls/langmuir.h5 ] && [ -f walls/neumann.h5 ] && [ -f walls/series.csv ] && [ -f walls/profiles.csv ]
ok $? "one output per variant, series.csv and profiles.csv"
head -n 1 walls/summary.csv | grep -q '^variant,bulk_mass:A,surface_mass:A,mean_gamma:A,flux_to_surface:A,rms_diff_C:A,wall_s,converted:A,uptake:wall:A,release:wall:A,surface_gain:wall:A,converted:wall:A,clipped:A$' \
  && [ "$(wc -l < walls/summary.csv)" -eq 4 ]
ok $? "summary.csv: the variant column first, one row per variant, the interface's uptake, release, gain and conversion"
# one --variant name given twice: the later replaces the earlier (which
# leaked its settings; LeakSanitizer watches this under .ci/run)
out=$("$rdsph" compare "$case" -o twice --quiet --set time.end=0.1 --set 'output.times=[0.1]' \
      --variant 'x:interfaces.wall.parameters.K=0.5' --variant 'x:interfaces.wall.parameters.K=2' 2>&1); rc=$?
[ $rc -eq 0 ] && [ "$(grep -c '^x,' twice/summary.csv)" -eq 1 ]
ok $? "a --variant name given twice: one variant, the later's settings (exit $rc)"
# per interface: a version-1 model's surface gains what the wall took up less what it released
awk -F, 'NR > 1 { d = $9 - $10 - $11; if (d < 0) d = -d; s = $9 + $10; if (s < 1e-300 || d > 1e-9 * s || $12 != 0) bad = 1 } END { exit bad }' walls/summary.csv
ok $? "summary.csv: uptake - release = surface gain, nothing converted, for each wall model"
# the Neumann wall takes q0 = 0.1 per unit length of the circle r = 1: 0.2 pi
awk -F, '$1 == "neumann" { d = $5 / (0.2 * 3.141592653589793) - 1; if (d < 0) d = -d; print "# neumann flux " $5 " (relative error " d ")"; exit !(d < 0.002) }' walls/summary.csv
ok $? "Neumann flux into the wall = q0 x 2 pi a within 0.2 % (band area)"
awk -F, '$1 == "robin" { exit !($6 == 0) } ' walls/summary.csv
ok $? "the first variant differs from itself by 0"
"$rdsph" run "$case" --set interfaces.wall.model=langmuir --set 'interfaces.wall.parameters={k1: 1.0, k2: 0.2, Gmax: 0.5}' -o run-langmuir.h5 --quiet >/dev/null 2>&1
/usr/bin/python3 - run-langmuir.h5 walls/langmuir.h5 <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1]), h5py.File(sys.argv[2])
names = []
a.visititems(lambda k, o: names.append(k) if isinstance(o, h5py.Dataset) else None)
bad = [k for k in names if not np.array_equal(a[k][()], b[k][()])]
print("# %d datasets compared, %d differ" % (len(names), len(bad)))
sys.exit(1 if bad or len(names) < 10 else 0)
PY
ok $? "the langmuir variant is bitwise the output of rdsph run --set with its settings"
s=$("$rdsph" series walls/neumann.h5 --outputs | wc -l)
[ "$s" -eq 10 ]; ok $? "rdsph series reads a variant's output ($s lines)"
[ -f walls/series.png ] && [ -f walls/profiles.png ]
ok $? "series.png and profiles.png drawn"

out=$("$rdsph" compare "$case" -o coarse --variant 'coarse:dx=0.1' --variant 'robin:interfaces.wall.parameters={K: 2, Ceq: 0.5}' 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "coarse changes the geometry" && has "$out" "4 variants on 2 geometries (2 lattice and phase-map builds, 2 interface-band builds" \
  && [ "$(wc -l < coarse/summary.csv)" -eq 5 ] && grep -q '^coarse,.*,nan,' coarse/summary.csv
ok $? "a command-line variant changing dx is built on its own; one replaces the file's robin"

bad() { # NAME TEXT EXPECT: compare a copy of the case with TEXT appended to its variants
    cp "$case" "$1.yaml"
    printf '%s\n' "$2" >> "$1.yaml"
    out=$("$rdsph" compare "$1.yaml" -o "$1-out" 2>&1); rc=$?
    [ $rc -eq 2 ] && has "$out" "$3" && [ ! -e "$1-out" ]
    ok $? "$4 (exit $rc, nothing written)"
}
line=$(($(wc -l < "$case") + 1))
bad unknown "  - {name: typo, set: {time.edn: 3}}" "unknown.yaml:$line:" "a variant with an unknown key is refused at its own line ($line)"
bad twice "  - {name: robin, set: {}}" "variant name 'robin' is used twice" "two variants with one name are refused"
bad slots "  - name: comp
    set: {interfaces.wall.model: competitive_langmuir}" "model 'competitive_langmuir' has no slot 'species'; its slots: oxy, chr" "a model whose slots the case cannot fill is refused"
bad badname "  - {name: a/b, set: {}}" "is not a valid name" "a variant name that is not file-name safe is refused"

# interrupt: the first variant finishes, the second is stopped
sed 's|^output:.*|output: {file: x.h5, times: [0.5, 1]}|; s|^time:.*|time: {end: 1}|' "$case" | sed '/^variants:/,$d' > intr.yaml
cat >> intr.yaml <<'YAML'
variants:
  - {name: fast, set: {}}
  - {name: slow, set: {time.end: 100000}}
YAML
"$rdsph" compare intr.yaml -o intr >intr.log 2>&1 &
pid=$!
i=0
while [ $i -lt 300 ] && ! grep -q "slow " intr.log 2>/dev/null; do sleep 0.1; i=$((i+1)); done
sleep 0.5
kill -INT $pid; wait $pid; rc=$?
rows=$("$rdsph" series intr/fast.h5 --outputs 2>/dev/null | wc -l)
[ $rc -eq 130 ] && [ "$rows" -eq 4 ]
ok $? "an interrupted compare exits 130 and leaves the finished variant complete (exit $rc, $rows lines)"
tap_done
