// CGAL stays behind this file: users of femdem's headers never see CGAL types.
#include "femdem/geometry/predicates.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/Mpzf.h>

#include <array>
#include <cmath>
#include <limits>

namespace femdem::geometry {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Sign to_sign(CGAL::Orientation o) {
  return o == CGAL::POSITIVE ? Sign::positive : (o == CGAL::NEGATIVE ? Sign::negative : Sign::zero);
}
// CGAL::angle(p, q, r) classifies the angle at q: acute ⇔ (p − q)·(r − q) > 0.
Sign to_sign(CGAL::Angle a) {
  return a == CGAL::ACUTE ? Sign::positive : (a == CGAL::OBTUSE ? Sign::negative : Sign::zero);
}

Projection classify(Sign at_a, Sign at_b) {
  if (at_a == Sign::negative || at_b == Sign::negative) return Projection::outside;
  if (at_a == Sign::zero || at_b == Sign::zero) return Projection::boundary;
  return Projection::inside;
}

/// Sign of the triple product [(b − a), (p − a), (b − a) × (c − a)] evaluated in number type NT.
template <class NT>
NT edge_side(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c) {
  std::array<NT, 3> e, q, f;
  for (int k = 0; k < 3; ++k) {
    e[std::size_t(k)] = NT(b[k]) - NT(a[k]);
    q[std::size_t(k)] = NT(p[k]) - NT(a[k]);
    f[std::size_t(k)] = NT(c[k]) - NT(a[k]);
  }
  const std::array<NT, 3> n{e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
  const std::array<NT, 3> exq{e[1] * q[2] - e[2] * q[1], e[2] * q[0] - e[0] * q[2], e[0] * q[1] - e[1] * q[0]};
  return exq[0] * n[0] + exq[1] * n[1] + exq[2] * n[2];
}

Sign exact_edge_side(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c) {
  {  // semi-static filter: the double value against a bound of its rounding error, computed from
     // the same expression in absolute values (16 ε covers the few roundings of each term)
    const double v = edge_side<double>(p, a, b, c);
    std::array<double, 3> e, q, f;
    for (int k = 0; k < 3; ++k) {
      e[std::size_t(k)] = std::abs(b[k] - a[k]);
      q[std::size_t(k)] = std::abs(p[k] - a[k]);
      f[std::size_t(k)] = std::abs(c[k] - a[k]);
    }
    const std::array<double, 3> n{e[1] * f[2] + e[2] * f[1], e[2] * f[0] + e[0] * f[2], e[0] * f[1] + e[1] * f[0]};
    const std::array<double, 3> x{e[1] * q[2] + e[2] * q[1], e[2] * q[0] + e[0] * q[2], e[0] * q[1] + e[1] * q[0]};
    const double bound = 16 * std::numeric_limits<double>::epsilon() * (x[0] * n[0] + x[1] * n[1] + x[2] * n[2]);
    if (v > bound) return Sign::positive;
    if (v < -bound) return Sign::negative;
  }
  {
    CGAL::Protect_FPU_rounding<true> protect;
    const CGAL::Interval_nt<false> v = edge_side<CGAL::Interval_nt<false>>(p, a, b, c);
    if (v.inf() > 0) return Sign::positive;
    if (v.sup() < 0) return Sign::negative;
  }
  // the expression has +, −, × only: CGAL's exact ring float Mpzf does (small values on the
  // stack, no rational normalisation, unlike Exact_rational)
  const CGAL::Sign sign = edge_side<CGAL::Mpzf>(p, a, b, c).sign();
  return sign == CGAL::POSITIVE ? Sign::positive : (sign == CGAL::NEGATIVE ? Sign::negative : Sign::zero);
}
}  // namespace

Sign orientation(const Vec<2>& a, const Vec<2>& b, const Vec<2>& c) {
  return to_sign(CGAL::orientation(Kernel::Point_2(a[0], a[1]), Kernel::Point_2(b[0], b[1]),
                                   Kernel::Point_2(c[0], c[1])));
}

Sign orientation(const Vec<3>& a, const Vec<3>& b, const Vec<3>& c, const Vec<3>& d) {
  return to_sign(CGAL::orientation(
      Kernel::Point_3(a[0], a[1], a[2]), Kernel::Point_3(b[0], b[1], b[2]),
      Kernel::Point_3(c[0], c[1], c[2]), Kernel::Point_3(d[0], d[1], d[2])));
}

Sign projection_side(const Vec<2>& p, const Vec<2>& a, const Vec<2>& b) {
  return to_sign(CGAL::angle(Kernel::Point_2(p[0], p[1]), Kernel::Point_2(a[0], a[1]), Kernel::Point_2(b[0], b[1])));
}
Sign projection_side(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b) {
  return to_sign(CGAL::angle(Kernel::Point_3(p[0], p[1], p[2]), Kernel::Point_3(a[0], a[1], a[2]),
                             Kernel::Point_3(b[0], b[1], b[2])));
}

Projection project_on_segment(const Vec<2>& p, const Vec<2>& a, const Vec<2>& b) {
  return classify(projection_side(p, a, b), projection_side(p, b, a));
}
Projection project_on_segment(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b) {
  return classify(projection_side(p, a, b), projection_side(p, b, a));
}

namespace {
template <std::size_t N>
Projection classify_sides(const std::array<Sign, N>& s) {
  bool zero = false;
  for (Sign x : s) {
    if (x == Sign::negative) return Projection::outside;
    zero = zero || x == Sign::zero;
  }
  return zero ? Projection::boundary : Projection::inside;
}
}  // namespace

Projection project_on_triangle(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c) {
  // One normal serves the three edges: (b − a) × (c − a), (c − b) × (a − b) and (a − c) × (b − c)
  // are the same polynomial, so edge k's sign is that of v = (e × q)·n with e its direction and
  // q = p − its start. The rounding of v (differences, two cross products, two dot products) is
  // below 18.2 ε |e| |q| |b − a| |c − a|: a sign clear of 32 ε times that is exact, and a sure
  // negative settles the triangle at once. Only the rest (a point within about 1e-14 of an edge's
  // line, or a scale where the squares under- or overflow) goes to the exact filter chain.
  const Vec<3> ab = b - a, ac = c - a;
  const Vec<3> n = ab.cross(ac);
  constexpr double c_eps = 32 * std::numeric_limits<double>::epsilon();
  const double scale2 = ab.squaredNorm() * ac.squaredNorm() * (c_eps * c_eps);
  const std::array<const Vec<3>*, 3> from{&a, &b, &c}, to{&b, &c, &a}, opposite{&c, &a, &b};
  std::array<bool, 3> settled{};
  for (std::size_t k = 0; k < 3; ++k) {
    const Vec<3> e = *to[k] - *from[k], q = p - *from[k];
    const double v = e.cross(q).dot(n);
    const double bound2 = scale2 * e.squaredNorm() * q.squaredNorm();
    if (!(v * v > bound2 && bound2 > 1e-200)) continue;  // (false for NaN too)
    if (v < 0) return Projection::outside;
    settled[k] = true;
  }
  bool zero = false;
  for (std::size_t k = 0; k < 3; ++k) {
    if (settled[k]) continue;
    const Sign s = exact_edge_side(p, *from[k], *to[k], *opposite[k]);
    if (s == Sign::negative) return Projection::outside;
    zero = zero || s == Sign::zero;
  }
  return zero ? Projection::boundary : Projection::inside;
}

Projection project_on_quad(const Vec<3>& p, const Vec<3>& a, const Vec<3>& b, const Vec<3>& c, const Vec<3>& d) {
  return classify_sides(std::array<Sign, 4>{exact_edge_side(p, a, b, c), exact_edge_side(p, b, c, d),
                                            exact_edge_side(p, c, d, a), exact_edge_side(p, d, a, b)});
}

}  // namespace femdem::geometry
