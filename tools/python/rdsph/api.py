"""rdsph from Python: cases, simulations and reaction models over the C
API of librdsph (ctypes; docs/python.md).

    import rdsph
    case = rdsph.Case.load("cases/annulus-robin.yaml", time__end=1.0,
                           output__times=[0.5, 1.0])
    sim = rdsph.Simulation(case)
    sim.advance(0.5)
    C = sim.C("A")              # interior particles, a view (no copy)
    sim.mass_balance("A")       # {'bulk': ..., 'error': ...}
    sim.write("run.h5")

Overrides are KEY=VALUE as for --set: keyword arguments with '__' for '.'
(time__end=1.0 is time.end=1.0), or a dict given as overrides=.
Reaction models written in NumPy (rdsph.Model) are registered in a
Context and found by their name in the cases loaded with it."""
import csv
import ctypes as C
import json
import math
import os

import numpy as np

from . import _lib
from ._lib import lib

__all__ = ["Error", "Context", "Case", "Simulation", "Model", "compare", "converge",
           "default_context"]


class Error(Exception):
    """A failure of librdsph: .code (2 bad input, 3 numerical, 5 out of
    memory, 1 other) and
    the message (FILE:LINE:COL: error: ... where the input has a position)."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


def _check(ctx, rc):
    if rc:
        e = lib.rdsph_context_error(ctx._h).contents
        raise Error(rc, e.message.decode("utf-8", "replace"))


def _value(v):
    """v as YAML flow text: numbers (NumPy's too) exactly, strings quoted,
    lists, tuples and arrays as lists, dicts as maps, None as null."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    elif isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join("%s: %s" % (json.dumps(str(k)), _value(x)) for k, x in v.items()) + "}"
    if v is None:
        return "null"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else (".nan" if v != v else ("-.inf" if v < 0 else ".inf"))
    if isinstance(v, int):
        return str(v)
    return json.dumps(str(v))  # a string: quoted (JSON strings are YAML)


def _overrides(overrides, kwargs):
    sets = []
    for k, v in (overrides or {}).items():
        sets.append("%s=%s" % (k, _value(v)))
    for k, v in kwargs.items():
        sets.append("%s=%s" % (k.replace("__", "."), _value(v)))
    arr = (C.c_char_p * max(1, len(sets)))(*[s.encode() for s in sets])
    return arr, len(sets)


class Context:
    """Settings (plugin path, threads, geometry sharing), registered
    models, the last error.  With share_geometry, simulations of cases with
    the same geometry borrow one lattice, geometry and set of bands, built
    once (a parameter sweep)."""

    def __init__(self, plugin_path=None, threads=0, share_geometry=False, cache_dir=None):
        self._h = lib.rdsph_context_new()
        if not self._h:
            raise MemoryError("rdsph_context_new")
        self._models = {}  # name -> the Model registered last
        self._kept = []  # every (Model, descriptor) ever registered: cases built from an
        # earlier registration still call it, so it lives as long as the context
        if plugin_path:
            self.plugin_path = plugin_path
        if threads:
            _check(self, lib.rdsph_context_set_threads(self._h, int(threads)))
        if share_geometry:
            _check(self, lib.rdsph_context_share_geometry(self._h, 1))
        if cache_dir:
            _check(self, lib.rdsph_context_set_cache_dir(self._h, os.fspath(cache_dir).encode()))

    @property
    def geometry_builds(self):
        """How many geometries this context has built (share_geometry)."""
        return lib.rdsph_context_geometry_builds(self._h)

    @property
    def plugin_path(self):
        return getattr(self, "_path", "")

    @plugin_path.setter
    def plugin_path(self, dirs):
        if isinstance(dirs, (list, tuple)):
            dirs = ":".join(dirs)
        self._path = dirs or ""
        _check(self, lib.rdsph_context_set_plugin_path(self._h, self._path.encode()))

    def register(self, model):
        """Register an rdsph.Model: cases loaded with this context find it by name."""
        desc = model._descriptor()
        _check(self, lib.rdsph_context_register_model(self._h, C.byref(desc)))
        self._kept.append((model, desc, model._keep))
        self._models[model.name] = model

    def check(self, name):
        """The conformance battery (rdsph check-plugin) on a registered model:
        its JSON report as a dict ('pass', 'checks')."""
        if isinstance(name, Model):
            if name.name not in self._models:
                self.register(name)
            name = name.name
        out = C.c_void_p()
        rc = lib.rdsph_context_check_model(self._h, name.encode(), C.byref(out))
        text = C.string_at(out.value).decode() if out.value else ""
        if out.value:
            _lib.libc.free(out.value)
        if rc and not text:
            _check(self, rc)
        return json.loads(text) if text else {"pass": False}

    def __del__(self):
        h = getattr(self, "_h", None)
        if h:
            lib.rdsph_context_free(h)
            self._h = None


