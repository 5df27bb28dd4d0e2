#pragma once
/// \file conversion/rules.hpp
/// The conversion slot of the Simulator: what happens to an element whose material reached its
/// limit (Material::reached_limit, the seed's Eq. 3 trigger).
///
///   NoConversion   the element stays, with its residual (softened) strength
///   DeleteElement  the element is removed and nothing replaces it — the death-element method
///                  the seed argues against, kept for comparison
///
/// A rule states what it does at compile time, so that the Simulator compiles only the work the
/// rule needs. The particle-creating rules of the conversion component add `creates_particles`.
#include <concepts>

namespace femdem {

template <class R>
concept ConversionRule = requires {
  { R::removes_elements } -> std::convertible_to<bool>;
};

struct NoConversion {
  static constexpr bool removes_elements = false;
};

struct DeleteElement {
  static constexpr bool removes_elements = true;
};

static_assert(ConversionRule<NoConversion> && ConversionRule<DeleteElement>);

}  // namespace femdem
