#!/bin/sh
# plugins_test.sh RDSPH FIXTURE_DIR PLUGIN_DIR — the loader refuses each
# broken fixture with its exact message, the battery fails the named check,
# and every shipped plugin imports no rdsph_ symbol and exports only its
# entry (nm -D).  TAP output.
set -u
rdsph=$1 fx=$2 pl=$3
. "$(dirname "$0")/tap.sh"
tap_plan 56

# expect FILE "exact fragment": check-plugin exits 1 and prints the fragment
expect() {
    out=$("$rdsph" check-plugin "$fx/$1.so" 2>&1); rc=$?
    case "$out" in *"$2"*) m=0 ;; *) m=1; printf '%s\n' "$out" | sed 's/^/# /' ;; esac
    [ $rc -eq 1 ] || m=1
    ok $m "$1 is refused: $2"
}
expect wrong_abi "FAIL load: $fx/wrong_abi.so: built against ABI 0, this rdsph speaks ABI 1 to 2: rebuild the plugin against this rdsph's rdsph/model.h"
expect no_entry "FAIL load: $fx/no_entry.so: no entry symbol 'rdsph_model_entry': not an rdsph reaction plugin (define one with RDSPH_MODEL_EXPORT)"
expect null_jacobian "FAIL load: $fx/null_jacobian.so: model 'null_jacobian' has a NULL jacobian: an analytic Jacobian is required"
expect small_struct "FAIL load: $fx/small_struct.so: descriptor is 24 bytes, smaller than the"
expect bad_name "FAIL load: $fx/bad_name.so: model name 'Bad Name' is not well formed"
expect dup_param "FAIL load: $fx/dup_param.so: model 'dup_param': parameter 'k1' declared twice (parameters 0 and 1)"
expect wrong_sign "FAIL jacobian: 1000 states, worst relative Frobenius error 2 (limit 1e-06) at state 574, most in dS_species/dG_species: analytic 9.4104"
expect undeclared_coupling "FAIL coupling: S_species changes with G_species, but the coupling declares no dependence: declare it in the coupling table"
expect nan_source "FAIL finite: non-finite source or Jacobian at state"
expect nan_jacobian2 "FAIL finite: non-finite source or Jacobian at state"
# version-2 models (rates(): J and R apart), each broken one way
expect v2_jac_r "FAIL jacobian-R: 1000 states, worst entry dR_b/dGamma_a: analytic"
expect v2_jac_j "FAIL jacobian-J: 1000 states, worst entry dJ_a/dC_a: analytic"
expect v2_undeclared_r "FAIL coupling-R: R_a changes with C_b, but the coupling declares no dependence: declare it"
expect v2_overdeclared_j "FAIL coupling-J: the coupling declares J_b depends on C_p, but it never changed over 1000 states: remove the entry"
expect v2_bad_law "FAIL conservation: 2 combinations, worst relative imbalance 1 (limit 1e-12) of 'a_units'"
expect v2_negative "FAIL positivity: Gamma_a = 0 yet R_a = -0.0"
expect v2_unaccounted "FAIL accounting: slot 'a': its flux from the bulk J differs from its surface production R, so its mass is not conserved, yet it is in no declared conserved combination and is not a declared sink"
expect v2_bulk_jac "FAIL jacobian-R: 1000 states, worst entry dr_c/dC_a: analytic"
expect v2_bulk_law "FAIL conservation: 2 combinations, worst relative imbalance"
expect v2_bulk_negative "FAIL positivity: C_a = 0 yet r_a = -0.01 would drive it negative"
# a plugin printing to stdout does not corrupt check-plugin's JSON
out=$("$rdsph" check-plugin "$fx/print_source.so" --json 2>/dev/null); rc=$?
printf '%s' "$out" | /usr/bin/python3 -c 'import json, sys; d = json.load(sys.stdin); assert d["pass"]' 2>/dev/null
ok $? "check-plugin --json on a plugin that prints to stdout: valid JSON, passing (exit $rc)"
# a summary that is not UTF-8: the JSON listing stays valid JSON
out=$("$rdsph" plugins "$fx/bad_utf8.so" --json 2>&1); rc=$?
printf '%s' "$out" | /usr/bin/python3 -c 'import json, sys; d = json.load(sys.stdin); assert "a caf\ufffd summary" in json.dumps(d, ensure_ascii=False)' 2>/dev/null
ok $? "plugins --json writes a Latin-1 summary as valid JSON (U+FFFD for the bad byte; exit $rc)"
out=$("$rdsph" check-plugin "$fx/v2_bulk_ok.so"); rc=$?
c=$(printf '%s\n' "$out" | grep -c '^PASS')
[ $rc -eq 0 ] && [ "$c" -eq 9 ]; ok $? "the correct bulk model passes all 9 checks (got $c PASS lines)"
expect v2_roles "FAIL roles: slot 'p' is bulk-only, yet R_p = 0.01"
expect v2_nan "FAIL finite: an error or a non-finite rate or Jacobian at state"
expect v2_blocks "FAIL block-size: rates() over blocks of 1 differ from one block of 1000"
out=$("$rdsph" check-plugin "$fx/v2_ok.so"); rc=$?
c=$(printf '%s\n' "$out" | grep -c '^PASS')
[ $rc -eq 0 ] && [ "$c" -eq 12 ]; ok $? "the correct version-2 model passes all 12 checks (got $c PASS lines)"
# plugins that misbehave: the battery runs in a child process and names them
# (in sanitizer builds the faults must reach rdsph, not the sanitizer's
# handlers, and a plugin's exit must not turn into a leak report)
ASAN_OPTIONS="${ASAN_OPTIONS:-}:handle_segv=0:handle_sigbus=0:handle_sigfpe=0:handle_sigill=0:allow_user_segv_handler=1:detect_leaks=0"
export ASAN_OPTIONS
expect crash_source "FAIL isolation: crash: signal 11 (Segmentation fault) in source() of model 'crash_source'"
expect abort_jacobian "FAIL isolation: crash: signal 6 (Aborted) in jacobian() of model 'abort_jacobian'"
expect exit_source "FAIL isolation: exit: the plugin's code ended the process (status 7) in source() of model 'exit_source'"
expect overrun_source "FAIL memory: memory corruption: source() wrote outside its block arrays"
expect underrun_source "FAIL memory: memory corruption: source() wrote outside its block arrays (before index 0"
expect entry_function "FAIL load: $fx/entry_function.so: the entry symbol 'rdsph_model_entry' is a function"
expect exit_ctor "FAIL isolation: exit: the plugin's code ended the process (status 0) in its constructor (while loading)"
RDSPH_CHECK_TIMEOUT=2 expect hang_jacobian "FAIL isolation: timeout: jacobian() of model 'hang_jacobian' did not return within 2 s"
json=$("$rdsph" check-plugin "$fx/crash_source.so" --json 2>/dev/null)
case "$json" in *'"check": "isolation", "pass": false'*'"pass": false'*) r=0 ;; *) r=1; printf '%s\n' "$json" | sed 's/^/# /' ;; esac
ok $r "check-plugin --json after a crash is whole JSON and fails"
# rdsph run names the model and function that crashed (exit 128 + SIGSEGV)
tmp=$(mktemp -d /tmp/rdsph-plug.XXXXXX)
cat > "$tmp/c.yaml" <<YAML
dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [2, 2]}
phases: [gas, solid]
geometry: [{shape: disk, center: [1, 1], radius: 0.5, phase: solid}]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
interfaces: [{name: w, phases: [gas, solid], model: $fx/crash_source.so, slots: {species: A}}]
time: {end: 1}
YAML
out=$("$rdsph" run "$tmp/c.yaml" -o "$tmp/c.h5" 2>&1); rc=$?
rm -rf "$tmp"
case "$out" in *"fatal: SIGSEGV (invalid memory access) in the reaction model 'crash_source', function source()"*) r=0 ;; *) r=1; printf '%s\n' "$out" | tail -3 | sed 's/^/# /' ;; esac
[ $rc -eq 139 ] || r=1
ok $r "rdsph run: a segfault in source() is reported naming model and function, exit $rc (139)"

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
case "$out" in *"no reaction model 'langmiur' (did you mean 'langmuir'?); available: bimolecular, chromium_poisoning, competitive_langmuir, deposition, eley_rideal, first_order, langmuir, langmuir_hinshelwood, neumann, noflux, robin"*) ok 0 "unknown model: did-you-mean and the list" ;; *) ok 1 "unknown model: $out" ;; esac

