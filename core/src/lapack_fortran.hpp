// core/src/lapack_fortran.hpp -- internal: Fortran prototypes of the LAPACK routines
// thetad::core calls (reference LAPACK 3.x built with gfortran: every argument by
// reference, LOGICAL = int, CHARACTER arguments followed by hidden size_t lengths at the
// end of the argument list). Not installed; use thetad/detail/lapack.hpp instead.
#pragma once

#include <cstddef>

extern "C" {

using thetad_lapack_select2 = int (*)(const double* wr, const double* wi);

// Real Schur factorization with optional eigenvalue ordering.
void dgees_(const char* jobvs, const char* sort, thetad_lapack_select2 select, const int* n,
            double* a, const int* lda, int* sdim, double* wr, double* wi, double* vs,
            const int* ldvs, double* work, const int* lwork, int* bwork, int* info,
            std::size_t jobvs_len, std::size_t sort_len);

// Balancing (permutation and/or diagonal scaling) of a general matrix.
void dgebal_(const char* job, const int* n, double* a, const int* lda, int* ilo, int* ihi,
             double* scale, int* info, std::size_t job_len);

// Eigenvalues (and optionally eigenvectors) of a general matrix.
void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda,
            double* wr, double* wi, double* vl, const int* ldvl, double* vr, const int* ldvr,
            double* work, const int* lwork, int* info, std::size_t jobvl_len,
            std::size_t jobvr_len);

// Eigenvectors of a quasi-triangular matrix.
void dtrevc_(const char* side, const char* howmny, int* select, const int* n, const double* t,
             const int* ldt, double* vl, const int* ldvl, double* vr, const int* ldvr,
             const int* mm, int* m, double* work, int* info, std::size_t side_len,
             std::size_t howmny_len);

// Reciprocal condition numbers of eigenvalues / eigenvectors of a quasi-triangular matrix.
void dtrsna_(const char* job, const char* howmny, const int* select, const int* n,
             const double* t, const int* ldt, const double* vl, const int* ldvl,
             const double* vr, const int* ldvr, double* s, double* sep, const int* mm, int* m,
             double* work, const int* ldwork, int* iwork, int* info, std::size_t job_len,
             std::size_t howmny_len);

// LU factorization, condition estimate, solve.
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgecon_(const char* norm, const int* n, const double* a, const int* lda,
             const double* anorm, double* rcond, double* work, int* iwork, int* info,
             std::size_t norm_len);
void dgetrs_(const char* trans, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t trans_len);

// Quasi-triangular Sylvester equation op(A) X + isgn X op(B) = scale C.
void dtrsyl_(const char* trana, const char* tranb, const int* isgn, const int* m, const int* n,
             const double* a, const int* lda, const double* b, const int* ldb, double* c,
             const int* ldc, double* scale, int* info, std::size_t trana_len,
             std::size_t tranb_len);

}  // extern "C"
