#!/bin/sh
# api_example_test.sh SOURCE_ROOT BUILD_ROOT — the example of docs/api.md,
# cut out of the page, built against the shared librdsph alone and run:
# its field within 1e-4 of the exact solution everywhere (it measures
# 3.3e-5) and its mass balance to 1e-13 (3.1e-14), five outputs written.
# TAP output.
set -u
src=$1 bld=$2
. "$(dirname "$0")/tap.sh"
tap_plan 6
if [ "${3:-plain}" = sanitized ]; then
    tap_skip_rest "a program built by hand cannot link a sanitizer build's library (tests/unit_api.c runs the API there)"
    tap_done; exit
fi
tap_tmp apiex
awk '/^<!-- example:/ {on = 1; next} on && /^```c$/ {grab = 1; next} grab && /^```$/ {exit} grab' \
    "$src/docs/api.md" > example.c
[ -s example.c ]; ok $? "the example is cut out of docs/api.md ($(wc -l < example.c) lines)"
out=$(${CC:-cc} -std=c11 -Wall -Wextra -Werror -I"$src/include" -I"$bld/include" example.c \
    "$bld/core/librdsph.so.0" -lm -Wl,-rpath,"$bld/core" -o example 2>&1)
ok $? "it builds against librdsph.so.0 with warnings as errors"
[ -n "$out" ] && printf '%s\n' "$out" | head -5 | sed 's/^/# /'
out=$(./example 2>&1); rc=$?
printf '%s\n' "$out" | sed 's/^/# /'
ok $rc "it runs (exit $rc)"
worst=$(printf '%s\n' "$out" | awk '/^worst error/ {print $3}')
awk -v w="${worst:-1}" 'BEGIN {exit !(w < 1e-4)}'; ok $? "worst error $worst below 1e-4 (the exact solution)"
bal=$(printf '%s\n' "$out" | awk '/balance error/ {v = $NF; if (v > m) m = v} END {print m + 0}')
awk -v b="$bal" 'BEGIN {exit !(b < 1e-13)}'; ok $? "balance errors at most $bal, below 1e-13"
n5=$(/usr/bin/python3 -c "import h5py; print(len(h5py.File('decay.h5', 'r')['steps']))" 2>/dev/null || echo "?")
[ "$n5" = 5 ]; ok $? "decay.h5 holds the 5 outputs written (got $n5)"
tap_done