# JSON listing is well formed and complete (its checker is Debian's python3,
# which tools/setup installs: without it the check fails, it does not skip)
if [ ! -x /usr/bin/python3 ]; then
    ok 1 "plugins --json: /usr/bin/python3 (Debian python3) is missing: run tools/setup"
else
    RDSPH_PLUGIN_PATH=$pl "$rdsph" plugins --json | /usr/bin/python3 -c '
import json,sys
d=json.load(sys.stdin)
names=sorted(m["name"] for m in d["models"])
assert names==["bimolecular","chromium_poisoning","competitive_langmuir","deposition","eley_rideal","first_order","langmuir","langmuir_hinshelwood","neumann","noflux","robin"], names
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

# new-plugin --kind wall|bulk: skeletons of contract 2 that build out of
# tree (against the source tree's header) and pass the battery
inc=$(cd "$(dirname "$0")/../include" && pwd)
np=$(mktemp -d /tmp/rdsph-np.XXXXXX)
for k in wall:12 bulk:9; do
    kind=${k%%:*} want=${k#*:}
    (cd "$np" && "$rdsph" new-plugin "my_$kind" --kind "$kind" >/dev/null) &&
        ${CC:-cc} -shared -fPIC -O2 -Wall -Wextra -Werror -I"$inc" -o "$np/my_$kind.so" "$np/my_$kind/my_$kind.c" -lm
    out=$("$rdsph" check-plugin "$np/my_$kind.so" 2>&1)
    case "$out" in *"$want of $want checks passed"*) r=0 ;; *) r=1; printf '%s\n' "$out" | tail -3 | sed 's/^/# /' ;; esac
    ok $r "new-plugin --kind $kind: the skeleton builds and passes all $want checks"
