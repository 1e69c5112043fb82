/* surface_norm.c — eq. (10)'s normalisation on the band's stencils.
 *
 * Eq. (10) normalises the band's gradient sum by the scalar dim / sum_j
 * r_ij^2 W'_ij, exact where the stencil is full (isotropic).  The band is a
 * few particles thick whatever dx, so a band particle's stencil is a slab
 * of fixed shape in units of h: along the band the isotropic factor
 * overestimates the gradient (by 4 % in the middle layers of a flat band,
 * 22 % in its fringes), and eq. (9)'s divergence, summed over the same
 * slab, sees only the slab's tangential moment tau_i (0.99 and 0.78 of a
 * full stencil's).  Their product carried the tangential rate: a cos(k x)
 * mode on a flat band decayed 2.2 % too fast at every dx (the area-
 * weighted mean of tau_i gamma_i, 1.022), a cos 2 theta mode on a circle
 * +0.19 % and +0.14 % at dx = 0.0125 and 0.00625.
 *
 * Here the gradient is M_i^-1 sum_j lap_ij e_ij (Gamma_j - Gamma_i), with
 * M_i = sum_j lap_ij e_ij e_ij^T over i's band neighbours (exact for a
 * linear Gamma in any direction), and lambda_i = D_s (A_i / V) grad Gamma
 * / tau_i, tau_i = V (tr M_i - n M_i n) / (dim - 1) the tangential moment
 * about the normal n (the geometry's where it has one, the band's averaged
 * normal in tangential mode, else the direction of M_i's smallest moment:
 * the band is thin along its normal; on a circle the smallest moment's
 * direction strays from the normal with the lattice and the rate kept
 * -0.086 % at every dx), so that the
 * divergence of eq. (9), still a sum of antisymmetric pair terms (mass
 * conserved to round-off), gives a flat band's tangential rate exactly
 * (1.0000 to 2e-5 as k -> 0).  Where M_i is nearly singular (a fringe
 * particle whose band neighbours lie on a line) the scalar factor stays.
 * On a full stencil both reduce to eq. (10). */
#include <math.h>

#include "surface_diffusion.h"

/* the smallest eigenvalue of the symmetric M (its upper 2 x 2 in 2D) */
static double smallest(double M[3][3], int dim)
{
    if (dim == 2) {
        const double h = 0.5 * (M[0][0] + M[1][1]), d = M[0][0] * M[1][1] - M[0][1] * M[1][0];
        return h - sqrt(fmax(h * h - d, 0));
    }
    const double p1 = M[0][1] * M[0][1] + M[0][2] * M[0][2] + M[1][2] * M[1][2];
    const double q = (M[0][0] + M[1][1] + M[2][2]) / 3;
    const double p2 = (M[0][0] - q) * (M[0][0] - q) + (M[1][1] - q) * (M[1][1] - q) +
                      (M[2][2] - q) * (M[2][2] - q) + 2 * p1;
    const double p = sqrt(p2 / 6);
    if (!(p > 0))
        return q;
    double B[3][3];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            B[a][b] = (M[a][b] - (a == b ? q : 0)) / p;
    const double r = 0.5 * (B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1]) -
                            B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0]) +
                            B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]));
    const double phi = r <= -1 ? M_PI / 3 : r >= 1 ? 0 : acos(r) / 3;
    return q + 2 * p * cos(phi + 2 * M_PI / 3);
}

void rdsph_surface_norm(const rdsph_lattice *L, double M[3][3], double av, const double *n,
                        double T[3][3])
{
    const int dim = L->dim;
    const double tr = M[0][0] + M[1][1] + (dim == 3 ? M[2][2] : 0);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            T[a][b] = 0;
    if (!(tr > 0))
        return;
    double det, inv[3][3] = {{0}};
    if (dim == 2) {
        det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
        inv[0][0] = M[1][1] / det, inv[1][1] = M[0][0] / det;
        inv[0][1] = inv[1][0] = -M[0][1] / det;
    } else {
        const double c00 = M[1][1] * M[2][2] - M[1][2] * M[2][1],
                     c01 = M[0][2] * M[2][1] - M[0][1] * M[2][2],
                     c02 = M[0][1] * M[1][2] - M[0][2] * M[1][1];
        det = M[0][0] * c00 + M[1][0] * c01 + M[2][0] * c02;
        inv[0][0] = c00 / det, inv[0][1] = inv[1][0] = c01 / det;
        inv[0][2] = inv[2][0] = c02 / det;
        inv[1][1] = (M[0][0] * M[2][2] - M[0][2] * M[2][0]) / det;
        inv[1][2] = inv[2][1] = (M[0][2] * M[1][0] - M[0][0] * M[1][2]) / det;
        inv[2][2] = (M[0][0] * M[1][1] - M[0][1] * M[1][0]) / det;
    }
    double MV[3][3];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            MV[a][b] = a < dim && b < dim ? L->V * M[a][b] : 0;
    /* nearly singular (the thinnest moment below 5 % of the mean: a fringe
     * particle whose band neighbours lie near a line, where M^-1 would
     * magnify the gradient across the band): the scalar factor */
    if (!(det > 0) || !(smallest(MV, dim) > 0.05 * L->V * tr / dim)) {
        for (int d = 0; d < dim; d++)
            T[d][d] = dim / tr * av;
        return;
    }
    double mn = 0; /* the moment along the normal: n M n, or the smallest */
    if (n)
        for (int a = 0; a < dim; a++)
            for (int b = 0; b < dim; b++)
                mn += n[a] * MV[a][b] * n[b];
    else
        mn = smallest(MV, dim);
    const double tau = (L->V * tr - mn) / (dim - 1);
    if (!(tau > 0)) {
        for (int d = 0; d < dim; d++)
            T[d][d] = dim / tr * av;
        return;
    }
    for (int a = 0; a < dim; a++)
        for (int b = 0; b < dim; b++)
            T[a][b] = inv[a][b] * av / tau;
}
