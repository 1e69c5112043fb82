#!/bin/sh
# hostile_outputs_test.sh RDSPH CASES — outputs that rdsph run does not
# write: every reader (rdsph plot, rdsph profile, rdsph series and the
# Python reader rdsph.read) refuses each with exit 2 and one line on stderr
# naming the file, never a traceback, a signal or a hang.  The files are
# made here from a real output (annulus-robin, t = 0, 0.1, 0.2) mutated
# with h5py: fields shorter than the particle count or of another shape or
# type, NaN and Inf in the positions, areas and volumes, a phase index of
# 200, dx 0, negative, NaN or too small for the positions, numbers stored
# as text and text as numbers, 1000 species names without their tables, a
# species name with a newline, missing groups, datasets and attributes, a
# damaged compressed chunk, a truncated file, an empty one, a text file,
# an HDF5 file of something else, a directory, a FIFO.  A command that does
# not read the damaged part is not asked.  What is data and not damage is
# read: NaN in a field (drawn red, left out of the profile, NaN in the
# series), an output cut by a crash (left out), 40 species (plot draws the
# first 16 fields and says so).  TAP output.
set -u
rdsph=$1 cases=$2
. "$(dirname "$0")/tap.sh"
tap_plan 219
# the scratch directory is the working directory: make the paths absolute
case $rdsph in /*) ;; */*) rdsph=$PWD/$rdsph ;; esac
case $cases in /*) ;; *) cases=$PWD/$cases ;; esac
# the reader: the source tree's, beside the cases; else the installed one
pyd=$cases/../tools/python
[ -d "$pyd" ] || pyd=$(dirname "$rdsph")/../share/rdsph/python
tap_tmp hostile-outputs
py=${RDSPH_PYTHON:-/usr/bin/python3}
if ! "$py" -c 'import numpy, h5py, matplotlib' 2>/dev/null; then
    tap_skip_rest "$py has no numpy/h5py/matplotlib (tools/setup installs them)"
    tap_done; exit
fi
# a guard against a reader that hangs, not a timing test: the readers run
# side by side, and under a sanitizer on a busy host the 80-field picture
# took over 60 s (a CI run with the suite running beside it)
to=""
command -v timeout >/dev/null 2>&1 && to="timeout 300"

"$rdsph" run "$cases/annulus-robin.yaml" --set time.end=0.2 --set "output.times=[0.1, 0.2]" \
    -o base.h5 --quiet >/dev/null 2>&1
ok $? "the base output: annulus-robin to t = 0.2"

# the Python reader as a program uses it: read, every field, one exception
# type for a malformed file.  read.py TAG FILE ...: each FILE in a process
# of its own (forked: numpy and h5py imported once), its stdout, stderr
# and exit status in TAG.out, .err, .rc
cat > read.py <<'PY'
import os, sys
import rdsph


def check(path):
    try:
        out = rdsph.read(path)
        for sp in out.species:
            for table in (out.C, out.G, out.m):
                if sp in table:
                    table[sp]
            out.soluble(sp)
        for k in range(len(out.times)):
            out.attrs(k)
    except rdsph.OutputError as e:
        print(e, file=sys.stderr)
        return 2
    print(f"{len(out.species)} species, {len(out.times)} outputs")
    return 0


args = sys.argv[1:]
for tag, path in zip(args[::2], args[1::2]):
    pid = os.fork()
    if pid == 0:
        fd = [os.open(f"{tag}.{x}", os.O_WRONLY | os.O_CREAT | os.O_TRUNC) for x in ("out", "err")]
        os.dup2(fd[0], 1)
        os.dup2(fd[1], 2)
        code = 1
        try:
            code = check(path)
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    status = os.waitpid(pid, 0)[1]
    with open(f"{tag}.rc", "w") as f:
        f.write(f"{os.waitstatus_to_exitcode(status) % 256}\n")
PY

# the hostile files, each a copy of base.h5 changed in one way
cat > gen.py <<'PY'
import os, shutil, sys
import h5py, numpy as np
base = "base.h5"
with h5py.File(base, "r") as f0:
    N = len(f0["particles/phase"])
    L = "steps/" + sorted(f0["steps"])[-1]
def ds(f, p, data):
    del f[p]
    f.create_dataset(p, data=data)
def short(p):
    return lambda f: ds(f, p, f[p][:-7])
def put(p, i, v):
    def go(f):
        a = f[p][:]
        a.reshape(-1)[i] = v
        ds(f, p, a)
    return go
def attr(k, v, where="/"):
    def go(f):
        f[where].attrs[k] = v
    return go
def delete(p):
    def go(f):
        del f[p]
    return go
def delattr_(k):
    def go(f):
        del f.attrs[k]
    return go
cases = {
    "short-C": short(f"{L}/C/A"),
    "short-G": short(f"{L}/G/A"),
    "short-m": short(f"{L}/m/A"),
    "short-area": short("particles/surface_area/A"),
    "short-volume": short("particles/volume/A"),
    "short-phase": short("particles/phase"),
    "short-position": lambda f: ds(f, "particles/position", f["particles/position"][:, :2]),
    "short-soluble": lambda f: ds(f, "species/A/soluble", np.array([1], np.uint8)),
    "C-two-columns": lambda f: ds(f, f"{L}/C/A", np.stack([f[f"{L}/C/A"][:]] * 2, axis=1)),
    "C-text": lambda f: ds(f, f"{L}/C/A", np.array([b"x"] * N)),
    "C-group": lambda f: (delete(f"{L}/C/A")(f), f.create_group(f"{L}/C/A")),
    "nan-position": put("particles/position", 5, np.nan),
    "inf-position": put("particles/position", 3 * 40 + 1, np.inf),
    "nan-area": put("particles/surface_area/A", 0, np.nan),
    "nan-volume": put("particles/volume/A", 0, np.nan),
    "phase-200": put("particles/phase", 3, 200),
    "dx-0": attr("dx", 0.0),
    "dx-negative": attr("dx", -0.05),
    "dx-nan": attr("dx", np.nan),
    "dx-tiny": attr("dx", 1e-12),
    "dx-text": attr("dx", np.bytes_(b"0.05")),
    "dx-list": attr("dx", np.array([0.05, 0.05])),
    "dimension-text": attr("dimension", np.bytes_(b"2")),
    "dimension-5": attr("dimension", 5),
    "n-wrong": attr("n", np.array([90, 91, 1], np.int32)),
    "time-text": attr("time", np.bytes_(b"0.1"), L),
    "time-nan": attr("time", np.nan, L),
    "species-numbers": attr("species", np.array([1, 2])),
    "phases-numbers": attr("phases", np.array([0.5, 1.5])),
    "axis-number": attr("natural_axis", 3),
    "axis-unknown": attr("natural_axis", np.bytes_(b"w")),
    "species-1000": attr("species", np.array([f"S{i}".encode() for i in range(1000)])),
    "species-newline": attr("species", np.array([b"A\nrdsph: fine"])),
    "species-twice": attr("species", np.array([b"A", b"A"])),
    "steps-stray": lambda f: f.create_group("steps/extra"),
    "no-position": delete("particles/position"),
    "no-phase": delete("particles/phase"),
    "no-particles": delete("particles"),
    "no-steps": delete("steps"),
    "no-species-group": delete("species"),
    "no-C-mid": delete("steps/000001/C/A"),
    "no-dx": delattr_("dx"),
    "no-dimension": delattr_("dimension"),
    "no-species": delattr_("species"),
}
for name, go in cases.items():
    shutil.copy(base, name + ".h5")
    with h5py.File(name + ".h5", "r+") as f:
        go(f)
with h5py.File("not-rdsph.h5", "w") as f:
    f["data"] = np.arange(10.0)
raw = open(base, "rb").read()
open("truncated.h5", "wb").write(raw[: len(raw) // 2])
open("empty.h5", "wb").close()
open("text.h5", "w").write("dimension: 2\n")
os.mkdir("directory.h5")
# a damaged compressed chunk: the field's bytes overwritten in place
with h5py.File(base, "r") as f:
    info = f[f"{L}/C/A"].id.get_chunk_info(0)
b = bytearray(raw)
b[info.byte_offset + 16: info.byte_offset + info.size] = b"\xa5" * (info.size - 16)
open("damaged-chunk.h5", "wb").write(bytes(b))
# data, not damage: NaN in a field, an output cut by a crash, 40 species
shutil.copy(base, "nan-C.h5")
with h5py.File("nan-C.h5", "r+") as f:
    a = f[f"{L}/C/A"][:]
    a[::50] = np.nan
    ds(f, f"{L}/C/A", a)
shutil.copy(base, "cut.h5")
with h5py.File("cut.h5", "r+") as f:
    del f[L].attrs["complete"]
    del f[f"{L}/C/A"]
shutil.copy(base, "species-40.h5")
with h5py.File("species-40.h5", "r+") as f:
    names = ["A"] + [f"S{i}" for i in range(1, 40)]
    f.attrs["species"] = np.array([s.encode() for s in names])
    for s in names[1:]:
        for p in ("species/A", "particles/surface_area/A", "particles/volume/A"):
            f.copy(p, p[:-1] + s)
        for k in f["steps"]:
            for kind in "CGm":
                f.copy(f"steps/{k}/{kind}/A", f"steps/{k}/{kind}/{s}")
PY
"$py" gen.py && [ -s short-C.h5 ] && [ -s species-40.h5 ]
ok $? "the hostile outputs made from it"
mkfifo fifo.h5 2>/dev/null

# start CMD FILE [FIELD [TIME]]: one reader on FILE, in the background;
# its stdout, stderr and exit status in r$jobs.out, .err, .rc.  collect
# runs the reads (one read.py) and waits for the rest
jobs=0 pids="" reads=""
start() {
    jobs=$((jobs+1))
    t=r$jobs
    if [ "$1" = read ]; then
        reads="$reads $t $2"
        return
    fi
    (
        case $1 in
        plot) $to "$rdsph" plot "$2" -o $t.png ;;
        profile) $to "$rdsph" profile "$2" --field "${3:-C:A}" ${4:+--time "$4"} ;;
        series) $to "$rdsph" series "$2" --outputs ;; # the per-output rows read every field
        esac >$t.out 2>$t.err
        echo $? >$t.rc
    ) &
    pids="$pids $!"
}
collect() {
    # shellcheck disable=SC2086
    [ -z "$reads" ] || PYTHONPATH=$pyd $to "$py" read.py $reads
    # shellcheck disable=SC2086
    wait $pids
    pids="" reads=""
}
# result K: job K's exit status in rc, its stdout and stderr files in out, err
result() {
    rc=$(cat r$1.rc 2>/dev/null || echo 255) out=r$1.out err=r$1.err
}

for c in plot profile series read; do start $c base.h5; done
collect
for k in 1 2 3 4; do
    result $k
    [ $rc -eq 0 ] && [ ! -s $err ]
    ok $? "$(echo "plot profile series read" | cut -d' ' -f$k) reads the base output (exit $rc)"
done
# data, not damage (nan-C, cut, species-40): started now, checked last
good_first=$((jobs+1))
for f in nan-C cut species-40; do
    for c in plot profile series read; do
        if [ $f = species-40 ] && [ $c = profile ]; then start profile $f.h5 C:S39; else start $c $f.h5; fi
    done
done
good_pids=$pids good_reads=$reads
pids="" reads=""

# NAME|COMMANDS|PROFILE FIELD|PROFILE TIME|WHAT: each of the commands refuses
# NAME.h5 with exit 2 and one line naming it, no traceback
cat > table.txt <<'EOF'
short-C|plot profile series read|C:A||a C field 7 values short
short-G|plot profile read|G:A||a G field 7 values short
short-m|series read|||an m field 7 values short
short-area|plot profile series read|G:A||surface areas 7 values short
short-volume|plot profile series read|||cut-cell volumes 7 values short
short-phase|plot profile series read|||phases 7 values short
short-position|plot profile series read|||positions of 2 columns
short-soluble|plot profile series read|||one solubility for two phases
C-two-columns|plot profile series read|||a C field of N x 2
C-text|plot profile series read|||a C field of text
C-group|plot profile series read|||a C field that is a group
nan-position|plot profile series read|||NaN in the positions
inf-position|plot profile series read|||Inf in the positions
nan-area|plot profile series read|||NaN in the surface areas
nan-volume|plot profile series read|||NaN in the cut-cell volumes
phase-200|plot profile series read|||a phase index of 200 with 2 phases
dx-0|plot profile series read|||dx = 0
dx-negative|plot profile series read|||dx = -0.05
dx-nan|plot profile series read|||dx = NaN
dx-tiny|plot profile series read|||dx = 1e-12, far below the positions' spacing
dx-text|plot profile series read|||dx stored as text
dx-list|plot profile series read|||dx stored as two numbers
dimension-text|plot profile series read|||dimension stored as text
dimension-5|plot profile series read|||dimension 5
n-wrong|plot profile series read|||n not the particle count
time-text|plot profile series read|||an output's time stored as text
time-nan|plot profile series read|||an output's time NaN
species-numbers|plot profile series read|||species stored as numbers
phases-numbers|plot profile series read|||phases stored as numbers
axis-number|plot profile series read|||natural_axis stored as a number
axis-unknown|plot profile series read|||natural_axis 'w'
species-1000|plot profile series read|||1000 species names, no tables for them
species-newline|plot profile series read|||a species name with a newline
species-twice|plot profile series read|||a species named twice
steps-stray|plot profile series read|||a group in steps that is not an output
no-position|plot profile series read|||no particles/position
no-phase|plot profile series read|||no particles/phase
no-particles|plot profile series read|||no particles group
no-steps|plot profile series read|||no steps group
no-species-group|plot profile series read|||no species group
no-C-mid|plot profile series read|C:A|0.1|output 1 without the C field the others have
no-dx|plot profile series read|||no dx attribute
no-dimension|plot profile series read|||no dimension attribute
no-species|plot profile series read|||no species attribute
damaged-chunk|plot profile series read|||a damaged compressed chunk
truncated|plot profile series read|||the file cut to half its size
empty|plot profile series read|||an empty file
text|plot profile series read|||a text file
not-rdsph|plot profile series read|||an HDF5 file that is not an rdsph output
directory|plot profile series read|||a directory
fifo|plot profile series read|||a FIFO (reading it would block)
EOF
# six files at a time: their readers run together
rows=$(wc -l < table.txt) b=1
while [ $b -le $rows ]; do
    sed -n "$b,$((b + 5))p" table.txt > batch.txt
    k=$((jobs+1))
    while IFS='|' read -r name cmds field tm what; do
        for c in $cmds; do start "$c" "$name.h5" "$field" "$tm"; done
    done < batch.txt
    collect
    while IFS='|' read -r name cmds field tm what; do
        for c in $cmds; do
            # the exit status, the lines of stderr, whether one names the
            # file, whether one is a traceback (one awk: a few hundred checks)
            set -- $(awk -v f="$name.h5" 'FNR == NR { rc = $1; next } { l++ }
                index($0, f) { named = 1 } /Traceback/ { tb = 1 }
                END { print (rc == "" ? 255 : rc), l + 0, named + 0, tb + 0 }' r$k.rc r$k.err)
            good=1
            [ "$1" -eq 2 ] && [ "$2" -eq 1 ] && [ "$3" -eq 1 ] && [ "$4" -eq 0 ] && good=0
            ok $good "$what: $c refuses it (exit $1, $2 line)"
            lines=0
            while [ $lines -lt 3 ] && IFS= read -r line; do
                printf "# %s\n" "$line"
                lines=$((lines+1))
            done < r$k.err
            k=$((k+1))
        done
    done < batch.txt
    b=$((b + 6))
done

pids=$good_pids reads=$good_reads
collect
k=$good_first
result $k
[ $rc -eq 0 ] && [ -s r$k.png ] && has "$(cat $out)" "137 of 6836 particles are NaN or Inf"
ok $? "NaN in a C field: plot draws it, red, and says how many (exit $rc)"
result $((k+1))
[ $rc -eq 0 ] && has "$(cat $out)" "137 particles NaN or Inf, left out" && [ "$(grep -v '^#' $out | grep -ci nan)" -eq 0 ]
ok $? "NaN in a C field: profile leaves it out and says so (exit $rc)"
result $((k+2))
[ $rc -eq 0 ] && [ "$(tail -n 1 $out | cut -d, -f2)" = nan ]
ok $? "NaN in a C field: series sums it, NaN (exit $rc)"
result $((k+3))
[ $rc -eq 0 ] && has "$(cat $out)" "1 species, 3 outputs"
ok $? "NaN in a C field: rdsph.read returns it (exit $rc)"
k=$((k+4))
for c in plot profile series read; do
    result $k
    k=$((k+1))
    good=1
    [ $rc -eq 0 ] && [ ! -s $err ] && good=0
    [ $c = series ] && [ "$(wc -l < $out)" -ne 3 ] && good=1
    [ $c = read ] && ! has "$(cat $out)" "1 species, 2 outputs" && good=1
    ok $good "an output cut by a crash (no 'complete'): $c leaves it out (exit $rc)"
done
result $k
[ $rc -eq 0 ] && [ -s r$k.png ] && has "$(cat $out)" "has 80 fields; drawn: the first 16"
ok $? "40 species: plot draws the first 16 fields and says so (exit $rc)"
result $((k+1))
[ $rc -eq 0 ] && has "$(cat $out)" "r,C:S39"
ok $? "40 species: profile of the last (exit $rc)"
result $((k+2))
[ $rc -eq 0 ] && [ "$(head -n 1 $out | tr , '\n' | grep -c '^bulk:')" -eq 40 ]
ok $? "40 species: series has a column of each (exit $rc)"
result $((k+3))
[ $rc -eq 0 ] && has "$(cat $out)" "40 species, 3 outputs"
ok $? "40 species: rdsph.read (exit $rc)"
tap_done
