#pragma once
// The name a misspelt one was likely meant as (scene keys, command-line options): the nearest by
// edit distance, when it lies within max(2, a third of the name's length) edits.
#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

namespace femdem::io {

/// Levenshtein distance: the fewest insertions, deletions and substitutions from a to b.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// The candidate nearest to `name` (the first of equals), or "" when none is near enough.
template <class Names>
std::string nearest_name(std::string_view name, const Names& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& candidate : candidates) {
    const std::size_t d = edit_distance(name, candidate);
    if (d < best_d) best_d = d, best = std::string(candidate);
  }
  return best_d <= std::max<std::size_t>(2, name.size() / 3) ? best : std::string{};
}

}  // namespace femdem::io
