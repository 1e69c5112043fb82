/* geometry.h — rasterise a case's geometry onto the lattice: phase labels
 * from primitives (later wins), voxel images and the seeded porous
 * generators; region masks for initial data and reservoirs. */
#ifndef RDSPH_GEOMETRY_H
#define RDSPH_GEOMETRY_H

#include "../case/case.h"
#include "../lattice/lattice.h"

/* The resolved geometry of a case on a lattice: the case's shapes plus the
 * voxels of its generated structures (porous generators), which depend on
 * the lattice and so are not part of the case.  The case is read-only. */
typedef struct rdsph_geometry {
    const rdsph_case *c;
    int n[3]; /* interior lattice the generated voxels cover */
    int ngen, cap;
    int analytic;              /* every phase shape is analytic (rdsph_geometry_analytic) */
    const rdsph_shape **shape; /* generated shapes ... */
    unsigned char **vox;       /* ... and their voxels over the interior lattice */
} rdsph_geometry;

/* Generate the lattice-dependent shapes of the case: those of its
 * geometry (RDSPH_GEO_PHASES), of its initial regions and reservoirs
 * (RDSPH_GEO_REGIONS), or both. */
enum { RDSPH_GEO_PHASES = 1, RDSPH_GEO_REGIONS = 2 };
int rdsph_geometry_init(rdsph_geometry *g, const rdsph_case *c, const rdsph_lattice *L, int parts,
                        rdsph_err *err);
void rdsph_geometry_fini(rdsph_geometry *g);

/* Fill L->phase (interior, then ghosts by mirror). */
void rdsph_geometry_rasterise(const rdsph_geometry *g, rdsph_lattice *L);

/* Phase at an arbitrary point. */
int rdsph_geometry_phase_at(const rdsph_geometry *g, const double *x);

/* Fraction of the lattice cell of particle i covered by phase p, by
 * supersampling the geometry (sub x sub [x sub] points). */
double rdsph_geometry_fraction(const rdsph_geometry *g, const rdsph_lattice *L, size_t i, int p,
                               int sub);
/* The same for the phases map[] sends to class cls (NULL: the phases). */
double rdsph_geometry_fraction_of(const rdsph_geometry *g, const rdsph_lattice *L, size_t i,
                                  const unsigned char *map, int cls, int sub);

/* 1 if every shape of the phase geometry is voxels on the lattice's own
 * cells (porous generators; images of the lattice's size): each cell then
 * lies in one phase, and no wall cuts a cell. */
int rdsph_geometry_cell_aligned(const rdsph_geometry *g);

/* Distance t from x along the unit vector dir to the first point that is
 * not in phase p, within tmax; NaN if there is none.  Exact on a
 * cell-aligned geometry (the cells the ray crosses, in turn); otherwise 32
 * samples, then bisection to 2.5e-11 tmax in the first interval that ends
 * outside p. */
double rdsph_geometry_exit(const rdsph_geometry *g, const double *x, const double *dir, int p,
                           double tmax);

/* 1 if every shape of the phase geometry is analytic (no voxel images or
 * porous generators): each phase then has a signed distance. */
int rdsph_geometry_analytic(const rdsph_geometry *g);

/* Unit normal at x of the boundary of phase p, pointing into p: the
 * gradient of the phase's signed distance (analytic: that of the shape
 * whose surface is nearest in the phases' order).  -1 where
 * the geometry is not analytic or there is no boundary of p. */
int rdsph_geometry_normal(const rdsph_geometry *g, int p, const double *x, double *n);

/* The signed distance of phase p at x (> 0 inside p) and the unit normal n
 * (pointing into p), so that x - d n is the nearest point of p's boundary;
 * NaN where the geometry is not analytic or p has no boundary. */
double rdsph_geometry_distance(const rdsph_geometry *g, int p, const double *x, double *n);

/* Mask (1 = inside) of a shape of the case over all particles (ghost
 * positions too). */
void rdsph_geometry_mask(const rdsph_geometry *g, const rdsph_lattice *L, const rdsph_shape *s,
                         unsigned char *mask);

/* Porous generator on its own: label[i] = 1 for solid over an nx*ny*nz grid
 * of spacing dx; hits the porosity (pore fraction) as closely as the grid
 * allows.  Bit-for-bit reproducible from the seed. */
int rdsph_porous_generate(int gen, double porosity, double feature, unsigned long seed, int dim,
                          const int *n, double dx, unsigned char *label);

#endif
