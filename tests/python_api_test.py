"""python_api_test.py CASES PLUGINS — the rdsph Python package over the C
API (tools/python/rdsph/api.py), run by Debian's /usr/bin/python3: cases
with overrides, fields as views of rdsph's arrays, errors with their
positions, a NumPy reaction model through the conformance battery and
against the exact solution and the C plugin of the same chemistry,
write and restart continuing bitwise, a sweep of ten rate constants on
one geometry built once, compare and converge from Python.  TAP output."""
import math
import os
import sys
import tempfile

if os.environ.get("RDSPH_TEST_BUILD") == "sanitized":
    print("1..0 # SKIP Python cannot load a sanitizer build's library (tests/unit_api.c runs the "
          "API there)")
    sys.exit(0)
try:
    import numpy as np

    import rdsph
    from rdsph import api as R
except ImportError as e:  # numpy or h5py missing: tools/setup installs them
    print("1..0 # SKIP %s" % e)
    sys.exit(0)

cases, plugins = sys.argv[1], sys.argv[2]
n = fail = 0
_results = []  # the results, printed after the plan (the plan first, as every rdsph test)


def ok(cond, what, detail=""):
    global n, fail
    n += 1
    _results.append("%s %d - %s" % ("ok" if cond else "not ok", n, what))
    if not cond:
        fail += 1
        for line in str(detail).splitlines()[:10]:
            _results.append("# " + line)


def done(code):
    """the plan, then every result; a test that stops early (an exception)
    prints what it has and fails"""
    print("1..%d" % n)
    print("\n".join(_results))
    sys.exit(code)


def excepthook(kind, value, tb):
    import traceback
    _results.extend("# " + l for l in "".join(traceback.format_exception(kind, value, tb)).splitlines())
    ok(False, "the test ran to its end")
    done(1)


sys.excepthook = excepthook


os.chdir(tempfile.mkdtemp(prefix="rdsph-py-"))
ctx = R.Context(plugin_path=plugins)
annulus = os.path.join(cases, "annulus-robin.yaml")
case = R.Case.load(annulus, context=ctx, time__end=0.2, output__times=[0.1, 0.2],
                   output__reference=None)
ok(case.species == ["A"] and case.phases == ["gas", "solid"] and case.interfaces == ["wall"]
   and case.end_time == 0.2 and case.output_times == [0.1, 0.2],
   "Case.load with overrides (time__end is time.end)", (case.species, case.output_times))
sim = R.Simulation(case)
C = sim.C("A")
ok(C.shape == (90, 90) and not C.flags.owndata, "sim.C is a view of rdsph's field, interior only",
   (C.shape, C.flags.owndata))
info = sim.plan_info()
ok(info["particles"] == 8100 and info["dt"] > 0 and "bulk" in info["dt_limit"],
   "plan_info: particles, dt and what sets it", info)
ok("plan: 2D, 90 x 90 particles (8100)" in sim.plan(), "plan() is the plan rdsph prints")
idx, area = sim.band("wall")
# measured 6.27992 (-0.05 %)
ok(abs(area.sum() / (2 * math.pi) - 1) < 2e-3, "the band's area is the circle's (%.5f)" % area.sum())
sim.advance(0.1)
mb = sim.mass_balance("A")
ok(sim.time == 0.1 and mb["error"] < 1e-13 and mb["inflow"] > 0,
   "advance(0.1): the balance holds (%.1e)" % mb["error"], mb)
try:
    sim.advance(0.05)
    ok(False, "advancing backwards raises")
except R.Error as e:
    ok(e.code == 2 and "before the simulation's time" in str(e), "advancing backwards raises "
       "rdsph.Error, code 2", e)
try:
    R.Case.load(annulus, context=ctx, dx=-1)
    ok(False, "a bad override raises")
except R.Error as e:
    ok(e.code == 2 and str(e).startswith("--set dx=-1:1:4: error: 'dx' must be a number > 0"),
       "a bad override raises rdsph.Error with its position", e)
