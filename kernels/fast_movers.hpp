// When the Verlet candidates must be searched again (physics.md §5.3), with fast movers told apart: a
// pair that was beyond 2r + skin at the search comes within 2r unseen only if the two together moved more
// than the skin. Bounding that by the two largest moves of all makes one fast projectile over a resting
// cake search whenever any two fast projectiles, even micrometres apart, have each moved half a skin.
// So each search also marks the particles faster than a threshold (the movers, at most max_movers of
// them) and the smallest distance between two movers of one group that are not candidates, less 2r
// (the gap, at least the skin). Then:
//   two slow particles        meet only if slow1 + slow2 >= skin,
//   a mover and a slow one    only if fast1 + slow1 >= skin,
//   two movers                only if fast1 + fast2 >= gap (they were at least gap + 2r apart),
// where fast1, fast2 and slow1, slow2 are the two largest moves of each kind since the search. Which
// particles count as movers changes how often the search runs, never what it finds: the candidates stay
// complete under either test, and the engine keeps them while one of the two holds.
// When the test fails, the search need not be done everywhere: every particle that has moved a quarter
// of a skin or more since its search position joins the movers, and the movers alone are searched again
// (NeighbourSearch::renew and search_around_movers), their moves starting from zero; the others have
// each moved less than a quarter skin, so no two of them can have met unseen. Then those of them that
// are slow count as slow again (keep_fast_movers): else the movers gather every particle that once
// drifted a quarter skin, until they pass max_movers and the search is done everywhere.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "views.hpp"

namespace dustagg::kernels {

// The two largest squared moves (m^2) of the movers and of the others, and how many of the others moved
// far2 or more (far_slow); `+=` merges two partial results (the monoid Kokkos::Sum reduces with).
struct TopMoves {
  double fast1 = 0.0, fast2 = 0.0, slow1 = 0.0, slow2 = 0.0;
  int far_slow = 0;

  KOKKOS_INLINE_FUNCTION static void insert(double& first, double& second, double d2) {
    if (d2 > first) second = first, first = d2;
    else if (d2 > second) second = d2;
  }
  KOKKOS_INLINE_FUNCTION void add(double d2, bool mover, double far2) {
    if (mover) insert(fast1, fast2, d2);
    else insert(slow1, slow2, d2), far_slow += d2 >= far2;
  }
  KOKKOS_INLINE_FUNCTION TopMoves& operator+=(const TopMoves& o) {
    insert(fast1, fast2, o.fast1), insert(fast1, fast2, o.fast2);
    insert(slow1, slow2, o.slow1), insert(slow1, slow2, o.slow2);
    far_slow += o.far_slow;
    return *this;
  }
  // Kokkos 3 joins reduction values through volatile references.
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile TopMoves& o) volatile {
    double f1 = fast1, f2 = fast2, s1 = slow1, s2 = slow2;
    insert(f1, f2, o.fast1), insert(f1, f2, o.fast2), insert(s1, s2, o.slow1), insert(s1, s2, o.slow2);
    fast1 = f1, fast2 = f2, slow1 = s1, slow2 = s2;
    far_slow += o.far_slow;
  }

  // Whether no pair can have come within 2r unseen (moves in metres, from the squares).
  bool candidates_hold(double skin_m, double gap_m) const {
    const double f1 = std::sqrt(fast1), f2 = std::sqrt(fast2), s1 = std::sqrt(slow1), s2 = std::sqrt(slow2);
    const double all1 = f1 > s1 ? f1 : s1;
    const double all2 = f1 > s1 ? (f2 > s1 ? f2 : s1) : (s2 > f1 ? s2 : f1);
    if (all1 + all2 < skin_m) return true;  // any two particles
    return s1 + s2 < skin_m && f1 + s1 < skin_m && f1 + f2 < gap_m;
  }
};

}  // namespace dustagg::kernels

template <>
struct Kokkos::reduction_identity<dustagg::kernels::TopMoves> {
  KOKKOS_FORCEINLINE_FUNCTION static dustagg::kernels::TopMoves sum() { return {}; }
};

namespace dustagg::kernels {

template <class Space>
struct FastMovers {
  // More: no particle is a mover (the gap, a pass over their pairs, would cost too much), and a failed
  // test searches everywhere. A search everywhere costs a 1e4 cake about 5 ms, the gap of 512 movers
  // (131 000 pairs) well under one (docs/kernels.md, "Movers that slow down count as slow again").
  static constexpr int max_movers = 512;

  ViewOf<Space, int*> is_mover;  // by original id: 1 for a mover
  ViewOf<Space, int*> movers;    // their stored indices at the search
  int count = 0;
  double gap_m = std::numeric_limits<double>::infinity();

  // Whether row k's speed (velocities v) exceeds the one whose square is fast2: a mover's speed.
  KOKKOS_INLINE_FUNCTION static bool faster(const ViewOf<Space, double* [3]>& v, int k, double fast2) {
    return v(k, 0) * v(k, 0) + v(k, 1) * v(k, 1) + v(k, 2) * v(k, 2) > fast2;
  }