_default = None


def default_context():
    """The context Case.load uses when none is given."""
    global _default
    if _default is None:
        _default = Context()
    return _default


class Case:
    """A validated case: the file (or text) with its overrides."""

    def __init__(self, handle, context):
        self._h, self.context = handle, context

    @classmethod
    def load(cls, path, context=None, overrides=None, **kwargs):
        ctx = context or default_context()
        arr, n = _overrides(overrides, kwargs)
        h = C.c_void_p()
        _check(ctx, lib.rdsph_case_open(ctx._h, os.fspath(path).encode(), arr, n, C.byref(h)))
        return cls(h.value, ctx)

    @classmethod
    def from_string(cls, text, name="(string)", context=None, overrides=None, **kwargs):
        ctx = context or default_context()
        arr, n = _overrides(overrides, kwargs)
        h = C.c_void_p()
        _check(ctx, lib.rdsph_case_open_string(ctx._h, text.encode(), name.encode(), arr, n,
                                               C.byref(h)))
        return cls(h.value, ctx)

    def _names(self, count, get):
        return [get(self._h, i).decode() for i in range(count(self._h))]

    @property
    def species(self):
        return self._names(lib.rdsph_case_nspecies, lib.rdsph_case_species)

    @property
    def phases(self):
        return self._names(lib.rdsph_case_nphases, lib.rdsph_case_phase)

    @property
    def interfaces(self):
        return self._names(lib.rdsph_case_ninterfaces, lib.rdsph_case_interface)

    @property
    def dim(self):
        return lib.rdsph_case_dimension(self._h)

    @property
    def end_time(self):
        return lib.rdsph_case_end_time(self._h)

    @property
    def output_times(self):
        n = C.c_int()
        p = lib.rdsph_case_output_times(self._h, C.byref(n))
        return [p[i] for i in range(n.value)]

    @property
    def resolved(self):
        """The resolved case (every default written out) as YAML text."""
        return lib.rdsph_case_resolved(self._h).decode()

    def plan(self):
        """The plan as `rdsph run --dry-run` prints it (builds a simulation)."""
        return Simulation(self).plan()

    def __del__(self):
        h = getattr(self, "_h", None)
        if h:
            lib.rdsph_case_close(h)
            self._h = None


def _view(owner, ptr, ctype, n):
    """A NumPy view of n values at ptr that keeps owner (the Simulation
    whose memory it is) alive as long as the view: its base is a ctypes
    array holding a reference to owner."""
    addr = C.cast(ptr, C.c_void_p).value
    buf = (ctype * max(1, n)).from_address(addr)
    buf._rdsph_owner = owner
    return np.frombuffer(buf, dtype=np.dtype(ctype), count=n)