# write into the view: rdsph sees it; a NaN is refused by refresh
xs, ys = sim.positions()
j, i = np.unravel_index(np.argmin(abs(np.hypot(xs, ys) - 1.5)), xs.shape)  # in the annulus
C = sim.C("A")  # again: after an advance the field may live in the other buffer
keep = C[j, i]
C[j, i] = float("nan")
try:
    sim.refresh()
    ok(False, "a NaN written into the view is refused")
except R.Error as e:
    ok("species 'A' is nan at particle" in str(e),
       "a NaN written into the view is refused by refresh, naming A and the particle", e)
C[j, i] = keep
sim.refresh()
# write and restart: the continued run is bitwise the straight one
sim.write("run.h5")
sim.close()
sim2 = R.Simulation(case)
sim2.restart("run.h5")
sim.advance(0.2)
sim2.advance(0.2)
ok(sim2.time == 0.2 and np.array_equal(sim.C("A"), sim2.C("A"))
   and np.array_equal(sim.m("wall", "A"), sim2.m("wall", "A")),
   "write, restart, advance: bitwise equal to the straight run")
out = rdsph.read("run.h5")
ok(len(out.times) == 1 and abs(out.times[0] - 0.1) < 1e-12, "the output reads back (rdsph.read)",
   out.times)
del sim, sim2


# a NumPy model: r = -k C, block-vectorised
def rates(p, C, G, J, R_):
    R_[0] = -p[0] * C[0]


def jacobian(p, C, G, dJdC, dJdG, dRdC, dRdG):
    dRdC[0, 0] = -p[0]


decay = R.Model("py_decay", kind="bulk", slots=[("a", "C")], params=[("k", 1.0, 0, math.inf)],
                coupling_r=[[1, 0]], sinks=[1], rates=rates, jacobian=jacobian)
ctx.register(decay)
rep = ctx.check("py_decay")
ok(rep.get("pass") is True and len(rep.get("checks", [])) >= 8,
   "the conformance battery passes the NumPy model (%d checks)" % len(rep.get("checks", [])), rep)


def wrong(p, C, G, dJdC, dJdG, dRdC, dRdG):
    dRdC[0, 0] = -2 * p[0]


bad = R.Model("py_wrong", kind="bulk", slots=[("a", "C")], params=[("k", 1.0, 0, math.inf)],
              coupling_r=[[1, 0]], sinks=[1], rates=rates, jacobian=wrong)
rep = ctx.check(bad)
failed = [c["check"] for c in rep.get("checks", []) if not c.get("pass")]
ok(rep.get("pass") is False and "jacobian-R" in failed,
   "... and fails one whose Jacobian is wrong (%s)" % ", ".join(failed), rep)
box = """dimension: 2
dx: 0.02
domain: {min: [0, 0], max: [1, 0.2]}
phases: [gas]
species: [{name: A, diffusivity: {gas: 0.1}, initial: "1 + 0.5 * cos(pi * x)"}]
reactions: [{name: r, phase: gas, model: MODEL, slots: {a: A}, parameters: {k: 2}}]
time: {end: 0.5}
"""
py = R.Simulation(R.Case.from_string(box.replace("MODEL", "py_decay"), context=ctx))
cc = R.Simulation(R.Case.from_string(box.replace("MODEL", "first_order"), context=ctx))
py.advance(0.5)
cc.advance(0.5)
x, y = py.positions()
exact = math.exp(-1.0) * (1 + 0.5 * np.cos(np.pi * x) * math.exp(-0.1 * math.pi ** 2 * 0.5))
err = abs(py.C("A") - exact).max()
# measured 2.5e-5 and 2.8e-14
ok(err < 1e-4 and py.mass_balance("A")["error"] < 1e-13,
   "the NumPy model's run against the exact solution: %.2e" % err)
diff = abs(py.C("A") - cc.C("A")).max()
ok(diff <= 1e-14, "... and the C plugin first_order's run: %.1e apart" % diff)
# a sweep on one geometry built once
sweep = R.Context(plugin_path=plugins, share_geometry=True)
uptake = []
for K in np.linspace(0.2, 2.0, 10):
    s = R.Simulation(R.Case.load(annulus, context=sweep, time__end=0.2, output__times=[0.2],
                                 output__reference=None,
                                 interfaces__wall__parameters__K=float(K)))
    s.advance(0.2)
    uptake.append(-s.mass_balance("A")["surface"])
