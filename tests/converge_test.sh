#!/bin/sh
# converge_test.sh RDSPH CASES — rdsph converge on the hollow-cylinder
# cases, whose outputs carry the analytic solution: the Richardson estimate
# of every non-finest level is within a factor 2 of the true per-particle
# RMS error (measured: 0.79-1.75 on Neumann, Robin and no-flux walls), the
# CSV has the documented columns, --target predicts a spacing and a time,
# the picture is drawn, and a ladder outside the asymptotic range (the
# Neumann wall's) is said to be.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_tmp converge
for w in neumann robin; do
    out=$("$rdsph" converge "$cases/annulus-$w.yaml" --field C:A -o $w --target 0.5% 2>err.txt); rc=$?
    [ $rc -eq 0 ] || sed 's/^/# /' err.txt
    awk -F, 'NR == 1 { ok = ($0 ~ /^dx,time,particles,steps,wall_s,error_estimate,observed_order,field/) }
             NR > 1 && $1 > 0.03 && $10 != "nan" { n++; r = $6 / $10; if (r < lo || lo == "") lo = r; if (r > hi) hi = r;
                                                  if (r < 0.5 || r > 2) bad++ }
             END { printf "# %s: %d estimates, est/true in [%.2f, %.2f]\n", FILENAME, n, lo, hi; exit !(ok && n >= 6 && !bad) }' $w/converge.csv
    ok $? "annulus-$w: every non-finest estimate within a factor 2 of the true error (exit $rc)"
    has "$out" "target 0.5 % on C:A at t = " && has "$out" "about" && has "$out" "cost ~ dx^-"
    ok $? "annulus-$w: --target predicts dx and the run time"
    [ -s $w/dx-0.025.h5 ] && [ -s $w/dx-0.1.h5 ]
    ok $? "annulus-$w: the levels' outputs are kept"
    [ $w = neumann ] && pre=$out
done
# the Neumann wall's late times sit at the no-flux wall's lattice floor
# (orders 3.0, 0.8 and undefined at t = 0.1, 0.5, 1)
has "$pre" "not in the asymptotic range"
ok $? "orders that disagree between output times are reported"
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
    [ -s robin/converge.png ]; ok $? "the error-against-cost picture is drawn"
fi
out=$("$rdsph" converge "$cases/annulus-robin.yaml" --dx 0.1,0.1,0.05 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "distinct spacings"
ok $? "--dx with a repeated spacing is refused (exit $rc)"
out=$("$rdsph" converge "$cases/annulus-robin.yaml" --levels 2 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "--levels takes an integer in [3, 8]"
ok $? "two levels are refused: no order from them (exit $rc)"
tap_done
