#!/bin/sh
# run_test.sh RDSPH CASES — running a case as a user would: --dry-run plans
# without stepping or writing; a run reports one line per output and a
# summary with particle-steps/s and the mass balance; a numerical failure
# exits 3 naming species, particle, time, dt and effect and leaves a
# readable file; profile and series print CSV; a case too large for memory
# is refused with the estimate.  TAP output.
set -u
rdsph=$1 cases=$2
here=$(cd "$(dirname "$0")" && pwd)
. "$(dirname "$0")/tap.sh"
tap_plan 13
tmp=$(mktemp -d /tmp/rdsph-run.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1

out=$("$rdsph" run "$cases/annulus-neumann.yaml" --dry-run -o plan.h5 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "bulk-diffusion[A]" && has "$out" "interface-band[wall]" && has "$out" "memory:" \
  && has "$out" "dt = " && has "$out" "limited by bulk diffusion" && has "$out" "# resolved case" && has "$out" "parameters: {q0: 0.1}" && has "$out" "newton_max: 30" && [ ! -e plan.h5 ]
ok $? "--dry-run prints the resolved case and the plan, writes nothing"

"$rdsph" run "$cases/annulus-neumann.yaml" --set time.end=0.2 --set "output.times=[0.1, 0.2]" -o a.h5 >run.out 2>run.err; rc=$?
[ $rc -eq 0 ] && has "$(cat run.err)" "output 1 at t = 0.1" && has "$(cat run.err)" "output 2 at t = 0.2" \
  && has "$(cat run.out)" "particle-steps/s" && has "$(cat run.out)" "balance error"
ok $? "a run prints one line per output (not a terminal) and a summary"
csv=$("$rdsph" profile a.h5 --axis r --field C:A --bins 10 --range 1,2)
has "$csv" "r,C:A" && [ "$(printf '%s\n' "$csv" | grep -c '^1\.')" -eq 10 ]
ok $? "profile prints r,C:A and 10 bins"
ser=$("$rdsph" series a.h5 --outputs)
has "$ser" "time,bulk:A,surface:A,meanG:A" && [ "$(printf '%s\n' "$ser" | wc -l)" -eq 4 ]
ok $? "series prints a header and one row per output (t = 0, 0.1, 0.2)"
# the surface gained q0 * area * t: 0.1 * 2 pi * 0.2
printf '%s\n' "$ser" | tail -n 1 | awk -F, '{ e = $3 / (0.1 * 2 * 3.14159265 * 0.2) - 1; if (e < 0) e = -e; exit !(e < 0.01) }'
ok $? "surface mass after 0.2 is q0 A t within 1 %"
h5dump -H a.h5 >/dev/null 2>&1 || true
"$rdsph" profile a.h5 --axis r --field C:B >/dev/null 2>err.txt; rc=$?
[ $rc -eq 2 ] && has "$(cat err.txt)" "no field C:B"
ok $? "profile of an unknown field: exit 2 with the species list"

# a Neumann sink far too strong for a positive concentration
msg=$("$rdsph" run "$cases/annulus-neumann.yaml" --set species.A.allow_negative=false \
      --set interfaces.wall.parameters.q0=50 -o f.h5 2>&1 >/dev/null); rc=$?
[ $rc -eq 3 ] && has "$msg" "numerical failure" && has "$msg" "species 'A'" && has "$msg" "particle" \
  && has "$msg" "t = " && has "$msg" "dt = " && has "$msg" "effect interface-exchange"
ok $? "negative concentration: exit 3 naming species, particle, time, dt and effect"
"$rdsph" series f.h5 --outputs | grep -q '^0,'
ok $? "the output written before the failure stays readable"

# memory: refused with the estimate, before allocating
msg=$("$rdsph" run "$cases/porous-case3.yaml" --set dx=0.01 --dry-run 2>&1); rc=$?
[ $rc -eq 2 ] && has "$msg" "needs about" && has "$msg" "GiB"
ok $? "a case that cannot fit in memory is refused with the estimate"

# The XDMF file grows by one grid per output, written in place: whole after
# every output (head once, one grid per time in order, the trailer last)
"$rdsph" run "$cases/annulus-neumann.yaml" --set time.end=0.3 --set "output={file: x.h5, every: 0.01}" -o x.h5 >/dev/null 2>&1; rc=$?
grids=$(grep -c '<Grid Name="step' x.xmf) heads=$(grep -c '<Xdmf' x.xmf)
last=$(grep 'Time Value' x.xmf | tail -1) tail3=$(tail -3 x.xmf | tr -d ' \n')
[ $rc -eq 0 ] && [ "$grids" -eq 31 ] && [ "$heads" -eq 1 ] && has "$last" 'Value="0.29999999999999999"' \
  && [ "$tail3" = "</Grid></Domain></Xdmf>" ]
ok $? "31 outputs: the XDMF file holds 31 grids in order and one head and trailer ($grids grids)"

# ParaView opens the XDMF file beside the HDF5 output (when installed)
if command -v pvpython >/dev/null 2>&1; then
    pv=$(timeout 300 pvpython "$here/xdmf_check.py" "$tmp/a.xmf" 2>/dev/null)
    has "$pv" "times [0.0, 0.1, 0.2]" && has "$pv" "points 8100" && has "$pv" "'C:A', 'G:A'"
    ok $? "ParaView reads a.xmf: $(printf '%s' "$pv" | tr '\n' ' ')"
else
    n=$((n+1)); echo "ok $n - # SKIP pvpython not installed (apt-get install paraview python3-paraview)"
fi

v=$("$rdsph" --version)
has "$v" "rdsph 0." && has "$v" "revision"
ok $? "--version: $v"
"$rdsph" help run | grep -q -- "--set KEY=VALUE"
ok $? "help run"
tap_done
