// Step 3a of physics.md §5.1: the cell grid and the touching pairs (§5.3). A hashed cell grid built by
// counting sort gives every particle its candidate partners within 2r + skin (a Verlet skin, searched
// again only when the particles have moved far enough); every step filters the candidates that are not
// contacts yet down to the pairs that touch (d < 2r). Pairs are i < j by original id, lists in that order.
#pragma once

#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "contact_slots.hpp"
#include "counting_sort.hpp"
#include "fast_movers.hpp"
#include "integration.hpp"
#include "views.hpp"

#include "physics/cell_index.hpp"

namespace dustagg::kernels {

// The x cell index of a particle of `group`: each group gets its own region of the cell grid, a million
// cells apart (an odd stride, so the regions also land in different buckets of the hash), and
// overlapping ensemble members rarely share a bucket.
KOKKOS_INLINE_FUNCTION std::int64_t group_cell(int group, double x, double width) {
  return cell_index(x, width) + static_cast<std::int64_t>(group) * 1000003;
}

// Linear cell hash, bucket = (ix A + iy B + iz) mod 2^k. A and B are chosen on the host so that the 27
// cells around any cell fall into 27 different buckets; a bucket may still hold far-away cells, which
// the distance check rejects.
struct CellHash {
  std::uint64_t a, b, mask;
  KOKKOS_INLINE_FUNCTION int operator()(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
    return static_cast<int>((static_cast<std::uint64_t>(ix) * a + static_cast<std::uint64_t>(iy) * b +
                             static_cast<std::uint64_t>(iz)) & mask);
  }
};

inline CellHash make_cell_hash(int buckets) {
  const std::uint64_t mask = static_cast<std::uint64_t>(buckets) - 1;
  const auto neighbours_distinct = [mask](std::uint64_t a, std::uint64_t b) {
    // No difference of two neighbour offsets (each coordinate in -2..2) may vanish modulo 2^k.
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz)
          if ((dx || dy || dz) &&
              ((static_cast<std::uint64_t>(dx) * a + static_cast<std::uint64_t>(dy) * b + static_cast<std::uint64_t>(dz)) & mask) == 0)
            return false;
    return true;
  };
  // Large odd multipliers (golden-ratio fractions of 2^k) spread cells over the buckets; the first pair
  // that keeps neighbours apart wins. (25, 5) always does for 2^k >= 128, as a last resort.
  std::uint64_t a = static_cast<std::uint64_t>(0.618034 * buckets) | 1, b = static_cast<std::uint64_t>(0.381966 * buckets) | 1;
  for (int attempt = 0; attempt < 1000; ++attempt, a += 2, b += 4)
    if (neighbours_distinct(a, b)) return {a, b, mask};
  return {25, 5, mask};
}

// The cell grid as the kernels read it: particles counting-sorted by hashed cell (CountingSort: bucket b
// holds order(start(b)) .. order(start(b + 1) - 1)) at the positions `at`, in cells of `width`.
template <class Space>
struct CellGrid {
  ViewOf<Space, int*> start, order;
  ViewOf<Space, double* [3]> at;
  ViewOf<Space, int*> group;
  CellHash hash;
  double width;

  // Calls visit(j) for every particle j in the 27 cells around particle i's (of i's group): all those
  // within `width` of it, and some further away.
  template <class Visit>
  KOKKOS_INLINE_FUNCTION void for_each_near(int i, const Visit& visit) const {
    const std::int64_t cx = group_cell(group(i), at(i, 0), width), cy = cell_index(at(i, 1), width), cz = cell_index(at(i, 2), width);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int b = hash(cx + dx, cy + dy, cz + dz);
          for (int k = start(b); k < start(b + 1); ++k) visit(order(k));
        }
  }
};

// The search's buffers and what it found. A pair can have come from beyond 2r + skin to within 2r unseen
// only if the two together moved more than the skin since the search.
template <class Space>
struct NeighbourSearch {
  static constexpr int candidates_per_particle = 32;

