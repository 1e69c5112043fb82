#!/bin/sh
# cli_test.sh RDSPH CASES — command-line conventions: --help on every
# subcommand (help included), long options through getopt_long with strict
# numbers, a missing file says why, rdsph plugins [NAME], the planned step
# count equal to the run's, the manual page and the completion words made
# from the subcommands' option tables.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 21
tap_tmp cli
subs=$("$rdsph" help --complete)
bad=""
for s in $subs; do
    [ "$s" = version ] && continue
    "$rdsph" "$s" --help >h.txt 2>&1 && has "$(cat h.txt)" "usage: rdsph" >/dev/null || bad="$bad $s"
done
[ -z "$bad" ] && [ "$(printf '%s\n' $subs | wc -l)" -ge 10 ]
ok $? "--help on every subcommand, help included (failed:${bad:- none})"
out=$("$rdsph" help --help); has "$out" "rdsph help [SUBCOMMAND]"; ok $? "rdsph help --help"
# one table a subcommand: every option its completion lists is in its help
# and its parser knows it (the value "x" and a missing file: some other
# error, never "unknown option")
bad=""
for s in $subs; do
    "$rdsph" help "$s" >h.txt 2>&1
    for o in $("$rdsph" help --complete "$s"); do
        case $o in --help | -?) continue ;; esac
        grep -q -- "$o\b" h.txt || bad="$bad $s:$o(help)"
        first=/nonexistent/x.yaml
        [ "$s" = reference ] && first=cylinder # its first word is the kind
        "$rdsph" "$s" $first "$o" x >o.txt 2>&1 </dev/null
        grep -q "unknown option" o.txt && bad="$bad $s:$o(parser)"
    done
done
[ -z "$bad" ]
ok $? "every subcommand's options are in its help and known to its parser (failed:${bad:- none})"
out=$("$rdsph" reference cylinder --D abc --t 1 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "--D takes a number" && has "$out" "'abc'"
ok $? "--D abc is an error naming the option and the value, not 0 (exit $rc)"
out=$("$rdsph" profile x.h5 --field C:A --bins 2x 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "--bins takes an integer in [1, 100000], got '2x'"
ok $? "--bins 2x refused (exit $rc)"
out=$("$rdsph" run "$cases/annulus-robin.yaml" --threads 0 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "--threads takes an integer in [1, 1024], got '0'"
ok $? "--threads 0 refused (exit $rc)"
out=$("$rdsph" run "$cases/annulus-robin.yaml" --bogus 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "unknown option '--bogus' (see 'rdsph help run')"
ok $? "an unknown option names itself and the help (exit $rc)"
out=$("$rdsph" run "$cases/annulus-robin.yaml" --restart 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "option '--restart' needs a value"
ok $? "an option without its value (exit $rc)"
out=$("$rdsph" run --quiet --set=time.end=0.2 "--set=output.times=[0.2]" "$cases/annulus-robin.yaml" -o=a.h5 2>&1; "$rdsph" run "$cases/annulus-robin.yaml" --quiet --set time.end=0.2 --set "output.times=[0.2]" --output a.h5 2>&1); rc=$?
[ $rc -eq 0 ] && [ -s a.h5 ]
ok $? "options before or after the case, --opt=value and --opt value"
for c in run compare; do
    out=$("$rdsph" $c nothere.yaml 2>&1); rc=$?
    [ $rc -eq 2 ] && has "$out" "nothere.yaml: No such file or directory"
    ok $? "$c of a missing case file says why (exit $rc)"
done
for c in profile series plot; do
    out=$("$rdsph" $c nothere.h5 --field C:A 2>&1); [ $c = series ] && out=$("$rdsph" $c nothere.h5 2>&1)
    has "$out" "nothere.h5: No such file or directory"
    ok $? "$c of a missing output says why"
done
out=$("$rdsph" plugins); rc=$?
[ $rc -eq 0 ] && [ "$(printf '%s\n' "$out" | grep -c '^[a-z_]* *[0-9.]* ')" -ge 5 ] && has "$out" "'rdsph plugins NAME' shows one in full"
ok $? "rdsph plugins: one line a model"
out=$("$rdsph" plugins langmuir); rc=$?
[ $rc -eq 0 ] && has "$out" "langmuir 1.0" && has "$out" "parameters:" && has "$out" "coupling" && ! has "$out" "robin" >/dev/null
ok $? "rdsph plugins langmuir: that model in full"
out=$("$rdsph" plugins nosuch 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "no reaction model 'nosuch'"
ok $? "rdsph plugins of an unknown model (exit $rc)"
# the planned step count is the run's, with output times that do not fall on steps
times=$(awk 'BEGIN { printf "["; for (i = 1; i <= 40; i++) printf "%s%.4f", (i > 1 ? ", " : ""), 0.0123 * i; printf "]" }')
"$rdsph" run "$cases/annulus-robin.yaml" --set time.end=0.492 --set "output.times=$times" -o b.h5 >run.txt 2>&1
plan=$(sed -n 's/.*, \([0-9]*\) steps to t = .*/\1/p' run.txt)
done_=$(sed -n 's/^done: \([0-9]*\) steps.*/\1/p' run.txt)
[ -n "$plan" ] && [ "$plan" = "$done_" ]
ok $? "the plan's step count is the run's ($plan planned, $done_ taken)"
man=$("$rdsph" help --man)
has "$man" ".TH RDSPH 1" && has "$man" ".SS run" && has "$man" ".SS plot" && has "$man" "\\-\\-threads"
ok $? "the manual page is made from every subcommand's help"
w=$("$rdsph" help --complete run | tr '\n' ' ')
has "$w" "--restart" && has "$w" "--threads" && has "$w" "--dry-run"
ok $? "completion words of run: $w"
if command -v bash >/dev/null; then
    comp=$(PATH="$(dirname "$rdsph"):$PATH" bash -c ". '$(dirname "$0")/../tools/rdsph.bash-completion'; COMP_WORDS=(rdsph pl); COMP_CWORD=1; _rdsph; echo \${COMPREPLY[*]}")
    has "$comp" "plugins" && has "$comp" "plot"
    ok $? "bash completion of 'rdsph pl': $comp"
else
    n=$((n+1)); echo "ok $n # SKIP bash is not installed: the bash completion is not tried"
fi
tap_done
