#pragma once
/// \file core/parameters.hpp
/// A policy's parameters, declared once, by the policy: each key's name (the scene file's), the
/// member of its `Parameters` it sets, whether a scene must give it, the range its values may
/// take and the fix for a bad one. The policy's constructor checks its values against that list
/// (check_parameter_ranges) and its own rules between keys; the scene reader reads the keys from
/// the same list and reports a bad value at its file and line with the same words. Nothing is
/// validated twice, and no list of keys is kept apart from the policy that uses them.
///
///     struct MyLaw {
///       struct Parameters { Real stiffness = 0; bool sticky = false; };
///       static constexpr auto parameter_keys() {
///         using P = Parameters;
///         return std::array{ParameterKey<P>::number("stiffness", &P::stiffness, required, above(0), "give Pa/m"),
///                           ParameterKey<P>::flag("sticky", &P::sticky, "true or false")};
///       }
///       static void validate(const Parameters& p) { check_parameter_ranges(p, parameter_keys(), "MyLaw"); }
///     };
#include "femdem/core/error.hpp"
#include "femdem/core/piecewise_linear.hpp"
#include "femdem/core/types.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <variant>

namespace femdem {

/// A bad parameter value: which key, what is wrong and the fix. where() is "POLICY KEY"; a scene
/// reader replaces it with the key's file and line.
class ParameterError : public InputError {
 public:
  ParameterError(std::string_view policy, std::string_view key, std::string what, std::string fix)
      : InputError(fmt::format("{} {}", policy, key), std::move(what), std::move(fix)), key_(key) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

/// The values a number may take: [lo, hi], either end open. `what` names the range in words
/// when it is one of plausibility (the densities of solids), not of definition.
struct ParameterRange {
  static constexpr Real largest = std::numeric_limits<Real>::max();
  Real lo = -infinity, hi = infinity;
  bool lo_open = false, hi_open = false;
  std::string_view what = {};

  [[nodiscard]] constexpr bool contains(Real v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  /// What a value outside says ("must be positive (got -1)").
  [[nodiscard]] std::string complaint(Real v) const {
    if (!what.empty() && lo > 0 && !(v > 0)) return fmt::format("must be positive (got {:g})", v);
    if (!what.empty()) return fmt::format("= {:g} lies outside {} ({:g} to {:g})", v, what, lo, hi);
    if (lo == 0 && (hi == infinity || hi == largest))
      return fmt::format("must {}{} (got {:g})", lo_open ? "be positive" : "not be negative", hi == largest ? " and finite" : "", v);
    return fmt::format("must lie in {}{:g}, {:g}{} (got {:g})", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']', v);
  }
};
inline constexpr ParameterRange any_value{};
/// (lo, ∞) and [lo, ∞).
[[nodiscard]] constexpr ParameterRange above(Real lo) { return {lo, infinity, true, false, {}}; }
[[nodiscard]] constexpr ParameterRange at_least(Real lo) { return {lo, infinity, false, false, {}}; }
/// [lo, ∞) without ∞ itself.
[[nodiscard]] constexpr ParameterRange finite_at_least(Real lo) { return {lo, ParameterRange::largest, false, false, {}}; }
/// [lo, hi) and [lo, hi].
[[nodiscard]] constexpr ParameterRange from_below(Real lo, Real hi) { return {lo, hi, false, true, {}}; }
[[nodiscard]] constexpr ParameterRange between(Real lo, Real hi, std::string_view what = {}) { return {lo, hi, false, false, what}; }

enum ParameterNeed : bool { optional_key = false, required = true };

/// One key of a policy's Parameters P.
template <class P>
struct ParameterKey {
  using Member = std::variant<Real P::*, bool P::*, std::uint64_t P::*, PiecewiseLinear P::*>;
  std::string_view key;
  Member member;
  ParameterNeed need = optional_key;
  ParameterRange range = any_value;
  std::string_view fix;  ///< how to give a good value ("give the cohesion in Pa")

  static constexpr ParameterKey number(std::string_view key, Real P::*m, ParameterNeed need, ParameterRange r,
                                       std::string_view fix) {
    return {key, Member(m), need, r, fix};
  }
  static constexpr ParameterKey flag(std::string_view key, bool P::*m, std::string_view fix) {
    return {key, Member(m), optional_key, any_value, fix};
  }
  /// A non-negative integer (a seed).
  static constexpr ParameterKey count(std::string_view key, std::uint64_t P::*m, std::string_view fix) {
    return {key, Member(m), optional_key, any_value, fix};
  }
  /// (x, y) points of a PiecewiseLinear (x strictly increasing).
  static constexpr ParameterKey table(std::string_view key, PiecewiseLinear P::*m, std::string_view fix) {
    return {key, Member(m), optional_key, any_value, fix};
  }
};

/// Checks every number of `p` against its key's range (NaN is never in one); throws
/// ParameterError naming the first key that fails.
template <class P, std::size_t N>
void check_parameter_ranges(const P& p, const std::array<ParameterKey<P>, N>& keys, std::string_view policy) {
  for (const ParameterKey<P>& k : keys)
    if (const auto* m = std::get_if<Real P::*>(&k.member))
      if (const Real v = p.**m; !k.range.contains(v)) throw ParameterError(policy, k.key, k.range.complaint(v), std::string(k.fix));
}

/// Two key lists as one (a policy that extends another's parameters).
template <class P, std::size_t N, std::size_t M>
[[nodiscard]] constexpr std::array<ParameterKey<P>, N + M> concat(const std::array<ParameterKey<P>, N>& a,
                                                                  const std::array<ParameterKey<P>, M>& b) {
  std::array<ParameterKey<P>, N + M> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = a[i];
  for (std::size_t i = 0; i < M; ++i) out[N + i] = b[i];
  return out;
}

/// A policy whose parameters a scene can give: `Parameters`, `parameter_keys()` (the keys of
/// its scene table) and `validate(const Parameters&)` (throws ParameterError).
template <class Policy>
concept DeclaresParameters = requires(const typename Policy::Parameters& p) {
  { Policy::parameter_keys() };
  { Policy::validate(p) };
};

}  // namespace femdem
