// core/src/lapack.cpp -- noexcept wrappers of thetad/detail/lapack.hpp.
#include "thetad/detail/lapack.hpp"

#include <algorithm>

#include "thetad/care.hpp"  // detail::dgebal_scale, detail::dgees_unordered

#include "lapack_fortran.hpp"

namespace thetad::detail {
namespace {
// dgees SELECT: the open left half plane. A stateless plain function, as dgees needs.
int select_stable(const double* wr, const double* /*wi*/) { return *wr < 0.0 ? 1 : 0; }
}  // namespace

int dgees_stable_first_lwork(int n) noexcept {
  const char jobvs = 'V';
  const char sort = 'S';
  const int lda = std::max(1, n);
  const int lwork = -1;
  int sdim = 0;
  int info = 0;
  double a = 0.0, wr = 0.0, wi = 0.0, vs = 0.0, query = 0.0;
  int bwork = 0;
  dgees_(&jobvs, &sort, &select_stable, &n, &a, &lda, &sdim, &wr, &wi, &vs, &lda, &query,
         &lwork, &bwork, &info, 1, 1);
  const int minimum = std::max(1, 3 * n);
  return info == 0 ? std::max(minimum, static_cast<int>(query)) : minimum;
}

int dgees_stable_first(int n, double* a, int lda, int* sdim, double* wr, double* wi,
                       double* vs, int ldvs, double* work, int lwork, int* bwork) noexcept {
  const char jobvs = 'V';
  const char sort = 'S';
  int info = 0;
  dgees_(&jobvs, &sort, &select_stable, &n, a, &lda, sdim, wr, wi, vs, &ldvs, work, &lwork,
         bwork, &info, 1, 1);
  return info;
}

int dgebal_scale(int n, double* a, int lda, double* scale) noexcept {
  const char job = 'S';
  int ilo = 0, ihi = 0, info = 0;
  dgebal_(&job, &n, a, &lda, &ilo, &ihi, scale, &info, 1);
  return info;
}

int dgees_unordered(int n, double* a, int lda, double* wr, double* wi, double* vs, int ldvs,
                    double* work, int lwork) noexcept {
  const char jobvs = 'V';
  const char sort = 'N';
  int sdim = 0;
  int info = 0;
  int bwork = 0;  // not referenced with SORT = 'N'
  dgees_(&jobvs, &sort, &select_stable, &n, a, &lda, &sdim, wr, wi, vs, &ldvs, work, &lwork,
         &bwork, &info, 1, 1);
  return info;
}

int dgeev_eigenvalues_lwork(int n) noexcept {
  const char no = 'N';
  const int lda = std::max(1, n);
  const int one = 1;
  const int lwork = -1;
  int info = 0;
  double a = 0.0, wr = 0.0, wi = 0.0, v = 0.0, query = 0.0;
  dgeev_(&no, &no, &n, &a, &lda, &wr, &wi, &v, &one, &v, &one, &query, &lwork, &info, 1, 1);
  const int minimum = std::max(1, 3 * n);
  return info == 0 ? std::max(minimum, static_cast<int>(query)) : minimum;
}

int dgeev_eigenvalues(int n, double* a, int lda, double* wr, double* wi, double* work,
                      int lwork) noexcept {
  const char no = 'N';
  const int one = 1;
  int info = 0;
  double v = 0.0;
  dgeev_(&no, &no, &n, a, &lda, wr, wi, &v, &one, &v, &one, work, &lwork, &info, 1, 1);
  return info;
}

int eigenvalue_rconds(int n, const double* t, int ldt, double* vl, double* vr, double* s,
                      double* work) noexcept {
  const char both = 'B', all = 'A', eig = 'E';
  int select = 0;  // not referenced with HOWMNY = 'A'
  int m = 0;
  int info = 0;
  dtrevc_(&both, &all, &select, &n, t, &ldt, vl, &n, vr, &n, &n, &m, work, &info, 1, 1);
  if (info != 0) return info;
  double sep = 0.0;
  const int ldwork = 1;
  int iwork = 0;
  dtrsna_(&eig, &all, &select, &n, t, &ldt, vl, &n, vr, &n, s, &sep, &n, &m, work, &ldwork,
          &iwork, &info, 1, 1);
  return info;
}

int lu_rcond(int n, double* a, int lda, int* ipiv, double anorm, double* rcond, double* work,
             int* iwork) noexcept {
  int info = 0;
  dgetrf_(&n, &n, a, &lda, ipiv, &info);
  if (info != 0) {
    *rcond = 0.0;
    return info;
  }
  const char one = '1';
  int cinfo = 0;
  dgecon_(&one, &n, a, &lda, &anorm, rcond, work, iwork, &cinfo, 1);
  return cinfo;
}

int lu_solve(char trans, int n, int nrhs, const double* lu, int lda, const int* ipiv, double* b,
             int ldb) noexcept {
  int info = 0;
  dgetrs_(&trans, &n, &nrhs, lu, &lda, ipiv, b, &ldb, &info, 1);
  return info;
}

int dtrsyl(char trana, char tranb, int isgn, int m, int n, const double* a, int lda,
           const double* b, int ldb, double* c, int ldc, double* scale) noexcept {
  int info = 0;
  dtrsyl_(&trana, &tranb, &isgn, &m, &n, a, &lda, b, &ldb, c, &ldc, scale, &info, 1, 1);
  return info;
}

}  // namespace thetad::detail
