#!/bin/sh
# plugins_test.sh RDSPH FIXTURE_DIR PLUGIN_DIR — the loader refuses each
# broken fixture with its exact message, the battery fails the named check,
# and every shipped plugin imports no rdsph_ symbol and exports only its
# entry (nm -D).  TAP output.
set -u
rdsph=$1 fx=$2 pl=$3
n=0 fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=$((fail+1)); fi; }

# expect FILE "exact fragment": check-plugin exits 1 and prints the fragment
expect() {
    out=$("$rdsph" check-plugin "$fx/$1.so" 2>&1); rc=$?
    case "$out" in *"$2"*) m=0 ;; *) m=1; printf '%s\n' "$out" | sed 's/^/# /' ;; esac
    [ $rc -eq 1 ] || m=1
    ok $m "$1 is refused: $2"
}
expect wrong_abi "FAIL load: $fx/wrong_abi.so: built against ABI 0, this rdsph speaks ABI 1: rebuild the plugin against this rdsph's rdsph/model.h"
expect no_entry "FAIL load: $fx/no_entry.so: no entry symbol 'rdsph_model_entry': not an rdsph reaction plugin (define one with RDSPH_MODEL_EXPORT)"
expect null_jacobian "FAIL load: $fx/null_jacobian.so: model 'null_jacobian' has a NULL jacobian: an analytic Jacobian is required"
expect small_struct "FAIL load: $fx/small_struct.so: descriptor is 24 bytes, smaller than the"
expect bad_name "FAIL load: $fx/bad_name.so: model name 'Bad Name' is not well formed"
expect wrong_sign "FAIL jacobian: 1000 states, worst relative Frobenius error"
expect undeclared_coupling "FAIL coupling: S_species changes with G_species, but the coupling declares no dependence: declare it in the coupling table"
expect nan_source "FAIL finite: non-finite source or Jacobian at state"

# the loader runs no plugin code before its checks: the battery of a good
# model passes and reports every check
out=$("$rdsph" check-plugin "$fx/jac_exact.so"); rc=$?
ok $rc "a correct model passes every check"
c=$(printf '%s\n' "$out" | grep -c '^PASS')
[ "$c" -eq 8 ]; ok $? "eight PASS lines for a correct model (got $c)"

# a missing file, an unknown name
out=$("$rdsph" check-plugin "$fx/none.so" 2>&1)
case "$out" in *"none.so: plugin file not found or not readable"*) ok 0 "missing file named" ;; *) ok 1 "missing file named: $out" ;; esac
out=$(RDSPH_PLUGIN_PATH=$pl "$rdsph" check-plugin langmiur 2>&1)
case "$out" in *"no reaction model 'langmiur' (did you mean 'langmuir'?); available: competitive_langmuir, langmuir, neumann, noflux, robin"*) ok 0 "unknown model: did-you-mean and the list" ;; *) ok 1 "unknown model: $out" ;; esac

# JSON listing is well formed and complete (its checker is Debian's python3,
# which tools/setup installs: without it the check fails, it does not skip)
if [ ! -x /usr/bin/python3 ]; then
    ok 1 "plugins --json: /usr/bin/python3 (Debian python3) is missing: run tools/setup"
else
    RDSPH_PLUGIN_PATH=$pl "$rdsph" plugins --json | /usr/bin/python3 -c '
import json,sys
d=json.load(sys.stdin)
names=sorted(m["name"] for m in d["models"])
assert names==["competitive_langmuir","langmuir","neumann","noflux","robin"], names
cl=[m for m in d["models"] if m["name"]=="competitive_langmuir"][0]
assert cl["coupling"]=={"oxy":["C:oxy","G:oxy","G:chr"],"chr":["C:chr","G:oxy","G:chr"]}, cl["coupling"]
assert [p["default"] for p in cl["parameters"] if p["name"].startswith("n_")]==[2,3]
rb=[m for m in d["models"] if m["name"]=="robin"][0]
assert rb["coupling"]=={"species":["C:species"]}
nm=[m for m in d["models"] if m["name"]=="neumann"][0]
assert nm["coupling"]=={"species":[]} and nm["parameters"][0]["required"] is True
'
    ok $? "plugins --json parses and states the paper models' coupling exactly"
fi

# symbols: imports no rdsph_, exports only the entry
for p in noflux neumann robin langmuir competitive_langmuir; do
    f="$pl/$p.so"
    imp=$(nm -D --undefined-only "$f" | grep -c 'rdsph_')
    exp=$(nm -D --defined-only "$f" | awk '$2 ~ /[TDRBVW]/ {print $3}' | sort | tr '\n' ' ')
    [ "$imp" -eq 0 ] && [ "$exp" = "rdsph_model_entry " ]
    ok $? "$p.so imports no rdsph_ symbol ($imp) and exports only: $exp"
done
echo "1..$n"
[ $fail -eq 0 ]