ok(sweep.geometry_builds == 1 and all(np.diff(uptake) > 0),
   "a sweep of ten K: one geometry built (%d), uptake rising with K" % sweep.geometry_builds,
   uptake)
# compare and converge from Python
rows = R.compare(annulus, out="cmp", variants={"slow": {"interfaces.wall.parameters.K": 0.5},
                                             "fast": {"interfaces.wall.parameters.K": 2.0}},
                 time__end=0.2, output__times=[0.2], output__reference=None)
names = [r["variant"] for r in rows]
ok("slow" in names and "fast" in names, "compare from Python: summary rows %s" % names, rows)
import signal

try:
    os.kill(os.getpid(), signal.SIGINT)
    import time as _t
    _t.sleep(0.1)
    ok(False, "after compare, Ctrl-C is Python's again")
except KeyboardInterrupt:
    ok(True, "after compare, Ctrl-C is Python's again (KeyboardInterrupt)")
rows2 = R.compare(annulus, out="cmp2", variants={"one": {"interfaces.wall.parameters.K": 1.0}},
                  time__end=0.1, output__times=[0.1], output__reference=None)
ok(len(rows2) >= 1, "... and a second compare runs (no interrupt left over)")
rows = R.converge(os.path.join(cases, "annulus-robin.yaml"), out="cv", levels=3,
                  fields=["C:A"], time__end=0.1, output__times=[0.1])
ok(len(rows) >= 3 and all("observed_order" in r for r in rows),
   "converge from Python: %d rows with observed orders" % len(rows), rows[:3])
# views keep their simulation alive; a model registered again leaves the
# simulations built with the first registration working
import gc

view = R.Simulation(R.Case.load(annulus, context=ctx, output__reference=None)).C("A")
gc.collect()
junk = [np.ones(10 ** 6) for _ in range(5)]
ok(view.sum() == 3076.0 and np.isfinite(view).all(),
   "a field's view outlives the Simulation object it came from (sum %.1f)" % view.sum())
del view, junk
py2 = R.Simulation(R.Case.from_string(box.replace("MODEL", "py_decay"), context=ctx))
py2.advance(0.1)
ctx.register(R.Model("py_decay", kind="bulk", slots=[("a", "C")], params=[("k", 1.0, 0, math.inf)],
                     coupling_r=[[1, 0]], sinks=[1], rates=rates, jacobian=jacobian))
gc.collect()
py2.advance(0.2)
ok(abs(py2.mass_balance("A")["error"]) < 1e-13, "a model registered again: the earlier "
   "simulation still runs on its first registration")
for bad_t in (float("inf"), 1e300, float("nan")):
    try:
        py2.advance(bad_t)
        ok(False, "advance(%g) is refused" % bad_t)
    except R.Error as e:
        ok(e.code == 2 and "a finite time within 1e+09 steps" in str(e), "advance(%g) is refused "
           "at once" % bad_t, e)
# Ctrl-C during a long advance: KeyboardInterrupt between two steps, and
# advancing again ends where the straight run does, bitwise
import signal
import threading

fine = R.Case.load(annulus, context=ctx, dx=0.0125, time__end=1.0, output__times=[1.0],
                   output__reference=None)
straight = R.Simulation(fine)
straight.advance(1.0)
cut = R.Simulation(fine)
threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
stopped = None
try:
    cut.advance(1.0)
except KeyboardInterrupt:
    stopped = cut.time
cut.advance(1.0)
ok(stopped is not None and 0 < stopped < 1.0 and np.array_equal(cut.C("A"), straight.C("A")),
   "Ctrl-C stops an advance between steps (at t = %s); advancing again ends bitwise on the "
   "straight run" % stopped)
# a refused restart leaves the simulation as it was; its lock is released
fresh = R.Simulation(case)
before = fresh.C("A").copy()
try:
    fresh.restart("nothere.h5")
