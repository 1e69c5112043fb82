"""rdsph plot OUT.h5 [-o PNG] [--field C:SP|G:SP ...] [--time T]

A picture of an rdsph output, from the HDF5 file alone: for every species
(or the fields named) a map at one output time (2D: the whole domain; 3D:
the lattice plane nearest the centre) and profiles along the geometry's
natural axis (r about the centre of disks, annuli, spheres; z for slabs) at
up to five output times.  Bulk C is drawn where the species dissolves (other
phases grey), Gamma on the interface band.  When the output carries a
reference (output.reference in the case), it is drawn as lines and its RMS
difference printed.  NaN or Inf in a field is drawn red on the map and left
out of the profiles, with a note.  At most 16 fields are drawn (the first
ones; --field chooses).  A malformed output is refused with one line on
stderr naming the file, exit 2 (a failure of rdsph plot itself: one line,
exit 1; RDSPH_DEBUG=1 shows its traceback).
"""
import argparse
import os
import sys

import numpy as np

from . import OutputError, _listed, read

MAX_FIELDS = 16  # rows of one picture
MAX_PIXELS = 60e6  # of the whole picture: about 240 MB of RGBA


def _fail(msg, code=2):
    """Bad input: the message on stderr, exit 2 (rdsph's convention)."""
    print(msg, file=sys.stderr)
    sys.exit(code)


def _coord(out, axis):
    x = out.position
    c = out.centre
    if axis == "r" or axis == "rc":
        return np.hypot(x[:, 0] - c[0], x[:, 1] - c[1]), "distance from the centre in the x-y plane" if out.dim == 3 else "r"
    if axis == "rs":
        return np.sqrt(((x - c) ** 2).sum(axis=1)), "spherical radius"
    k = "xyz".index(axis) if axis in ("x", "y", "z") else 2
    return x[:, k], "xyz"[k]


def _slice(out):
    """2D: every particle.  3D: the lattice plane nearest the centre, normal
    to y for slabs along z, to z otherwise; whatever the particle count's
    parity, a plane of particles (the nearest one, ties to the lower)."""
    x = out.position
    if out.dim == 2:
        return np.ones(len(x), bool), 0, 1, ""
    normal = 1 if out.natural_axis == "z" else 2
    levels = np.unique(x[:, normal])
    lev = levels[np.argmin(np.abs(levels - out.centre[normal]))]
    sel = np.abs(x[:, normal] - lev) < 0.25 * out.dx
    a, b = [k for k in range(3) if k != normal]
    return sel, a, b, f" (plane {'xyz'[normal]} = {lev:g})"


def raster(out, sel, a, b, values, mask):
    """The map of a lattice plane as an image: one pixel block per particle
    of the plane sel (axes a, b) at the lattice spacing; values where mask,
    NaN elsewhere; and where there are particles at all.  Returns (image,
    present, extent) for imshow(origin="lower")."""
    x, y = out.position[sel, a], out.position[sel, b]
    dx = out.dx
    x0, y0 = x.min(), y.min()
    # a lattice plane of spacing dx: at most one pixel block a particle
    # (rdsph.read checks dx against the attribute n; files without n here)
    cells = ((x.max() - x0) / dx + 1) * ((y.max() - y0) / dx + 1)
    if not cells <= 4 * len(x) + 1024:
        raise OutputError(out.path, f"the positions are not a lattice of spacing dx = {dx:g} (their "
                          f"plane spans {cells:.3g} cells of dx for {len(x)} particles)")
    i = np.rint((x - x0) / dx).astype(int)
    j = np.rint((y - y0) / dx).astype(int)
    img = np.full((j.max() + 1, i.max() + 1), np.nan)
    present = np.zeros(img.shape, bool)
    m = mask[sel]
    img[j[m], i[m]] = values[sel][m]
    present[j, i] = True
    extent = (x0 - 0.5 * dx, x0 + (i.max() + 0.5) * dx, y0 - 0.5 * dx, y0 + (j.max() + 0.5) * dx)
    return img, present, extent


def color_limits(v):
    """Colour limits for the finite values v: their range, or, for a field
    constant to round-off (range below 1e-9 of its size), a window of 1 %
    about it so that it is drawn as one colour; and whether it is constant."""
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return 0.0, 1.0, False
    lo, hi = float(v.min()), float(v.max())
    size = max(abs(lo), abs(hi))
    if hi - lo <= 1e-9 * size or hi == lo:
        mid = 0.5 * (lo + hi)
        w = 0.01 * abs(mid) if mid != 0 else 1.0
        return mid - w, mid + w, True
    return lo, hi, False


