/* par.c — the slab decomposition over MPI ranks, its halo messages, the
 * step's agreement and the gathering for outputs (par.h).  Without MPI
 * (RDSPH_MPI undefined) one rank, and every function is the identity. */
#include "par.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the slab group of lattice plane p: slab boundaries lie between groups */
static int group(const rdsph_lattice *L, int axis, long p)
{
    const long k = p - L->g[axis];
    return k < 0 ? 0 : (int)(k / RDSPH_PAR_PLANES);
}

long rdsph_par_blocks(const rdsph_lattice *L, const long *idx, long n, long max, long *start)
{
    const int axis = L->dim == 3 ? 2 : 1;
    const long plane = axis == 2 ? (long)L->N[0] * L->N[1] : (long)L->N[0];
    long nb = 0;
    for (long e = 0; e < n; e++)
        if (e == 0 || e - start[nb - 1] >= max ||
            group(L, axis, idx[e] / plane) != group(L, axis, idx[e - 1] / plane))
            start[nb++] = e;
    start[nb] = n;
    return nb;
}

static int axis_of(const rdsph_lattice *L)
{
    return L->dim == 3 ? 2 : 1;
}

static long plane_of(const rdsph_lattice *L)
{
    return L->dim == 3 ? (long)L->N[0] * L->N[1] : (long)L->N[0];
}

/* the planes' partial sums part[0, N[axis]) combined in order: the owned
 * ones are this rank's, the others come from their owners */
static double planes_total(const rdsph_lattice *L, double *part);

double rdsph_par_psum(const rdsph_lattice *L, const long *idx, long n, const double *a,
                      const double *b)
{
    const int np = L->N[axis_of(L)];
    const long pl = plane_of(L);
    double part[4096], *pt = np <= 4096 ? part : malloc(sizeof(double) * (size_t)np);
    if (!pt)
        return NAN;
    int p0 = 0, p1 = np;
    if (rdsph_par_on(L))
        p0 = L->par->own_lo, p1 = L->par->own_hi;
#pragma omp parallel for schedule(dynamic, 4) if (n >= RDSPH_PAR_GRAIN)
    for (int p = p0; p < p1; p++) {
        const long e0 = rdsph_par_lower(idx, n, p * pl), e1 = rdsph_par_lower(idx, n, (p + 1) * pl);
        double s = 0;
        if (b) {
#pragma omp simd reduction(+ : s)
            for (long e = e0; e < e1; e++)
                s += a[e] * b[e];
        } else {
#pragma omp simd reduction(+ : s)
            for (long e = e0; e < e1; e++)
                s += a[e];
        }
        pt[p] = s;
    }
    const double t = planes_total(L, pt);
    if (pt != part)
        free(pt);
    return t;
}

double rdsph_par_lsum(const rdsph_lattice *L, const double *f)
{
    return rdsph_par_lsum_w(L, f, NULL);
}

double rdsph_par_lsum_w(const rdsph_lattice *L, const double *f, const double *w)
{
    const int ax = axis_of(L), np = L->N[ax];
    double part[4096], *pt = np <= 4096 ? part : malloc(sizeof(double) * (size_t)np);
    if (!pt)
        return NAN;
    int p0 = L->g[ax], p1 = L->g[ax] + L->n[ax];
    rdsph_par_rows(L, ax, &p0, &p1);
#pragma omp parallel for schedule(dynamic, 1) if (L->nint >= RDSPH_PAR_GRAIN)
    for (int p = p0; p < p1; p++) {
        double s = 0;
        const int z0 = ax == 2 ? p : 0, z1 = ax == 2 ? p + 1 : 1;
        const int y0 = ax == 2 ? L->g[1] : p, y1 = ax == 2 ? L->g[1] + L->n[1] : p + 1;
        for (int z = z0; z < z1; z++)
            for (int y = y0; y < y1; y++) {
                const size_t base = rdsph_lat_index(L, L->g[0], y, z);
                const double *r = f + base;
                if (w) {
                    const double *v = w + base;
#pragma omp simd reduction(+ : s)
                    for (int x = 0; x < L->n[0]; x++)
                        s += r[x] * v[x];
                } else {
#pragma omp simd reduction(+ : s)
                    for (int x = 0; x < L->n[0]; x++)
                        s += r[x];
                }
            }
        pt[p] = s;
    }
    for (int p = 0; p < np; p++)
        if (p < L->g[ax] || p >= L->g[ax] + L->n[ax])
            pt[p] = 0;
    const double t = planes_total(L, pt);
    if (pt != part)
        free(pt);
    return t;
}

#ifdef RDSPH_MPI
#include <mpi.h>

