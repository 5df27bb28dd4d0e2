// Shape traits without the face list must be rejected with one message naming it.
#include "femdem/mesh/shapes.hpp"

struct Line2 {
  static constexpr int dim = 1, n_nodes = 2, n_points = 1, n_faces = 2, face_size = 1;
  static constexpr std::string_view name = "Line2";
  static constexpr int vtk_type = 3, gmsh_type = 1;
};

static_assert(femdem::check_shape<Line2>());
