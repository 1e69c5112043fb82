/* par.h — distributed runs: the lattice split over MPI ranks in slabs along
 * its slowest axis (z in 3D, y in 2D), as SWIFT and LAMMPS split theirs
 * over a Cartesian communicator (MPI_Cart_create; here one dimension).
 *
 * Each rank builds its scene, band and fields on the planes it owns and
 * RDSPH_PAR_WINDOW more each side (its window: L->w0, L->w1), with the
 * same arithmetic as a serial run there, so that the decomposition never
 * changes a particle's phase, area or wall lead.  In the step each rank
 * applies the effects to the particles it owns, a slab of whole lattice
 * planes, and brings the RDSPH_PAR_HALO planes on either side of it up to
 * date from its neighbours after each effect that writes a field the next
 * ones read (halo messages, MPI_Sendrecv).  A particle's update reads
 * only particles within the stencil (3 planes), sums run plane by plane
 * (rdsph_par_psum), so results are bitwise independent of the number of
 * ranks.  Slab boundaries fall on multiples of RDSPH_PAR_PLANES interior
 * planes; the exchange's blocks of particles (whose backward-Euler
 * fallback is decided per block) never cross one.
 *
 * Outputs: every rank writes its particles' rows of the one file
 * collectively (parallel HDF5, io/h5util.c).
 *
 * In a build without MPI (the default), and in an MPI build started
 * without mpirun/srun, L->par is NULL and every helper here is the serial
 * identity.  Private to the core. */
#ifndef RDSPH_PAR_H
#define RDSPH_PAR_H

#include <stddef.h>

#include "../lattice/lattice.h"
#include "../util.h"

/* planes of the halo each side of a slab: the stencil's reach (3) and one
 * more, for a block of eight lanes that spans the end of one row and the
 * start of the next (2D) */
#define RDSPH_PAR_HALO 4
/* slab boundaries fall on multiples of this many interior planes */
#define RDSPH_PAR_PLANES 4
/* the planes a rank holds beyond its own each side: the set-up (the band,
 * its areas and wall leads) is computed there, correct on the rank's own
 * planes and its halo (its chain of stencils reaches about 25 planes) */
#define RDSPH_PAR_WINDOW 32
/* a plane sum over fewer entries runs on one thread */
#define RDSPH_PAR_GRAIN rdsph_omp_grain /* util.h */

typedef struct rdsph_par {
    int rank, size;
    int axis;           /* the decomposed axis: the lattice's slowest (2 in 3D, 1 in 2D) */
    size_t plane;       /* particles in one lattice plane of that axis */
    int *lo;            /* size + 1 entries: rank r owns lattice planes [lo[r], lo[r + 1]) */
    double *weight;     /* size: the load of each slab (particles + 6 x band particles) */
    size_t i0, i1;      /* this rank's particles: linear indices [i0, i1) */
    int own_lo, own_hi; /* its planes */
    void *comm;         /* the Cartesian communicator (MPI_Comm) */
} rdsph_par;

/* Is L split over more than one rank? */
static inline int rdsph_par_on(const rdsph_lattice *L)
{
    return L->par && L->par->size > 1;
}

/* The interior planes along the decomposed axis that this rank owns,
 * [*a, *b) in lattice coordinates; for loops over y (2D) or z (3D).  The
 * serial run owns all of them. */
static inline void rdsph_par_rows(const rdsph_lattice *L, int axis, int *a, int *b)
{
    *a = L->g[axis], *b = L->g[axis] + L->n[axis];
    if (L->par && L->par->axis == axis) {
        if (L->par->own_lo > *a)
            *a = L->par->own_lo;
        if (L->par->own_hi < *b)
            *b = L->par->own_hi;
    }
}

