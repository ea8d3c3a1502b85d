// thetad/detail/lapack.hpp -- thin, noexcept, non-template wrappers around the few
// LAPACK routines the header-only solver templates need. They are defined in
// core/src/lapack.cpp so that LAPACK stays a PRIVATE dependency of thetad::core
// (the Fortran prototypes live in the internal header core/src/lapack_fortran.hpp).
// Every wrapper works on caller-provided storage and never allocates.
#pragma once

namespace thetad::detail {

/// Optimal LWORK of dgees_(JOBVS='V', SORT='S') for an n-by-n matrix (workspace query,
/// LWORK = -1). Returns at least 3n and at least 1.
[[nodiscard]] int dgees_stable_first_lwork(int n) noexcept;

/// Ordered real Schur form A = VS * T * VS^T with all eigenvalues of negative real part
/// first: LAPACK dgees_(JOBVS='V', SORT='S', SELECT = "Re(lambda) < 0").
/// On exit `a` holds T, `vs` the orthogonal Schur vectors, `*sdim` the number of selected
/// (stable) eigenvalues, (wr, wi) the eigenvalues in Schur order. `work` has `lwork`
/// doubles (see dgees_stable_first_lwork), `bwork` n ints (Fortran LOGICAL).
/// Returns dgees's INFO: 0 ok; 1..n QR failed; n+1 reordering failed; n+2 roundoff
/// changed the selected set after reordering.
[[nodiscard]] int dgees_stable_first(int n, double* a, int lda, int* sdim, double* wr,
                                     double* wi, double* vs, int ldvs, double* work,
                                     int lwork, int* bwork) noexcept;

/// Optimal LWORK of dgeev_(JOBVL='N', JOBVR='N') for an n-by-n matrix (>= max(1, 3n)).
[[nodiscard]] int dgeev_eigenvalues_lwork(int n) noexcept;

/// Eigenvalues only (LAPACK dgeev_, JOBVL = JOBVR = 'N'): `a` is destroyed, (wr, wi)
/// receive the n eigenvalues. Returns INFO (0 ok, > 0 QR failed).
[[nodiscard]] int dgeev_eigenvalues(int n, double* a, int lda, double* wr, double* wi,
                                    double* work, int lwork) noexcept;

/// Reciprocal condition numbers s_i of all eigenvalues of a matrix in real Schur form T
/// (LAPACK dtrevc_(SIDE='B', HOWMNY='A') for the left/right eigenvectors of T, then
/// dtrsna_(JOB='E', HOWMNY='A')): s_i = |y_i^H x_i| / (||x_i|| ||y_i||); the first-order
/// error of a computed eigenvalue is <= ||E|| / s_i for a perturbation E of T.
/// vl, vr: n-by-n scratch (ld n); s: n outputs in Schur order (a complex pair gets the
/// same value twice); work: 3n doubles. Returns INFO (0 ok).
[[nodiscard]] int eigenvalue_rconds(int n, const double* t, int ldt, double* vl, double* vr,
                                    double* s, double* work) noexcept;

/// LU factorization with partial pivoting of the n-by-n matrix `a` (LAPACK dgetrf_), then
/// the 1-norm reciprocal condition estimate (dgecon_) from anorm = ||a||_1 (of the matrix
/// before factorization). ipiv: n ints; work: 4n doubles; iwork: n ints. Returns INFO of
/// dgetrf (> 0: exactly singular, *rcond = 0).
[[nodiscard]] int lu_rcond(int n, double* a, int lda, int* ipiv, double anorm, double* rcond,
                           double* work, int* iwork) noexcept;

/// Solves op(A) X = B with the factors of lu_rcond (LAPACK dgetrs_, trans 'N' or 'T');
/// B (n-by-nrhs) is overwritten with X. Returns INFO.
[[nodiscard]] int lu_solve(char trans, int n, int nrhs, const double* lu, int lda,
                           const int* ipiv, double* b, int ldb) noexcept;

/// Real Sylvester equation with quasi-triangular coefficients (LAPACK dtrsyl_):
/// op(A)*X + isgn*X*op(B) = scale*C, A m-by-m, B n-by-n in real Schur form,
/// op = 'N' or 'T'. C is overwritten with X; returns INFO (1 = A and -isgn*B have
/// close eigenvalues; perturbed values were used).
[[nodiscard]] int dtrsyl(char trana, char tranb, int isgn, int m, int n, const double* a,
                         int lda, const double* b, int ldb, double* c, int ldc,
                         double* scale) noexcept;

}  // namespace thetad::detail
