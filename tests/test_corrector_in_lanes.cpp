// The host corrector in SIMD lanes (kernels/integration.hpp's correct_in_lanes) gives every particle the
// bits the scalar corrector gives it, and reports the same first non-finite particle and largest move.
// The engine takes the lanes only where a register holds four (lane_batch.hpp's particles_in_lanes), so
// a build with two would never run them in the equivalence suite: here they run with whatever the build
// has, on Kokkos's host space. And the corrector that gathers its loads itself (gather.hpp's
// GatheredLoads: the scalar corrector's where there are no walls, as on a GPU) gives the bits of a
// corrector handed the sums computed here, contact by contact (in lanes where the build has four).
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "gather.hpp"
#include "integration.hpp"

namespace dustagg {
namespace {

#if defined(DUSTAGG_HOST_LANES)
using Space = Kokkos::DefaultHostExecutionSpace;
using Rows3 = kernels::ViewOf<Space, double* [3]>;
using Rows4 = kernels::ViewOf<Space, double* [4]>;

struct Particles {
  kernels::ParticleViews<Space> p;
  Rows3 x_search;
};

// n particles whose spins span every form of the turn (none, the series to h^2 and to h^8, the closed
// form), loads for StoredLoads in f and t, and a NaN velocity at nan_at (none if it is negative).
Particles particles(int n, int nan_at) {
  Particles out;
  kernels::ParticleViews<Space>& p = out.p;
  const auto rows3 = [&](const std::string& label) { return Rows3(label, n); };
  p.x = rows3("x"), p.v = rows3("v"), p.w = rows3("w"), p.f = rows3("f"), p.t = rows3("t");
  p.f_old = rows3("f_old"), p.t_old = rows3("t_old"), p.x_old = rows3("x_old"), out.x_search = rows3("x_search");
  p.q = Rows4("q", n), p.q_next = Rows4("q_next", n);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss;
  const double turns_rad[] = {0.0, 1e-6, 1e-3, 0.5};
  for (int k = 0; k < n; ++k) {
    for (int d = 0; d < 3; ++d) {
      p.x(k, d) = 1e-6 * gauss(rng), out.x_search(k, d) = p.x(k, d) + 1e-8 * gauss(rng);
      p.v(k, d) = gauss(rng), p.f(k, d) = 1e-7 * gauss(rng), p.f_old(k, d) = 1e-7 * gauss(rng);
      p.t(k, d) = 1e-14 * gauss(rng), p.t_old(k, d) = 1e-14 * gauss(rng);
    }
    const double turn = turns_rad[k % 4], dt_s = 1e-10;
    for (int d = 0; d < 3; ++d) p.w(k, d) = gauss(rng) * turn / dt_s / std::sqrt(3.0);
    Quat q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    q.normalize();
    p.q(k, 0) = q.w(), p.q(k, 1) = q.x(), p.q(k, 2) = q.y(), p.q(k, 3) = q.z();
  }
  if (nan_at >= 0) p.v(nan_at, 1) = std::numeric_limits<double>::quiet_NaN();
  return out;
}

template <class View>
void expect_same_bits(const View& a, const View& b, const char* what) {
  for (std::size_t k = 0; k < a.extent(0); ++k)
    for (std::size_t d = 0; d < a.extent(1); ++d) {
      const double x = a(k, d), y = b(k, d);
      EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << what << " of particle " << k << ": " << x << " against " << y;
    }
}

// A batch of consecutive rows (lane_batch.hpp: with AVX whole registers and shuffles) comes into lanes
// element for element, and goes back into exactly its rows, at a batch that starts off any alignment.
TEST(CorrectorInLanes, ConsecutiveRowsComeIntoLanesAndGoBackElementForElement) {
  const int n = 3 * lane_count, c0 = lane_count + 1;
  Rows3 vectors("vectors", n), stored_vectors("stored_vectors", n);
  Rows4 quaternions("quaternions", n), stored_quaternions("stored_quaternions", n);
  kernels::ViewOf<Space, double*> values("values", n), stored_values("stored_values", n);
  for (int k = 0; k < n; ++k) {  // every element a value of its own, the stored rows a pattern to keep
    values(k) = 100.0 * k, stored_values(k) = -1.0;
    for (int d = 0; d < 4; ++d) {
      if (d < 3) vectors(k, d) = 100.0 * k + d, stored_vectors(k, d) = -1.0;
      quaternions(k, d) = 100.0 * k + 10.0 + d, stored_quaternions(k, d) = -1.0;
    }
  }
  const kernels::LaneBatch batch{c0};
  const Vector3<Lanes> vector = kernels::row(vectors, batch);
  const Eigen::Quaternion<Lanes> quaternion = kernels::quat(quaternions, batch);
  const Lanes value = kernels::values(values, batch);
  for (int l = 0; l < lane_count; ++l) {
    const int k = c0 + l;
    EXPECT_EQ(double(value[l]), values(k)) << "lane " << l;
    for (int d = 0; d < 3; ++d) EXPECT_EQ(double(vector[d][l]), vectors(k, d)) << "lane " << l << ", component " << d;
    const double q[4] = {quaternion.w()[l], quaternion.x()[l], quaternion.y()[l], quaternion.z()[l]};
    for (int d = 0; d < 4; ++d) EXPECT_EQ(q[d], quaternions(k, d)) << "lane " << l << ", component " << d;
  }
  kernels::set_row(stored_vectors, batch, vector), kernels::set_quat(stored_quaternions, batch, quaternion);
  kernels::set_values(stored_values, batch, value);
  for (int k = 0; k < n; ++k) {
    const bool in_batch = k >= c0 && k < c0 + lane_count;
    EXPECT_EQ(stored_values(k), in_batch ? values(k) : -1.0) << "row " << k;
    for (int d = 0; d < 4; ++d) {
      if (d < 3) {
        EXPECT_EQ(stored_vectors(k, d), in_batch ? vectors(k, d) : -1.0) << "row " << k << ", component " << d;
      }
      EXPECT_EQ(stored_quaternions(k, d), in_batch ? quaternions(k, d) : -1.0) << "row " << k << ", component " << d;
    }
  }
}

TEST(CorrectorInLanes, GivesEveryParticleTheScalarCorrectorsBits) {
  // Two blocks of rows, three full batches and an incomplete one; the NaN, where there is one, in the
  // second batch.
  const int n = 2 * kernels::rows_per_move_block + 3 * lane_count + lane_count / 2 + 1;
  const VerletFactors verlet = verlet_factors(1e-10, 2.4e-15, 3.5e-28);  // a silicate monomer of 0.6 um
  for (const int nan_at : {-1, lane_count + 1}) {
    const Particles in_lanes = particles(n, nan_at), alone = particles(n, nan_at);
    const auto loads_of = [](const Particles& s) { return kernels::StoredLoads<Space>{s.p.f, s.p.t}; };
    const kernels::ViewOf<Space, double*> block_move_m("block_move", kernels::move_blocks(n));
    const kernels::Corrected by_lanes =
        kernels::correct_in_lanes(n, kernels::correction_of(verlet, in_lanes.p, in_lanes.x_search, loads_of(in_lanes)), block_move_m);
    const auto particle = kernels::correction_of(verlet, alone.p, alone.x_search, loads_of(alone));
    kernels::Corrected by_particle{n, 0.0};
    std::vector<double> block_most2(kernels::move_blocks(n), 0.0);
    for (int k = 0; k < n; ++k) {
      const double move2 = particle(k, by_particle.first_non_finite);
      kernels::raise_move(move2, by_particle.next_move2);
      kernels::raise_move(move2, block_most2[k / kernels::rows_per_move_block]);
    }
    // Each block's largest move (the look for new pairs bounds its particles' moves by it).
    ASSERT_TRUE(by_lanes.moves_by_block);
    ASSERT_EQ(block_move_m.extent(0), 3u);
    for (int b = 0; b < 3; ++b) EXPECT_EQ(block_move_m(b), std::sqrt(block_most2[b])) << "block " << b;

    const int first_non_finite = nan_at < 0 ? n : nan_at;  // n or more: none
    EXPECT_EQ(std::min(by_lanes.first_non_finite, n), first_non_finite);
    EXPECT_EQ(std::min(by_particle.first_non_finite, n), first_non_finite);
    // The largest move is the same whatever the order it is reduced in (threads), but for a NaN, which
    // stops the run anyway.
    if (nan_at < 0) {
      EXPECT_EQ(by_lanes.next_move2, by_particle.next_move2);
    }
    expect_same_bits(in_lanes.p.v, alone.p.v, "velocity");
    expect_same_bits(in_lanes.p.w, alone.p.w, "angular velocity");
    expect_same_bits(in_lanes.p.x_old, alone.p.x_old, "predicted position");
    expect_same_bits(in_lanes.p.q_next, alone.p.q_next, "predicted orientation");
  }
}
TEST(CorrectorInLanes, GatheringItsLoadsGivesTheBitsOfTheContactsSums) {
  const int n = 5 * lane_count + 1;
  const VerletFactors verlet = verlet_factors(1e-10, 2.4e-15, 3.5e-28);
  const Particles gathering = particles(n, -1), handed = particles(n, -1);
  // Contacts of each particle with the next one and with the one three on (up to four a particle), their
  // loads at random; the slots list each particle's contacts in partner order, a partner >= 0 where the
  // particle is the contact's first (contact_slots.hpp).
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i)
    for (const int step : {1, 3})
      if (i + step < n) pairs.emplace_back(i, i + step);
  const int m = static_cast<int>(pairs.size());
  kernels::ContactLoads<Space> loads(m);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss;
  for (int c = 0; c < m; ++c)
    for (int d = 0; d < 3; ++d)
      loads.force(c, d) = 1e-7 * gauss(rng), loads.torque_i(c, d) = 1e-14 * gauss(rng), loads.torque_j(c, d) = 1e-14 * gauss(rng);
  kernels::ContactSlots<Space> slots(n);
  for (int k = 0; k < n; ++k) {
    std::vector<std::pair<int, int>> mine;  // (partner, contact)
    for (int c = 0; c < m; ++c)
      if (pairs[c].first == k || pairs[c].second == k) mine.emplace_back(pairs[c].first == k ? pairs[c].second : pairs[c].first, c);
    std::sort(mine.begin(), mine.end());
    slots.count(k) = static_cast<int>(mine.size());
    Vec3 force_sum_N = Vec3::Zero(), torque_sum_Nm = Vec3::Zero();
    for (std::size_t s = 0; s < mine.size(); ++s) {
      const auto [partner, c] = mine[s];
      slots.slot(k, s) = c, slots.partner(k, s) = pairs[c].first == k ? partner : -1 - partner;
      // The force acts on the first particle as stored and on the second reversed; each has its torque.
      force_sum_N += kernels::row(loads.force, c) * (pairs[c].first == k ? 1.0 : -1.0);
      torque_sum_Nm += pairs[c].first == k ? kernels::row(loads.torque_i, c) : kernels::row(loads.torque_j, c);
    }
    kernels::set_row(handed.p.f, k, force_sum_N), kernels::set_row(handed.p.t, k, torque_sum_Nm);
  }
  const kernels::ViewOf<Space, double*> block_move_m("block_move", kernels::move_blocks(n));
  const kernels::Corrected by_gathering = kernels::correct<Space>(verlet, n, gathering.p, gathering.x_search,
                                                                 kernels::GatheredLoads<Space>(slots, loads, gathering.p), block_move_m);
  const kernels::Corrected by_handed = kernels::correct<Space>(verlet, n, handed.p, handed.x_search,
                                                              kernels::StoredLoads<Space>{handed.p.f, handed.p.t}, block_move_m);
  EXPECT_EQ(by_gathering.next_move2, by_handed.next_move2);
  expect_same_bits(gathering.p.f, handed.p.f, "force kept for the next step");
  expect_same_bits(gathering.p.t, handed.p.t, "torque kept for the next step");
  expect_same_bits(gathering.p.v, handed.p.v, "velocity");
  expect_same_bits(gathering.p.w, handed.p.w, "angular velocity");
  expect_same_bits(gathering.p.x_old, handed.p.x_old, "predicted position");
  expect_same_bits(gathering.p.q_next, handed.p.q_next, "predicted orientation");
}
#endif

}  // namespace
}  // namespace dustagg