static int started;       /* MPI_Init called by rdsph_par_init */
static double sent_bytes; /* halo traffic of this rank: bytes and messages sent */
static long sent_msgs;
static double halo_seconds; /* and the wall time spent in them */

void rdsph_par_traffic(double *bytes, long *messages, double *seconds)
{
    *bytes = sent_bytes, *messages = sent_msgs, *seconds = halo_seconds;
}

static double planes_total(const rdsph_lattice *L, double *part)
{
    const int np = L->N[axis_of(L)];
    if (rdsph_par_on(L)) {
        const rdsph_par *p = L->par;
        int cnt[1024], dsp[1024];
        int *c = p->size <= 1024 ? cnt : malloc(sizeof(int) * (size_t)p->size);
        int *d = p->size <= 1024 ? dsp : malloc(sizeof(int) * (size_t)p->size);
        if (!c || !d)
            MPI_Abort(*(const MPI_Comm *)p->comm, 1);
        for (int r = 0; r < p->size; r++)
            c[r] = p->lo[r + 1] - p->lo[r], d[r] = p->lo[r];
        MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, part, c, d, MPI_DOUBLE,
                       *(const MPI_Comm *)p->comm);
        if (c != cnt)
            free(c), free(d);
    }
    double t = 0;
    for (int q = 0; q < np; q++)
        t += part[q];
    return t;
}

int rdsph_par_init(int *argc, char ***argv, int *rank)
{
    *rank = 0;
    /* a launcher's environment: Open MPI's mpirun, PMIx (srun, prterun), MPICH's PMI */
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_SIZE"))
        return 1;
    int provided;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        return 1;
    started = 1;
    int size;
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return size;
}

void rdsph_par_finalize(void)
{
    if (started)
        MPI_Finalize();
    started = 0;
}

int rdsph_par_abort(int code)
{
    if (started)
        MPI_Abort(MPI_COMM_WORLD, code);
    return code;
}

static MPI_Comm comm_of(const rdsph_par *p)
{
    return *(const MPI_Comm *)p->comm;
}

/* the entries of the ascending list idx[0, n) in planes [p0, p1) */
static void list_span(const rdsph_par *p, const long *idx, long n, long p0, long p1, long *a,
                      long *e)
{
    *a = rdsph_par_lower(idx, n, p0 * (long)p->plane);
    *e = rdsph_par_lower(idx, n, p1 * (long)p->plane);
}

/* the ranks below and above this one's slab (or MPI_PROC_NULL), and the
 * communicator */
static MPI_Comm around(const rdsph_lattice *L, int *down, int *up)
{
    const rdsph_par *p = L->par;
    *down = p->rank > 0 ? p->rank - 1 : MPI_PROC_NULL;
    *up = p->rank < p->size - 1 ? p->rank + 1 : MPI_PROC_NULL;
    return comm_of(p);
}

void rdsph_par_halo(const rdsph_lattice *L, double *f, int nf, size_t stride)
{
    if (!rdsph_par_on(L))
        return;
    int down, up;
    const MPI_Comm c = around(L, &down, &up);
    const rdsph_par *p = L->par;
    const size_t n = p->plane * RDSPH_PAR_HALO;
    const int cnt = (int)n;
    sent_bytes += (double)nf * (double)((down != MPI_PROC_NULL) + (up != MPI_PROC_NULL)) *
                  (double)n * sizeof(double);
    sent_msgs += (long)nf * ((down != MPI_PROC_NULL) + (up != MPI_PROC_NULL));
    const double t0 = MPI_Wtime();
    for (int a = 0; a < nf; a++) {
        double *g = f + (size_t)a * stride;
        const size_t lo = (size_t)p->own_lo * p->plane, hi = (size_t)p->own_hi * p->plane;
        /* my lowest planes down, the upper neighbour's lowest into my halo above */
        MPI_Sendrecv(g + lo, down == MPI_PROC_NULL ? 0 : cnt, MPI_DOUBLE, down, 1, g + hi,
                     up == MPI_PROC_NULL ? 0 : cnt, MPI_DOUBLE, up, 1, c, MPI_STATUS_IGNORE);
        /* my highest planes up, the lower neighbour's highest into my halo below */
        MPI_Sendrecv(up == MPI_PROC_NULL ? g : g + hi - n, up == MPI_PROC_NULL ? 0 : cnt,
                     MPI_DOUBLE, up, 2, down == MPI_PROC_NULL ? g : g + lo - n,
                     down == MPI_PROC_NULL ? 0 : cnt, MPI_DOUBLE, down, 2, c, MPI_STATUS_IGNORE);
    }
    halo_seconds += MPI_Wtime() - t0;
}

