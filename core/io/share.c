/* share.c — the particles of an output in the serial order, and in a
 * distributed run (par.h) each rank's share of them: every rank fills its
 * particles [q0, q1) of a field and writes them into the one file
 * (collectively, rdsph_h5_share). */
#include <stdlib.h>
#include <string.h>

#include "output.h"
#include "output_impl.h"

int rdsph_output_lattice(rdsph_output *o, const rdsph_sim *s)
{
    const rdsph_lattice *L = &s->sc.L;
    o->nint = L->nint;
    o->lat = malloc(sizeof(long) * L->nint);
    o->buf = malloc(sizeof(double) * L->nint); /* one field */
    const int nr = rdsph_par_on(L) ? L->par->size : 1;
    o->qa = malloc(sizeof(long) * (size_t)(nr + 1));
    if (!o->lat || !o->buf || !o->qa)
        return -1;
    /* this rank's interior particles: whole planes of the slowest axis,
     * consecutive in the serial order (all of them in a serial run) */
    const int ax = L->dim == 3 ? 2 : 1;
    int a, b;
    rdsph_par_rows(L, ax, &a, &b);
    const size_t per = L->nint / (size_t)L->n[ax];
    o->q0 = (size_t)(a - L->g[ax]) * per, o->q1 = (size_t)(b - L->g[ax]) * per;
    rdsph_par_ranges(L, (long)(o->q1 - o->q0), o->qa);
    size_t n = 0;
    for (int z = L->g[2]; z < L->g[2] + L->n[2]; z++)
        for (int y = L->g[1]; y < L->g[1] + L->n[1]; y++) {
            if (n + (size_t)L->n[0] <= o->q0 || n >= o->q1) {
                n += (size_t)L->n[0]; /* another rank's: not touched */
                continue;
            }
            for (int x = L->g[0]; x < L->g[0] + L->n[0]; x++)
                o->lat[n++] = (long)rdsph_lat_index(L, x, y, z);
        }
    return 0;
}

/* This rank's share of band b's band-order datasets: its own entries, at
 * *off, n of them, in rank order (the serial band order); returns the
 * band's total.  Collective. */
long rdsph_output_band_share(const rdsph_sim *s, const rdsph_band *b, long *off, long *n)
{
    const rdsph_lattice *L = &s->sc.L;
    long e0, e1;
    rdsph_par_span(L, b->idx, (long)b->nbi, &e0, &e1);
    const int nr = rdsph_par_on(L) ? L->par->size : 1;
    long ra[1025], *a = nr < 1024 ? ra : malloc(sizeof(long) * (size_t)(nr + 1));
    if (!a)
        exit(rdsph_par_abort(RDSPH_EFAIL));
    rdsph_par_ranges(L, e1 - e0, a);
    const int me = rdsph_par_on(L) ? L->par->rank : 0;
    *off = a[me], *n = e1 - e0;
    const long total = a[nr];
    if (a != ra)
        free(a);
    return total;
}

/* The area per particle of species sp (summed over its interfaces) in
 * o->buf, rank 0's complete; 0 if no interface carries it. */
int rdsph_output_surface_area(rdsph_output *o, const rdsph_sim *s, int sp)
{
    const rdsph_case *c = s->c;
    for (size_t q = o->q0; q < o->q1; q++)
        o->buf[q] = 0;
    int on_surface = 0;
    for (int k = 0; k < c->nif; k++)
        for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k); a++)
            if (c->ifc[k].slot_species[a] == sp) {
                on_surface = 1;
                const rdsph_band *b = s->sc.band[k];
                for (size_t q = o->q0; q < o->q1; q++) {
                    int e = b->map[o->lat[q]];
                    if (e >= 0)
                        o->buf[q] += b->A[e];
                }
            }
    return on_surface;
}