  // Per particle: its candidates j (id(j) > id(i), sorted by id) and those of them that are not contacts.
  ViewOf<Space, int**> candidates, free_candidates;
  ViewOf<Space, int*> candidate_count, free_count;
  // Per particle: how far beyond touching (m) its nearest free candidate was at the two particles' search
  // positions (about 1e154 with none): the look for new touching pairs skips a particle whose gap the
  // moves since the search cannot have closed.
  ViewOf<Space, double*> free_gap;
  // Per particle: whether it or one of its free candidates is a mover (listed with them), so that its
  // gap may have closed by a mover's move, not only by two slow ones' (filter).
  ViewOf<Space, int*> free_near_mover;
  // Where the corrector measures the moves per block of rows (integration.hpp, host backends): per
  // particle the blocks other than its own that hold its free candidates (-1: none), or many_blocks in
  // the first column where they are more than two (listed with them); and per block its largest move
  // since the search positions as of the corrector's prediction, valid for the look of the next step
  // while block_moves_valid. A search only lowers a move (to zero), so the blocks' moves stay bounds
  // after one; a permutation or a prediction without the corrector makes them invalid.
  static constexpr int many_blocks = -2;
  ViewOf<Space, int* [2]> free_blocks;
  ViewOf<Space, double*> block_move_m;
  bool block_moves_valid = false;
  // free_candidates and free_gap agree with the candidates and the contact slots (free_valid), but for
  // the particles flagged in ContactSlots::changed where some_flagged.
  bool free_valid = false, some_flagged = false;
  // This step's new touching pairs: their number per particle (then its prefix sum) and partners.
  ViewOf<Space, int*> new_pair_count;
  ViewOf<Space, int**> new_partners;
  int n_new_pairs = 0;
  // Each particle's position at its last search (a search around the movers renews only theirs), and
  // the largest squared move since (measured by the predictor).
  ViewOf<Space, double* [3]> x_at_search;
  double largest_move2 = 0.0;
  // The largest squared move since the search positions of the particles that are not movers, as far as
  // this step knows it: the movers' test measures it, else the largest move of all bounds it.
  double slow_move2 = 0.0;
  FastMovers<Space> movers;  // fast at the last search everywhere, or joined since (fast_movers.hpp)
  std::int64_t searches_around_movers = 0;  // how many searches were around the movers alone
  // Changes whenever x_at_search or the storage order does (a search, a permutation, forget()): what
  // was made from them (the walls' list of the particles near them) is stale while it differs.
  std::uint64_t version = 1;
  // The cell grid: particles counting-sorted by hashed cell.
  CountingSort<Space> cells;
  int buckets = 0;
  CellHash hash{};

  bool searched() const { return candidate_count.extent(0) != 0; }
  void forget() { candidate_count = ViewOf<Space, int*>(), ++version, block_moves_valid = false; }  // positions changed wholesale: search afresh

  // Searches again where the candidates need it (contact_m: 2r; reach: 2r + skin): nowhere while no pair
  // can have met unseen (fast_movers.hpp), else around the movers and the particles that moved a quarter
  // of the skin while they are few, else everywhere. A quarter, not the half that would do: the movers
  // may then move three quarters of the skin, not half, before the next search (it halves the searches
  // of an erosion run, docs/kernels.md). The moves of each kind are looked at only when the largest
  // alone passes half the skin (below that, no two particles can have moved a skin together).
  // A search around the movers flags in slots.changed the particles whose candidates it changed.
  void renew(int n, const ParticleViews<Space>& p, double contact_m, double skin_m, double fast_m_s, const ContactSlots<Space>& slots,
             std::int64_t step) {
    const double reach_m = contact_m + skin_m, half2 = 0.25 * skin_m * skin_m, far2 = 0.0625 * skin_m * skin_m;
    slow_move2 = largest_move2;
    if (searched() && largest_move2 == largest_move2) {  // not NaN
      if (largest_move2 < half2) return;
      const TopMoves top = movers.top_moves(n, p.x, x_at_search, p.id, far2);
      slow_move2 = top.slow1;  // still a bound after a search around the movers: the slow keep their positions
      if (top.candidates_hold(skin_m, movers.gap_m)) return;
      if (movers.count + top.far_slow <= FastMovers<Space>::max_movers) {
        search_around_movers(n, p, reach_m, contact_m, fast_m_s, far2, slots.changed, step);
        return;
      }
    }
    search(n, p, reach_m, contact_m, fast_m_s, step);
  }