class Simulation:
    """The scene, plan, fields and state of a case; advance it, read and
    write its fields as NumPy views of rdsph's own arrays."""

    def __init__(self, case):
        self.case, self.context = case, case.context
        h = C.c_void_p()
        _check(self.context, lib.rdsph_sim_create(self.context._h, case._h, C.byref(h)))
        self._h = h.value
        g = _lib.Grid()
        lib.rdsph_sim_grid(self._h, C.byref(g))
        self.dim, self.dx, self.volume = g.dim, g.dx, g.volume
        self.shape = tuple(int(g.shape[d]) for d in range(3))
        self._lo = tuple(int(g.lo[d]) for d in range(3))
        self._n = tuple(int(g.n[d]) for d in range(3))
        self._origin = tuple(g.origin[d] for d in range(3))

    # ---- time ----
    def advance(self, t):
        """Step to time t (the last step lands on it); every field is then at t.
        Ctrl-C stops it between two steps (KeyboardInterrupt; advancing
        again continues): the steps run in a thread of their own while this
        one waits, so Python sees the signal."""
        import threading
        res, done = [], threading.Event()

        def run():
            try:
                res.append(lib.rdsph_sim_advance(self._h, float(t)))
            finally:
                done.set()
        threading.Thread(target=run, daemon=True).start()
        try:  # (an Event, not Thread.join: a join cut by Ctrl-C may say a live thread ended)
            while not done.wait(0.05):
                pass
        except KeyboardInterrupt:
            lib.rdsph_context_interrupt(self.context._h)
            while True:  # until the steps stopped, whatever more Ctrl-Cs come
                try:
                    if done.wait(0.05):
                        break
                except KeyboardInterrupt:
                    lib.rdsph_context_interrupt(self.context._h)
            raise
        _check(self.context, res[0])
        return self

    @property
    def time(self):
        return lib.rdsph_sim_time(self._h)

    @property
    def steps(self):
        return lib.rdsph_sim_steps(self._h)

    def plan(self):
        p = lib.rdsph_sim_plan(self._h)
        text = C.string_at(p).decode() if p else ""
        _lib.libc.free(p)
        return text

    def plan_info(self):
        i = _lib.PlanInfo()
        lib.rdsph_sim_plan_info(self._h, C.byref(i))
        return {"particles": i.particles, "memory_bytes": i.memory_bytes, "dt": i.dt,
                "dt_limit": (i.dt_limit or b"").decode(), "steps": i.steps,
                "seconds": i.seconds}

    # ---- the lattice and fields ----
    def _view(self, arr, ghosts):
        """The lattice array (slowest axis first) squeezed to the dimension,
        or its interior: a view either way."""
        a = arr.reshape(self.shape)
        if not ghosts:
            a = a[tuple(slice(l, l + n) for l, n in zip(self._lo, self._n))]
        return a[0] if self.dim == 2 else a

    def _lattice(self, ptr, dtype):
        n = self.shape[0] * self.shape[1] * self.shape[2]
        return _view(self, ptr, dtype, n)

    def C(self, species, ghosts=False):
        """The bulk concentration of species over the interior particles
        ([y, x] in 2D, [z, y, x] in 3D): a writable view of rdsph's array,
        valid until the next advance (rdsph steps into a second buffer and
        swaps them: call C() again after advancing); refresh() after
        writing it."""
        p = lib.rdsph_sim_concentration(self._h, species.encode())
        if not p:
            _check(self.context, 2)
        return self._view(self._lattice(p, C.c_double), ghosts)

    def axes(self):
        """The particles' coordinates along x, y (and z), interior only."""
        return [self._origin[d] + self.dx * (self._lo[2 - d] + np.arange(self._n[2 - d]))
                for d in range(self.dim)]

    def positions(self):
        """x, y (, z) arrays of the interior particles' positions, shaped as C()."""
        ax = self.axes()
        grids = np.meshgrid(*ax[::-1], indexing="ij")  # slowest first
        return grids[::-1]

    @property
    def phases(self):
        return self._view(self._lattice(lib.rdsph_sim_phases(self._h), C.c_ubyte), False)

    def soluble(self, species):
        m = np.zeros(self.shape[0] * self.shape[1] * self.shape[2], np.uint8)
        _check(self.context, lib.rdsph_sim_soluble(
            self._h, species.encode(), m.ctypes.data_as(C.POINTER(C.c_ubyte))))
        return self._view(m, False).astype(bool)

    def volumes(self, species=None):
        """Each interior particle's volume (cut cells their own; species
        None: the geometry's cut cells without a species' floor)."""
        if species is not None and species not in self.case.species:
            raise Error(2, "no species '%s' (species: %s)" % (species, ", ".join(self.case.species)))
        v = np.zeros(self.shape[0] * self.shape[1] * self.shape[2])
        lib.rdsph_sim_volumes(self._h, species.encode() if species else None,
                              v.ctypes.data_as(_lib.DP))
        return self._view(v, False)

    def band(self, interface):
        """(indices, areas) of the interface's band particles: indices into
        the lattice with its ghost layers (C(sp, ghosts=True).ravel(), or
        band_positions() for their positions), areas of eq. 7 (read-only
        views)."""
        n = C.c_size_t()
        area = _lib.DP()
        idx = lib.rdsph_sim_band(self._h, interface.encode(), C.byref(n), C.byref(area))
        if not idx or n.value == 0:
            raise Error(2, "no band for interface '%s'" % interface)
        i, a = _view(self, idx, C.c_long, n.value), _view(self, area, C.c_double, n.value)
        i.setflags(write=False), a.setflags(write=False)
        return i, a

    def band_positions(self, interface):
        """[n, dim] positions of the interface's band particles."""
        idx, _ = self.band(interface)
        k, rem = np.divmod(idx, self.shape[1] * self.shape[2])
        j, i = np.divmod(rem, self.shape[2])
        pos = [self._origin[0] + self.dx * i, self._origin[1] + self.dx * j]
        if self.dim == 3:
            pos.append(self._origin[2] + self.dx * k)
        return np.stack(pos, axis=1)

    def G(self, interface, species):
        """Gamma of species on the interface's band particles (a read-only
        view: Gamma follows from m, write m and refresh())."""
        g = self._surface(interface, species, b"G")
        g.setflags(write=False)
        return g

    def m(self, interface, species):
        """The surface mass (a writable view; call refresh() after writing)."""
        return self._surface(interface, species, b"m")

    def _surface(self, interface, species, which):
        n = C.c_size_t()
        lib.rdsph_sim_band(self._h, interface.encode(), C.byref(n), None)
        p = lib.rdsph_sim_surface(self._h, interface.encode(), species.encode(), which)
        if not p:
            _check(self.context, 2)
        return _view(self, p, C.c_double, n.value)

    def refresh(self):
        """After writing fields: Gamma from the surface masses, every field checked."""
        _check(self.context, lib.rdsph_sim_refresh(self._h))

    def mass_balance(self, species=None):
        """bulk, surface, initial, inflow, converted and the relative balance
        error of a species (of every species when None: a dict of dicts)."""
        if species is None:
            return {sp: self.mass_balance(sp) for sp in self.case.species}
        b = _lib.Balance()
        _check(self.context, lib.rdsph_sim_mass_balance(self._h, species.encode(), C.byref(b)))
        return {k: getattr(b, k) for k, _ in _lib.Balance._fields_}

    # ---- files ----
    def write(self, path):
        """Append the state to an output (created by the first call)."""
        _check(self.context, lib.rdsph_sim_write(self._h, os.fspath(path).encode()))

    def restart(self, path):
        """Continue from the last complete output of path."""
        _check(self.context, lib.rdsph_sim_restart(self._h, os.fspath(path).encode()))

    def close(self):
        """Close the output being written."""
        _check(self.context, lib.rdsph_sim_close_output(self._h))

    def __del__(self):
        h = getattr(self, "_h", None)
        if h:
            lib.rdsph_sim_destroy(h)
            self._h = None


