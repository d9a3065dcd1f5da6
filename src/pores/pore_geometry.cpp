#include "pores/pore_geometry.hpp"

#include <algorithm>
#include <limits>

namespace rodperc::pores {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The tangent-sphere problem |p - c_i| = r_i + r: subtracting the first equation from the
// others leaves a linear system in p whose solution is p = alpha + beta r; the first equation
// then is a quadratic in r. Of its roots, the gap sphere is the smallest with r_i + r >= 0 for
// every i (the other root is the enclosing sphere of Descartes' theorem, r < -max r_i).
double smallest_tangent_root(double qa, double qb, double qc, double r_min) {
  std::array<double, 2> roots{kNaN, kNaN};
  if (std::abs(qa) < 1e-14) {
    if (qb != 0) roots[0] = -qc / qb;
  } else {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc < 0) return kNaN;
    const double s = std::sqrt(disc);
    // Numerically stable pair of roots.
    const double q = -0.5 * (qb + (qb >= 0 ? s : -s));
    roots[0] = q / qa;
    roots[1] = (q != 0) ? qc / q : -qb / qa;
  }
  double best = kNaN;
  for (double r : roots)
    if (std::isfinite(r) && r + r_min >= -1e-12 * (1 + std::abs(r_min)) && !(r >= best)) best = r;
  if (std::isnan(best)) {
    // Overlapping spheres: no root keeps every r_i + r >= 0; the larger root is the (negative)
    // size of the closed gap.
    for (double r : roots)
      if (std::isfinite(r) && !(r <= best)) best = r;
  }
  return best;
}

}  // namespace

double throat_diameter_d_L(const Ball& a, const Ball& b, const Ball& c) {
  // Orthonormal frame of the plane with a at the origin and b on the first axis.
  const double bx = b.x - a.x, by = b.y - a.y, bz = b.z - a.z;
  const double cx = c.x - a.x, cy = c.y - a.y, cz = c.z - a.z;
  const double lb = std::sqrt(bx * bx + by * by + bz * bz);
  if (!(lb > 0)) return kNaN;
  const double ex[3] = {bx / lb, by / lb, bz / lb};
  const double u3 = cx * ex[0] + cy * ex[1] + cz * ex[2];
  const double px = cx - u3 * ex[0], py = cy - u3 * ex[1], pz = cz - u3 * ex[2];
  const double v3 = std::sqrt(px * px + py * py + pz * pz);
  if (!(v3 > 1e-12 * lb)) return kNaN;
  const double u2 = lb;
  // 2 u u2 = u2^2 - (r2^2 - r1^2) - 2 r (r2 - r1)
  // 2 (u u3 + v v3) = u3^2 + v3^2 - (r3^2 - r1^2) - 2 r (r3 - r1)
  const double r1 = a.r, r2 = b.r, r3 = c.r;
  const double au = (u2 * u2 - (r2 * r2 - r1 * r1)) / (2 * u2), bu = -(r2 - r1) / u2;
  const double av = (u3 * u3 + v3 * v3 - (r3 * r3 - r1 * r1) - 2 * u3 * au) / (2 * v3);
  const double bv = (-2 * (r3 - r1) - 2 * u3 * bu) / (2 * v3);
  // u^2 + v^2 = (r1 + r)^2
  const double qa = bu * bu + bv * bv - 1, qb = 2 * (au * bu + av * bv - r1),
               qc = au * au + av * av - r1 * r1;
  const double r = smallest_tangent_root(qa, qb, qc, std::min({r1, r2, r3}));
  return 2 * r;
}

namespace {

// Solves M x = rhs for a 3x3 M (Cramer's rule; fine for the well-shaped cells of a packing,
// and the caller checks the result). False when M is singular.
bool solve3(const double M[3][3], const double rhs[3], double x[3]) {
  const double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                     M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  const double scale = std::abs(M[0][0]) + std::abs(M[1][1]) + std::abs(M[2][2]) + 1e-300;
  if (std::abs(det) < 1e-15 * scale * scale * scale) return false;
  for (int k = 0; k < 3; ++k) {
    double A[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A[i][j] = (j == k) ? rhs[i] : M[i][j];
    x[k] = (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
            A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
            A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0])) /
           det;
  }
  return true;
}

// Rows 2 (c_i - c_1) with c_1 at the origin.
void difference_matrix(const Ball* s, double M[3][3]) {
  for (int i = 0; i < 3; ++i) {
    M[i][0] = 2 * (s[i + 1].x - s[0].x);
    M[i][1] = 2 * (s[i + 1].y - s[0].y);
    M[i][2] = 2 * (s[i + 1].z - s[0].z);
  }
}

double norm2_rel(const Ball& p, const Ball& o) {
  const double dx = p.x - o.x, dy = p.y - o.y, dz = p.z - o.z;
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

Ball tangent_sphere(const Ball& a, const Ball& b, const Ball& c, const Ball& d) {
  const Ball s[4] = {a, b, c, d};
  double M[3][3];
  difference_matrix(s, M);
  // 2 (c_i - c_1).p = |c_i - c_1|^2 - (r_i^2 - r_1^2) - 2 r (r_i - r_1), p relative to c_1.
  double rhs0[3], rhs1[3], alpha[3], beta[3];
  for (int i = 0; i < 3; ++i) {
    const Ball& q = s[i + 1];
    rhs0[i] = norm2_rel(q, a) - (q.r * q.r - a.r * a.r);
    rhs1[i] = -2 * (q.r - a.r);
  }
  if (!solve3(M, rhs0, alpha) || !solve3(M, rhs1, beta)) return Ball{kNaN, kNaN, kNaN, kNaN};
  const double qa = beta[0] * beta[0] + beta[1] * beta[1] + beta[2] * beta[2] - 1;
  const double qb = 2 * (alpha[0] * beta[0] + alpha[1] * beta[1] + alpha[2] * beta[2] - a.r);
  const double qc = alpha[0] * alpha[0] + alpha[1] * alpha[1] + alpha[2] * alpha[2] - a.r * a.r;
  const double r = smallest_tangent_root(qa, qb, qc, std::min({a.r, b.r, c.r, d.r}));
  return Ball{a.x + alpha[0] + beta[0] * r, a.y + alpha[1] + beta[1] * r,
              a.z + alpha[2] + beta[2] * r, r};
}

double pore_diameter_d_L(const Ball& a, const Ball& b, const Ball& c, const Ball& d) {
  return 2 * tangent_sphere(a, b, c, d).r;
}

OrthoSphere ortho_sphere(const Ball& a, const Ball& b, const Ball& c, const Ball& d) {
  const Ball s[4] = {a, b, c, d};
  double M[3][3], rhs[3], o[3];
  difference_matrix(s, M);
  for (int i = 0; i < 3; ++i) {
    const Ball& q = s[i + 1];
    rhs[i] = norm2_rel(q, a) - (q.r * q.r - a.r * a.r);
  }
  OrthoSphere out;
  if (!solve3(M, rhs, o)) return out;
  out.x = a.x + o[0];
  out.y = a.y + o[1];
  out.z = a.z + o[2];
  out.rho = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - a.r * a.r;
  out.ok = std::isfinite(out.rho);
  return out;
}

}  // namespace rodperc::pores
