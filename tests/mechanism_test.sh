#!/bin/sh
# mechanism_test.sh RDSPH INCLUDE_DIR — mechanisms in the case file as a
# user meets them: `rdsph plugins CASE:ENTRY` shows the reactions, rate
# laws and conservation laws; `rdsph check-plugin CASE:ENTRY` runs the
# battery on it; `rdsph new-plugin --from` writes a C plugin that passes
# the battery and, swapped in by a `rdsph compare` variant, gives bitwise
# the mechanism's fields; every malformed mechanism exits 2 at its line and
# column, naming the reaction and what is allowed.  TAP output, plan first.
set -u
rdsph=$1 inc=$2
. "$(dirname "$0")/tap.sh"
tap_plan 19
tap_tmp mechanism

cat > lh.yaml <<'EOF'
description: Langmuir-Hinshelwood as equations, the bulk diffusing
dimension: 2
dx: 0.1
domain: {min: [-1.5, -1.5], max: [1.5, 1.5], boundaries: {x-: {fixed: {a: 1.0, b: 0.8}}}}
phases: [gas, solid]
geometry:
  - {shape: disk, center: [0, 0], radius: 0.8, phase: solid}
species:
  - {name: a, diffusivity: {gas: 1.0}, initial: 1.0}
  - {name: b, diffusivity: {gas: 1.0}, initial: 0.8}
  - {name: p, diffusivity: {gas: 1.0}, initial: 0.0}
interfaces:
  - name: wall
    phases: [gas, solid]
    mechanism:
      site_density: 1.0
      species: [a, b, {name: p, composition: {a: 1, b: 1}}]
      reactions:
        - {equation: "a + (s) <=> a(s)", rate: {k: 1.0}, reverse: {k: 0.1}}
        - {equation: "b + (s) <=> b(s)", rate: {k: 2.0}, reverse: {k: 0.3}}
        - {equation: "a(s) + b(s) => p + 2 (s)", id: surf, rate: {k: 5.0}}
variants:
  - {name: mechanism, set: {}}
  - name: plugin
    set:
      interfaces.wall.mechanism: null
      interfaces.wall.model: ./gen/lh_gen.so
      interfaces.wall.slots: {a: a, b: b, p: p}
time: {end: 0.5}
output: {file: lh.h5}
EOF

out=$("$rdsph" plugins lh.yaml:wall 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "3. a(s) + b(s) => p + 2 (s)  (line 21)" && has "$out" "forward: surf [a(s)] [b(s)],  surf = 5" \
  && has "$out" "+1 C_a +1 Gamma_a +1 C_p" && has "$out" "operations per particle for the rates"
ok $? "rdsph plugins CASE:ENTRY shows the reactions with their lines, rate laws and the laws from the compositions"
out=$("$rdsph" check-plugin lh.yaml:wall 2>&1); rc=$?
[ $rc -eq 0 ] && has "$out" "12 of 12 checks passed"
ok $? "rdsph check-plugin CASE:ENTRY: the battery passes on the mechanism"
out=$("$rdsph" check-plugin lh.yaml:nope 2>&1); rc=$?
[ $rc -ne 0 ] && has "$out" "lh.yaml has no interface or reaction 'nope' (its interfaces and reactions: wall)"
ok $? "check-plugin on an entry the case has not names the ones it has"

out=$("$rdsph" new-plugin lh_gen gen --from lh.yaml:wall 2>&1); rc=$?
[ $rc -eq 0 ] && [ -f gen/lh_gen.c ] && [ -f gen/Makefile ] && has "$out" "slots: {a: a, b: b, p: p}"
ok $? "new-plugin --from writes the C source, a Makefile and how a case names it"
if command -v cc >/dev/null 2>&1; then
    cc -O2 -std=c11 -Wall -Wextra -Werror -fPIC -shared -fvisibility=hidden -I"$inc" -o gen/lh_gen.so gen/lh_gen.c -lm
    ok $? "the generated plugin builds with -Wall -Wextra -Werror"
    out=$("$rdsph" check-plugin ./gen/lh_gen.so 2>&1); rc=$?
    [ $rc -eq 0 ] && has "$out" "12 of 12 checks passed"
    ok $? "the generated plugin passes the battery"
    out=$("$rdsph" compare lh.yaml -o cmp 2>&1); rc=$?
    [ $rc -eq 0 ] && [ -f cmp/plugin.h5 ]
    ok $? "a compare variant swaps the mechanism for the generated plugin (model set, mechanism: null)"
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /^rms_diff_C:/) c[i] = 1 }
             NR == 3 { for (i in c) if ($i != 0) bad = 1; print "# plugin row: " $0 } END { exit bad }' cmp/summary.csv
    ok $? "the generated plugin's fields are bitwise the mechanism's (RMS difference 0 for a, b, p)"
