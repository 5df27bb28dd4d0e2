#pragma once
/// \file io/particles_csv.hpp
/// Particle files: CSV with a header row naming the columns x, y[, z], radius[, vx, vy[, vz]]
/// (any order; blank lines and lines starting with # are skipped).
#include "femdem/core/types.hpp"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace femdem::io {

template <int Dim>
struct ParticleRecord {
  Vec<Dim> position = Vec<Dim>::Zero();
  Real radius = 0;
  Vec<Dim> velocity = Vec<Dim>::Zero();
};

/// Throws InputError naming the file, line and column of a bad row.
template <int Dim>
[[nodiscard]] std::vector<ParticleRecord<Dim>> read_particles_csv(const std::filesystem::path& file);
template <int Dim>
[[nodiscard]] std::vector<ParticleRecord<Dim>> parse_particles_csv(std::string_view text, const std::string& source);

extern template std::vector<ParticleRecord<2>> read_particles_csv<2>(const std::filesystem::path&);
extern template std::vector<ParticleRecord<3>> read_particles_csv<3>(const std::filesystem::path&);
extern template std::vector<ParticleRecord<2>> parse_particles_csv<2>(std::string_view, const std::string&);
extern template std::vector<ParticleRecord<3>> parse_particles_csv<3>(std::string_view, const std::string&);

}  // namespace femdem::io
