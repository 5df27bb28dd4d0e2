// Shape traits: partition of unity, Kronecker property, Gauss weights, outward faces.
#include "femdem/mesh/shapes.hpp"

#include <catch2/catch.hpp>

using namespace femdem;

namespace {
template <ElementShape S>
void check_shape_traits(Real reference_measure) {
  static_assert(check_shape<S>());
  using Tables = ShapeTables<S>;
  Real w = 0;
  for (Real x : S::weights) w += x;
  CHECK(w == Approx(reference_measure).epsilon(1e-15));
  for (int g = 0; g < S::n_points; ++g) {
    Real sum = 0;
    std::array<Real, S::dim> dsum{};
    for (int a = 0; a < S::n_nodes; ++a) {
      sum += Tables::N[g][a];
      for (int k = 0; k < S::dim; ++k) dsum[k] += Tables::dN[g][a][k];
    }
    CHECK(sum == Approx(1).epsilon(1e-15));
    for (Real d : dsum) CHECK(std::abs(d) < 1e-15);
  }
  for (int a = 0; a < S::n_nodes; ++a)
    for (int b = 0; b < S::n_nodes; ++b)
      CHECK(S::shape_value(a, S::reference_nodes[b]) == Approx(a == b ? 1.0 : 0.0).margin(1e-15));
  // a face's right-hand normal points away from the element's centre
  std::array<Real, S::dim> centre{};
  for (const auto& p : S::reference_nodes)
    for (int k = 0; k < S::dim; ++k) centre[k] += p[k] / S::n_nodes;
  for (const auto& f : S::faces) {
    Vec<S::dim> a, b, c, n;
    for (int k = 0; k < S::dim; ++k) {
      a[k] = S::reference_nodes[f[0]][k];
      b[k] = S::reference_nodes[f[1]][k];
    }
    if constexpr (S::dim == 2) {
      n = Vec<2>(b[1] - a[1], -(b[0] - a[0]));
    } else {
      for (int k = 0; k < 3; ++k) c[k] = S::reference_nodes[f[2]][k];
      n = (b - a).cross(c - a);
    }
    Vec<S::dim> to_face;
    for (int k = 0; k < S::dim; ++k) to_face[k] = a[k] - centre[k];
    CHECK(n.dot(to_face) > 0);
  }
}
}  // namespace

TEST_CASE("shape traits: partition of unity, Gauss weights and outward faces", "[unit][shapes]") {
  check_shape_traits<Tri3>(0.5);
  check_shape_traits<Quad4>(4.0);
  check_shape_traits<Tet4>(1.0 / 6);
  check_shape_traits<Hex8>(8.0);
}

TEST_CASE("the 2x2(x2) Gauss rules integrate bilinear (trilinear) products exactly", "[unit][shapes]") {
  // ∫ N_a N_b over the reference square: 4/9 (a = b), 2/9 (edge neighbours), 1/9 (opposite)
  using T = ShapeTables<Quad4>;
  Real m00 = 0, m01 = 0, m02 = 0;
  for (int g = 0; g < 4; ++g) {
    m00 += Quad4::weights[g] * T::N[g][0] * T::N[g][0];
    m01 += Quad4::weights[g] * T::N[g][0] * T::N[g][1];
    m02 += Quad4::weights[g] * T::N[g][0] * T::N[g][2];
  }
  CHECK(m00 == Approx(4.0 / 9).epsilon(1e-14));
  CHECK(m01 == Approx(2.0 / 9).epsilon(1e-14));
  CHECK(m02 == Approx(1.0 / 9).epsilon(1e-14));
  using H = ShapeTables<Hex8>;
  Real h00 = 0;
  for (int g = 0; g < 8; ++g) h00 += Hex8::weights[g] * H::N[g][0] * H::N[g][0];
  CHECK(h00 == Approx(8.0 / 27).epsilon(1e-14));
}
