"""rdsph — run cases from Python and read rdsph outputs (HDF5) into numpy
arrays.

Running (rdsph.Case, rdsph.Simulation, rdsph.Model, rdsph.compare,
rdsph.converge; docs/python.md) goes through librdsph's C API and loads
the library on first use; reading needs only numpy and h5py:

    import rdsph
    out = rdsph.read("annulus-robin.h5")
    out.species, out.phases, out.dim, out.dx, out.times   # the tables
    out.position          # [N, 3] particle centres (z = 0 in 2D)
    out.phase             # [N] phase index into out.phases
    out.C["A"]            # [outputs, N] bulk concentration, read on first use
    out.G["A"], out.m["A"]  # surface concentration and mass (interface species)
    out.area["A"]         # [N] interface area carrying the species
    out.volume["A"]       # [N] particle volumes (cut cells their own; masses: (C * volume).sum())
    out.soluble("A")      # [N] bool: the particle's phase dissolves A
    out.at(2.0)           # index of the output nearest t = 2
    out.series            # the fine time series: dict column -> array (or None)
    out.reference         # None, or a dict: kind, parameters, and per output
                          #   "C" [outputs, N] or "G_mean" [outputs, species]

Needs numpy and h5py (Debian: python3-numpy, python3-h5py).  Every path it
reads is described in docs/output-format.md; files of rdsph 0.1 (joined
strings, no output index) are read too.

A file that is not a well-formed rdsph output (not HDF5, cut short, a table
missing or of the wrong type or size, non-finite positions, volumes or dx,
a phase index beyond the phases table) raises rdsph.OutputError, whose
text is one line "FILE: what is wrong (what was expected)": read() checks
the tables, a field is checked when first used.  NaN and Inf in the fields
(C, G, m) are data, returned as they are.  Outputs without the attribute
`complete` (cut by a crash) are left out, as a restart leaves them.
"""
import os
import re
import stat

import h5py
import numpy as np

__all__ = ["read", "Output", "OutputError", "Context", "Case", "Simulation", "Model", "Error",
           "compare", "converge", "default_context"]
_API = ("Context", "Case", "Simulation", "Model", "Error", "compare", "converge",
        "default_context")


def __getattr__(name):
    """The running half (rdsph.api) on first use: reading needs no library."""
    if name in _API:
        from . import api
        return getattr(api, name)
    raise AttributeError("module 'rdsph' has no attribute %r" % name)

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,62}\Z")  # rdsph_name_valid's names
_AXES = ("r", "rs", "rc", "x", "y", "z")
_MISSING = object()


class OutputError(ValueError):
    """The file is not a well-formed rdsph output.  str(e) is one line,
    "FILE: what is wrong (what was expected)"; e.path is the file."""

    def __init__(self, path, what):
        self.path = path
        super().__init__(" ".join(f"{path}: {what}".splitlines()))


def _text(v):
    if isinstance(v, bytes):
        return v.decode("utf-8", "backslashreplace")
    if isinstance(v, np.ndarray) and v.dtype.kind in "SOU":
        return [_text(x) for x in v.tolist()]
    return v


def _show(v, width=40):
    """A name from the file as it can be printed on one line: escaped, cut."""
    s = v if isinstance(v, str) else repr(v)
    s = s.encode("unicode_escape").decode("ascii")
    return s if len(s) <= width else s[: width - 3] + "..."


def _listed(names, most=8):
    """'a, b, c' of at most `most` names, then how many there are."""
    shown = ", ".join(_show(s) for s in names[:most])
    return shown + (f", ... ({len(names)} in all)" if len(names) > most else "")


def _holds(a):
    """What an attribute or dataset holds, for a message."""
    if isinstance(a, h5py.Empty):
        return "nothing (an empty dataspace)"
    kind = np.dtype(a.dtype).kind
    return {"S": "text", "O": "text", "U": "text", "f": "numbers", "i": "integers",
            "u": "integers", "b": "booleans"}.get(kind, f"values of type {a.dtype}")


