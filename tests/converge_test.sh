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
tap_plan 12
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
    # the prediction agrees with the table: a dx between the coarsest level
    # that meets the target and the next coarser (last output time)
    dxp=$(printf '%s\n' "$out" | sed -n 's/^target 0.5 % on C:A at t = [^:]*: dx = \([0-9.e+-]*\).*/\1/p')
    awk -F, -v dxp="$dxp" 'NR > 1 && $8 == "C:A" { if ($2 > tl) { tl = $2; n = 0 } if ($2 == tl) { n++; dx[n] = $1; pct[n] = $9 } }
         END { for (i = 1; i <= n; i++) if (pct[i] <= 0.5) { l = i; break }
               lo = l ? dx[l] : 0; hi = l > 1 ? dx[l - 1] : 1e300
               if (l == 1) { lo = dx[1]; hi = 1e300 }
               printf "# predicted dx %s; the coarsest level within 0.5 %%: %s (the next coarser %s)\n", dxp, (l ? dx[l] : "none"), (l > 1 ? dx[l - 1] : "-")
               exit !(dxp != "" && (l ? dxp + 0 >= lo * 0.999 && dxp + 0 <= hi * 1.001 : dxp + 0 < dx[n])) }' $w/converge.csv
    ok $? "annulus-$w: the predicted dx lies where the table's estimates cross the target"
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
else
    n=$((n+1)); echo "ok $n # SKIP /usr/bin/python3 has no matplotlib: converge.png is not drawn"
fi
out=$("$rdsph" converge "$cases/annulus-robin.yaml" --dx 0.1,0.1,0.05 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "distinct spacings"
ok $? "--dx with a repeated spacing is refused (exit $rc)"
out=$("$rdsph" converge "$cases/annulus-robin.yaml" --levels 2 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "--levels takes an integer in [3, 8]"
ok $? "two levels are refused: no order from them (exit $rc)"
tap_done