void rdsph_par_halo_list(const rdsph_lattice *L, const long *idx, long n, double *f)
{
    if (!rdsph_par_on(L))
        return;
    int down, up;
    const MPI_Comm c = around(L, &down, &up);
    const rdsph_par *p = L->par;
    const long H = RDSPH_PAR_HALO, lo = p->own_lo, hi = p->own_hi;
    long s0, s1, r0, r1;
    /* lowest planes down; the upper neighbour's lowest into the halo above */
    list_span(p, idx, n, lo, lo + H, &s0, &s1);
    list_span(p, idx, n, hi, hi + H, &r0, &r1);
    sent_bytes += down == MPI_PROC_NULL ? 0 : (double)(s1 - s0) * sizeof(double);
    sent_msgs += down != MPI_PROC_NULL;
    const double t0 = MPI_Wtime();
    MPI_Sendrecv(f + s0, down == MPI_PROC_NULL ? 0 : (int)(s1 - s0), MPI_DOUBLE, down, 3, f + r0,
                 up == MPI_PROC_NULL ? 0 : (int)(r1 - r0), MPI_DOUBLE, up, 3, c, MPI_STATUS_IGNORE);
    list_span(p, idx, n, hi - H, hi, &s0, &s1);
    list_span(p, idx, n, lo - H, lo, &r0, &r1);
    sent_bytes += up == MPI_PROC_NULL ? 0 : (double)(s1 - s0) * sizeof(double);
    sent_msgs += up != MPI_PROC_NULL;
    MPI_Sendrecv(f + s0, up == MPI_PROC_NULL ? 0 : (int)(s1 - s0), MPI_DOUBLE, up, 4, f + r0,
                 down == MPI_PROC_NULL ? 0 : (int)(r1 - r0), MPI_DOUBLE, down, 4, c,
                 MPI_STATUS_IGNORE);
    halo_seconds += MPI_Wtime() - t0;
}

int rdsph_par_agree(const rdsph_lattice *L, int rc, char *msg, size_t len, int *flags, int nflags)
{
    if (!rdsph_par_on(L))
        return rc;
    const rdsph_par *p = L->par;
    const MPI_Comm c = comm_of(p);
    /* whether any failed, the lowest failing rank (as -rank: a maximum),
     * the flags; then that rank's code and message */
    int v[9] = {rc != 0, rc ? -p->rank : -p->size}, w[9];
    for (int i = 0; i < nflags && i < 7; i++)
        v[2 + i] = flags[i];
    MPI_Allreduce(v, w, 2 + (nflags < 7 ? nflags : 7), MPI_INT, MPI_MAX, c);
    for (int i = 0; i < nflags && i < 7; i++)
        flags[i] = w[2 + i];
    if (!w[0])
        return 0;
    int code = rc;
    MPI_Bcast(&code, 1, MPI_INT, -w[1], c);
    if (msg)
        MPI_Bcast(msg, (int)len, MPI_CHAR, -w[1], c);
    return code;
}

double rdsph_par_max(const rdsph_lattice *L, double v, double *payload)
{
    if (!rdsph_par_on(L))
        return v;
    const MPI_Comm c = comm_of(L->par);
    struct {
        double v;
        int r;
    } in = {isnan(v) ? -HUGE_VAL : v, L->par->rank}, out;
    MPI_Allreduce(&in, &out, 1, MPI_DOUBLE_INT, MPI_MAXLOC, c);
    if (payload)
        MPI_Bcast(payload, 1, MPI_DOUBLE, out.r, c);
    return out.v == -HUGE_VAL && isnan(v) ? v : out.v;
}

int rdsph_par_any(const rdsph_lattice *L, int flag)
{
    if (!rdsph_par_on(L))
        return flag;
    int f = flag != 0, o;
    MPI_Allreduce(&f, &o, 1, MPI_INT, MPI_MAX, comm_of(L->par));
    return o;
}

void rdsph_par_sum(const rdsph_lattice *L, const double *v, double *out, int n)
{
    if (!rdsph_par_on(L)) {
        memmove(out, v, sizeof(double) * (size_t)n);
        return;
    }
    MPI_Allreduce(v, out, n, MPI_DOUBLE, MPI_SUM, comm_of(L->par));
}

void rdsph_par_scatter(const rdsph_lattice *L, void *f, const long *a, size_t unit)
{
    if (!rdsph_par_on(L))
        return;
    const rdsph_par *p = L->par;
    int *cnt = malloc(sizeof(int) * (size_t)p->size), *dsp = malloc(sizeof(int) * (size_t)p->size);
    if (!cnt || !dsp)
        MPI_Abort(comm_of(p), 1);
    MPI_Datatype u;
    MPI_Type_contiguous((int)unit, MPI_BYTE, &u);
    MPI_Type_commit(&u);
    for (int r = 0; r < p->size; r++)
        cnt[r] = (int)(a[r + 1] - a[r]), dsp[r] = (int)a[r];
    if (p->rank == 0)
        MPI_Scatterv(f, cnt, dsp, u, MPI_IN_PLACE, cnt[0], u, 0, comm_of(p));
    else
        MPI_Scatterv(NULL, NULL, NULL, u, (char *)f + (size_t)a[p->rank] * unit, cnt[p->rank], u, 0,
                     comm_of(p));
    MPI_Type_free(&u);
    free(cnt), free(dsp);
}

