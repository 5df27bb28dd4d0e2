// A broad phase that does not give its candidate pairs must be rejected with one message.
#include "femdem/contact/contact_detector.hpp"
#include "femdem/contact/laws/linear_spring_mohr_coulomb.hpp"

struct BoxesOnly {
  BoxesOnly(const femdem::Vec<2>&, const femdem::Vec<2>&, femdem::Real, femdem::Real) {}
  void build(std::span<const femdem::Real>, std::span<const femdem::Real>) {}
  void build_facets(std::span<const femdem::Real>, std::span<const femdem::Real>, std::span<const femdem::Real>,
                    std::span<const femdem::Real>) {}
  const std::vector<femdem::contact::CandidatePair>& facet_pairs() const { return facets; }
  bool needs_rebuild(std::span<const femdem::Real>) const { return true; }
  femdem::Index n_builds() const { return 0; }
  femdem::Real cell_size() const { return 1; }
  std::vector<femdem::contact::CandidatePair> facets;
};

static_assert(sizeof(femdem::contact::ContactDetector<2, femdem::contact::LinearSpringMohrCoulomb<2>, BoxesOnly>) > 0);