  // Every particle's candidates within `reach` (2r + skin), from the cell grid of that width; the
  // particles faster than fast_m_s become the movers (contact_m: 2r, for their gap).
  void search(int n, const ParticleViews<Space>& p, double reach_m, double contact_m, double fast_m_s, std::int64_t step) {
    int needed_buckets = 128;
    while (needed_buckets < 2 * n) needed_buckets *= 2;
    if (needed_buckets != buckets || !searched()) allocate(n, needed_buckets);
    Kokkos::deep_copy(x_at_search, p.x);
    const CellGrid<Space> grid = bin(n, p.group, reach_m);
    const double reach2 = reach_m * reach_m;
    const auto x = p.x;
    const auto id = p.id, group = p.group;
    const auto found_in = candidates;
    const auto found_count = candidate_count;
    int most = 0;
    Kokkos::parallel_reduce(
        "dustagg::candidate_pairs", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const int i, int& largest) {
          int found = 0;
          const auto slot = [&](int u) -> int& { return found_in(i, u); };
          const auto by_id = [&](int a, int b) { return id(a) < id(b); };
          grid.for_each_near(i, [&](const int j) {
            if (id(j) <= id(i)) return;        // each pair once, the lower original id first
            if (group(j) != group(i)) return;  // a hash collision with another ensemble member
            const double ddx = x(i, 0) - x(j, 0), ddy = x(i, 1) - x(j, 1), ddz = x(i, 2) - x(j, 2);
            if (!(ddx * ddx + ddy * ddy + ddz * ddz < reach2)) return;  // NaN is never a candidate
            if (found < candidates_per_particle) insert_in_order(slot, 0, found, j, by_id);  // the list stays sorted
            ++found;
          });
          found_count(i) = found;
          if (found > largest) largest = found;
        },
        Kokkos::Max<int>(most));
    check_capacity(most, step);
    movers.classify(n, p, reach_m, contact_m, fast_m_s);
    largest_move2 = slow_move2 = 0.0;
    free_valid = false;
    ++version;
  }

  // The candidates searched again around the movers and the particles that moved far2 (squared) or
  // more since their search positions, which join the movers. Each particle's candidates are the partners
  // within reach at the two particles' own search positions x_at_search: a pair that was not a candidate
  // then can have come within 2r only if the two moved the skin together since, which the test of the
  // moves (each particle's from its own x_at_search) rules out. So the movers' search positions become
  // their present ones, every pair with a mover is dropped and found anew against the grid of the search
  // positions, and the pairs of two others stay as the last search found them. Only the particles whose
  // candidates change, the movers and those with a mover among them, are flagged in `changed` for their
  // free candidates (a few hundred of a cake, which listing every particle's again cost a third of a step).
  void search_around_movers(int n, const ParticleViews<Space>& p, double reach_m, double contact_m, double fast_m_s, double far2,
                            const ViewOf<Space, int*>& changed, std::int64_t step) {
    const auto x = p.x, at = x_at_search;
    const auto id = p.id, group = p.group;
    if (movers.add_far_movers(n, x, at, id, far2) > FastMovers<Space>::max_movers)
      throw std::logic_error("search around the movers: more movers than FastMovers::max_movers");
    const auto flag = movers.is_mover;
    const auto listed = movers.movers;
    Kokkos::parallel_for(
        "dustagg::movers_to_search", Kokkos::RangePolicy<Space>(0, movers.count), KOKKOS_LAMBDA(const int m) {
          set_row(at, listed(m), row(x, listed(m)));
        });
    const CellGrid<Space> grid = bin(n, group, reach_m);
    const auto found_in = candidates;
    const auto found_count = candidate_count;
    Kokkos::parallel_for(
        "dustagg::drop_mover_pairs", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int i) {
          int kept = 0;
          if (!flag(id(i)))
            for (int c = 0; c < found_count(i); ++c)
              if (!flag(id(found_in(i, c)))) found_in(i, kept++) = found_in(i, c);
          if (flag(id(i)) || kept < found_count(i)) changed(i) = 1;
          found_count(i) = kept;
        });
    const double reach2 = reach_m * reach_m;
    Kokkos::parallel_for(
        "dustagg::mover_pairs", Kokkos::RangePolicy<Space>(0, movers.count), KOKKOS_LAMBDA(const int m) {
          const int k = listed(m);
          grid.for_each_near(k, [&](const int j) {
            if (j == k || group(j) != group(k)) return;
            if (flag(id(j)) && id(j) < id(k)) return;  // a pair of movers is found by its lower id
            if (!((row(at, k) - row(at, j)).squaredNorm() < reach2)) return;
            const int lower = id(k) < id(j) ? k : j, higher = lower == k ? j : k;
            const int u = Kokkos::atomic_fetch_add(&found_count(lower), 1);
            if (u < candidates_per_particle) found_in(lower, u) = higher;
            Kokkos::atomic_exchange(&changed(lower), 1);
          });
        });
    int most = 0;
    Kokkos::parallel_reduce(
        "dustagg::sort_candidates", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const int i, int& largest) {
          const int listed_here = found_count(i) < candidates_per_particle ? found_count(i) : candidates_per_particle;
          const auto slot = [&](int u) -> int& { return found_in(i, u); };
          const auto by_id = [&](int a, int b) { return id(a) < id(b); };
          for (int c = 1; c < listed_here; ++c) insert_in_order(slot, 0, c, found_in(i, c), by_id);  // the appended pairs, by id
          if (found_count(i) > largest) largest = found_count(i);
        },
        Kokkos::Max<int>(most));
    check_capacity(most, step);
    movers.keep_fast_movers(n, p, at, reach_m, contact_m, fast_m_s);
    some_flagged = true;
    ++version;
    ++searches_around_movers;
  }

  // The cell grid of the search positions x_at_search, in cells of `width`.
  CellGrid<Space> bin(int n, const ViewOf<Space, int*>& group, double width) {
    const auto at = x_at_search;
    const CellHash h = hash;
    cells.sort(n, n, buckets, KOKKOS_LAMBDA(const int k) {
      return h(group_cell(group(k), at(k, 0), width), cell_index(at(k, 1), width), cell_index(at(k, 2), width));
    });
    return CellGrid<Space>{cells.start, cells.order, at, group, h, width};
  }

  static void check_capacity(int most, std::int64_t step) {
    if (most > candidates_per_particle)
      throw std::runtime_error(fmt::format("more than {} particles within 2r + skin of one particle at step {} (overlapping state?)",
                                           int(candidates_per_particle), step));
  }

  // The touching pairs (d < 2r) among the candidates that are not contacts yet, per particle in candidate
  // order, into new_pair_count and new_partners; a step in which nothing touches anew (most steps) ends
  // here. A contact's partner needs no distance check.
  // device_count: a count an earlier pass of the step left on the device (the broken contacts), read in
  // the same wait as the new pairs (one wait a step for both on a GPU) and returned.
  // A particle's free pairs are looked at only where its gap is less than the most the particle and a
  // partner can have moved together since their search positions: a pair at distance s there is at
  // least s minus the two moves apart now, so a larger gap cannot have closed. The partner's move is
  // bounded by the largest of all (largest_move2) where the particle or one of its free candidates is a
  // mover, else by the largest of the others (slow_move2): a projectile in flight then makes only its
  // neighbours look. The particle's own move is first bounded the same way (no read), and measured only
  // where that bound does not settle it: most of a cake barely moves while a few of its monomers set the
  // largest move. Where the blocks' moves are valid, the partner's move is bounded by the largest of the
  // blocks holding the particle and its free candidates instead, and the particle's own by its block's:
  // in a cake shaken by impacts most blocks barely move while a few monomers near the impacts set the
  // largest move (1e5 erosion launch: 14 400 particles a step failed the first test with the global
  // bounds, about 2 000 with the blocks'). The margin of 1e-9 of the contact distance covers the roundings
  // of the distances (1e-16 of them); the pairs found are those of the full look.
  int filter(int n, const ParticleViews<Space>& p, double touch_m, const ContactSlots<Space>& slots,
             const ViewOf<Space, int>& device_count, std::int64_t step) {
    if (!free_valid || some_flagged) list_free(n, touch_m, p.id, slots, /*changed_only=*/free_valid);
    const auto x = p.x;
    const double touch2 = touch_m * touch_m, margin_m = 1e-9 * touch_m;
    // NaN: every particle is looked at. Where the movers' test has not told the slow move apart (most
    // steps of a static run), the two bounds are one and no particle's flag is read.
    const double largest_m = std::sqrt(largest_move2), slow_m = std::sqrt(slow_move2);
    const bool kinds_differ = slow_move2 < largest_move2;
    const bool by_block = particles_in_lanes<Space>() && block_moves_valid;
    const auto block_move = block_move_m;
    const auto blocks_of = free_blocks;
    const auto at = x_at_search;
    const auto near_mover = free_near_mover;
    const auto free_in = free_candidates;
    const auto free_n = free_count;
    const auto gap = free_gap;
    const auto count = new_pair_count;
    const auto partners = new_partners;
    int overfull = 0, carried = 0;
    Kokkos::parallel_reduce(
        "dustagg::new_touching_pairs", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const int i, int& found_total, int& overfull_particles, int& carried_count) {
          if (i == 0) carried_count += device_count();
          int found = 0;
          double partner_m = kinds_differ && !near_mover(i) ? slow_m : largest_m;
          bool look = !(gap(i) >= 2.0 * partner_m + margin_m);
          // The blocks' bounds only where the global ones do not settle it (a resting cake reads nothing
          // more), each where it is the tighter (a mover's block bounds its slow neighbours by its move).
          if (look && by_block && blocks_of(i, 0) != many_blocks) {
            double own_m = block_move(i / rows_per_move_block), blocks_m = own_m;
            for (int u = 0; u < 2; ++u)
              if (blocks_of(i, u) >= 0) raise_move(block_move(blocks_of(i, u)), blocks_m);  // (a NaN is kept: looked at)
            if (own_m > partner_m) own_m = partner_m;
            if (blocks_m < partner_m) partner_m = blocks_m;
            look = !(gap(i) >= own_m + partner_m + margin_m);
          }
          if (look) look = !(gap(i) >= kokkos_math::sqrt((row(x, i) - row(at, i)).squaredNorm()) + partner_m + margin_m);
          const int looked_at = look ? free_n(i) : 0;
          for (int c = 0; c < looked_at; ++c) {
            const int j = free_in(i, c);
            const double ddx = x(i, 0) - x(j, 0), ddy = x(i, 1) - x(j, 1), ddz = x(i, 2) - x(j, 2);
            if (!(ddx * ddx + ddy * ddy + ddz * ddz < touch2)) continue;  // NaN never touches
            if (found < slots_per_particle) partners(i, found) = j;
            ++found;
          }
          count(i) = found;
          found_total += found;
          if (found > slots_per_particle) ++overfull_particles;
        },
        n_new_pairs, overfull, carried);
    // More new touching partners than a particle has slots cannot all become contacts: a capacity error.
    if (overfull > 0)
      throw std::runtime_error(
          fmt::format("contact capacity exceeded: a particle touches more than {} others at step {}", int(slots_per_particle), step));
    return carried;
  }

  // Each particle's candidates that are not its contacts (a contact is known when i's slots hold j as a
  // second particle), in candidate order, their gap (free_gap, touch_m: 2r) and whether a mover is among
  // them or the particle: of every particle after a search everywhere or a reorder, else (changed_only)
  // of those flagged in slots.changed (their slots changed in place, or a search around the movers
  // changed their candidates).
  void list_free(int n, double touch_m, const ViewOf<Space, int*>& id, const ContactSlots<Space>& slots, bool changed_only) {
    const auto all = candidates;
    const auto all_count = candidate_count;
    const auto free_in = free_candidates;
    const auto free_n = free_count;
    const auto gap = free_gap;
    const auto near_mover = free_near_mover;
    const auto blocks_of = free_blocks;
    const auto is_mover = movers.is_mover;
    const auto at = x_at_search;
    const auto slot_partner = slots.partner;
    const auto slot_count = slots.count, changed = slots.changed;
    const double none2 = std::numeric_limits<double>::max();  // no free candidate: a gap nothing closes
    Kokkos::parallel_for(
        "dustagg::free_candidates", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int i) {
          if (changed_only && changed(i) == 0) return;
          changed(i) = 0;
          int kept = 0;
          double nearest2 = none2;
          bool mover_near = is_mover(id(i)) != 0;
          int other_blocks[2] = {-1, -1};
          for (int c = 0; c < all_count(i) && c < candidates_per_particle; ++c) {
            const int j = all(i, c);
            bool known = false;
            for (int s = 0; s < slot_count(i); ++s) known = known || slot_partner(i, s) == j;
            if (known) continue;
            free_in(i, kept++) = j;
            mover_near = mover_near || is_mover(id(j)) != 0;
            if (particles_in_lanes<Space>()) add_block(other_blocks, i / rows_per_move_block, j / rows_per_move_block);
            const double d2 = (row(at, i) - row(at, j)).squaredNorm();
            if (!(d2 >= nearest2)) nearest2 = d2;  // a NaN distance gives a NaN gap: looked at every step
          }
          free_n(i) = kept;
          gap(i) = kokkos_math::sqrt(nearest2) - touch_m;
          near_mover(i) = mover_near;
          if (particles_in_lanes<Space>()) blocks_of(i, 0) = other_blocks[0], blocks_of(i, 1) = other_blocks[1];
        });
    free_valid = true;
    some_flagged = false;
  }

  // Adds `block` to the two blocks other than `own` a particle's free candidates lie in (-1: none yet),
  // or marks them many_blocks where it would be a third.
  KOKKOS_INLINE_FUNCTION static void add_block(int (&others)[2], int own, int block) {
    if (block == own || block == others[0] || block == others[1] || others[0] == many_blocks) return;
    if (others[0] < 0) others[0] = block;
    else if (others[1] < 0) others[1] = block;
    else others[0] = many_blocks;
  }

  // The candidates follow their particles when the storage is permuted (row k from row from(k), to the
  // inverse), renumbered; each list stays sorted (it is ordered by original id), so a reordering costs
  // no new search. spare_lists and spare_counts: scratch of the same shapes, swapped in.
  void permute(int n, const ViewOf<Space, int*>& from, const ViewOf<Space, int*>& to, ViewOf<Space, int**>& spare_lists,
               ViewOf<Space, int*>& spare_counts) {
    ++version;
    block_moves_valid = false;  // measured in the old order
    if (!searched()) return;
    if (spare_lists.extent(0) != candidates.extent(0))
      spare_lists = uncleared<ViewOf<Space, int**>>(candidates.label(), n, int(candidates_per_particle));
    ensure_extent(spare_counts, candidate_count.label(), n);
    const auto moved = spare_lists;
    const auto moved_count = spare_counts;
    const auto source = candidates;
    const auto source_count = candidate_count;
    Kokkos::parallel_for(
        "dustagg::permute_candidates", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int k) {
          const int old = from(k);
          moved_count(k) = source_count(old);
          for (int u = 0; u < source_count(old); ++u) moved(k, u) = to(source(old, u));
        });
    std::swap(candidates, spare_lists);
    std::swap(candidate_count, spare_counts);
    free_valid = false;
  }

  void allocate(int n, int bucket_count) {
    buckets = bucket_count;
    // The lists uncleared (views.hpp): a particle's entries from its count on are never read.
    new_pair_count = ViewOf<Space, int*>("new_pair_count", n + 1);
    new_partners = uncleared<ViewOf<Space, int**>>("new_partners", n, slots_per_particle);
    candidates = uncleared<ViewOf<Space, int**>>("candidates", n, candidates_per_particle);
    candidate_count = ViewOf<Space, int*>("candidate_count", n);
    free_candidates = uncleared<ViewOf<Space, int**>>("free_candidates", n, candidates_per_particle);
    free_count = ViewOf<Space, int*>("free_candidate_count", n);
    free_gap = ViewOf<Space, double*>("free_candidate_gap", n);
    free_near_mover = ViewOf<Space, int*>("free_candidate_near_mover", n);
    free_blocks = ViewOf<Space, int* [2]>("free_candidate_blocks", particles_in_lanes<Space>() ? n : 0);
    block_move_m = ViewOf<Space, double*>("block_move", particles_in_lanes<Space>() ? move_blocks(n) : 0);
    block_moves_valid = false;
    x_at_search = ViewOf<Space, double* [3]>("x_at_search", n);
    hash = make_cell_hash(bucket_count);
  }
};

}  // namespace dustagg::kernels