done
# the skeleton's own Makefile, written by the build tree's rdsph (as the
# README shows): no installed rdsph.pc needed
if command -v make >/dev/null 2>&1; then
    (cd "$np" && "$rdsph" new-plugin my_make >/dev/null) && out=$(make -C "$np/my_make" check 2>&1)
    case "$out" in *"8 of 8 checks passed"*) r=0 ;; *) r=1; printf '%s\n' "$out" | tail -3 | sed 's/^/# /' ;; esac
    ok $r "new-plugin from the build tree: make -C NAME check builds and passes (no rdsph.pc installed)"
else
    n=$((n+1)); echo "ok $n - # SKIP make is not installed"
fi
rm -rf "$np"

# symbols: imports no rdsph_, exports only the entry
for p in noflux neumann robin langmuir competitive_langmuir langmuir_hinshelwood eley_rideal deposition chromium_poisoning first_order bimolecular; do
    f="$pl/$p.so"
    imp=$(nm -D --undefined-only "$f" | grep -c 'rdsph_')
    exp=$(nm -D --defined-only "$f" | awk '$2 ~ /[TDRBVW]/ {print $3}' | sort | tr '\n' ' ')
    [ "$imp" -eq 0 ] && [ "$exp" = "rdsph_model_entry " ]
    ok $? "$p.so imports no rdsph_ symbol ($imp) and exports only: $exp"
done
tap_done