void rdsph_par_ranges(const rdsph_lattice *L, long n, long *a)
{
    if (!rdsph_par_on(L)) {
        a[0] = 0, a[1] = n;
        return;
    }
    const rdsph_par *p = L->par;
    MPI_Allgather(&n, 1, MPI_LONG, a + 1, 1, MPI_LONG, comm_of(p));
    a[0] = 0;
    for (int r = 0; r < p->size; r++)
        a[r + 1] += a[r];
}

void rdsph_par_bcast(const rdsph_lattice *L, void *buf, size_t bytes)
{
    if (!rdsph_par_on(L))
        return;
    const size_t chunk = (size_t)1 << 30;
    for (size_t o = 0; o < bytes; o += chunk)
        MPI_Bcast((char *)buf + o, (int)(bytes - o < chunk ? bytes - o : chunk), MPI_BYTE, 0,
                  comm_of(L->par));
}

int rdsph_par_open(rdsph_par *par)
{
    memset(par, 0, sizeof *par);
    par->size = 1;
    if (!started)
        return 1;
    MPI_Comm_size(MPI_COMM_WORLD, &par->size);
    if (par->size == 1)
        return 1;
    par->comm = malloc(sizeof(MPI_Comm));
    if (!par->comm)
        return -1;
    const int dims[1] = {par->size}, periods[1] = {0};
    MPI_Cart_create(MPI_COMM_WORLD, 1, dims, periods, 0, (MPI_Comm *)par->comm);
    MPI_Comm_rank(*(MPI_Comm *)par->comm, &par->rank);
    return par->size;
}

void rdsph_par_fini(rdsph_par *par)
{
    if (par->comm)
        MPI_Comm_free((MPI_Comm *)par->comm);
    free(par->comm), free(par->lo), free(par->weight);
    memset(par, 0, sizeof *par);
}

#else /* no MPI: one rank */

void rdsph_par_traffic(double *bytes, long *messages, double *seconds)
{
    *bytes = 0, *messages = 0, *seconds = 0;
}

static double planes_total(const rdsph_lattice *L, double *part)
{
    double t = 0;
    for (int q = 0; q < L->N[axis_of(L)]; q++)
        t += part[q];
    return t;
}

int rdsph_par_init(int *argc, char ***argv, int *rank)
{
    (void)argc, (void)argv;
    *rank = 0;
    return 1;
}
void rdsph_par_finalize(void) {}
int rdsph_par_abort(int code)
{
    return code;
}
void rdsph_par_halo(const rdsph_lattice *L, double *f, int nf, size_t stride)
{
    (void)L, (void)f, (void)nf, (void)stride;
}
void rdsph_par_halo_list(const rdsph_lattice *L, const long *idx, long n, double *f)
{
    (void)L, (void)idx, (void)n, (void)f;
}
int rdsph_par_agree(const rdsph_lattice *L, int rc, char *msg, size_t len, int *flags, int nflags)
{
    (void)L, (void)msg, (void)len, (void)flags, (void)nflags;
    return rc;
}
double rdsph_par_max(const rdsph_lattice *L, double v, double *payload)
{
    (void)L, (void)payload;
    return v;
}
int rdsph_par_any(const rdsph_lattice *L, int flag)
{
    (void)L;
    return flag;
}
void rdsph_par_sum(const rdsph_lattice *L, const double *v, double *out, int n)
{
    (void)L;
    memmove(out, v, sizeof(double) * (size_t)n);
}
int rdsph_par_open(rdsph_par *par)
{
    memset(par, 0, sizeof *par);
    par->size = 1;
    return 1;
}
void rdsph_par_fini(rdsph_par *par)
{
    memset(par, 0, sizeof *par);
}
void rdsph_par_scatter(const rdsph_lattice *L, void *f, const long *a, size_t unit)
{
    (void)L, (void)f, (void)a, (void)unit;
}
void rdsph_par_ranges(const rdsph_lattice *L, long n, long *a)
{
    (void)L;
    a[0] = 0, a[1] = n;
}
void rdsph_par_bcast(const rdsph_lattice *L, void *buf, size_t bytes)
{
    (void)L, (void)buf, (void)bytes;
}
#endif
