// The pair contacts' history (physics.md §3.1), structure of arrays: what survives from one step to the
// next (the engine keeps a second set as the locality sort's spare rows). History of an effect the set
// Fx lacks is allocated empty and never touched.
#pragma once

#include "views.hpp"

#include "physics/contact_interaction.hpp"

namespace dustagg::kernels {

template <class Space, class Fx>
struct ContactArrays {
  ViewOf<Space, int*> ci, cj, is_new;  // stored indices, the lower original id first
  ViewOf<Space, double* [3]> normal_old, b1, b2;  // b1, b2: the contact pointers in the body frames
  ViewOf<Space, double*> delta_old, twist, damping_old;  // delta_old: the compression at the last evaluation
  ViewOf<Space, double* [3]> springs_old;  // the springs' energies at the last evaluation

  // Uncleared: a contact's row is written when the contact is made (create_contacts, copy_to, a restore;
  // springs_old by its first evaluation, which comes before any breaking reads it), and no pass reads a
  // row from n_contacts on (the lanes' last, incomplete batch runs contact by contact).
  explicit ContactArrays(int capacity = 0)
      : ci(uncleared<decltype(ci)>("ci", capacity)),
        cj(uncleared<decltype(cj)>("cj", capacity)),
        is_new(uncleared<decltype(is_new)>("is_new", capacity)),
        normal_old(uncleared<decltype(normal_old)>("normal_old", capacity)),
        b1(uncleared<decltype(b1)>("pointer_i", Fx::pointers ? capacity : 0)),
        b2(uncleared<decltype(b2)>("pointer_j", Fx::pointers ? capacity : 0)),
        delta_old(uncleared<decltype(delta_old)>("delta_old", capacity)),
        twist(uncleared<decltype(twist)>("twist", Fx::twisting ? capacity : 0)),
        damping_old(uncleared<decltype(damping_old)>("damping_old", Fx::damping_history ? capacity : 0)),
        springs_old(uncleared<decltype(springs_old)>("springs_old", Fx::pointers || Fx::twisting ? capacity : 0)) {}

  // Bytes per contact: ids and new flag, previous normal, compression, and what the effect set needs.
  static constexpr std::size_t bytes_per_contact() {
    return sizeof(int) * 3 + sizeof(double) * (3 + 1) + (Fx::pointers ? sizeof(double) * 6 : 0) +
           (Fx::twisting ? sizeof(double) : 0) + (Fx::damping_history ? sizeof(double) : 0) +
           (Fx::pointers || Fx::twisting ? sizeof(double) * 3 : 0);
  }

  KOKKOS_INLINE_FUNCTION TangentialHistory history(int c) const {
    TangentialHistory h{Vec3::Zero(), Vec3::Zero(), 0.0};
    if constexpr (Fx::pointers) h.pointer_i_body = row(b1, c), h.pointer_j_body = row(b2, c);
    if constexpr (Fx::twisting) h.twist_rad = twist(c);
    return h;
  }
  KOKKOS_INLINE_FUNCTION void store_pointers(int c, const TangentialHistory& h) const {
    if constexpr (Fx::pointers) set_row(b1, c, h.pointer_i_body), set_row(b2, c, h.pointer_j_body);
  }
  KOKKOS_INLINE_FUNCTION void store_history(int c, const TangentialHistory& h) const {
    store_pointers(c, h);
    if constexpr (Fx::twisting) twist(c) = h.twist_rad;
  }
  // Contact c of this into slot d of `to`.
  KOKKOS_INLINE_FUNCTION void copy_to(int c, const ContactArrays& to, int d) const {
    to.ci(d) = ci(c), to.cj(d) = cj(c), to.is_new(d) = is_new(c);
    set_row(to.normal_old, d, row(normal_old, c));
    to.delta_old(d) = delta_old(c);
    to.store_history(d, history(c));
    if constexpr (Fx::damping_history) to.damping_old(d) = damping_old(c);
    if constexpr (Fx::pointers || Fx::twisting)
      for (int k = 0; k < 3; ++k) to.springs_old(d, k) = springs_old(c, k);
  }

  // Contacts in the order row c from row from(c), for the first `count`; `spare` is the other buffer.
  void permute(ContactArrays& spare, const ViewOf<Space, int*>& from, int count) {
    permute_rows<Space>(ci, spare.ci, from, count), permute_rows<Space>(cj, spare.cj, from, count);
    permute_rows<Space>(is_new, spare.is_new, from, count);
    permute_rows<Space>(normal_old, spare.normal_old, from, count), permute_rows<Space>(delta_old, spare.delta_old, from, count);
    if constexpr (Fx::pointers) permute_rows<Space>(b1, spare.b1, from, count), permute_rows<Space>(b2, spare.b2, from, count);
    if constexpr (Fx::twisting) permute_rows<Space>(twist, spare.twist, from, count);
    if constexpr (Fx::damping_history) permute_rows<Space>(damping_old, spare.damping_old, from, count);
    if constexpr (Fx::pointers || Fx::twisting) permute_rows<Space>(springs_old, spare.springs_old, from, count);
  }
};

}  // namespace dustagg::kernels
