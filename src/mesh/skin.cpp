#include "femdem/mesh/skin.hpp"

#include "femdem/core/parallel.hpp"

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

namespace {
/// Local face f of an element of shape S with nodes n, its nodes in outward order.
template <class S>
ElementFace element_face(ElementId id, int f, const Index* n) {
  ElementFace ef{id, f, {}};
  ef.nodes.size = static_cast<std::uint8_t>(S::face_size);
  for (int a = 0; a < S::face_size; ++a) ef.nodes.nodes[std::size_t(a)] = n[S::faces[std::size_t(f)][std::size_t(a)]];
  return ef;
}
/// Calls f(element, local face, make) for every face of every alive element in ascending order
/// (the blocks hold ascending ids, one after the other); make() gives its ElementFace.
template <int Dim, class F>
void for_each_alive_face(const Mesh<Dim>& mesh, F&& f) {
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      const ElementId id(b.first + e);
      if (!mesh.alive(id)) continue;
      const Index* n = b.nodes(e);
      for (int k = 0; k < S::n_faces; ++k) f(id, k, [&] { return element_face<S>(id, k, n); });
    }
  });
}
}  // namespace

template <int Dim>
FaceIndex<Dim>::FaceIndex(const Mesh<Dim>& mesh) {
  for_each_alive_face(mesh, [&](ElementId, int, auto make) {
    const ElementFace ef = make();
    faces_[facet_key(ef.nodes)].push_back(ef);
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

template <int Dim>
std::uint64_t FaceAdjacency<Dim>::fingerprint(const Mesh<Dim>& mesh) {
  std::uint64_t h = 1469598103934665603ULL;
  const auto mix = [&](std::uint64_t v) { h = (h ^ v) * 1099511628211ULL; };
  mix(std::uint64_t(mesh.n_nodes()));
  mix(std::uint64_t(mesh.n_elements()));
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e)
      for (int a = 0; a < S::n_nodes; ++a) mix(std::uint64_t(std::uint32_t(b.nodes(e)[a])));
  });
  return h;
}

template <int Dim>
FaceAdjacency<Dim>::FaceAdjacency(const Mesh<Dim>& mesh) : fingerprint_(fingerprint(mesh)) {
  struct Entry {
    std::array<Index, 4> key;
    Index face, element;
  };
  std::vector<Entry> all;
  first_face_.assign(std::size_t(mesh.n_elements()) + 1, 0);
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (Index e = 0; e < b.size(); ++e) {
      const Index id = b.first + e;
      const Index* n = b.nodes(e);
      first_face_[std::size_t(id) + 1] = S::n_faces;
      for (int f = 0; f < S::n_faces; ++f)
        all.push_back({facet_key(element_face<S>(ElementId(id), f, n).nodes), f, id});  // (the local face for now)
    }
  });
  for (std::size_t e = 0; e < std::size_t(mesh.n_elements()); ++e) first_face_[e + 1] += first_face_[e];
  for (Entry& x : all) x.face += first_face_[std::size_t(x.element)];
  std::sort(all.begin(), all.end(), [](const Entry& a, const Entry& b) { return a.key != b.key ? a.key < b.key : a.face < b.face; });
  other_.assign(all.size(), -1);
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    while (j < all.size() && all[j].key == all[i].key) ++j;
    if (j - i == 2) {
      other_[std::size_t(all[i].face)] = all[i + 1].element;
      other_[std::size_t(all[i + 1].face)] = all[i].element;
    } else if (j - i > 2) {
      std::vector<Index> owners;
      for (std::size_t k = i; k < j; ++k) owners.push_back(all[k].element);
      for (std::size_t k = i; k < j; ++k) other_[std::size_t(all[k].face)] = -2 - Index(shared_.size());
      shared_.push_back(std::move(owners));
    }
    i = j;
  }
}

template <int Dim>
bool FaceAdjacency<Dim>::open(const Mesh<Dim>& mesh, ElementId id, int k) const {
  const Index other = other_[std::size_t(first_face_[std::size_t(id.value)] + k)];
  if (other <= -2) {
    int alive = 0;
    for (Index o : shared_[std::size_t(-2 - other)]) alive += mesh.alive(ElementId(o));
    return alive == 1;
  }
  return other == -1 || !mesh.alive(ElementId(other));
}

template <int Dim>
std::vector<ElementFace> FaceAdjacency<Dim>::skin(const Mesh<Dim>& mesh, int threads) const {
  // chunks of each block's elements on the threads, their faces joined in chunk order: ascending
  std::vector<ElementFace> out;
  mesh.for_each_block([&](const auto& b) {
    using S = typename std::decay_t<decltype(b)>::Shape;
    for (const auto& part : parallel::map_chunks<std::vector<ElementFace>>(b.size(), threads, [&](Index lo, Index hi) {
           std::vector<ElementFace> faces;
           for (Index e = lo; e < hi; ++e) {
             const ElementId id(b.first + e);
             if (!mesh.alive(id)) continue;
             for (int k = 0; k < S::n_faces; ++k)
               if (open(mesh, id, k)) faces.push_back(element_face<S>(id, k, b.nodes(e)));
           }
           return faces;
         }))
      out.insert(out.end(), part.begin(), part.end());
  });
  return out;
}

template class FaceIndex<2>;
template class FaceIndex<3>;
template class FaceAdjacency<2>;
template class FaceAdjacency<3>;

}  // namespace femdem
