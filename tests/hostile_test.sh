#!/bin/sh
# hostile_test.sh RDSPH CASES — inputs that crashed, hung or destroyed
# files in the first release: each now stops with a clear error (exit 2, or
# 1 for a file-system failure) and the position or the OS reason, never a
# signal, and leaves the user's files alone.  Deep inputs are generated
# here (40,000-deep YAML, 40,000 parentheses, a 300,000-term sum, 10^6
# unary minuses, a 10^5-long ^ chain), from files and through --set where
# the shell allows.  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 41
tap_tmp hostile
py=/usr/bin/python3
base=$cases/annulus-robin.yaml
cp "$base" case.yaml
# expect WHAT RC FRAGMENT CMD...: exit RC (never a signal), message has FRAGMENT, no out.h5
expect() {
    what=$1 want=$2 frag=$3
    shift 3
    msg=$("$@" 2>&1 >/dev/null); rc=$?
    good=0
    [ $rc -eq "$want" ] || good=1
    case "$msg" in *"$frag"*) ;; *) good=1 ;; esac
    [ -e out.h5 ] && good=1
    [ $good -eq 0 ] || echo "# exit $rc: $(printf '%s' "$msg" | head -c 400)"
    ok $good "$what (exit $rc)"
    rm -f out.h5 out.xmf
}
# deep and long inputs
$py -c "print('description: ' + '['*40000 + ']'*40000)" > deep.yaml
expect "YAML nested 40,000 deep" 2 "deep.yaml:1:" "$rdsph" run deep.yaml -o out.h5
expect "YAML nested 40,000 deep through --set" 2 "nested more than 64 levels" "$rdsph" run case.yaml -o out.h5 --set "description=$(cat deep.yaml | cut -c14-)"
# a list one entry over the cap (lists grew one entry at a time: 52 s
# under AddressSanitizer, which copies on every realloc)
$py -c "print(open('case.yaml').read()); print('variants: [' + ', '.join(['{name: v, set: {dx: 0.1}}'] * 65537) + ']')" > long.yaml
t0=$(date +%s)
expect "a list of 65,537 entries" 2 "more than 65536 entries in one list" "$rdsph" run long.yaml -o out.h5
t1=$(date +%s)
[ $((t1 - t0)) -lt 20 ]; ok $? "... refused in $((t1 - t0)) s (under 20, sanitizers included)"
gen() { # NAME PYTHON-EXPR: case.yaml with species A's initial value replaced
    $py - "$2" > "$1.yaml" <<'PY'
import sys
text = open("case.yaml").read()
print(text.replace("initial: 0.0", "initial: \"%s\"" % eval(sys.argv[1]), 1))
PY
}
gen parens "'('*40000 + 'x' + ')'*40000"
expect "40,000 nested parentheses" 2 "nests deeper than 64 levels" "$rdsph" run parens.yaml -o out.h5
expect "40,000 nested parentheses through --set" 2 "nests deeper than 64 levels" "$rdsph" run case.yaml -o out.h5 --set "species.A.initial=\"$($py -c "print('('*20000 + 'x' + ')'*20000)")\""
gen sum "'+'.join(['x']*300000)"
expect "a 300,000-term sum" 2 "more than 2000 operations" "$rdsph" run sum.yaml -o out.h5
gen neg "'-'*1000000 + 'x'"
expect "10^6 unary minuses" 2 "nests deeper than 64 levels" "$rdsph" run neg.yaml -o out.h5
gen pow "'x' + '^x'*100000"
expect "a 10^5-long ^ chain" 2 "nests deeper than 64 levels" "$rdsph" run pow.yaml -o out.h5
# missing pieces
expect "a boundary given as {}" 2 "needs 'fixed: {SPECIES: C}'" "$rdsph" run case.yaml -o out.h5 --set "domain.boundaries={x+: {}}"
expect "an image file given as a list" 2 "image 'file' (a path) must be a value" "$rdsph" run case.yaml -o out.h5 --set "geometry=[{shape: image, file: [x], dims: [4, 4], phase: solid}]"
$py -c "
import h5py, numpy as np
with h5py.File('img.h5', 'w') as f:
    f.create_dataset('labels', data=np.zeros((4, 4), 'u1'))
    f.create_dataset('huge', shape=(2**31, 2**30), dtype='u1', chunks=(64, 64))
    f.create_dataset('empty', shape=(0, 4), dtype='u1')
"
expect "an image dataset given as a mapping" 2 "image 'dataset' (a path inside the file) must be a value" "$rdsph" run case.yaml -o out.h5 --set "geometry=[{shape: image, format: hdf5, file: $tmp/img.h5, dataset: {a: 1}, phase: solid}]"
expect "an HDF5 image of 2^31 x 2^30 voxels" 2 "each axis must have 1 to 100000" "$rdsph" run case.yaml -o out.h5 --set "geometry=[{shape: image, format: hdf5, file: $tmp/img.h5, dataset: huge, phase: solid}]"
expect "an empty HDF5 image" 2 "0 voxels along its axis" "$rdsph" run case.yaml -o out.h5 --set "geometry=[{shape: image, format: hdf5, file: $tmp/img.h5, dataset: empty, phase: solid}]"
# a large image: progress while it is read, and bounded by the memory there is
$py -c "open('big.raw', 'wb').write(bytes(200 * 200 * 200))"
cat > big.yaml <<YAML
dimension: 3
dx: 0.1
domain: {min: [0, 0, 0], max: [1, 1, 1]}
phases: [gas, solid]
geometry: [{shape: image, file: big.raw, dims: [200, 200, 200], phase: solid}]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
time: {end: 0.001}
YAML
msg=$(RDSPH_PROGRESS_AFTER=0 "$rdsph" run big.yaml --dry-run 2>&1 >/dev/null); rc=$?
case "$msg" in *"reading image 'big.raw': 100% of 8000000 voxels"*) r=0 ;; *) r=1; echo "# $msg" | head -3 ;; esac
[ $rc -eq 0 ] || r=1
ok $r "a large image's read shows its progress (exit $rc)"
expect "an image larger than the memory a job may use (RDSPH_MEMORY=4M)" 2 "has 8000000 voxels: they need" env RDSPH_MEMORY=4M "$rdsph" run big.yaml -o out.h5
# out of memory past the guard (a 64M-particle box under a 600 MB address
# space): its own exit code, 5, and no output; not under AddressSanitizer,
# whose shadow memory needs the address space
if grep -q __asan_init "$rdsph" 2>/dev/null || ldd "$rdsph" 2>/dev/null | grep -q libasan; then
    n=$((n+1)); echo "ok $n # SKIP AddressSanitizer build: ulimit -v would stop the sanitizer itself"
