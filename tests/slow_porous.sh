#!/bin/sh
# slow_porous.sh RDSPH CASES — the paper's porous-cathode Case 3 at full
# size (1,048,576 particles, about 2 minutes): the open-scene mass balance
# closes, the z-averaged C falls with depth from the held top, and the
# surface concentration never exceeds the equilibrium of eq. (19) at C = 1.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 4
tmp=$(mktemp -d /tmp/rdsph-slow.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
"$rdsph" run "$cases/porous-case3.yaml" -o "$tmp/p3.h5" >"$tmp/log" 2>&1; rc=$?
ok $rc "porous Case 3 runs to T = 8"
bal=$(grep 'balance error' "$tmp/log" | sed 's/.*balance error \([^ ]*\).*/\1/')
awk -v b="$bal" 'BEGIN { if (b < 0) b = -b; exit !(b < 1e-12) }'
ok $? "open-scene mass balance (inflow through the top) closes to $bal"
"$rdsph" profile "$tmp/p3.h5" --axis z --field C:Cr --bins 16 --time 8 | grep -v '^#' | tail -n +2 > "$tmp/c.csv"
awk -F, 'NR > 1 && $2 < prev - 1e-12 { bad = 1 } { prev = $2 } END { exit bad }' "$tmp/c.csv"
ok $? "z-averaged C increases towards the held top: $(tr '\n' ' ' < "$tmp/c.csv" | cut -c1-80)..."
"$rdsph" profile "$tmp/p3.h5" --axis z --field G:Cr --bins 16 --time 8 | grep -v '^#' | tail -n +2 > "$tmp/g.csv"
awk -F, '$2 > 1.0 / 1.2 + 1e-9 { bad = 1 } END { exit bad }' "$tmp/g.csv"
ok $? "z-averaged Gamma below eq. (19) at C = 1 (0.8333) everywhere"
tap_done