except R.Error:
    pass
ok(fresh.time == 0 and np.array_equal(fresh.C("A"), before), "a refused restart changes nothing")
fresh.write("after.h5")
fresh.close()
ok(os.path.exists("after.h5") and not os.path.exists("nothere.h5.lock"),
   "... and leaves no lock behind (a write follows)")
# one geometry per image content, not per file name
for d, fill in (("a", 1), ("b", 0)):
    os.makedirs(d, exist_ok=True)
    np.full((20, 20), fill, np.uint8).tofile(os.path.join(d, "img.raw"))
    with open(os.path.join(d, "w.yaml"), "w") as f:
        f.write("dimension: 2\ndx: 0.05\ndomain: {min: [0, 0], max: [1, 1]}\n"
                "phases: [gas, solid]\n"
                "geometry: [{shape: image, file: img.raw, dims: [20, 20], phase: solid}]\n"
                "species: [{name: A, diffusivity: {gas: 1}, initial: 1}]\ntime: {end: 0.01}\n")
sh = R.Context(share_geometry=True)
na = int((R.Simulation(R.Case.load("a/w.yaml", context=sh)).phases == 1).sum())
nb = int((R.Simulation(R.Case.load("b/w.yaml", context=sh)).phases == 1).sum())
ok(na == 400 and nb == 0 and sh.geometry_builds == 2,
   "two images of one name in two directories: two geometries (%d and %d solid)" % (na, nb))
# what a careless user passes: overrides quoted as YAML (a '#' in a string,
# NumPy arrays and scalars), read-only views, refresh taking an edit as a
# source, the command's own message in compare's error, unknown species
c2 = R.Case.load(annulus, context=ctx, description="run #3: of the sweep",
                 output__times=np.array([0.5, 1.0]), time__end=np.float64(1.0),
                 output__reference=None)
ok("run #3: of the sweep" in c2.resolved and c2.output_times == [0.5, 1.0],
   "overrides: a string with '#' and ':', a NumPy array and scalar, written as YAML")
s2 = R.Simulation(c2)
gv = s2.G("wall", "A")
bi, ba = s2.band("wall")
ok(not gv.flags.writeable and not bi.flags.writeable and not ba.flags.writeable,
   "Gamma and the band's indices and areas are read-only views")
cc2 = s2.C("A")
cc2[xs.shape[0] // 2, 5] += 1.0
s2.refresh()
s2.advance(0.05)
ok(s2.mass_balance("A")["error"] < 1e-13, "refresh takes an edit of C as a source: the balance "
   "holds after it (%.1e)" % s2.mass_balance("A")["error"])
try:
    s2.volumes("B")
    ok(False, "volumes of an unknown species raises")
except R.Error as e:
    ok("no species 'B'" in str(e), "volumes of an unknown species raises, naming it", e)
try:
    R.compare(annulus, out="cmpbad", variants={"bad": {"dx": -1}})
    ok(False, "a bad compare raises")
except R.Error as e:
    ok("'dx' must be a number > 0" in str(e), "a bad compare raises with the command's message",
       e)
# the sweep of docs/python.md, as written there, from the source tree
root = os.path.dirname(cases)
doc = open(os.path.join(root, "docs", "python.md")).read()
block = doc.split("<!-- sweep:", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
cwd = os.getcwd()
os.chdir(root)
import contextlib
import io

buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    exec(compile(block, "docs/python.md", "exec"), {})
os.chdir(cwd)
lines = buf.getvalue().splitlines()
gains = [float(l.split()[6]) for l in lines if l.startswith("K =")]
bals = [float(l.split()[-1]) for l in lines if l.startswith("K =")]
# measured: 4.39061 ... 5.27207, balances <= 6e-16
ok(len(gains) == 10 and abs(gains[0] - 4.39061) < 1e-4 and abs(gains[-1] - 5.27207) < 1e-4
   and max(bals) < 2e-15 and lines[-1] == "geometries built: 1",
   "docs/python.md's sweep runs as printed there", "\n".join(lines))
done(1 if fail else 0)
