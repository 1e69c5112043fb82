#!/bin/sh
# estimate_plan_test.sh RDSPH CASES — what the run-time estimates must
# print, whatever the machine's speed (no wall-clock ratio: those are
# estimate_test.sh's, in the slow suite, and tools/bench --estimates):
# from a fresh cache, `--dry-run` estimates a multirate case (surface
# diffusion every m steps: applied over its window by the calibration,
# not stepped 2m times) and a coupled one (the exchange inside bulk
# diffusion's stages needs no cost of its own), set-up included; a run
# gives its estimate's ratio with the set-up and without; a probe
# baseline that is not this machine's (an edited cache) is replaced, not
# believed.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 7
tap_tmp estimate-plan
export RDSPH_CACHE_DIR="$tmp/cache"
# porous Case 1's structure on an eighth of its domain: 131,072 particles,
# surface diffusion every ~200 steps
small="--set domain.max=[16,16,8] --set time.end=0.5 --set output.times=[0.5]"
out=$("$rdsph" run "$cases/porous-case1.yaml" $small --dry-run 2>&1)
has "$out" "estimated wall time on this machine" && has "$out" "set-up" &&
    has "$out" "surface diffusion every"
ok $? "a multirate case from a fresh cache: estimated, set-up included"
spent=$(printf '%s\n' "$out" | sed -n 's/.*calibrated on this case in \([0-9.]*\) s.*/\1/p')
[ -n "$spent" ] && awk -v t="$spent" 'BEGIN { exit !(t < 30) }'
ok $? "its calibration stopped (${spent:-?} s; stepping 2m steps would not be bounded)"
rm -rf "$RDSPH_CACHE_DIR"
cpl="--set time.bulk=rkl2 --set time.exchange=coupled --set time.dt=0.25"
out=$("$rdsph" run "$cases/porous-case1.yaml" $small $cpl --dry-run 2>&1)
has "$out" "estimated wall time on this machine"
ok $? "a coupled case from a fresh cache: estimated (the coupled exchange needs no cost)"
out=$("$rdsph" run "$cases/porous-case1.yaml" $small $cpl -o run.h5 2>&1)
has "$out" "beforehand:" && has "$out" "set-up included; the steps and outputs alone"
ok $? "a run gives its estimate's ratio, with the set-up and without"
grep -q ' probe/4000000/' "$RDSPH_CACHE_DIR/calibration"
ok $? "the probe's idle baseline is cached per build and thread count"
# a baseline no probe can match: replaced, the share taken as 1
sed 's/\( probe\/[^ ]* [0-9]* [0-9]*\) [^ ]*/\1 1e-300/' "$RDSPH_CACHE_DIR/calibration" > c2 &&
    mv c2 "$RDSPH_CACHE_DIR/calibration"
out=$("$rdsph" run "$cases/porous-case1.yaml" $small --dry-run 2>&1)
est=$(printf '%s\n' "$out" | sed -n 's/.*estimated wall time on this machine: \([0-9.e+]*\) s (.*/\1/p')
# (a believed baseline would make the share ~1e-298: an estimate of 1e298 s)
[ -n "$est" ] && awk -v e="$est" 'BEGIN { exit !(e > 0 && e < 1000) }'
ok $? "a foreign probe baseline (1e-300 s) is not believed: the estimate stays ${est:-?} s"
awk '/ probe\// { exit !($5 > 1e-6) }' "$RDSPH_CACHE_DIR/calibration"
ok $? "... and it is replaced by this machine's"
tap_done
