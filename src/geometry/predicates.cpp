// CGAL stays behind this file: users of femdem's headers never see CGAL types.
#include "femdem/geometry/predicates.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace femdem::geometry {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Sign to_sign(CGAL::Orientation o) {
  return o == CGAL::POSITIVE ? Sign::positive : (o == CGAL::NEGATIVE ? Sign::negative : Sign::zero);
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

}  // namespace femdem::geometry
