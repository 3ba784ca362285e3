// Monomer-wall contacts (physics.md §7.1, core/physics/wall_interaction.hpp), particle-parallel: each
// particle owns its wall contacts, and their forces are added to its force after its pair contributions,
// wall by wall, as the reference engine does.
#pragma once

#include <cstdint>

#include "energy_channels.hpp"
#include "views.hpp"

#include "physics/wall_interaction.hpp"

namespace dustagg::kernels {

template <class Space>
struct WallViews {
  ViewOf<Space, Wall*> walls;
  // A particle's contacts with the walls are the `count` rows of `contacts` from row_of(particle) * count
  // on (wall k's in the k-th); a row holds a contact only where the particle's bit k in in_contact is
  // set, and row_of and the rows are never read otherwise (the rows are not cleared when allocated).
  // Between searches the rows of the particles near the walls are their places in `near`
  // (list_particles_near_walls moves them there), so that the wall pass reads them one after another
  // instead of one row far from the last per particle (the 2 200 floor contacts of a 1e5 cake lay 26 kB
  // apart in particle order: a cache and a TLB miss each, most of the pass's time). After a restore or a
  // removal, until the next listing, a particle's rows are at its own index.
  ViewOf<Space, WallContact*> contacts;
  ViewOf<Space, WallContact*> spare;  // the listing's target, swapped with contacts
  ViewOf<Space, int*> row_of;         // per stored particle: the place of its rows (read where in_contact is set)
  ViewOf<Space, int*> in_contact;     // per stored particle: bit k set while it is in contact with wall k
  int count = 0;
  // The particles the walls can act on until the next search (list_particles_near_walls), made for the
  // search's version near_for.
  ViewOf<Space, int*> near;
  int near_count = 0;
  std::uint64_t near_for = 0;
};

// The contact bits from the wall contacts themselves (after they were loaded at each particle's own
// index), and those places as the particles' rows.
template <class Space>
void refresh_wall_bits(int n, const WallViews<Space>& walls) {
  if (walls.count == 0) return;
  const auto contacts = walls.contacts;
  const auto in_contact = walls.in_contact;
  const auto row_of = walls.row_of;
  const int count = walls.count;
  Kokkos::parallel_for(
      "dustagg::wall_bits", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int p) {
        int bits = 0;
        for (int k = 0; k < count; ++k) bits |= contacts(p * count + k).active << k;
        in_contact(p) = bits;
        row_of(p) = p;
      });
}

// The wall contacts and bits of particle row from(k) of `source` become those of row k of `to`, for k < n,
// at k's own index (the contacts only where they are in contact): the removal's new storage.
template <class Space>
void gather_wall_rows(int n, const WallViews<Space>& to, const WallViews<Space>& source, const ViewOf<Space, int*>& from) {
  if (to.count == 0) return;
  const auto moved = to.contacts;
  const auto old = source.contacts;
  const auto old_row = source.row_of;
  const auto bits = source.in_contact;
  const auto row_of = to.row_of;
  const int count = to.count;
  Kokkos::parallel_for(
      "dustagg::gather_wall_rows", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int k) {
        const int contacts = bits(from(k));
        for (int u = 0; u < count; ++u)
          if ((contacts >> u) & 1) moved(k * count + u) = old(old_row(from(k)) * count + u);
        row_of(k) = k;
      });
  gather_rows<Space>(to.in_contact, source.in_contact, from, n);
}

// A particle's contact bits and the place of its wall contacts move with it when the storage is
// permuted (row k from row from(k)); the contacts stay where they are.
template <class Space>
void permute_wall_contacts(int n, WallViews<Space>& walls, const ViewOf<Space, int*>& from, ViewOf<Space, int*>& spare_ints) {
  if (walls.count == 0) return;
  permute_rows<Space>(walls.in_contact, spare_ints, from, n);
  permute_rows<Space>(walls.row_of, spare_ints, from, n);
}