else
    cat > oom.yaml <<YAML
dimension: 3
dx: 0.005
domain: {min: [0, 0, 0], max: [2, 2, 2]}
phases: [gas]
species: [{name: A, diffusivity: {gas: 1}, initial: 1}]
time: {end: 1e-6}
YAML
    expect "out of memory in set-up (ulimit -v 600000)" 5 "error: out of memory for" sh -c "ulimit -v 600000 && exec '$rdsph' run oom.yaml -o out.h5"
fi
mkfifo pipe.raw pipe.yaml
expect "a named pipe as the case file" 2 "not a regular file" "$rdsph" run pipe.yaml -o out.h5
expect "a missing case file says why" 2 "nothere.yaml: No such file or directory" "$rdsph" run nothere.yaml -o out.h5
expect "a named pipe as an image" 2 "is not a regular file" "$rdsph" run case.yaml -o out.h5 --set "geometry=[{shape: image, file: $tmp/pipe.raw, dims: [4, 4], phase: solid}]"
# time and output bounds
expect "time.end = 1e300" 2 "at most 1e+09 are allowed" "$rdsph" run case.yaml -o out.h5 --set time.end=1e300
expect "time.dt = 1e-300" 2 "at most 1e+09 are allowed" "$rdsph" run case.yaml -o out.h5 --set time.dt=1e-300
expect "time.safety = 1e-300" 2 "at most 1e+09 are allowed" "$rdsph" run case.yaml -o out.h5 --set time.safety=1e-300
expect "output.every = 1e-4" 2 "at most 4094 are allowed" "$rdsph" run case.yaml -o out.h5 --set "output={every: 1e-4}"
# initial values
for v in '"1/0"' '"sqrt(x-100)"' '"exp(1000)"' '-1'; do
    expect "initial value $v" 2 "the initial concentration of species 'A' is" "$rdsph" run case.yaml -o out.h5 --set "species.A.initial=$v"
done
expect "a species named A/B" 2 "species name 'A/B' is not a valid name" "$rdsph" run case.yaml -o out.h5 --set "species=[{name: A/B, diffusivity: {gas: 1}, initial: 1}]"
# outputs never replace inputs
before=$(cksum < case.yaml)
expect "-o the case file" 2 "would replace the case file" "$rdsph" run case.yaml -o case.yaml
# outputs that cannot be created say why, before anything is written
mkdir -p adir.h5
expect "-o a directory" 1 "cannot create the output file: it is a directory" "$rdsph" run case.yaml -o adir.h5
expect "-o into a missing directory" 1 "cannot create the output file: the directory does not exist" "$rdsph" run case.yaml -o nodir/out.h5
long=$(printf 'a%.0s' $(seq 1 250))
expect "-o a 250-character name" 2 "the output file name is too long" "$rdsph" run case.yaml -o "$long.h5"
[ ! -e "$long.h5" ]; ok $? "the 250-character name created no file"
[ "$(cksum < case.yaml)" = "$before" ]; ok $? "the case file is unchanged"
printf '\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\1' > img.raw
sed 's|^geometry:|geometry:\n  - {shape: image, file: img.raw, dims: [4, 4], phase: solid}|' case.yaml > withimg.yaml
before=$(cksum < img.raw)
expect "-o the voxel image" 2 "would replace a voxel image of the case" "$rdsph" run withimg.yaml -o img.raw
[ "$(cksum < img.raw)" = "$before" ]; ok $? "the image is unchanged"
expect "output.file empty" 2 "'file' is empty" "$rdsph" run case.yaml --set 'output.file=""'
expect "an output in a missing directory" 1 "the directory does not exist" "$rdsph" run case.yaml -o "$tmp/none/out.h5"
$py -c "
import h5py
h5py.File('plain.h5', 'w').create_dataset('x', data=[1.0])
"
expect "series of an HDF5 file that is not an rdsph output" 2 "not an rdsph output" "$rdsph" series plain.h5
# a misspelled model name lists plugin files without loading them: a
# library's constructor must not run
mkdir -p evil
printf '#include <stdio.h>\n__attribute__((constructor)) static void c(void) { FILE *f = fopen("%s/ran", "w"); if (f) fclose(f); }\n' "$tmp" > evil/evil.c
cc -shared -fPIC -o evil/evil.so evil/evil.c 2>/dev/null
msg=$(RDSPH_PLUGIN_PATH="$tmp/evil" "$rdsph" check-plugin evl 2>&1)
[ ! -e ran ] && has "$msg" "no reaction model 'evl' (did you mean 'evil'?)"
ok $? "a misspelled model name suggests from file names and runs no library's code"
tap_done
