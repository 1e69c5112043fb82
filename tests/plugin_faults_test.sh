#!/bin/sh
# plugin_faults_test.sh RDSPH FIXTURE_DIR PLUGIN_DIR — plugins that fail
# inside `rdsph run` and `rdsph plugins` (check-plugin isolates the same
# faults in a child process; plugins_test.sh): a partly copied .so, an
# entry symbol that is a function, a segfault in a library constructor or
# in validate(), a validate() that fills its message buffer with no NUL or
# never returns, exit(0) in source().  Each is refused or reported naming
# the file or the model and function, with an exit status that says the
# run did not finish, and no output passes for a finished one.  TAP output.
set -u
rdsph=$1 fx=$2 pl=$3
. "$(dirname "$0")/tap.sh"
tap_plan 12
tap_tmp faults
# sanitizer builds: the faults must reach rdsph's handlers
ASAN_OPTIONS="${ASAN_OPTIONS:-}:handle_segv=0:handle_sigbus=0:handle_sigfpe=0:handle_sigill=0:allow_user_segv_handler=1:detect_leaks=0"
export ASAN_OPTIONS
case_for() { # MODEL-PATH: a small 2D case with one wall using it
    cat > c.yaml <<YAML
dimension: 2
dx: 0.1
domain: {min: [0, 0], max: [2, 2]}
phases: [gas, solid]
geometry: [{shape: disk, center: [1, 1], radius: 0.5, phase: solid}]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
interfaces: [{name: w, phases: [gas, solid], model: $1, slots: {species: A}}]
time: {end: 0.05}
YAML
}
# run WANT-RC FRAGMENT WHAT: rdsph run c.yaml; exit WANT-RC, FRAGMENT on stderr, no summary line
run() {
    rm -f o.h5 o.xmf
    out=$("$rdsph" run c.yaml -o o.h5 2>&1); rc=$?
    r=0
    [ $rc -eq "$1" ] || r=1
    has "$out" "$2" || r=1
    case "$out" in *"mass balance"*|*"finished"*) r=1; echo "# a summary line was printed" ;; esac
    ok $r "$3 (exit $rc, want $1)"
}
head -c 6000 "$pl/langmuir.so" > trunc.so
case_for "$tmp/trunc.so"
run 2 "trunc.so: not a complete shared object: the file has 6000 bytes" "a truncated .so is refused before dlopen"
mkdir lib && cp trunc.so lib/ && cp "$pl/robin.so" lib/
out=$(RDSPH_PLUGIN_PATH="$tmp/lib" "$rdsph" plugins 2>&1); rc=$?
r=0; [ $rc -lt 128 ] || r=1
has "$out" "robin" || r=1
has "$out" "not a complete shared object" || r=1
ok $r "rdsph plugins lists the good plugin beside a truncated one, naming it (exit $rc)"
/usr/bin/python3 -c "print('not an ELF file ' * 20)" > text.so
case_for "$tmp/text.so"
run 2 "text.so: not a shared object (no ELF header)" "a text file named .so is refused"
mkfifo pipe.so
case_for "$tmp/pipe.so"
run 2 "pipe.so: not a regular file" "a named pipe as a plugin is refused without blocking"
mkdir fifo && mkfifo fifo/p.so && cp "$pl/robin.so" fifo/
out=$(RDSPH_PLUGIN_PATH="$tmp/fifo" "$rdsph" plugins 2>&1); rc=$?
r=0; [ $rc -lt 128 ] || r=1
has "$out" "robin" || r=1
ok $r "rdsph plugins with a named pipe on the search path lists the rest (exit $rc)"
case_for "$fx/entry_function.so"
run 2 "the entry symbol 'rdsph_model_entry' is a function, not the data object" "an entry symbol defined as a function is refused"
case_for "$fx/crash_ctor.so"
run 139 "fatal: SIGSEGV (invalid memory access) in the reaction model '$fx/crash_ctor.so', function a constructor of the library (while loading)" "a segfault in a library constructor names the file"
case_for "$fx/crash_validate.so"
run 139 "fatal: SIGSEGV (invalid memory access) in the reaction model 'crash_validate', function validate()" "a segfault in validate() names model and function"
case_for "$fx/nonul_validate.so"
run 2 "model 'nonul_validate' rejects its parameters: xxxxxxxxxx" "a validate() message without a NUL is cut by rdsph, not over-read"
case_for "$fx/hang_validate.so"
t0=$(date +%s)
RDSPH_PLUGIN_TIMEOUT=1 run 4 "the reaction model 'hang_validate' did not return from validate() within the time limit" "a validate() that never returns is stopped"
t1=$(date +%s)
[ $((t1 - t0)) -lt 30 ]; ok $? "... within the limit, not hanging ($((t1 - t0)) s)"
case_for "$fx/exit0_source.so"
run 4 "fatal: exit() called in the reaction model 'exit0_source', function source(): the plugin ended the process; the run did not finish" "exit(0) in source() does not look like a finished run"
tap_done