// The particles the walls can act on until the next candidate search, in storage order, into walls.near:
// those in contact with a wall, and those whose centre was, at the search's positions x_at_search, less
// than r + skin in front of a wall or anywhere behind it. While the search's candidates are kept no
// particle has moved a skin since (fast_movers.hpp), and a wall's height changes by at most the move
// (its normal is a unit vector to 1e-12, validate(); reach_m adds 1e-9 of a skin for that), so no other
// particle can come within r of a wall's front, where a contact is made (wall_contact_may_act). A cake's
// interior, most of its monomers, is then not visited at each step. Their wall contacts move to their
// places in the list (WallViews).
template <class Space>
void list_particles_near_walls(int n, WallViews<Space>& walls, const ViewOf<Space, double* [3]>& x_at_search,
                               std::uint64_t search_version, double radius_m, double skin_m) {
  walls.near_for = search_version;
  if (walls.count == 0) return;
  ensure_extent(walls.near, "particles_near_walls", n);
  const int count = walls.count;
  const auto wall = walls.walls;
  const auto in_contact = walls.in_contact;
  const auto row_of = walls.row_of;
  const auto rows = walls.contacts;
  const auto moved = walls.spare;
  const auto near = walls.near;
  const double reach_m = radius_m + skin_m * (1.0 + 1e-9);
  int listed = 0;
  Kokkos::parallel_scan(
      "dustagg::particles_near_walls", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, int& position, const bool final) {
        const int bits = in_contact(k);
        bool close = bits != 0;
        for (int u = 0; u < count && !close; ++u) close = (row(x_at_search, k) - wall(u).point_m).dot(wall(u).normal) < reach_m;
        if (!close) return;  // (and in contact with no wall: it has no rows)
        if (final) {
          near(position) = k;
          for (int u = 0; u < count; ++u)
            if ((bits >> u) & 1) moved(position * count + u) = rows(row_of(k) * count + u);
          row_of(k) = position;
        }
        ++position;
      },
      listed);
  walls.near_count = listed;
  std::swap(walls.contacts, walls.spare);
}

struct WallPhysics {
  ContactLaw law;  // the sphere-wall law
  double radius_m, inertia_kg_m2, dt_s;
};

// Adds every wall's force and torque to the particles' and books the walls' energy terms, for the
// particles near the walls (walls.near, listed since the last search); the effects are the effect set
// Fx's constants.
template <class Space, class Fx>
void wall_forces(const WallPhysics& s, const ParticleViews<Space>& p, const WallViews<Space>& walls,
                 bool first_evaluation, const DeviceLedger<Space>& ledger) {
  if (walls.count == 0) return;
  const int count = walls.count;
  const auto wall = walls.walls;
  const auto wc = walls.contacts;
  const auto in_contact = walls.in_contact;
  const auto near = walls.near;
  const auto x = p.x, x_old = p.x_old, w = p.w, t_old = p.t_old, f = p.f, t = p.t;
  const auto q = p.q;
  ledger.sum(
      "dustagg::wall_forces", 0, walls.near_count, p.group, KOKKOS_LAMBDA(const int listed, const EnergySum<Space>& sum) {
        const int k = near(listed);
        // The walls whose step can do something (the others would add zeros), from the particle's contact
        // bits and its position, without reading its wall contacts; most particles of a cake have none.
        const Vec3 xp = row(x, k);
        const int contacts = in_contact(k);
        int acting = contacts;
        for (int u = 0; u < count; ++u)
          if (!((acting >> u) & 1) && wall_contact_may_act(s.radius_m, wall(u), xp, false)) acting |= 1 << u;
        if (acting == 0) return;
        const WallMotion motion{xp, row(x_old, k), quat(q, k), row(w, k), row(t_old, k)};
        Vec3 force = row(f, k), torque = row(t, k);
        EnergyLedger e;
        int now_in_contact = 0;
        for (int u = 0; u < count; ++u) {
          if (!((acting >> u) & 1)) continue;
          WallContact& c = wc(listed * count + u);  // its rows are its place in the list
          if (!((contacts >> u) & 1)) c = WallContact();  // the row holds no contact: a new one may start
          const WallStepResult res = wall_contact_step(s.law, Fx::damping, TangentialSwitches{Fx::rolling, Fx::sliding, Fx::twisting},
                                                       s.radius_m, s.inertia_kg_m2, s.dt_s, wall(u), motion, first_evaluation, c);
          now_in_contact |= c.active << u;
          force += res.force_N, torque += res.torque_Nm;
          add_wall_step_energies(e, res);
        }
        in_contact(k) = now_in_contact;
        set_row(f, k, force), set_row(t, k, torque);
        sum.add(k, e);
      });
  ledger.book(/*replaces_elastic=*/false);  // the wall terms add to the pair contacts' ones
}

}  // namespace dustagg::kernels
