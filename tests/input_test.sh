#!/bin/sh
# input_test.sh RDSPH CORPUS_DIR — every malformed case in the corpus is
# refused with exit code 2, a message FILE:LINE:COL: error: ... carrying the
# expected fragment (N.expect), and no output file.  Overrides (--set) are
# validated the same way and named in the message.  TAP output.
set -u
rdsph=$1 dir=$2
. "$(dirname "$0")/tap.sh"
tap_plan 67
tmp=$(mktemp -d /tmp/rdsph-input.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
for y in "$dir"/*.yaml; do
    name=$(basename "$y" .yaml)
    want=$(cat "$dir/$name.expect")
    cp "$y" "$tmp/$name.yaml"
    msg=$(cd "$tmp" && "$rdsph" run "$name.yaml" -o "$tmp/out.h5" 2>&1 >/dev/null); rc=$?
    good=0
    [ $rc -eq 2 ] || good=1
    pos=${want%%: error: *} frag=${want#*: error: }
    case "$msg" in "$name.yaml:$pos: error: "*) ;; *) good=1 ;; esac
    case "$msg" in *"$frag"*) ;; *) good=1 ;; esac
    [ -e "$tmp/out.h5" ] && good=1
    [ $good -eq 0 ] || { echo "# exit $rc, got: $msg"; echo "# want: $name.yaml:$want"; }
    ok $good "$name: exit 2, $want"
    rm -f "$tmp/out.h5" "$tmp/out.xmf"
done
# overrides: same validation, named as --set
good_case="$dir/../../cases/annulus-neumann.yaml"
msg=$("$rdsph" run "$good_case" --dry-run --set dx=-1 2>&1); rc=$?
case "$msg" in "--set dx=-1:1:4: error: 'dx' must be a number > 0, got -1"*) [ $rc -eq 2 ]; ok $? "override error names the override" ;; *) echo "# $msg"; ok 1 "override error names the override" ;; esac
msg=$("$rdsph" run "$good_case" --dry-run --set species.B.initial=1 2>&1); rc=$?
case "$msg" in *"--set species.B.initial=1: error: no entry named 'B' in the sequence"*) [ $rc -eq 2 ]; ok $? "override of an unknown sequence entry" ;; *) echo "# $msg"; ok 1 "override of an unknown sequence entry" ;; esac
msg=$("$rdsph" run "$good_case" --dry-run --set interfaces.wall.parameters.q1=2 2>&1); rc=$?
case "$msg" in *"--set interfaces.wall.parameters.q1=2:1:"*"model 'neumann' has no parameter 'q1' (did you mean 'q0'?)"*) [ $rc -eq 2 ]; ok $? "override of an unknown model parameter" ;; *) echo "# $msg"; ok 1 "override of an unknown model parameter" ;; esac
out=$("$rdsph" run "$good_case" --dry-run --set species.A.diffusivity.gas=0.25 --set time.end=1.5 2>&1); rc=$?
case "$out" in *"diffusivity: {gas: 0.25}"*"end: 1.5"*) [ $rc -eq 0 ]; ok $? "overrides reach the resolved case" ;; *) echo "# $out" | head -5; ok 1 "overrides reach the resolved case" ;; esac
msg=$("$rdsph" run "$tmp/none.yaml" 2>&1); rc=$?
case "$msg" in *"none.yaml: No such file or directory"*) [ $rc -eq 2 ]; ok $? "missing case file" ;; *) ok 1 "missing case file: $msg" ;; esac
msg=$("$rdsph" run "$good_case" --bogus 2>&1); rc=$?
[ $rc -eq 2 ]; ok $? "unknown option exits 2: $msg"
# what a user may mean is a note of the plan, with its position: a shape
# the domain clips, a phase no particle has
cat > "$tmp/notes.yaml" <<'YAML'
dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [1, 1]}
phases: [gas, solid, spare]
geometry: [{shape: disk, center: [0.9, 0.5], radius: 0.3, phase: solid}]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
time: {end: 0.01}
YAML
out=$(cd "$tmp" && "$rdsph" run notes.yaml --dry-run 2>&1); rc=$?
case "$out" in *"note: geometry entry 1 (notes.yaml:5:12) reaches beyond the domain: the domain clips it"*"note: phase 'spare' (notes.yaml:4:22) has no particles"*) [ $rc -eq 0 ]; ok $? "a clipped shape and an empty phase are noted with their positions (exit $rc)" ;; *) echo "$out" | sed 's/^/# /' | head -20; ok 1 "a clipped shape and an empty phase are noted" ;; esac
msg=$("$rdsph" rn 2>&1); rc=$?
case "$msg" in *"unknown subcommand 'rn' (did you mean 'run'?)"*) [ $rc -eq 2 ]; ok $? "unknown subcommand: did-you-mean, exit 2" ;; *) ok 1 "unknown subcommand: $msg" ;; esac
tap_done
