#!/bin/sh
# estimate_test.sh RDSPH CASES — run-time estimates: `rdsph run --dry-run`
# calibrates on the case and prints an estimated wall time, the real run
# prints it beforehand and its ratio to the time taken; on the shipped 2D
# cases the ratio is within [0.5, 2] (a case is tried twice: a busy machine
# may slow one of the two moments); a small and a large case run in turn
# are each estimated from their own size's costs, the exchange from its
# model's.  A fresh cache
# directory, so nothing from earlier runs counts.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 9
tap_tmp estimate
export RDSPH_CACHE_DIR="$tmp/cache"
out=$("$rdsph" run "$cases/annulus-robin.yaml" -o first.h5 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "no wall-time estimate yet"
ok $? "no calibration yet: the run says so and how to get one"
try() { # try CASE [--set ...]: dry-run then run; prints the ratio
    c=$1; shift
    "$rdsph" run "$cases/$c.yaml" "$@" --dry-run > dry.txt 2>&1 || return 1
    grep -q "estimated wall time on this machine" dry.txt || return 1
    "$rdsph" run "$cases/$c.yaml" "$@" -o o.h5 > run.txt 2>&1 || return 1
    sed -n 's/.*beforehand: \([0-9.e+-]*\) x the time taken.*/\1/p' run.txt
}
for spec in "annulus-neumann" "annulus-robin" "surface-diffusion-circle" "competitive-adsorption --set time.end=8 --set output.every=1"; do
    r=$(try $spec); [ -n "$r" ] && awk -v r="$r" 'BEGIN { exit !(r >= 0.5 && r <= 2) }' || r2=$(try $spec)
    if [ -n "${r2:-}" ]; then r="$r, again $r2"; fi
    last=${r##* }
    [ -n "$last" ] && awk -v r="$last" 'BEGIN { exit !(r >= 0.5 && r <= 2) }'
    ok $? "${spec%% *}: estimate / time taken = $r"
    r2=""
done
[ -s "$RDSPH_CACHE_DIR/calibration" ] && grep -q "bulk-diffusion 2 " "$RDSPH_CACHE_DIR/calibration"
ok $? "the calibration is cached per machine, effect, dimension and threads"
grep -q " interface-exchange/robin 2 " "$RDSPH_CACHE_DIR/calibration" \
  && grep -q " interface-exchange/competitive_langmuir 2 " "$RDSPH_CACHE_DIR/calibration"
ok $? "the exchange's cost is kept for each model"
# sizes: a case's cost per particle is taken from a calibration of about
# its size (a small one's is mostly each step's fixed cost), so runs of a
# small and a large version in turn, no dry run, keep each estimate
export RDSPH_CACHE_DIR="$tmp/cache2"
ratio() { sed -n 's/.*beforehand: \([0-9.e+-]*\) x the time taken.*/\1/p'; }
small="--set dx=0.125 --set time.end=20 --set output.times=[10,20]" large="--set dx=0.02 --set time.end=2 --set output.times=[1,2]"
"$rdsph" run "$cases/annulus-robin.yaml" $small -o s.h5 >/dev/null 2>&1
"$rdsph" run "$cases/annulus-robin.yaml" $large -o l.h5 >/dev/null 2>&1
both() { # both RATIO RATIO: each within a factor 2
    [ -n "$1" ] && [ -n "$2" ] && awk -v a="$1" -v b="$2" 'BEGIN { exit !(a >= 0.5 && a <= 2 && b >= 0.5 && b <= 2) }'
}
rs=$("$rdsph" run "$cases/annulus-robin.yaml" $small -o s.h5 2>&1 | ratio)
rl=$("$rdsph" run "$cases/annulus-robin.yaml" $large -o l.h5 2>&1 | ratio)
if ! both "$rs" "$rl"; then # a busy machine may slow one moment: once more
    rs=$("$rdsph" run "$cases/annulus-robin.yaml" $small -o s.h5 2>&1 | ratio)
    rl=$("$rdsph" run "$cases/annulus-robin.yaml" $large -o l.h5 2>&1 | ratio)
fi
both "$rs" "$rl"
ok $? "a small and a large annulus in turn: estimate / time taken $rs and $rl"
[ "$(grep -c ' bulk-diffusion 2 ' "$RDSPH_CACHE_DIR/calibration")" -eq 2 ]
ok $? "the calibration keeps a cost for each size"
tap_done
