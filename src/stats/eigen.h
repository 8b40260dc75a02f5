/* eigen.h - eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations, the
 * one implementation the stats leaves share (lmm.c's Newton steps, ddf.c's Satterthwaite and
 * Kenward-Roger algebra).  Matrices are flat row-major; nothing here allocates. */
#ifndef PITCHLAB_EIGEN_H
#define PITCHLAB_EIGEN_H

#include <stddef.h>

/* a (n x n symmetric, destroyed) into its eigenvalues w (in the order the rotations leave
 * them on the diagonal) and eigenvectors in the columns of v (n x n).  Sweeps (at most 100)
 * stop once the off-diagonal sum of squares is zero or at most rtol times the sum of squares
 * of the whole matrix.  Cost O(n^3) per sweep: for the handful of variance parameters of a
 * mixed model. */
void stats_eigen_jacobi(size_t n, double *a, double *w, double *v, double rtol);

/* Sorts eigenvalues w into descending order (like R's eigen), moving the columns of v
 * (n x n) along. */
void stats_eigen_sort_desc(size_t n, double *w, double *v);

#endif
