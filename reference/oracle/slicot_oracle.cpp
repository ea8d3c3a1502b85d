// reference/oracle/slicot_oracle.cpp -- see slicot_oracle.hpp.
// Fortran prototypes below follow the SLICOT 5.0 argument lists (gfortran ABI: all
// arguments by reference, LOGICAL = int, hidden size_t CHARACTER lengths appended).
#include "slicot_oracle.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <vector>

extern "C" {
void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal,
             const char* sort, const int* n, double* a, const int* lda, double* g,
             const int* ldg, double* q, const int* ldq, double* rcond, double* wr, double* wi,
             double* s, const int* lds, double* u, const int* ldu, int* iwork, double* dwork,
             const int* ldwork, int* bwork, int* info, std::size_t, std::size_t, std::size_t,
             std::size_t, std::size_t);

void sb03md_(const char* dico, const char* job, const char* fact, const char* trana,
             const int* n, double* a, const int* lda, double* u, const int* ldu, double* c,
             const int* ldc, double* scale, double* sep, double* ferr, double* wr, double* wi,
             int* iwork, double* dwork, const int* ldwork, int* info, std::size_t, std::size_t,
             std::size_t, std::size_t);

void bb01ad_(const char* def, const int* nr, double* dpar, int* ipar, const int* bpar,
             char* chpar, int* vec, int* n, int* m, int* p, double* a, const int* lda,
             double* b, const int* ldb, double* c, const int* ldc, double* g, const int* ldg,
             double* q, const int* ldq, double* x, const int* ldx, double* dwork,
             const int* ldwork, int* info, std::size_t def_len, std::size_t chpar_len);
}

namespace thetad::oracle {
namespace {
void require_square_same(const char* fn, const Eigen::MatrixXd& A,
                         std::initializer_list<const Eigen::MatrixXd*> others) {
  if (A.rows() != A.cols()) throw std::invalid_argument(std::string(fn) + ": A must be square");
  for (const auto* M : others)
    if (M->rows() != A.rows() || M->cols() != A.cols())
      throw std::invalid_argument(std::string(fn) + ": matrices must have the size of A");
}
}  // namespace

Sb02mdResult sb02md_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                         const Eigen::MatrixXd& Q, bool scale) {
  require_square_same("sb02md_care", A, {&G, &Q});
  const int n = static_cast<int>(A.rows());
  const int n2 = 2 * n;
  const int ld = std::max(1, n);
  const int ld2 = std::max(1, n2);
  Eigen::MatrixXd a = A, g = G, q = Q;
  Eigen::MatrixXd s(ld2, ld2), u(ld2, ld2);
  Eigen::VectorXd wr(std::max(1, n2)), wi(std::max(1, n2));
  std::vector<int> iwork(static_cast<std::size_t>(std::max(1, n2)));
  std::vector<int> bwork(static_cast<std::size_t>(std::max(1, n2)));
  const int ldwork = std::max(2, 6 * n) + 64 * n2;  // > minimum, room for blocking
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  const char dico = 'C', hinv = 'D', uplo = 'U', scal = scale ? 'G' : 'N', sort = 'S';
  Sb02mdResult r;
  sb02md_(&dico, &hinv, &uplo, &scal, &sort, &n, a.data(), &ld, g.data(), &ld, q.data(), &ld,
          &r.rcond, wr.data(), wi.data(), s.data(), &ld2, u.data(), &ld2, iwork.data(),
          dwork.data(), &ldwork, bwork.data(), &r.info, 1, 1, 1, 1, 1);
  r.X = q;
  r.scale_factor = dwork[1];
  r.closed_loop_eigenvalues.resize(n);
  for (int i = 0; i < n; ++i) r.closed_loop_eigenvalues(i) = {wr(i), wi(i)};
  return r;
}

Sb03mdResult sb03md_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  require_square_same("sb03md_lyapunov", A, {&C});
  const int n = static_cast<int>(A.rows());
  const int ld = std::max(1, n);
  Eigen::MatrixXd a = A, c = C, u(ld, ld);
  Eigen::VectorXd wr(ld), wi(ld);
  std::vector<int> iwork(static_cast<std::size_t>(std::max(1, n * n)));
  const int ldwork = std::max(1, 2 * n * n + 3 * n) + 64 * n;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  const char dico = 'C', job = 'X', fact = 'N', trana = 'N';
  double sep = 0.0, ferr = 0.0;
  Sb03mdResult r;
  sb03md_(&dico, &job, &fact, &trana, &n, a.data(), &ld, u.data(), &ld, c.data(), &ld, &r.scale,
          &sep, &ferr, wr.data(), wi.data(), iwork.data(), dwork.data(), &ldwork, &r.info, 1, 1,
          1, 1);
  r.X = c / r.scale;
  return r;
}

