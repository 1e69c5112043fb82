"""rdsph — read rdsph outputs (HDF5) into numpy arrays.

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
    out.reference         # None, or a dict: kind, parameters, and per output
                          #   "C" [outputs, N] or "G_mean" [outputs, species]

Needs numpy and h5py (Debian: python3-numpy, python3-h5py).  Every path it
reads is described in docs/output-format.md; files of rdsph 0.1 (joined
strings, no output index) are read too.
"""
import h5py
import numpy as np

__all__ = ["read", "Output"]


def _text(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "SO":
        return [_text(x) for x in v.tolist()]
    return v


def _names(f, key):
    v = _text(f.attrs[key])
    if isinstance(v, str):  # rdsph 0.1: "a,b"
        return v.split(",") if v else []
    return list(v)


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
    """An rdsph output file, its tables read, its fields read on first use."""

    def __init__(self, path):
        self.path = path
        self.file = h5py.File(path, "r")
        f = self.file
        self.dim = int(np.asarray(f.attrs["dimension"]).reshape(-1)[0])
        self.dx = float(f.attrs["dx"])
        self.phases = _names(f, "phases")
        self.species = _names(f, "species")
        self.description = _text(f.attrs.get("description", ""))
        self.natural_axis = _text(f.attrs.get("natural_axis", "z" if self.dim == 3 else "x"))
        self.centre = np.asarray(f.attrs.get("natural_axis_centre", np.zeros(3)), float)
        self.steps = sorted(k for k in f["steps"].keys() if "complete" in f["steps"][k].attrs
                            or "time" in f["steps"][k].attrs)
        self.times = np.array([float(f["steps"][k].attrs["time"]) for k in self.steps])
        self.position = f["particles/position"][:]
        self.phase = f["particles/phase"][:].astype(int)
        self.area = {s: f[f"particles/surface_area/{s}"][:] for s in self.species
                     if f"particles/surface_area/{s}" in f}
        # each particle's volume per species: dx^dim, but where a wall cuts
        # the lattice (domain.walls: cut) the cut cells' own
        V = self.dx ** self.dim
        self.volume = {s: (f[f"particles/volume/{s}"][:] if f"particles/volume/{s}" in f
                           else np.full(len(self.phase), V)) for s in self.species}
        self.C, self.G, self.m = _Lazy(self, "C"), _Lazy(self, "G"), _Lazy(self, "m")
        self.interfaces = {}
        if "interfaces" in f:
            for name, g in f["interfaces"].items():
                d = {k: _text(v) for k, v in g.attrs.items()}
                if "parameter_names" in d:
                    d["parameters"] = dict(zip(d["parameter_names"], np.asarray(g.attrs["parameters"])))
                self.interfaces[name] = d
        self.reference = None
        if "reference" in f:
            r = {k: _text(v) for k, v in f["reference"].attrs.items()}
            if r.get("kind") == "hollow-cylinder":
                sp = self.species[0]
                r["C"] = {sp: np.array([f["steps"][k][f"reference/C/{sp}"][:] for k in self.steps])}
            elif r.get("kind") == "langmuir-kinetics":
                r["G_mean"] = np.array([f["steps"][k]["reference"].attrs["G_mean"] for k in self.steps])
            self.reference = r

    def _has(self, kind, sp):
        return len(self.steps) > 0 and f"{kind}/{sp}" in self.file["steps"][self.steps[-1]]

    def _stack(self, kind, sp):
        if not self._has(kind, sp):
            raise KeyError(f"{self.path}: no field {kind}:{sp} (species: {', '.join(self.species)}; "
                           "G and m exist only for species on an interface)")
        return np.array([self.file["steps"][k][f"{kind}/{sp}"][:] for k in self.steps])

    def attrs(self, k):
        """The attributes of output k (time, step, dt, masses, balance)."""
        return {a: _text(v) for a, v in self.file["steps"][self.steps[k]].attrs.items()}

    def soluble(self, sp):
        """Per particle: does its phase dissolve species sp."""
        sol = self.file[f"species/{sp}/soluble"][:].astype(bool)
        return sol[self.phase]

    def at(self, t):
        """Index of the output nearest time t."""
        return int(np.argmin(np.abs(self.times - t)))

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read(path):
    """Open an rdsph output: Output with tables, fields by species and time."""
    return Output(path)
