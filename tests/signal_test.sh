#!/bin/sh
# signal_test.sh RDSPH CASES — SIGINT, SIGTERM (batch schedulers at the
# time limit) and SIGHUP stop a run at the next step: the state is written
# as a last output, the exit code is 128 + the signal, and the file is a
# complete, readable output; a second signal right after the first does
# not cut the write short.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 4
tap_tmp signal
run() { # SIGNAL TWICE: a long run, stopped once it has stepped a while
    rm -f s.h5 s.xmf log
    "$rdsph" run "$cases/annulus-robin.yaml" --set time.end=100000 --set 'output.times=[0.5]' \
        -o s.h5 >log 2>&1 &
    pid=$!
    i=0 # (up to 5 minutes: on a busy host set-up and the first output take long)
    while [ $i -lt 6000 ] && ! grep -q "output 1 at t = 0.5" log 2>/dev/null; do sleep 0.05; i=$((i+1)); done
    kill -"$1" $pid
    [ "$2" = twice ] && kill -"$1" $pid
    wait $pid
}
for pair in INT:2 TERM:15 HUP:1; do
    sig=${pair%:*}
    run $sig once; rc=$?
    want=$((128 + ${pair#*:}))
    rows=$("$rdsph" series s.h5 2>/dev/null | wc -l)
    [ $rc -eq $want ] && [ "$rows" -ge 4 ] && grep -q "state written to s.h5" log
    ok $? "SIG$sig: exit $rc (want $want), the state written as a last output ($rows lines of series)"
done
run TERM twice; rc=$?
rows=$("$rdsph" series s.h5 2>/dev/null | wc -l)
[ $rc -eq 143 ] && [ "$rows" -ge 4 ]
r=$?
[ $r -eq 0 ] || { tail -3 log | sed 's/^/# /'; "$rdsph" series s.h5 2>&1 | head -3 | sed 's/^/# /'; }
ok $r "two SIGTERMs: the second waits for the write (exit $rc, $rows lines)"
tap_done
