/* geometry.h — rasterise a case's geometry onto the lattice: phase labels
 * from primitives (later wins), voxel images and the seeded porous
 * generators; region masks for initial data and reservoirs. */
#ifndef RDSPH_GEOMETRY_H
#define RDSPH_GEOMETRY_H

#include "../case/case.h"
#include "../lattice/lattice.h"

/* Fill L->phase (interior, then ghosts by mirror).  Generated shapes are
 * rasterised onto the lattice here. */
int rdsph_geometry_rasterise(rdsph_case *c, rdsph_lattice *L, rdsph_err *err);

/* Phase at an arbitrary point (after rasterise has resolved the shapes). */
int rdsph_geometry_phase_at(const rdsph_case *c, const double *x);

/* Fraction of the lattice cell of particle i covered by phase p, by
 * supersampling the geometry (sub x sub [x sub] points). */
double rdsph_geometry_fraction(const rdsph_case *c, const rdsph_lattice *L, size_t i, int p,
                               int sub);

/* Mask (1 = inside) of a shape over all particles (ghost positions too). */
int rdsph_geometry_mask(const rdsph_case *c, const rdsph_lattice *L, rdsph_shape *s,
                        unsigned char *mask, rdsph_err *err);

/* Porous generator on its own: label[i] = 1 for solid over an nx*ny*nz grid
 * of spacing dx; hits the porosity (pore fraction) as closely as the grid
 * allows.  Bit-for-bit reproducible from the seed. */
int rdsph_porous_generate(int gen, double porosity, double feature, unsigned long seed, int dim,
                          const int *n, double dx, unsigned char *label);

#endif
