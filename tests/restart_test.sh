#!/bin/sh
# restart_test.sh RDSPH — checkpoint and restart: a run continued with
# --restart from a shorter run's file, and runs interrupted (SIGINT,
# SIGTERM) at different points and continued, end bitwise equal to the
# uninterrupted run (every field dataset of the last output: h5diff finds
# no difference); time.checkpoint_every writes state outputs between the
# scheduled ones and they restart the same way; a restart from another
# case's file, from a missing file and from a non-HDF5 file is refused
# (exit 2), with where the cases differ; the same bitwise continuation under
# SDIRK2 with Strang splitting (a raised end, an interrupt); the summary's line that says how to
# continue repeats the run's overrides.  The case: 2D, bulk diffusion with surface diffusion (multirate
# engaged: an interrupt falls between surface-diffusion steps), Langmuir.
set -u
rdsph=$1
. "$(dirname "$0")/tap.sh"
tap_plan 16
tap_tmp restart
cat > rs.yaml <<'YAML'
dimension: 2
dx: 0.02
domain: {min: [0, 0], max: [2, 2], boundaries: {x-: symmetry, y+: {fixed: {A: 1.0}}}}
phases: [gas, solid]
geometry: [{shape: disk, center: [0.8, 0.9], radius: 0.5, phase: solid}]
species: [{name: A, diffusivity: {gas: 1.0}, initial: "0.2 + 0.3 * x", surface_diffusivity: 0.01, initial_surface: "0.1 + 0.1 * y"}]
interfaces: [{name: w, phases: [gas, solid], model: langmuir, slots: {species: A}}]
time: {end: 2}
output: {file: rs.h5, times: [0.5, 1, 1.5, 2]}
YAML
# the last output of A against that of B: every dataset equal
same_end() {
    la=$(h5ls "$1/steps" 2>/dev/null | tail -1 | cut -d' ' -f1)
    lb=$(h5ls "$2/steps" 2>/dev/null | tail -1 | cut -d' ' -f1)
    [ -n "$la" ] && [ -n "$lb" ] || { echo "# last outputs '$la' and '$lb'"; return 1; }
    for f in C/A G/A m/A state/m/0/0; do
        h5diff "$1" "$2" "/steps/$la/$f" "/steps/$lb/$f" >/dev/null 2>&1 || { echo "# $f differs"; return 1; }
    done
}
# run rs.yaml (overrides after SIG) into TAG.h5, send SIG once output AFTER
# is written; rc is the run's exit status, stopped where it stopped
interrupt() {
    tag=$1 after=$2 sig=$3
    shift 3
    rm -f "$tag.h5" "$tag.xmf" "$tag.log"
    "$rdsph" run rs.yaml "$@" -o "$tag.h5" >"$tag.log" 2>&1 &
    pid=$!
    i=0
    while [ $i -lt 2400 ] && ! grep -q "output $after at t" "$tag.log" 2>/dev/null; do sleep 0.01; i=$((i+1)); done
    kill -"$sig" $pid 2>/dev/null
    wait $pid; rc=$?
    stopped=$(grep -o 'at t = [0-9.e-]*; state written' "$tag.log" | head -1)
}
out=$("$rdsph" run rs.yaml -o ref.h5 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "multirate: surface diffusion every"
ok $? "the uninterrupted run (multirate engaged)"

"$rdsph" run rs.yaml --set time.end=1 --set 'output.times=[0.5, 1]' -o p.h5 >/dev/null 2>&1
out=$("$rdsph" run rs.yaml --restart p.h5 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "restarting from output 2 of p.h5 at t = 1" && same_end ref.h5 p.h5 \
  && [ "$(grep -c '<Grid Name="step' p.xmf)" -eq 5 ]
ok $? "time.end raised: --restart continues from t = 1 and ends bitwise equal, XDMF 5 grids"

# the same under SDIRK2 with Strang splitting (the exchange's half steps
# around the rest): raised time.end, and an interrupt
"$rdsph" run rs.yaml --set time.exchange=sdirk2 -o ref2.h5 >/dev/null 2>&1
"$rdsph" run rs.yaml --set time.exchange=sdirk2 --set time.end=1 --set 'output.times=[0.5, 1]' -o p2.h5 >/dev/null 2>&1
out=$("$rdsph" run rs.yaml --set time.exchange=sdirk2 --restart p2.h5 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "SDIRK2" && same_end ref2.h5 p2.h5
ok $? "SDIRK2 with Strang splitting: time.end raised, --restart ends bitwise equal"
interrupt i2 2 INT --set time.exchange=sdirk2
out=$("$rdsph" run rs.yaml --set time.exchange=sdirk2 --restart i2.h5 2>&1); rc2=$?
[ $rc2 -eq 0 ] && same_end ref2.h5 i2.h5
ok $? "SDIRK2 with Strang splitting: SIGINT after output 2 (${stopped:-finished first}), restarted: bitwise equal at the end"

# interrupted at several points, continued until done
for pair in INT:1 TERM:2 INT:3; do
    sig=${pair%:*} after=${pair#*:}
    interrupt i "$after" "$sig"
    out=$("$rdsph" run rs.yaml --restart i.h5 2>&1); rc2=$?
    [ -n "$stopped" ] && [ $rc2 -eq 0 ] && same_end ref.h5 i.h5
    ok $? "SIG$sig after output $after (exit $rc, ${stopped:-finished first}), restarted: bitwise equal at the end"
done

# a state output whose plan lists its effects in another order (another
# version's plan: the counters go by each effect's name, not position):
# interrupted mid-window, the file's order reversed, restarted
py=/usr/bin/python3
if $py -c 'import h5py' 2>/dev/null; then
    interrupt i3 1 INT
    $py - i3.h5 <<'PY'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r+") as f:
    g = f["steps"][sorted(f["steps"])[-1]]
    plan = g.attrs["plan"]
    plan = (plan.decode() if isinstance(plan, bytes) else str(plan)).rstrip("\n").split("\n")
    n = len(plan)
    g.attrs["plan"] = np.bytes_("\n".join(plan[::-1]) + "\n")
    for a in ("multirate_due", "multirate_pending", "multirate_window", "carried"):
        if a in g.attrs:
            v = g.attrs[a]
            g.attrs[a] = v[:n][::-1]
PY
    pr=$?
    out=$("$rdsph" run rs.yaml --restart i3.h5 2>&1); rc2=$?
    [ -n "$stopped" ] && [ $pr -eq 0 ] && [ $rc2 -eq 0 ] && same_end ref.h5 i3.h5
    ok $? "a state output (${stopped:-finished first}) with its plan's order reversed: the counters follow the names, bitwise equal at the end"
else
    n=$((n+1)); echo "ok $n # SKIP a state output with its plan's order reversed (no python3-h5py)"
fi

# wall-clock checkpoints
out=$("$rdsph" run rs.yaml --set time.checkpoint_every=0.05 -o k.h5 2>&1); rc=$?
nck=$(printf '%s\n' "$out" | grep -c 'checkpoint: output')
[ $rc -eq 0 ] && [ "$nck" -ge 1 ] && same_end ref.h5 k.h5
ok $? "time.checkpoint_every: $nck state outputs between the scheduled ones; the end is unchanged"

# refused
"$rdsph" run rs.yaml --set species.A.diffusivity.gas=0.5 --restart p.h5 >/dev/null 2>e1; r1=$?
"$rdsph" run rs.yaml --restart missing.h5 >/dev/null 2>e2; r2=$?
echo "not hdf5" > bad.h5
"$rdsph" run rs.yaml --restart bad.h5 >/dev/null 2>e3; r3=$?
[ $r1 -eq 2 ] && has "$(cat e1)" "was not written by this case" && [ $r2 -eq 2 ] \
  && has "$(cat e2)" "No such file or directory" && [ $r3 -eq 2 ] && has "$(cat e3)" "not an HDF5 file"
ok $? "restart refused: another case ($r1), a missing file ($r2), not HDF5 ($r3)"
has "$(cat e1)" "first differ under 'species', where the file's has 'diffusivity: {gas: 1.0}' and this one 'diffusivity: {gas: 0.5}'"
ok $? "the refusal names where the two cases differ: $(cat e1)"

# the line that says how to continue repeats the run's overrides, and works
out=$("$rdsph" run rs.yaml --set time.end=0.5 --set 'output.times=[0.5]' --set "species.A.initial=0.3 + 0.2 * x" -o o.h5 2>&1)
has "$out" "rdsph run rs.yaml --set time.end=0.5 --set 'output.times=[0.5]' --set 'species.A.initial=0.3 + 0.2 * x' --restart o.h5"
r1=$?
"$rdsph" run rs.yaml --set time.end=1 --set 'output.times=[0.5, 1]' --set 'species.A.initial=0.3 + 0.2 * x' --restart o.h5 >/dev/null 2>&1
r2=$?
[ $r1 -eq 0 ] && [ $r2 -eq 0 ]
ok $? "the run's summary repeats its --set overrides, quoted, in the command that continues it"
# the run to t = 2 against one to t = 1 continued by --restart, with the
# overrides given (TAG names the files): its end bitwise the same
continued() {
    tag=$1
    shift
    "$rdsph" run rs.yaml "$@" -q -o "$tag-full.h5" >/dev/null 2>&1 &&
        "$rdsph" run rs.yaml "$@" --set time.end=1 --set 'output.times=[0.5, 1]' -q \
            -o "$tag-part.h5" >/dev/null 2>&1 &&
        "$rdsph" run rs.yaml "$@" --restart "$tag-part.h5" -q >/dev/null 2>&1 &&
        same_end "$tag-full.h5" "$tag-part.h5"
}
# bulk diffusion stepped by accuracy (SDIRK2: its preconditioner follows
# the step, nothing carried from earlier steps; RKL2): continued bit for bit
for sch in implicit rkl2; do
    continued bk --set time.bulk=$sch --set time.dt=0.01
    ok $? "time.bulk: $sch, restarted at t = 1: ends bitwise as the uninterrupted run"
done
# and with the exchange inside RKL2's stages (its surface masses' stages
# start from the state, nothing carried)
continued cx --set time.bulk=rkl2 --set time.dt=0.01 --set time.exchange=coupled
ok $? "time.exchange: coupled, restarted at t = 1: ends bitwise as the uninterrupted run"
# and RKL2's sub-steps by accuracy (dt: auto): the sub-step it carries is
# in the outputs
continued ca --set time.bulk=rkl2 --set time.exchange=coupled --set time.tolerance=1e-4
ok $? "RKL2 by accuracy (dt: auto), restarted at t = 1: ends bitwise as the uninterrupted run"
tap_done