class _Lazy(dict):
    """Species name -> [outputs, N] array, read from the file on first use."""

    def __init__(self, out, kind):
        super().__init__()
        self._out, self._kind = out, kind

    def __missing__(self, sp):
        arr = self._out._stack(self._kind, sp)
        self[sp] = arr
        return arr

    def keys(self):
        return [s for s in self._out.species if self._out._has(self._kind, s)]

    def __contains__(self, sp):
        return self._out._has(self._kind, sp)

    def __iter__(self):
        return iter(self.keys())


class Output:
    """An rdsph output file, its tables read and checked, its fields read
    (and checked) on first use.  Raises OutputError for a malformed file."""

    def __init__(self, path):
        self.path = path
        try:  # a FIFO would block h5py, a directory is no output
            mode = os.stat(path).st_mode
        except OSError as e:
            raise OutputError(path, e.strerror) from None
        if not stat.S_ISREG(mode):
            raise OutputError(path, f"is {'a directory' if stat.S_ISDIR(mode) else 'not a regular file'} "
                              "(expected an rdsph output file)")
        try:
            self.file = h5py.File(path, "r")
        except OSError as e:
            raise OutputError(path, _open_error(e)) from None
        try:
            self._load()
        except OutputError:
            self.file.close()
            raise
        except (OSError, RuntimeError) as e:  # HDF5 failed below the checks
            self.file.close()
            raise OutputError(path, f"HDF5 cannot read it ({e})") from None

    # ----- the checks: every value read through these ------------------
    def _fail(self, what):
        raise OutputError(self.path, what)

    def _obj(self, p):
        """The group or dataset at p, or None where there is none."""
        try:
            return self.file[p] if p in self.file else None
        except (KeyError, OSError, RuntimeError) as e:
            self._fail(f"{p} cannot be opened ({e})")

    def _group(self, p, why):
        g = self._obj(p)
        if g is None:
            self._fail(f"no group {p} ({why})")
        if not isinstance(g, h5py.Group):
            self._fail(f"{p} is a dataset, not a group ({why})")
        return g

    @staticmethod
    def _where(obj, key):
        name = obj.name.strip("/")
        return f"attribute '{key}'" + (f" of {name}" if name else "")

    def _attr(self, obj, key, default=_MISSING):
        try:
            if key not in obj.attrs:
                if default is _MISSING:
                    self._fail(f"no {self._where(obj, key)} (an rdsph output has it)")
                return default
            return obj.attrs[key]
        except (OSError, TypeError, RuntimeError) as e:
            self._fail(f"{self._where(obj, key)} cannot be read ({e})")

    def _numbers(self, obj, key, size=None, default=_MISSING, finite=True):
        """A numeric attribute as a float array (of `size` values)."""
        v = self._attr(obj, key, default)
        if v is default and default is not _MISSING:
            return default
        a = v if isinstance(v, h5py.Empty) else np.asarray(v)
        where = self._where(obj, key)
        if isinstance(a, h5py.Empty) or a.dtype.kind not in "iuf":
            self._fail(f"{where} holds {_holds(a)} (expected a number)")
        a = a.reshape(-1).astype(float)
        if size is not None and a.size != size:
            self._fail(f"{where} has {a.size} values (expected {size})")
        if finite and not np.isfinite(a).all():
            self._fail(f"{where} is {a[~np.isfinite(a)][0]} (expected a finite number)")
        return a

    def _number(self, obj, key, default=_MISSING):
        a = self._numbers(obj, key, 1, default)
        return a if a is default else float(a[0])

    def _string(self, obj, key, default):
        v = self._attr(obj, key, default)
        t = _text(v)
        if not isinstance(t, str):
            held = v if isinstance(v, h5py.Empty) else np.asarray(v)
            self._fail(f"{self._where(obj, key)} holds {_holds(held)} (expected text)")
        return t

    def _names(self, obj, key):
        """A table of names: an array of strings (rdsph 0.1: "a,b")."""
        v = self._attr(obj, key)
        where = self._where(obj, key)
        a = v if isinstance(v, h5py.Empty) else np.asarray(v)
        if isinstance(a, h5py.Empty) or a.dtype.kind not in "SOU" or a.ndim > 1:
            self._fail(f"{where} holds {_holds(a)} (expected a list of names)")
        t = _text(v)
        names = (t.split(",") if t else []) if isinstance(t, str) else list(t)
        for i, s in enumerate(names):
            if not isinstance(s, str) or not _NAME.match(s):
                self._fail(f"{where}: entry {i + 1} of {len(names)}, '{_show(s)}', is not a name "
                           "(expected a letter, then letters, digits, '_' or '-', at most 63)")
            if s in names[:i]:
                self._fail(f"{where} names '{s}' twice (expected each once)")
        return names

    def _dataset(self, p, n=None, kinds="iuf", why="an rdsph output has it"):
        """Dataset p as an array: numbers, one per particle when n is given."""
        d = self._obj(p)
        if d is None:
            self._fail(f"no dataset {p} ({why})")
        if not isinstance(d, h5py.Dataset):
            self._fail(f"{p} is a group (expected a dataset)")
        if d.dtype.kind not in kinds:
            self._fail(f"{p} holds {_holds(d)} (expected numbers)")
        if n is not None and d.shape != (n,):
            got = f"{d.shape[0]} values" if len(d.shape) == 1 else \
                f"shape [{' x '.join(str(s) for s in d.shape)}]"
            self._fail(f"{p} has {got} (expected one value per particle: {n})")
        try:
            return d[()]
        except MemoryError:
            self._fail(f"{p} is too large to read ({d.size} values)")
        except (OSError, RuntimeError, TypeError, ValueError) as e:
            self._fail(f"{p} cannot be read, its data are damaged ({e})")

    def _finite(self, p, a, what):
        bad = ~np.isfinite(a)
        if bad.any():
            i = int(np.argmax(bad.reshape(len(a), -1).any(axis=1)))
            cnt = int(bad.sum())
            self._fail(f"{p} is not finite at particle {i} ({cnt} value{'s' if cnt > 1 else ''} "
                       f"in all; expected finite {what})")
        return a

    # ----- the tables ---------------------------------------------------
    def _load(self):
        f = self.file
        if "dimension" not in f.attrs and "species" not in f.attrs:
            self._fail("not an rdsph output (it has no 'dimension' or 'species' attribute; "
                       "rdsph run writes them)")
        dim = self._number(f, "dimension")
        if dim not in (2.0, 3.0):
            self._fail(f"attribute 'dimension' is {dim:g} (expected 2 or 3)")
        self.dim = int(dim)
        self.dx = self._number(f, "dx")
        if not self.dx > 0:
            self._fail(f"attribute 'dx' is {self.dx:g} (expected the particle spacing, a positive length)")
        self.phases = self._names(f, "phases")
        self.species = self._names(f, "species")
        self.description = self._string(f, "description", "")
        self.natural_axis = self._string(f, "natural_axis", "z" if self.dim == 3 else "x")
        if self.natural_axis not in _AXES:
            self._fail(f"attribute 'natural_axis' is '{_show(self.natural_axis)}' "
                       f"(expected one of {', '.join(_AXES)})")
        self.centre = self._numbers(f, "natural_axis_centre", 3, np.zeros(3))
        self.steps, self.times = self._outputs()
        self._particles()
        self._species_tables()
        self.C, self.G, self.m = _Lazy(self, "C"), _Lazy(self, "G"), _Lazy(self, "m")
        self.interfaces = self._interfaces()
        self.reference = self._reference()

    def _outputs(self):
        """The complete outputs (NNNNNN, in order) and their times."""
        g = self._group("steps", "an rdsph output keeps its outputs there")
        names = sorted(g.keys())
        groups = []
        for k in names:
            s = self._obj(f"steps/{k}")
            if not re.fullmatch(r"[0-9]{6}", k) or not isinstance(s, h5py.Group):
                self._fail(f"steps/{_show(k)} is not an output (expected groups steps/NNNNNN)")
            groups.append((k, s))
        done = [(k, s) for k, s in groups if "complete" in s.attrs]
        keep = done if done else [(k, s) for k, s in groups if "time" in s.attrs]
        return [k for k, _ in keep], np.array([self._number(s, "time") for _, s in keep], float)

    def _particles(self):
        p = "particles/position"
        pos = self._dataset(p)
        if pos.ndim != 2 or pos.shape[1] != 3:
            self._fail(f"{p} has shape [{' x '.join(str(s) for s in pos.shape)}] "
                       "(expected [N x 3]: x, y, z of every particle)")
        self.position = self._finite(p, pos.astype(float), "coordinates")
        N = len(pos)
        if N == 0:
            self._fail(f"{p} has no rows (expected at least one particle)")
        self.phase = self._dataset("particles/phase", N, kinds="iu").astype(np.int64)
        P = len(self.phases)
        bad = (self.phase < 0) | (self.phase >= P)
        if bad.any():
            i = int(np.argmax(bad))
            self._fail(f"particles/phase is {self.phase[i]} at particle {i} (expected an index "
                       f"into the {P} phases, 0 to {P - 1})")
        self._lattice()

    def _lattice(self):
        """n (where the file has it: not rdsph 0.1) agrees with the
        particle count, and the positions span (n - 1) dx along each axis."""
        f, pos = self.file, self.position
        if "n" not in f.attrs:
            return
        n = self._numbers(f, "n", 3)
        if (n < 1).any() or (n != np.round(n)).any() or np.prod(n) != len(pos):
            self._fail(f"attribute 'n' is {n.astype(int).tolist()} (expected particles along x, "
                       f"y, z, {len(pos)} in all as particles/position has)")
        span = pos.max(axis=0) - pos.min(axis=0) if len(pos) else np.zeros(3)
        want = (n - 1) * self.dx
        tol = 1e-6 * np.maximum(span, want) + 1e-12 * (np.abs(pos).max(initial=0) + self.dx)
        for k in np.nonzero(np.abs(span - want) > tol)[0]:
            self._fail(f"attribute 'dx' = {self.dx:g} does not fit the positions: they span "
                       f"{span[k]:g} along {'xyz'[k]} (expected {int(n[k])} particles at dx: {want[k]:g})")

    def _species_tables(self):
        P, N = len(self.phases), len(self.phase)
        self._sol = {}
        for sp in self.species:
            p = f"species/{sp}/soluble"
            s = self._dataset(p, kinds="iub", why=f"attribute 'species' lists {len(self.species)}; "
                                                  "each has one")
            if s.shape != (P,):
                self._fail(f"{p} has shape {list(s.shape)} (expected one value per phase: {P})")
            self._sol[sp] = s.astype(bool)
        # each particle's volume per species: dx^dim, but where a wall cuts
        # the lattice (domain.walls: cut) the cut cells' own
        V = self.dx ** self.dim
        self.area, self.volume = {}, {}
        for sp in self.species:
            for table, name, what in ((self.area, "surface_area", "areas"),
                                      (self.volume, "volume", "volumes")):
                p = f"particles/{name}/{sp}"
                if self._obj(p) is not None:
                    table[sp] = self._finite(p, self._dataset(p, N).astype(float), what)
            self.volume.setdefault(sp, np.full(N, V))

    def _interfaces(self):
        res = {}
        if self._obj("interfaces") is None:
            return res
        g = self._group("interfaces", "the interface tables")
        for name in g:
            s = self._group(f"interfaces/{name}", "one group per interface")
            d = {k: _text(self._attr(s, k)) for k in s.attrs}
            if "parameter_names" in d:
                names = d["parameter_names"]
                names = [] if isinstance(names, h5py.Empty) else names
                if not isinstance(names, list) or not all(isinstance(x, str) for x in names):
                    self._fail(f"{self._where(s, 'parameter_names')} is not a list of names")
                vals = self._numbers(s, "parameters", len(names), finite=False) if names else []
                d["parameters"] = dict(zip(names, vals))
            res[name] = d
        return res

    def _reference(self):
        g = self._obj("reference")
        if g is None:
            return None
        r = {k: _text(self._attr(g, k)) for k in g.attrs}
        kind = self._string(g, "kind", None) if "kind" in g.attrs else None
        if kind is None:
            self._fail("no attribute 'kind' of reference (expected the reference's name)")
        N, S = len(self.phase), len(self.species)
        if kind == "hollow-cylinder" and S:
            sp = self.species[0]
            C = np.empty((len(self.steps), N))
            for i, k in enumerate(self.steps):
                C[i] = self._dataset(f"steps/{k}/reference/C/{sp}", N,
                                     why="the output carries the hollow-cylinder reference")
            r["C"] = {sp: C}
        elif kind == "langmuir-kinetics":
            G = np.empty((len(self.steps), S))
            for i, k in enumerate(self.steps):
                s = self._group(f"steps/{k}/reference", "the output carries the langmuir-kinetics reference")
                G[i] = self._numbers(s, "G_mean", S, finite=False)
            r["G_mean"] = G
        return r

    # ----- fields -------------------------------------------------------
    def _has(self, kind, sp):
        return len(self.steps) > 0 and f"{kind}/{sp}" in self.file["steps"][self.steps[-1]]

    def _stack(self, kind, sp):
        if not self._has(kind, sp):
            raise KeyError(f"{self.path}: no field {kind}:{sp} (species: {_listed(self.species)}; "
                           "G and m exist only for species on an interface)")
        N = len(self.phase)
        arr = np.empty((len(self.steps), N))
        for i, k in enumerate(self.steps):
            arr[i] = self._dataset(f"steps/{k}/{kind}/{sp}", N,
                                   why=f"the last output has {kind}:{sp}; every output should")
        return arr

    def attrs(self, k):
        """The attributes of output k (time, step, dt, masses, balance)."""
        g = self.file["steps"][self.steps[k]]
        return {a: _text(self._attr(g, a)) for a in g.attrs}

    def soluble(self, sp):
        """Per particle: does its phase dissolve species sp."""
        if sp not in self._sol:
            raise KeyError(f"{self.path}: no species '{sp}' (species: {_listed(self.species)})")
        return self._sol[sp][self.phase]

    @property
    def series(self):
        """The fine time series (/series: a row every output.series_every,
        independent of the field outputs) as a dict column -> array: time,
        step, bulk:SP, surface:SP, inflow:SP, surface:IFACE:SP, uptake:...,
        release:..., inflow:SOURCE:SP (docs/output-format.md); None in an
        older output without one."""
        d = self._obj("series")
        if d is None:
            return None
        cols = _text(d.attrs.get("columns")) if hasattr(d, "attrs") else None
        if not isinstance(cols, list) or not hasattr(d, "shape") or len(d.shape) != 2 \
                or d.shape[1] != len(cols) or not cols or cols[0] != "time":
            self._fail("/series is not a table of its named columns (expected [rows, columns] "
                       "with a 'columns' attribute starting with 'time')")
        v = np.asarray(d[()], dtype=float)
        if v.size and (not np.all(np.isfinite(v[:, 0])) or np.any(np.diff(v[:, 0]) < 0)):
            self._fail("/series has a time that is not finite or runs backwards")
        return {c: v[:, j] for j, c in enumerate(cols)}

    def at(self, t):
        """Index of the output nearest time t."""
        return int(np.argmin(np.abs(self.times - t)))

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _open_error(e):
    msg = str(e)
    if "truncated file" in msg:
        return f"the file is cut short, HDF5 cannot open it ({msg})"
    if "file signature not found" in msg:
        return "not an HDF5 file (expected an rdsph output: HDF5, from rdsph run)"
    return f"cannot be opened as HDF5 ({msg})"


def read(path):
    """Open an rdsph output: Output with tables, fields by species and time.
    Raises OutputError (one line naming the file) for a malformed one."""
    return Output(path)
