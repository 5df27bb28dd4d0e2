#pragma once
/// \file contact/contact_pass.hpp
/// ContactPass<Dim, Law>: what one pass does for every contact, whatever its kind. Each kind
/// (particle pair, particle–wall, particle–facet, node–facet) finds its contacts in its own
/// deterministic order and supplies their kinematics (make_kinematics) and the scatter of the
/// force; the pass turns the history onto the contact's plane, calls the law, sums the energies
/// in call order and decides when a contact is over. One place, so that a law sees the same
/// protocol from every kind.
#include "femdem/contact/concepts.hpp"
#include "femdem/contact/node_fields.hpp"

namespace femdem::contact {

template <int Dim, class Law>
struct ContactPass {
  using History = history_t<Law, Dim>;

  const Law& law;
  PassClock clock;
  Real stored = 0, slip = 0, damping = 0;  ///< this pass's sums, in call order (values: the force spans cannot alias them)

  /// The law's force on the contact (in `force`): true while the contact carries one; false when
  /// it is over (the law separated it, or it is apart, unbonded and gets no force), its history
  /// emptied. The dissipated work is booked in both cases, the stored energy only while it lasts.
  [[gnu::always_inline]] bool respond(History& h, const ContactKinematics<Dim>& k, Vec<Dim>& force) {
    rotate_onto<Dim>(h, k.normal);
    const ContactResponse<Dim> resp = law.force(k, h);
    slip += resp.slip_dissipation;
    damping += resp.damping_dissipation;
    if (resp.separated || (k.overlap <= 0 && !h.bonded && resp.force.squaredNorm() == 0)) {
      h = {};
      return false;
    }
    stored += resp.stored_energy;
    force = resp.force;
    return true;
  }

  /// A contact that ended (its feature or facet is gone): the law sees it once more, apart and
  /// unbonded, so that it books the last step of its dashpot and releases its shear spring.
  void last_call(History& h, const ContactKinematics<Dim>& k) {
    h.bonded = false;
    Vec<Dim> unused;
    (void)respond(h, k, unused);
  }

  /// Adds the sums to a pass result.
  void add_to(ContactPassResult& r) const {
    r.stored_energy += stored;
    r.slip_work += slip;
    r.damping_work += damping;
  }
  /// A pass whose sums go on from a result's (the call order of the sums kept across passes).
  static ContactPass continuing(const Law& law, const PassClock& clock, const ContactPassResult& r) {
    return {law, clock, r.stored_energy, r.slip_work, r.damping_work};
  }
  /// Writes the sums back into the result a continuing() pass started from.
  void write_to(ContactPassResult& r) const {
    r.stored_energy = stored;
    r.slip_work = slip;
    r.damping_work = damping;
  }
};

}  // namespace femdem::contact