class Model:
    """A reaction model written as block-vectorised NumPy functions, for
    prototyping: the same contract as a C plugin's (docs/writing-plugins.md).

        def rates(p, C, G, J, R):      # C, G, J, R: [nslots, n] views
            R[0] = -p[0] * C[0]
        def jacobian(p, C, G, dJdC, dJdG, dRdC, dRdG):   # [nslots, nslots, n]
            dRdC[0, 0] = -p[0]
        decay = rdsph.Model("py_decay", kind="bulk", slots=[("a", "C")],
                            params=[("k", 1.0)], coupling_r=[[1, 0]],
                            sinks=[1], rates=rates, jacobian=jacobian)

    slots: (name, reads) with reads "C", "G", "CG" or ""; params: (name,
    default[, min, max]); coupling_j, coupling_r: nslots rows of 2 nslots
    0/1 (columns C then Gamma); roles: "bulk-surface", "surface", "bulk"
    per slot; sinks: nslots 0/1; laws: (name, wc, wg).  For a bulk model G,
    J and their derivatives are None.  p is the parameter vector; the
    functions return nothing (or a nonzero int to report failure)."""

    _roles = {"bulk-surface": 0, "surface": 1, "bulk": 2}

    def __init__(self, name, slots, rates, jacobian, params=(), kind="wall", coupling_j=None,
                 coupling_r=None, roles=None, sinks=None, laws=(), summary="", validate=None):
        self.name, self.rates, self.jacobian, self.validate = name, rates, jacobian, validate
        self.kind = {"wall": _lib.RDSPH_MODEL_WALL, "bulk": _lib.RDSPH_MODEL_BULK}[kind]
        self.slots = [(s, "") if isinstance(s, str) else tuple(s) for s in slots]
        self.params = [tuple(p) for p in params]
        self.coupling_j, self.coupling_r = coupling_j, coupling_r
        self.roles, self.sinks, self.laws, self.summary = roles, sinks, list(laws), summary

    def _bytes(self, rows):
        flat = [int(bool(v)) for row in rows for v in (row if hasattr(row, "__len__") else [row])]
        return (C.c_ubyte * len(flat))(*flat)

    def _descriptor(self):
        ns = len(self.slots)
        keep = self._keep = []  # everything the descriptor points to
        sl = (_lib.Slot * ns)()
        for a, (nm, reads) in enumerate(self.slots):
            r = (_lib.RDSPH_READS_C if "C" in reads else 0) | (_lib.RDSPH_READS_G if "G" in reads else 0)
            sl[a] = _lib.Slot(nm.encode(), r, nm.encode())
        pa = (_lib.Param * max(1, len(self.params)))()
        for k, p in enumerate(self.params):
            lo = p[2] if len(p) > 2 else -math.inf
            hi = p[3] if len(p) > 3 else math.inf
            pa[k] = _lib.Param(p[0].encode(), b"-", float(p[1]), 0, lo, hi, p[0].encode())
        d = _lib.Model()
        d.abi, d.struct_size = _lib.RDSPH_MODEL_ABI, C.sizeof(_lib.Model)
        d.name, d.version = self.name.encode(), b"python"
        d.summary = (self.summary or "a NumPy model").encode()
        d.nslots, d.slots, d.nparams, d.params = ns, sl, len(self.params), pa
        d.kind = self.kind
        for field, rows in (("coupling_j", self.coupling_j), ("coupling_r", self.coupling_r),
                            ("sinks", self.sinks)):
            if rows is not None:
                b = self._bytes(rows)
                keep.append(b)
                setattr(d, field, C.cast(b, C.POINTER(C.c_ubyte)))
        if self.roles is not None:
            b = (C.c_ubyte * ns)(*[self._roles.get(r, r) for r in self.roles])
            keep.append(b)
            d.roles = C.cast(b, C.POINTER(C.c_ubyte))
        if self.laws:
            la = (_lib.Law * len(self.laws))()
            for q, (nm, wc, wg) in enumerate(self.laws):
                a, b = (C.c_double * ns)(*wc), (C.c_double * ns)(*wg)
                keep += [a, b]
                la[q] = _lib.Law(nm.encode(), C.cast(a, _lib.DP), C.cast(b, _lib.DP), nm.encode())
            d.nlaws, d.laws = len(self.laws), la
            keep.append(la)
        d.rates, d.rates_jacobian = _lib.RATES(self._c_rates), _lib.RATES_JAC(self._c_jac)
        if self.validate:
            d.validate = _lib.VALIDATE(self._c_validate)
        keep += [sl, pa, d.rates, d.rates_jacobian, d.validate, d]
        self._np = len(self.params)
        return d

    def _arr(self, p, shape):
        if not p:
            return None
        return np.ctypeslib.as_array(p, shape=shape)

    def _c_rates(self, p, env, n, Cp, Gp, Jp, Rp):
        try:
            ns = len(self.slots)
            par = np.ctypeslib.as_array(p, shape=(max(1, self._np),))
            rc = self.rates(par, self._arr(Cp, (ns, n)), self._arr(Gp, (ns, n)),
                            self._arr(Jp, (ns, n)), self._arr(Rp, (ns, n)))
            return int(rc or 0)
        except Exception:  # a Python error must not cross into C
            self._report("rates()")
            return 1

    def _c_jac(self, p, env, n, Cp, Gp, a, b, c, d):
        try:
            ns = len(self.slots)
            par = np.ctypeslib.as_array(p, shape=(max(1, self._np),))
            sh = (ns, ns, n)
            rc = self.jacobian(par, self._arr(Cp, (ns, n)), self._arr(Gp, (ns, n)),
                               self._arr(a, sh), self._arr(b, sh), self._arr(c, sh),
                               self._arr(d, sh))
            return int(rc or 0)
        except Exception:
            self._report("jacobian()")
            return 1

    def _report(self, fn):
        """The first error of each function with its traceback on stderr,
        later ones counted (the battery calls a model thousands of times)."""
        import sys
        import traceback
        self._errors = getattr(self, "_errors", {})
        k = self._errors[fn] = self._errors.get(fn, 0) + 1
        if k == 1:
            print("rdsph: the NumPy model '%s' raised in %s (rdsph sees a failed call):" %
                  (self.name, fn), file=sys.stderr)
            traceback.print_exc()
        elif k in (10, 100, 1000, 10000):
            print("rdsph: the NumPy model '%s' has raised in %s %d times" % (self.name, fn, k),
                  file=sys.stderr)

    def _c_validate(self, p, msg, length):
        par = np.ctypeslib.as_array(p, shape=(max(1, self._np),))
        try:
            why = self.validate(par)
        except Exception as e:
            why = "validate() raised %r" % e
        if not why:
            return 0
        b = str(why).encode()[: length - 1]
        C.memmove(msg, b + b"\0", len(b) + 1)
        return 1