/* First position in the ascending list v[0, n) not below x. */
static inline long rdsph_par_lower(const long *v, long n, long x)
{
    long lo = 0, hi = n;
    while (lo < hi) {
        const long mid = lo + (hi - lo) / 2;
        if (v[mid] < x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* The entries of the ascending particle list v[0, n) that this rank owns:
 * [*a, *b). */
static inline void rdsph_par_span(const rdsph_lattice *L, const long *v, long n, long *a, long *b)
{
    if (!rdsph_par_on(L)) {
        *a = 0, *b = n;
        return;
    }
    *a = rdsph_par_lower(v, n, (long)L->par->i0);
    *b = rdsph_par_lower(v, n, (long)L->par->i1);
}

/* Does this rank own particle i? */
static inline int rdsph_par_owns(const rdsph_lattice *L, long i)
{
    return !L->par || ((size_t)i >= L->par->i0 && (size_t)i < L->par->i1);
}

/* Does the block of eight lanes from lattice index i hold any particle
 * this rank owns? */
static inline int rdsph_par_block(const rdsph_lattice *L, long i)
{
    return !L->par || ((size_t)i < L->par->i1 && (size_t)i + 8 > L->par->i0);
}

/* The halo: the RDSPH_PAR_HALO planes beyond each end of this rank's
 * slab, from the neighbours that own them.  nf lattice fields f,
 * f + stride, ... (nf = 1 for one field). */
void rdsph_par_halo(const rdsph_lattice *L, double *f, int nf, size_t stride);
/* The same for a field on the entries of an ascending particle list
 * idx[0, n) (a band's interior entries: its mirror images are the
 * caller's, rdsph_band_mirror). */
void rdsph_par_halo_list(const rdsph_lattice *L, const long *idx, long n, double *f);

/* The halo traffic this rank has sent so far: bytes, messages, and the
 * wall time spent in the exchanges (waiting for the neighbours included). */
void rdsph_par_traffic(double *bytes, long *messages, double *seconds);

/* Combine a step's outcome over the ranks: the lowest failing rank's code
 * is returned and its failure message replaces msg (len bytes) on every
 * rank (code and message agree; 0 when no rank failed).  flags[0, nflags) are or-ed over the ranks
 * (interrupts). */
int rdsph_par_agree(const rdsph_lattice *L, int rc, char *msg, size_t len, int *flags, int nflags);

/* Sums that do not depend on the decomposition: each lattice plane of the
 * decomposed axis summed on its own (in entry order, vectorised alike in
 * every run), then the planes in order, whichever rank owns them; the
 * same bits on any number of ranks and threads.  Collective.
 *   rdsph_par_psum: sum of a[e] b[e] (b NULL: a[e]) over the entries of
 *   the ascending particle list idx[0, n) (a band's, or a solve's unknowns);
 *   rdsph_par_lsum: sum of a lattice field over the interior particles. */
double rdsph_par_psum(const rdsph_lattice *L, const long *idx, long n, const double *a,
                      const double *b);
double rdsph_par_lsum(const rdsph_lattice *L, const double *f);
/* The same of f w (w NULL: of f). */
double rdsph_par_lsum_w(const rdsph_lattice *L, const double *f, const double *w);

/* The largest v over the ranks; with payload: the payload of the lowest
 * rank that holds it too (a serial run's first).  Collective. */
double rdsph_par_max(const rdsph_lattice *L, double v, double *payload);
/* Or of flag over the ranks.  Collective. */
int rdsph_par_any(const rdsph_lattice *L, int flag);

/* Sum v[0, n) over the ranks into out (every rank). */
void rdsph_par_sum(const rdsph_lattice *L, const double *v, double *out, int n);

/* Rank 0's ranges [a[r], a[r + 1]) of f to each rank r, in units of
 * `unit` bytes.  Collective. */
void rdsph_par_scatter(const rdsph_lattice *L, void *f, const long *a, size_t unit);
/* The ranks' counts n in rank order, as ranges a[0, size] (prefix sums,
 * every rank).  Collective. */
void rdsph_par_ranges(const rdsph_lattice *L, long n, long *a);
/* bytes of buf from rank 0 to every rank.  Collective. */
void rdsph_par_bcast(const rdsph_lattice *L, void *buf, size_t bytes);
/* The ranks of MPI_COMM_WORLD on a one-dimensional Cartesian communicator
 * (rank, size, comm set; the slabs are the caller's: integrate/distribute.c);
 * returns the number of ranks (1: a serial run), -1 if out of memory. */
int rdsph_par_open(rdsph_par *par);
void rdsph_par_fini(rdsph_par *par);

/* The ascending particle list idx[0, n) in blocks of at most max
 * consecutive entries, none spanning two slab groups: block q is entries
 * [start[q], start[q + 1]) (start has room for n + 1); returns the number
 * of blocks.  The same in every run, whatever the number of ranks. */
long rdsph_par_blocks(const rdsph_lattice *L, const long *idx, long n, long max, long *start);

/* MPI: start when launched by mpirun or srun (more than one rank, or a
 * launcher's environment); returns the number of ranks (1 otherwise, or
 * without MPI) and sets *rank. */
int rdsph_par_init(int *argc, char ***argv, int *rank);
void rdsph_par_finalize(void);
int rdsph_par_abort(int code);

#endif
