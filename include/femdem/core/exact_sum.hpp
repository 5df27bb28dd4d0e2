#pragma once
/// \file core/exact_sum.hpp
/// A sum of doubles that is exact until it is read, and read correctly rounded: the same bits
/// whatever the order of the terms and however they are split into partial sums — one process
/// adding a group's terms in id order and ranks adding their own parts, then the parts, agree.
///
/// The accumulator is a fixed-point integer in units of 2^-1074 (the smallest subnormal), wide
/// enough for every finite double and 2^77 of the largest: each term is at most two 64-bit limbs
/// of it, added with carries in two's complement. value() rounds to nearest, ties to even.
/// Infinities and NaN are summed apart (as plain doubles) and dominate the result.
/// Trivially copyable: partial sums travel between ranks as bytes.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

namespace femdem {

class ExactSum {
 public:
  static constexpr int n_limbs = 34;  ///< 2,176 bits: 2^-1074 … 2^1024 and 78 bits of headroom

  ExactSum& add(double x) {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const auto biased = int((bits >> 52) & 0x7FF);
    if (biased == 0x7FF) {  // infinite or NaN
      special_ += x;
      return *this;
    }
    std::uint64_t mantissa = bits & ((std::uint64_t(1) << 52) - 1);
    if (mantissa == 0 && biased == 0) return *this;  // ±0
    int shift = 0;                                    // x = ±mantissa × 2^shift units
    if (biased > 0) mantissa |= std::uint64_t(1) << 52, shift = biased - 1;
    const int k = shift / 64, offset = shift % 64;
    const std::uint64_t low = mantissa << offset, high = offset ? mantissa >> (64 - offset) : 0;
    if (bits >> 63) {
      subtract_at(k, low), subtract_at(k + 1, high);
    } else {
      add_at(k, low), add_at(k + 1, high);
    }
    return *this;
  }
  ExactSum& operator+=(double x) { return add(x); }

  /// Another partial sum (exact: the result is as if its terms had been added here).
  ExactSum& operator+=(const ExactSum& other) {
    std::uint64_t carry = 0;
    for (int k = 0; k < n_limbs; ++k) {
      const std::uint64_t a = limbs_[k], b = other.limbs_[k];
      const std::uint64_t s = a + b;
      const std::uint64_t t = s + carry;
      carry = std::uint64_t(s < a) + std::uint64_t(t < s);
      limbs_[k] = t;
    }
    special_ += other.special_;
    return *this;
  }

  /// The exact sum rounded to the nearest double (ties to even); ±inf past the largest, NaN or
  /// ±inf when such a term was added.
  [[nodiscard]] double value() const {
    if (special_ != 0) return special_;  // (NaN compares unequal too)
    const bool negative = limbs_[n_limbs - 1] >> 63;
    std::array<std::uint64_t, n_limbs> m = limbs_;
    if (negative) {  // two's complement: the magnitude is ~m + 1
      std::uint64_t carry = 1;
      for (auto& w : m) {
        w = ~w + carry;
        carry = carry && w == 0;
      }
    }
    int top = n_limbs - 1;
    while (top >= 0 && m[top] == 0) --top;
    if (top < 0) return 0.0;
    const int msb = 64 * top + 63 - std::countl_zero(m[top]);  // the highest set bit
    double magnitude;
    if (msb < 53) {  // fewer than 54 bits: exact (subnormal or the smallest normals)
      magnitude = std::ldexp(double(m[0]), -1074);
    } else {
      // the 64 bits below and at msb, and whether any bit under them is set
      const int lowest = msb - 63;  // may be negative: zeros below bit 0
      std::uint64_t window;
      bool sticky = false;
      if (lowest <= 0) {
        window = m[0] << -lowest;
      } else {
        const int k = lowest / 64, offset = lowest % 64;
        window = m[k] >> offset;
        if (offset) window |= m[k + 1] << (64 - offset);
        sticky = (offset && (m[k] << (64 - offset)) != 0) ||
                 std::any_of(m.begin(), m.begin() + k, [](std::uint64_t w) { return w != 0; });
      }
      std::uint64_t mantissa = window >> 11;  // 53 bits
      const std::uint64_t rest = window & 0x7FF, half = 0x400;
      if (rest > half || (rest == half && (sticky || (mantissa & 1)))) ++mantissa;
      magnitude = std::ldexp(double(mantissa), msb - 52 - 1074);  // (2^53 after a carry: exact)
    }
    return negative ? -magnitude : magnitude;
  }

 private:
  std::array<std::uint64_t, n_limbs> limbs_{};
  double special_ = 0;

  void add_at(int k, std::uint64_t w) {
    for (; w != 0 && k < n_limbs; ++k) {
      const std::uint64_t s = limbs_[k] + w;
      w = s < limbs_[k] ? 1 : 0;
      limbs_[k] = s;
    }
  }
  void subtract_at(int k, std::uint64_t w) {
    for (; w != 0 && k < n_limbs; ++k) {
      const std::uint64_t s = limbs_[k] - w;
      w = s > limbs_[k] ? 1 : 0;
      limbs_[k] = s;
    }
  }
};

}  // namespace femdem