  // Marks the particles faster than fast_m_s at the search (positions x) and measures their gap (reach_m:
  // the candidates' 2r + skin; contact_m: 2r).
  void classify(int n, const ParticleViews<Space>& p, double reach_m, double contact_m, double fast_m_s) {
    ensure_extent(is_mover, "is_mover", n), ensure_extent(movers, "movers", max_movers);
    const auto v = p.v;
    const double fast2 = fast_m_s * fast_m_s;
    const int found = list(n, p.id, KOKKOS_LAMBDA(const int k) { return faster(v, k, fast2); });
    if (found > max_movers) {
      Kokkos::deep_copy(is_mover, 0);
      count = 0;
      gap_m = std::numeric_limits<double>::infinity();
      return;
    }
    count = found;
    measure_gap(p.x, p.group, reach_m, contact_m);
  }

  // After a search around the movers (joined by the particles that moved far): the movers slower than
  // fast_m_s count as slow again, their moves starting from zero at their new search positions x_search,
  // and the gap is measured anew. Movers are only demoted, never others promoted: every candidate list
  // holding a mover was listed again by that search, so the free lists' mover flags (list_free) follow.
  void keep_fast_movers(int n, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search, double reach_m,
                        double contact_m, double fast_m_s) {
    const auto flag = is_mover;
    const auto v = p.v;
    const auto id = p.id;
    const double fast2 = fast_m_s * fast_m_s;
    // Each row reads its own flag before list() rewrites it (the ids are a permutation of the rows).
    count = list(n, id, KOKKOS_LAMBDA(const int k) { return flag(id(k)) != 0 && faster(v, k, fast2); });
    measure_gap(x_search, p.group, reach_m, contact_m);
  }

  // The movers joined by the particles that moved far2 (squared) or more since x_search, listed at their
  // present stored indices (a locality sort moves them); returns how many there are now.
  int add_far_movers(int n, const ViewOf<Space, double* [3]>& x, const ViewOf<Space, double* [3]>& x_search,
                     const ViewOf<Space, int*>& id, double far2) {
    const auto flag = is_mover;
    count = list(n, id, KOKKOS_LAMBDA(const int k) { return flag(id(k)) != 0 || (row(x, k) - row(x_search, k)).squaredNorm() >= far2; });
    return count;
  }

  // The smallest distance, less contact_m, between two listed movers of one group at positions x that
  // are at least reach_m apart (closer ones are candidates, for which no test is needed): at least the
  // skin, infinite when there are none.
  void measure_gap(const ViewOf<Space, double* [3]>& x, const ViewOf<Space, int*>& group, double reach_m, double contact_m) {
    gap_m = std::numeric_limits<double>::infinity();
    if (count < 2) return;
    const auto listed = movers;
    const int m = count;
    const double reach2 = reach_m * reach_m;
    double closest2 = std::numeric_limits<double>::infinity();
    // Mover u against the movers after it: each pair once, without dividing a pair index into two.
    Kokkos::parallel_reduce(
        "dustagg::mover_gap", Kokkos::RangePolicy<Space>(0, m - 1),
        KOKKOS_LAMBDA(const int u, double& least) {
          const int a = listed(u);
          const Vec3 xa = row(x, a);
          for (int v = u + 1; v < m; ++v) {
            const int b = listed(v);
            if (group(a) != group(b)) continue;
            const double d2 = (xa - row(x, b)).squaredNorm();
            if (d2 >= reach2 && d2 < least) least = d2;  // (a NaN position stops the run at the corrector)
          }
        },
        Kokkos::Min<double>(closest2));
    gap_m = std::sqrt(closest2) - contact_m;
  }

  // Flags the particles for which is_fast(k) holds and lists the first max_movers of them in storage
  // order; returns how many there are.
  template <class IsFast>
  int list(int n, const ViewOf<Space, int*>& id, const IsFast& is_fast) {
    const auto flag = is_mover;
    const auto listed = movers;
    int found = 0;
    Kokkos::parallel_scan(
        "dustagg::movers", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const int k, int& position, const bool final) {
          const bool fast = is_fast(k);
          if (final) {
            flag(id(k)) = fast ? 1 : 0;
            if (fast && position < max_movers) listed(position) = k;
          }
          if (fast) ++position;
        },
        found);
    return found;
  }

  // The two largest moves of each kind since the positions x_search, and how many slow particles moved
  // far2 (squared) or more.
  TopMoves top_moves(int n, const ViewOf<Space, double* [3]>& x, const ViewOf<Space, double* [3]>& x_search,
                     const ViewOf<Space, int*>& id, double far2) const {
    const auto flag = is_mover;
    TopMoves top;
    Kokkos::parallel_reduce(
        "dustagg::top_moves", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const int k, TopMoves& t) { t.add((row(x, k) - row(x_search, k)).squaredNorm(), flag(id(k)) != 0, far2); },
        Kokkos::Sum<TopMoves>(top));
    return top;
  }
};

}  // namespace dustagg::kernels