def _cli(args, echo=False, context=None):
    """The command line in this process; its standard output (tables,
    progress) shown only with echo; its standard error kept for the
    message of rdsph.Error (and shown); the context's plugin path searched.
    Returns (exit code, the command's error lines)."""
    import sys
    import tempfile
    argv = (C.c_char_p * (len(args) + 1))(*[a.encode() for a in args], None)
    env_was = os.environ.get("RDSPH_PLUGIN_PATH")
    path = (context or default_context()).plugin_path
    if path:
        os.environ["RDSPH_PLUGIN_PATH"] = path + (":" + env_was if env_was else "")
    sys.stdout.flush(), sys.stderr.flush()
    _lib.libc.fflush(None)
    keep_out, keep_err = os.dup(1), os.dup(2)
    err = tempfile.TemporaryFile()
    null = os.open(os.devnull, os.O_WRONLY)
    if not echo:
        os.dup2(null, 1)
    os.dup2(err.fileno(), 2)
    try:
        rc = lib.rdsph_cli_main(len(args), argv)
    finally:
        _lib.libc.fflush(None)
        os.dup2(keep_out, 1), os.dup2(keep_err, 2)
        os.close(keep_out), os.close(keep_err), os.close(null)
        if path:
            if env_was is None:
                os.environ.pop("RDSPH_PLUGIN_PATH", None)
            else:
                os.environ["RDSPH_PLUGIN_PATH"] = env_was
    err.seek(0)
    text = err.read().decode("utf-8", "replace")
    err.close()
    if text:
        sys.stderr.write(text)
    lines = [l for l in text.splitlines() if "error" in l or "fatal" in l]
    return rc, "; ".join(lines[-3:]) if lines else text.strip()[-500:]


