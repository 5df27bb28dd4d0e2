// ExactSum (core/exact_sum.hpp): exact until read, read correctly rounded, whatever the order
// of the terms and however they are split into partial sums.
#include "femdem/core/exact_sum.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

using femdem::ExactSum;

namespace {

double sum_of(const std::vector<double>& terms) {
  ExactSum s;
  for (double x : terms) s += x;
  return s.value();
}

/// A double of random sign, mantissa and binary exponent in [lo, hi].
double random_double(std::mt19937_64& rng, int lo, int hi) {
  std::uniform_real_distribution<double> mantissa(1.0, 2.0);
  std::uniform_int_distribution<int> exponent(lo, hi);
  const double x = std::ldexp(mantissa(rng), exponent(rng));
  return rng() & 1 ? -x : x;
}

}  // namespace

TEST_CASE("an exact sum keeps what naive addition loses and rounds once", "[unit][exact_sum]") {
  CHECK(sum_of({1e100, 1.0, -1e100}) == 1.0);
  CHECK(sum_of({1.0, 1e100, 1.0, -1e100}) == 2.0);
  // the doubles nearest 0.1, 0.2 and 0.3 sum to 2^-55 exactly; added in turn, to 2^-54
  CHECK(sum_of({0.1, 0.2, -0.3}) == std::ldexp(1.0, -55));
  CHECK((0.1 + 0.2) - 0.3 == std::ldexp(1.0, -54));
  // ties to even: 1 + 2^-53 is halfway between 1 and its successor
  CHECK(sum_of({1.0, std::ldexp(1.0, -53)}) == 1.0);
  CHECK(sum_of({1.0, std::ldexp(1.0, -52), std::ldexp(1.0, -53)}) == 1.0 + std::ldexp(1.0, -51));
  // a bit far below breaks the tie upwards
  CHECK(sum_of({1.0, std::ldexp(1.0, -53), std::ldexp(1.0, -300)}) == std::nextafter(1.0, 2.0));
  CHECK(sum_of({-1.0, -std::ldexp(1.0, -53), -std::ldexp(1.0, -300)}) == -std::nextafter(1.0, 2.0));
  // subnormals, the largest double, and past it
  const double tiny = std::numeric_limits<double>::denorm_min(), big = std::numeric_limits<double>::max();
  CHECK(sum_of({tiny, tiny, tiny}) == 3 * tiny);
  CHECK(sum_of({std::numeric_limits<double>::min(), -tiny}) == std::numeric_limits<double>::min() - tiny);
  CHECK(sum_of({big, big, -big}) == big);
  CHECK(sum_of({big, big}) == std::numeric_limits<double>::infinity());
  CHECK(sum_of({-big, -big}) == -std::numeric_limits<double>::infinity());
  // nothing, zeros, and the non-finite terms
  CHECK(sum_of({}) == 0.0);
  CHECK(sum_of({0.0, -0.0, 5.0, -5.0}) == 0.0);
  CHECK(std::isnan(sum_of({1.0, std::numeric_limits<double>::quiet_NaN()})));
  CHECK(sum_of({1.0, std::numeric_limits<double>::infinity()}) == std::numeric_limits<double>::infinity());
  CHECK(std::isnan(sum_of({std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()})));
}

TEST_CASE("an exact sum is the correctly rounded sum in any order and any split", "[unit][exact_sum]") {
  std::mt19937_64 rng(20261224);
  // against a sum known exactly: integers below 2^40 (their double sum is exact), each term
  // with its negative scaled by a power of two added as well as a huge term and its negative
  std::vector<double> terms;
  double exact = 0;
  for (int i = 0; i < 2000; ++i) {
    const double n = double(std::int64_t(rng() % (std::uint64_t(1) << 30)) - (std::int64_t(1) << 29));
    terms.push_back(n), exact += n;
    const double noise = random_double(rng, -1000, 1000);
    terms.push_back(noise), terms.push_back(-noise);
  }
  terms.push_back(1e300), terms.push_back(-1e300);
  const double reference = sum_of(terms);
  CHECK(reference == exact);
  for (int order = 0; order < 5; ++order) {
    std::shuffle(terms.begin(), terms.end(), rng);
    CHECK(sum_of(terms) == reference);
    // split into parts (ranks), each summed alone, the parts then added in any order
    std::vector<ExactSum> parts(7);
    for (std::size_t i = 0; i < terms.size(); ++i) parts[rng() % parts.size()] += terms[i];
    std::shuffle(parts.begin(), parts.end(), rng);
    ExactSum whole;
    for (const ExactSum& p : parts) whole += p;
    CHECK(whole.value() == reference);
  }
#ifdef __SIZEOF_FLOAT128__
  // the rounding against quadruple precision: three terms within 2^50 of each other sum exactly
  // in 113 bits, and one rounding of that to a double is the correctly rounded sum
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const int e = int(rng() % 1950) - 1000;  // (the sums stay finite)
    const double a = random_double(rng, e, e + 50), b = random_double(rng, e, e + 50), c = random_double(rng, e, e + 50);
    const double quad = double(__float128(a) + __float128(b) + __float128(c));
    checked += sum_of({a, b, c}) == quad && sum_of({c, a, b}) == quad;
  }
  CHECK(checked == 20000);
#endif
}