def _profile(coord, val, wgt, dx, layered):
    ok = (wgt > 0) & np.isfinite(val)
    if not ok.any():
        return np.array([]), np.array([])
    c = coord[ok]
    if layered:  # one bin per lattice layer
        key = np.round((c - c.min()) / dx).astype(int)
    else:
        key = np.floor((c - c.min()) / dx).astype(int)
    n = key.max() + 1
    sw = np.bincount(key, wgt[ok], n)
    sv = np.bincount(key, wgt[ok] * val[ok], n)
    sc = np.bincount(key, wgt[ok] * c, n)
    has = sw > 0
    return sc[has] / sw[has], sv[has] / sw[has]


def _times(out, t):
    if t is not None:
        return [out.at(t)]
    n = len(out.times)
    if n <= 5:
        return list(range(n))
    return sorted(set(np.linspace(0, n - 1, 5).round().astype(int).tolist()))


def fields_of(out, wanted):
    if wanted:
        res = []
        for w in wanted:
            if ":" not in w or w[0] not in "CG":
                _fail(f"rdsph plot: error: --field takes C:SPECIES or G:SPECIES, got '{w}'")
            kind, sp = w.split(":", 1)
            if sp not in out.species:
                _fail(f"rdsph plot: error: no species '{sp}' in {out.path} (species: "
                      f"{_listed(out.species)})")
            if sp not in (out.C if kind == "C" else out.G):
                _fail(f"rdsph plot: error: no field {w} in {out.path} (G exists only for "
                      "species on an interface; C only when output.fields has C)")
            res.append((kind, sp))
        if len(res) > MAX_FIELDS:
            _fail(f"rdsph plot: error: {len(res)} fields asked for; one picture draws at most {MAX_FIELDS}")
        return res
    res = []
    for sp in out.species:
        # a surface-only species (soluble nowhere) has no bulk to draw
        if sp in out.C and out.soluble(sp).any():
            res.append(("C", sp))
        if sp in out.G:
            res.append(("G", sp))
    if len(res) > MAX_FIELDS:
        print(f"note: {out.path} has {len(res)} fields; drawn: the first {MAX_FIELDS} "
              f"({', '.join(f'{k}:{s}' for k, s in res[:MAX_FIELDS])}); --field chooses others")
    return res[:MAX_FIELDS]


class _Scene:
    """What every row of the picture shares: the output, the map's time and
    plane, the profile axis and times."""

    def __init__(self, out, t):
        self.out = out
        self.k_map = out.at(t) if t is not None else len(out.times) - 1
        self.sel, self.a, self.b, self.plane = _slice(out)
        self.axis = out.natural_axis
        self.coord, self.clabel = _coord(out, self.axis)
        self.layered = self.axis in ("x", "y", "z")
        self.ks = _times(out, t)


def _draw_map(sc, fig, ax_m, kind, sp, v, mask, report):
    """The map of field kind:sp (values v) at the scene's output; the map's
    entry for draw's result, or None where the field has no particle."""
    from matplotlib.colors import ListedColormap

    out, sel, a, b = sc.out, sc.sel, sc.a, sc.b
    name = "C" if kind == "C" else "Gamma"
    on = mask[sel]
    img, present, extent = raster(out, sel, a, b, v, mask)
    # where the field is not defined: grey (another phase, off the band)
    ax_m.imshow(np.where(present, 0.85, 1.0), origin="lower", extent=extent, cmap="gray",
                vmin=0, vmax=1, interpolation="nearest")
    note, entry = "", None
    if on.any():
        cmap = "viridis" if kind == "C" else "magma"
        lo, hi, const = color_limits(v[sel][on])
        im = ax_m.imshow(np.ma.masked_invalid(img), origin="lower", extent=extent, cmap=cmap,
                         vmin=lo, vmax=hi, interpolation="nearest")
        fig.colorbar(im, ax=ax_m, label=f"{name}:{sp}")
        if const:
            note = f"; constant {0.5 * (lo + hi):.6g}"
        entry = {"ax": ax_m, "field": f"{kind}:{sp}", "image": img, "extent": extent,
                 "cmap": cmap, "limits": (lo, hi)}
        # NaN or Inf (a run that failed, say): red, and said
        bad = mask & ~np.isfinite(v)
        if bad[sel].any():
            red, _, _ = raster(out, sel, a, b, np.ones(len(v)), bad)
            ax_m.imshow(np.ma.masked_invalid(red), origin="lower", extent=extent,
                        cmap=ListedColormap(["red"]), interpolation="nearest")
            note += f"; {int(bad[sel].sum())} not finite (red)"
    else:
        ax_m.text(0.5, 0.5, f"{'insoluble' if kind == 'C' else 'no interface'} in this plane",
                  transform=ax_m.transAxes, ha="center")
    ax_m.set_title(f"{name}:{sp} at t = {out.times[sc.k_map]:g}{sc.plane}{note}", fontsize=9)
    ax_m.set_aspect("equal")
    ax_m.set_xlabel("xyz"[a])
    ax_m.set_ylabel("xyz"[b])
    return entry


