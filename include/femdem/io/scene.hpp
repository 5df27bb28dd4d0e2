#pragma once
/// \file io/scene.hpp
/// Scene files (TOML): the contract of docs/scene-format.md, parsed and validated. Every
/// error names the file, the line and the key, and suggests the fix (a misspelt key gets the
/// nearest known one).
#include "femdem/contact/laws/linear_spring_parameters.hpp"
#include "femdem/core/types.hpp"
#include "femdem/material/mohr_coulomb_softening.hpp"

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace femdem::io {

/// A [[material]]: its group, its model (the scene_model of LinearElastic or
/// MohrCoulombSoftening) and the model's keys, read into the Parameters of the model they
/// belong to (linear-elastic fills density, young_modulus and poisson_ratio only).
struct SceneMaterial {
  std::string group, model;
  MohrCoulombSoftening::Parameters parameters;
  bool gravity = true;  ///< [model] gravity acts on the group's elements (false: weightless)
  int line = 0;
};

struct SceneBoundary {
  std::string group;
  std::vector<int> fix;                           ///< axes 0, 1, 2
  std::array<std::optional<Real>, 3> velocity{};  ///< prescribed components
  Real ramp_time = 0;
  std::optional<std::array<Real, 3>> traction;
  std::optional<Real> pressure;
  int line = 0;
};

struct SceneInitialStress {
  std::string group;
  std::array<Real, 6> stress{};  ///< xx, yy, zz, xy, yz, xz
  int line = 0;
};

struct SceneParticles {
  std::filesystem::path file;  ///< absolute; empty when generated
  bool generated = false;
  std::array<Real, 3> box_min{}, box_max{};
  Real radius_min = 0, radius_max = 0;
  long count = 0, seed = 0;
  Real density = 0;
  int line = 0;
};

/// [contact]: the contact law's parameters (its keys) and the detector's options.
struct SceneContact {
  contact::LinearSpringParameters law;
  Real skin = 0;                  ///< Verlet margin of the broad phase, m (0: a quarter of the mean radius)
  /// the block's faces touch each other (crack faces, voids' sides); unset: on when the scene has
  /// [[crack]]s or a [conversion] rule that removes elements
  std::optional<bool> face_contact;
  /// particles that start overlapping (beyond 5 % of the smaller radius) are refused unless set
  bool allow_initial_overlap = false;
  /// steps per contact duration of the automatic step (negative: the law's default, 12 (1 + 5ζ);
  /// 0: the stable step only)
  Real steps_per_collision = -1;
  int line = 0;
};

/// A rigid plane wall ([[wall]], femdem's addition): a point of it and its normal towards the particles.
struct SceneWall {
  std::array<Real, 3> point{}, normal{};
  int line = 0;
};

/// [[crack]]: a segment in 2D (from, to), a rectangle (size) or a disc (radius) in 3D.
struct SceneCrack {
  std::array<Real, 3> from{}, to{};
  std::array<Real, 3> center{}, normal{}, axis{};  ///< axis zero: the default (mesh/crack.hpp)
  std::array<Real, 2> size{};                      ///< the rectangle's sides
  Real radius = 0;                                 ///< > 0: a disc
  int line = 0;
};

struct SceneProbe {
  std::string name, group, quantity;
  int line = 0;
};

struct Scene {
  std::filesystem::path file;       ///< the scene file
  std::filesystem::path directory;  ///< where relative paths start
  // [model]
  int dimension = 2;
  Plane plane = Plane::strain;
  Real thickness = 1;
  std::array<Real, 3> gravity{};
  // [mesh]
  std::optional<std::filesystem::path> mesh_file;  ///< absolute
  HexIntegration hexahedra = HexIntegration::reduced;  ///< 3D: Hex8R (one point + hourglass) or Hex8
  Real hourglass = default_hourglass_coefficient;      ///< Hex8R's hourglass coefficient ε
  std::vector<SceneCrack> cracks;
  std::vector<SceneMaterial> materials;
  std::vector<SceneBoundary> boundaries;
  std::vector<SceneInitialStress> initial_stresses;
  std::vector<SceneParticles> particles;
  std::optional<SceneContact> contact;
  std::vector<SceneWall> walls;
  std::string conversion_rule = "none";
  Real release_time = 0;  ///< [conversion] release_time: s over which a converted element's forces fall
  // [damping]
  std::string damping = "none";
  Real damping_alpha = 0.8;
  Real damping_ratio = 0, damping_frequency = 0;
  bool damp_particles = true;  ///< the damping acts on the particles too
  // [time]
  std::optional<Real> end_time;
  std::optional<long> steps;
  std::optional<Real> dt;  ///< empty: "auto"
  Real safety = 0.5;
  // [output]
  std::filesystem::path output_directory;  ///< absolute
  Real vtk_interval = 0;
  bool vtk_pieces = false;  ///< [output] vtk_pieces: the blocks as one piece per rank (io::VtkLayout)
  std::optional<Real> history_interval;
  Real checkpoint_interval = 0;  ///< s of simulated time between checkpoints (0: none)
  long checkpoint_keep = 2;      ///< the checkpoints kept (the oldest go)
  std::vector<SceneProbe> probes;
  /// One digest per table of the scene (its keys and values, not their layout), what a
  /// checkpoint of this scene is labelled with: [output] is left out, and [time] without
  /// end_time and steps, so that a restart may go to another end or write elsewhere.
  std::vector<std::pair<std::string, std::string>> table_digests;
  // [checks] (femdem's addition)
  Real energy_tolerance = 0.1;
  long energy_interval = 100;
  long time_step_interval = 1000;
  bool enforce_stable_step = true;
  // [parallel] (femdem's addition): the ranks' balance by measured load (SimulatorOptions)
  long balance_interval = 1000;  ///< steps between balances (0: none)
  Real balance_tolerance = 0.05; ///< the slowest rank's excess over the mean that triggers one
};

/// Parses and validates a scene file. Throws InputError (file:line: what. Fix: how).
[[nodiscard]] Scene read_scene(const std::filesystem::path& file);
/// The same from text; `file` names it and anchors relative paths.
[[nodiscard]] Scene parse_scene(std::string_view text, const std::filesystem::path& file);

}  // namespace femdem::io