def compare(path, out=None, variants=None, overrides=None, quiet=True, echo=False, context=None,
            **kwargs):
    """rdsph compare on one geometry: variants a dict NAME -> {KEY: VALUE}
    (added to, or replacing, the case file's); returns summary.csv's rows
    as dicts of numbers (the variant's name a string; echo: show the
    command's table too).  The command runs in this process and finds
    plugins on the context's plugin path; models registered in a context
    are not visible to it (use a plugin or a mechanism).  Raises
    rdsph.Error with the command's message."""
    out = out or os.path.splitext(os.fspath(path))[0] + "-compare"
    args = ["rdsph", "compare", os.fspath(path), "-o", out] + (["--quiet"] if quiet else [])
    for name, sets in (variants or {}).items():
        args += ["--variant", name + ":" + ";".join("%s=%s" % (k, _value(v)) for k, v in sets.items())]
    return _command(args, out, "summary.csv", overrides, kwargs, echo, context)


def converge(path, out=None, levels=3, fields=(), target=None, overrides=None, echo=False,
             context=None, **kwargs):
    """rdsph converge: the case on a ladder of dx; returns converge.csv's
    rows as dicts (dx, time, error_estimate, observed_order, field, ...)."""
    out = out or os.path.splitext(os.fspath(path))[0] + "-converge"
    args = ["rdsph", "converge", os.fspath(path), "-o", out, "--levels", str(levels)]
    for f in fields:
        args += ["--field", f]
    if target is not None:
        args += ["--target", str(target)]
    return _command(args, out, "converge.csv", overrides, kwargs, echo, context)


def _command(args, out, table, overrides, kwargs, echo, context):
    """args with the overrides as --set, run in this process; the rows of
    out/table as dicts of numbers, or rdsph.Error with the command's message."""
    for s in _overrides(overrides, kwargs)[0]:
        if s:
            args = args + ["--set", s.decode()]
    rc, why = _cli(args, echo, context)
    if rc:
        raise Error(rc, "rdsph %s %s failed (exit %d): %s" % (args[1], args[2], rc, why))
    with open(os.path.join(out, table)) as f:
        return [_numbers(r) for r in csv.DictReader(f)]


def _numbers(row):
    """A CSV row with its numeric cells as floats."""
    out = {}
    for k, v in row.items():
        try:
            out[k] = float(v)
        except (TypeError, ValueError):
            out[k] = v
    return out