namespace {
constexpr int kLd = 256;  // largest CAREX example we request (3.2 default n = 64)

struct Bb01Raw {
  int info = -1, n = 0, m = 0, p = 0;
  std::array<double, 7> dpar{};
  std::array<int, 9> vec{};
  std::vector<double> a, b, c, g, q, x;
  std::string note;
};

Bb01Raw call_bb01ad(int group, int number, std::optional<double> dpar1,
                    std::optional<int> ipar1, bool g_full) {
  Bb01Raw r;
  const char def = (dpar1 || ipar1) ? 'N' : 'D';
  const std::array<int, 2> nr{group, number};
  std::array<int, 4> ipar{ipar1.value_or(0), 0, 0, 0};
  if (def == 'N') {
    // Defaults from BB01AD's own tables, then override the given entries: run once
    // with DEF='D' to fetch them.
    Bb01Raw d = call_bb01ad(group, number, std::nullopt, std::nullopt, g_full);
    r.dpar = d.dpar;
    if (!ipar1) ipar[0] = d.n;
    if (dpar1) r.dpar[0] = *dpar1;
  }
  // BPAR: G (not B,R) if g_full, full storage, -, Q (not C,W), full storage, -.
  const std::array<int, 6> bpar{g_full ? 1 : 0, 1, 1, 1, 1, 1};
  std::array<char, 255> chpar{};
  std::fill(chpar.begin(), chpar.end(), ' ');
  const std::size_t sz = static_cast<std::size_t>(kLd) * kLd;
  r.a.assign(sz, 0.0);
  r.b.assign(sz, 0.0);
  r.c.assign(sz, 0.0);
  r.g.assign(sz, 0.0);
  r.q.assign(sz, 0.0);
  r.x.assign(sz, 0.0);
  const int ld = kLd;
  const int ldwork = kLd * kLd;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  bb01ad_(&def, nr.data(), r.dpar.data(), ipar.data(), bpar.data(), chpar.data(), r.vec.data(),
          &r.n, &r.m, &r.p, r.a.data(), &ld, r.b.data(), &ld, r.c.data(), &ld, r.g.data(), &ld,
          r.q.data(), &ld, r.x.data(), &ld, dwork.data(), &ldwork, &r.info, 1, chpar.size());
  r.note.assign(chpar.begin(), chpar.end());
  r.note.erase(r.note.find_last_not_of(' ') + 1);
  return r;
}

Eigen::MatrixXd block(const std::vector<double>& v, int rows, int cols) {
  return Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>(v.data(), rows, cols,
                                                                    Eigen::OuterStride<>(kLd));
}
}  // namespace

CarexExample bb01ad_carex(int group, int number, std::optional<double> dpar1,
                          std::optional<int> ipar1) {
  CarexExample ex;
  ex.group = group;
  ex.number = number;
  const Bb01Raw full = call_bb01ad(group, number, dpar1, ipar1, /*g_full=*/true);
  ex.info = full.info;
  ex.note = full.note;
  if (full.info != 0) return ex;
  ex.n = full.n;
  ex.m = full.m;
  ex.p = full.p;
  ex.A = block(full.a, full.n, full.n);
  ex.G = block(full.g, full.n, full.n);
  ex.Q = block(full.q, full.n, full.n);
  if (full.vec[8] != 0) ex.X = block(full.x, full.n, full.n);
  ex.dpar = Eigen::Map<const Eigen::Matrix<double, 7, 1>>(full.dpar.data());
  const Bb01Raw factored = call_bb01ad(group, number, dpar1, ipar1, /*g_full=*/false);
  if (factored.info == 0) {
    ex.B = block(factored.b, full.n, factored.m);
    ex.R = block(factored.g, factored.m, factored.m);
  }
  return ex;
}

}  // namespace thetad::oracle