else
    for t in build battery compare bitwise; do n=$((n+1)); echo "ok $n # SKIP no C compiler: the generated plugin's $t"; done
fi

# errors at the line and column, exit 2
err() { # NAME SED-EXPRESSION EXPECTED
    sed "$2" lh.yaml > "$1.yaml"
    out=$("$rdsph" run "$1.yaml" --dry-run 2>&1); rc=$?
    [ $rc -eq 2 ] && has "$out" "$3"
    ok $? "$1: exit 2 with '$3'"
}
err unbalanced 's/composition: {a: 1, b: 1}/composition: {a: 1}/' \
  "unbalanced.yaml:21:23: error: reaction 'a(s) + b(s) => p + 2 (s)' does not balance element 'b': 1 on the left, 0 on the right"
err sites 's/p + 2 (s)/p + (s)/' \
  "sites.yaml:21:23: error: reaction 'a(s) + b(s) => p + (s)' does not balance sites: 2 on the left, 1 on the right"
err unknown 's/"b + (s) <=> b(s)"/"q + (s) <=> q(s)"/' \
  "unknown.yaml:20:23: error: unknown species 'q': a mechanism's species are the case's (a, b, p)"
err units 's/rate: {k: 1.0}, reverse/rate: {k: "1.0 1\/s"}, reverse/; s/site_density: 1.0/site_density: 1.0\n      units: {length: m, quantity: mol, time: s}/' \
  "units.yaml:20:52: error: rate constant 'k' has units '1/s' (time^-1); it needs length^3 amount^-1 time^-1"
err kink 's/rate: {k: 5.0}/rate: {expression: "5*abs(C_a - 1)*G_b"}/' \
  "kink.yaml:21:80: error: the forward rate of 'a(s) + b(s) => p + 2 (s)' is not differentiable inside the states the conformance battery draws"
err kink2 's/rate: {k: 5.0}/rate: {expression: "5*(abs(C_a - 5) + max(C_a, 1))*G_b"}/' \
  "kink2.yaml:21:80: error: the forward rate of 'a(s) + b(s) => p + 2 (s)' is not differentiable inside the states the conformance battery draws"
err reserved 's/id: surf,/id: theta_a,/' \
  "reserved.yaml:21:54: error: 'theta_a' looks like a species variable (C_X, G_X, theta_X)"
err divzero 's/rate: {k: 5.0}/rate: {expression: "5*G_b\/G_a"}/' \
  "divzero.yaml:21:80: error: the forward rate of 'a(s) + b(s) => p + 2 (s)' is"
err name 's/rate: {k: 5.0}/rate: {expression: "5*G_a*G_x"}/' \
  "name.yaml:21:86: error: the forward rate expression '5*G_a*G_x' of 'a(s) + b(s) => p + 2 (s)': unknown name 'G_x' (names: C_a G_a theta_a"
err charge 's/{name: p, composition: {a: 1, b: 1}}/{name: p, composition: {a: 1, b: 1}, charge: 1}/' \
  "charge.yaml:21:23: error: reaction 'a(s) + b(s) => p + 2 (s)' does not balance charge: 0 on the left, 1 on the right"
err reverse 's/rate: {k: 1.0}, reverse: {k: 0.1}/rate: {k: 1.0}/' \
  "reverse.yaml:19:11: error: reaction 'a + (s) <=> a(s)' is reversible: give its 'reverse' rate"
tap_done