def _draw_profiles(sc, ax_p, kind, sp, data, mask, wgt, report):
    """Profiles of kind:sp along the natural axis at the scene's times, with
    the reference the output carries and its RMS difference."""
    out, coord = sc.out, sc.coord
    name = "C" if kind == "C" else "Gamma"
    ref = None
    if kind == "C" and out.reference is not None and "C" in out.reference:
        ref = out.reference["C"].get(sp)
    for k in sc.ks:
        bad = (wgt > 0) & ~np.isfinite(data[k])
        if bad.any():  # NaN or Inf (a run that failed, say): said
            report.append(f"note: {name}:{sp} at t = {out.times[k]:g}: {int(bad.sum())} of "
                          f"{int((wgt > 0).sum())} particles are NaN or Inf: left out of the profile"
                          + (", drawn red on the map" if k == sc.k_map else ""))
        pc, pv = _profile(coord, data[k], wgt, out.dx, sc.layered)
        if len(pc) == 0:
            continue
        line, = ax_p.plot(pc, pv, "o-" if ref is None else "o", ms=3, lw=1,
                          label=f"t = {out.times[k]:g}")
        if ref is None:
            continue
        rk = ref[k]
        ok = np.isfinite(rk) & mask
        if ok.any():
            o = np.argsort(coord[ok])
            ax_p.plot(coord[ok][o], rk[ok][o], "-", lw=1, color=line.get_color())
            ok &= np.isfinite(data[k])
            if out.times[k] > 0 and ok.any():
                err = np.sqrt(np.mean((data[k][ok] - rk[ok]) ** 2))
                report.append(f"{name}:{sp} t = {out.times[k]:g}: RMS difference from the "
                              f"{out.reference['kind']} reference {err:.4g} "
                              f"({100 * err / max(abs(rk[ok]).max(), 1e-300):.3f} % of its maximum)")
    ax_p.set_xlabel(sc.clabel)
    ax_p.set_ylabel(f"{name}:{sp}" + (" (area-weighted)" if kind == "G" else ""))
    what = "bin means (dots)" + (f", {out.reference['kind']} reference (lines)" if ref is not None else "")
    ax_p.set_title(f"profile along {sc.axis}: {what}", fontsize=9)
    ax_p.grid(alpha=0.3)
    if ax_p.lines:
        ax_p.legend(fontsize=7)


def _draw_kinetics(out, ax, ax2, report):
    """The langmuir-kinetics reference: interface-mean Gamma against the ODE."""
    ref = out.reference["G_mean"]
    for i, sp in enumerate(out.species[:MAX_FIELDS]):
        if sp not in out.m or sp not in out.area:
            continue
        A = out.area[sp].sum()
        mean = out.m[sp].sum(axis=1) / A if A > 0 else np.zeros(len(out.times))
        line, = ax.plot(out.times, mean, "o", ms=3, label=f"SPH {sp}")
        ax.plot(out.times, ref[:, i], "-", lw=1, color=line.get_color(), label=f"ODE {sp}")
        err = np.max(np.abs(mean - ref[:, i]))
        report.append(f"mean Gamma:{sp}: largest difference from the ODE {err:.3g}")
    ax.set_xlabel("t")
    ax.set_ylabel("interface-mean Gamma")
    ax.set_title("langmuir-kinetics reference: SPH (dots), ODE at the held bulk (lines)", fontsize=9)
    ax.grid(alpha=0.3)
    if ax.lines:
        ax.legend(fontsize=7)
    ax2.axis("off")


