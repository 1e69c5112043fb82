#!/bin/sh
# abi1_test.sh RDSPH ABI1_DIR PLUGIN_DIR — plugins of contract version 1
# (built against the version-1 rdsph/model.h as it shipped) still load, and
# every case gives bitwise the same fields as with the same plugins built
# against the current header.  TAP output.
set -u
rdsph=$1 abi1=$2 pl=$3
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d /tmp/rdsph-abi1.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
. "$(dirname "$0")/tap.sh"
tap_plan 10
for p in noflux neumann robin langmuir competitive_langmuir; do
    out=$("$rdsph" check-plugin "$abi1/$p.so" 2>&1)
    case "$out" in *"(ABI 1,"*"8 of 8 checks passed"*) r=0 ;; *) r=1; printf '%s\n' "$out" | tail -3 | sed 's/^/# /' ;; esac
    ok $r "$p built against the ABI 1 header loads as ABI 1 and passes the battery"
done
for c in annulus-robin annulus-neumann competitive-adsorption porous-case3 surface-diffusion-circle; do
    name=$c set="time.end=0.5"; sets="--set output.times=[0.1,0.5]"
    [ $c = competitive-adsorption ] && set="time.end=2" sets=""
    [ $c = porous-case3 ] && set="time.end=1" sets="--set output.times=[1] --set dx=1"
    [ $c = surface-diffusion-circle ] && set="time.end=0.5" sets=""
    RDSPH_PLUGIN_PATH=$abi1 "$rdsph" run "$src/cases/$name.yaml" --set "$set" $sets -o "$tmp/$name-1.h5" >/dev/null 2>&1
    r1=$?
    RDSPH_PLUGIN_PATH=$pl "$rdsph" run "$src/cases/$name.yaml" --set "$set" $sets -o "$tmp/$name-2.h5" >/dev/null 2>&1
    r2=$?
    same=1 k=0
    if [ $r1 -eq 0 ] && [ $r2 -eq 0 ]; then
        same=0
        for g in $(h5ls -r "$tmp/$name-1.h5" | awk '$2 == "Dataset" && $1 ~ /^\/steps\/.*\/(C|G|m)\// {print $1}'); do
            h5diff -q "$tmp/$name-1.h5" "$tmp/$name-2.h5" "$g" "$g" >/dev/null 2>&1 || { same=1; echo "# $g differs"; }
        done
        k=$(h5ls -r "$tmp/$name-1.h5" | awk '$2 == "Dataset" && $1 ~ /^\/steps\/.*\/(C|G|m)\// ' | wc -l)
        [ "$k" -gt 0 ] || same=1
    fi
    ok $same "$name ($set): the ABI 1 build's fields bitwise those of the ABI 2 build ($k datasets)"
    rm -f "$tmp/$name-1.h5" "$tmp/$name-2.h5"
done
tap_done
