#!/bin/sh
# disk_test.sh RDSPH CASES — a full disk: on a 1400 KB tmpfs (needs root to
# mount; skipped otherwise) the annulus run stops at the first output that
# does not fit with exit 1 and "No space left on device", never a crash;
# the outputs before it stay whole (series reads them, the XDMF file lists
# exactly them) and a restart from them is possible once there is room.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 2
tap_tmp disk
mkdir full
if [ "$(id -u)" -ne 0 ] || ! mount -t tmpfs -o size=1400k tmpfs full 2>/dev/null; then
    tap_skip_rest "cannot mount a small tmpfs (not root)"
    tap_done
    exit
fi
trap 'umount "$tmp/full" 2>/dev/null; rm -rf "$tmp"' EXIT
# uncompressed, so that the outputs outgrow the 1400 KB
"$rdsph" run "$cases/annulus-robin.yaml" -o full/o.h5 --set output.compression=0 >out 2>err; rc=$?
rows=$("$rdsph" series full/o.h5 --outputs 2>/dev/null | wc -l)
grids=$(grep -c '<Grid Name="step' full/o.xmf)
ser=$("$rdsph" series full/o.h5 --outputs 2>/dev/null)
[ $rc -eq 1 ] && has "$(cat err)" "No space left on device" && [ "$rows" -ge 3 ] && [ "$grids" -eq $((rows - 1)) ] \
  && ! printf '%s\n' "$ser" | grep -qi 'nan'
ok $? "full disk: exit $rc with the reason, $((rows - 1)) outputs whole and readable, XDMF $grids grids"
cp full/o.h5 room.h5
out=$("$rdsph" run "$cases/annulus-robin.yaml" --restart room.h5 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "restarting from output"
ok $? "with room again, the run continues from the last whole output (exit $rc)"
tap_done
