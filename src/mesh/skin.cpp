#include "femdem/mesh/skin.hpp"

#include <algorithm>

namespace femdem {

std::array<Index, 4> facet_key(const Facet& f) {
  std::array<Index, 4> k{-1, -1, -1, -1};
  for (int a = 0; a < f.size; ++a) k[std::size_t(a)] = f.nodes[std::size_t(a)];
  std::sort(k.begin(), k.begin() + f.size);
  return k;
}

template <int Dim>
std::size_t FaceIndex<Dim>::KeyHash::operator()(const std::array<Index, 4>& k) const noexcept {
  std::size_t h = 1469598103934665603ULL;
  for (Index v : k) h = (h ^ static_cast<std::size_t>(static_cast<std::uint32_t>(v))) * 1099511628211ULL;
  return h;
}

template <int Dim>
FaceIndex<Dim>::FaceIndex(const Mesh<Dim>& mesh) {
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      const ElementId id(b.first + e);
      if (!mesh.alive(id)) continue;
      const Index* n = b.nodes(e);
      for (int f = 0; f < S::n_faces; ++f) {
        ElementFace ef{id, f, {}};
        ef.nodes.size = static_cast<std::uint8_t>(S::face_size);
        for (int a = 0; a < S::face_size; ++a)
          ef.nodes.nodes[std::size_t(a)] = n[S::faces[std::size_t(f)][std::size_t(a)]];
        faces_[facet_key(ef.nodes)].push_back(ef);
      }
    }
  });
}

template <int Dim>
std::vector<ElementFace> FaceIndex<Dim>::owners(const Facet& f) const {
  const auto it = faces_.find(facet_key(f));
  return it == faces_.end() ? std::vector<ElementFace>{} : it->second;
}

template <int Dim>
std::vector<ElementFace> FaceIndex<Dim>::skin() const {
  std::vector<ElementFace> out;
  for (const auto& [key, list] : faces_)
    if (list.size() == 1) out.push_back(list.front());
  std::sort(out.begin(), out.end(), [](const ElementFace& a, const ElementFace& b) {
    return a.element != b.element ? a.element < b.element : a.local_face < b.local_face;
  });
  return out;
}

template class FaceIndex<2>;
template class FaceIndex<3>;

}  // namespace femdem
