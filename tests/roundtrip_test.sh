#!/bin/sh
# roundtrip_test.sh RDSPH CASES — the resolved case that --dry-run prints
# (and the output stores) is itself a valid case file with the same
# effective values, for every shipped case.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 11
tap_tmp roundtrip
for c in "$cases"/*.yaml; do
    name=$(basename "$c" .yaml)
    "$rdsph" run "$c" --dry-run > "$tmp/a.txt" 2>&1
    sed -n '/^# resolved case/,/^# effective values/p' "$tmp/a.txt" | sed '1d;$d' > "$tmp/$name.yaml"
    sed -n '/^# effective values/,/^plan:/p' "$tmp/a.txt" | grep -v '^#\|^plan:\|output: {file' > "$tmp/a.eff"
    "$rdsph" run "$tmp/$name.yaml" --dry-run > "$tmp/b.txt" 2>&1; rc=$?
    sed -n '/^# effective values/,/^plan:/p' "$tmp/b.txt" | grep -v '^#\|^plan:\|output: {file' > "$tmp/b.eff"
    [ $rc -eq 0 ] && [ -s "$tmp/a.eff" ] && cmp -s "$tmp/a.eff" "$tmp/b.eff"
    r=$?
    [ $r -eq 0 ] || { sed 's/^/# /' "$tmp/b.txt" | head -5; diff "$tmp/a.eff" "$tmp/b.eff" | head -5 | sed 's/^/# /'; }
    ok $r "$name: the resolved case is a valid case with the same effective values"
done
tap_done