def draw(path, png, wanted=None, t=None, dpi=110):
    # the file and the fields drawn read (and checked) first: a malformed
    # file is refused before matplotlib loads
    out = read(path)
    if len(out.times) == 0:
        _fail(f"rdsph plot: error: {path} holds no output")
    flds = fields_of(out, wanted)
    if not flds:
        _fail(f"rdsph plot: error: {path} holds no C or G field to draw")
    kin = out.reference is not None and out.reference.get("kind") == "langmuir-kinetics"
    for kind, sp in flds:
        (out.C if kind == "C" else out.G)[sp]
    for sp in out.species[:MAX_FIELDS] if kin else []:
        if sp in out.m:
            out.m[sp]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = len(flds) + (1 if kin else 0)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 4.0 * rows), squeeze=False)
    sc = _Scene(out, t)
    report, maps = [], []
    for row, (kind, sp) in enumerate(flds):
        data = (out.C if kind == "C" else out.G)[sp]
        if kind == "C":
            mask = out.soluble(sp)
            wgt = mask.astype(float)
        else:
            A = out.area.get(sp, np.zeros(len(out.phase)))
            mask = A > 0
            wgt = A
        entry = _draw_map(sc, fig, axes[row][0], kind, sp, data[sc.k_map], mask, report)
        if entry is not None:
            maps.append(entry)
        _draw_profiles(sc, axes[row][1], kind, sp, data, mask, wgt, report)
    if kin:
        _draw_kinetics(out, axes[-1][0], axes[-1][1], report)
    fig.suptitle(f"{os.path.basename(path)}: {out.description}", fontsize=10)
    # a lattice of many particles gets the resolution to show each one (a
    # band one particle thick included): about 1.2 pixels a particle
    # across a map, at most 400 dpi, and the whole picture at most
    # MAX_PIXELS
    n = max((mp["image"].shape[1] for mp in maps), default=0)
    dpi = max(dpi, min(400, int(np.ceil(1.2 * n / 3.4))))
    w, h = fig.get_size_inches()
    dpi = max(10, min(dpi, int(np.sqrt(MAX_PIXELS / (w * h)))))
    fig.set_dpi(dpi)
    fig.tight_layout()
    fig.savefig(png, dpi=dpi)
    # where each map landed in the picture's pixels (rows from the top)
    height = fig.get_size_inches()[1] * dpi
    for mp in maps:
        box = mp.pop("ax").get_window_extent()
        mp["pixels"] = (box.x0, height - box.y1, box.x1, height - box.y0)
    plt.close(fig)
    out.close()
    for line in report:
        print(line)
    print(f"wrote {png}")
    return maps


def main(argv=None):
    ap = argparse.ArgumentParser(prog="rdsph plot", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("output", metavar="OUT.h5")
    ap.add_argument("-o", dest="png", metavar="PNG", help="picture to write (default: OUT.png)")
    ap.add_argument("--field", action="append", metavar="C:SP|G:SP",
                    help="draw this field (repeatable; default: every species, C and Gamma)")
    ap.add_argument("--time", type=float, metavar="T", help="the output nearest T (default: the last)")
    ap.add_argument("--dpi", type=int, default=110)
    a = ap.parse_args(argv)
    if not os.path.exists(a.output):
        _fail(f"rdsph plot: error: {a.output}: No such file or directory")
    if a.time is not None and not np.isfinite(a.time):
        _fail(f"rdsph plot: error: --time takes a finite number, got '{a.time}'")
    if not 10 <= a.dpi <= 1000:
        _fail(f"rdsph plot: error: --dpi takes an integer in [10, 1000], got '{a.dpi}'")
    png = a.png or (a.output[:-3] if a.output.endswith(".h5") else a.output) + ".png"
    try:
        draw(a.output, png, a.field, a.time, a.dpi)
    except OutputError as e:  # the file is not a well-formed output
        _fail(f"rdsph plot: error: {e}")
    except OSError as e:  # the file vanished, or the picture cannot be written
        _fail(" ".join(f"rdsph plot: error: {a.output}: {e}".splitlines()))
    except MemoryError:
        _fail(f"rdsph plot: error: {a.output}: out of memory drawing it", 1)
    except Exception as e:  # rdsph plot's own failure: one line, RDSPH_DEBUG=1 for the traceback
        if os.environ.get("RDSPH_DEBUG"):
            raise
        _fail(" ".join(f"rdsph plot: error: {a.output}: drawing it failed ({type(e).__name__}: {e}; "
                       "RDSPH_DEBUG=1 shows where)".splitlines()), 1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
