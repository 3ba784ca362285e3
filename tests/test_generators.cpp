// Sample generators against physics.md §9 #7-#9 at sizes that run in seconds, plus the properties
// every sample must have: force-free, reproducible from its seed, no overlaps, one component.
//
// Statistical tolerances: each statistic is averaged over 3 seeds; the bounds are the physics.md
// target +- about 4 standard errors of that mean (run-to-run scatter measured at these sizes, stated
// next to each bound), unless a size effect or a definition difference is stated.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "analysis/structure.hpp"
#include "generators/generators.hpp"
#include "io/sample_io.hpp"
#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();

Sample make(const std::string& kind, std::int64_t n, std::uint64_t seed, double base_um = 25.0) {
  GeneratorOptions o;
  o.kind = kind;
  o.n = n;
  o.seed = seed;
  o.base_x_m = o.base_z_m = base_um * 1e-6;
  return generate(o, mat);
}

struct Mean {
  double filling = 0, shell_filling = 0, coordination = 0, height = 0, outer = 0, dimension = 0;
};

// Filling factor in the shell 0.3 - 0.7 R_out about the centre of mass (physics.md §6.2).
double shell_filling_factor(const Sample& s) {
  Vec3 com = Vec3::Zero();
  for (const Vec3& p : s.position_m) com += p;
  com /= static_cast<double>(s.position_m.size());
  double outer = 0;
  for (const Vec3& p : s.position_m) outer = std::max(outer, (p - com).norm());
  std::size_t inside = 0;
  for (const Vec3& p : s.position_m) {
    const double d = (p - com).norm();
    inside += d >= 0.3 * outer && d < 0.7 * outer;
  }
  const double r = mat.radius_m;
  return inside * r * r * r / (std::pow(0.7 * outer, 3) - std::pow(0.3 * outer, 3));
}

Mean mean_over_seeds(const std::string& kind, std::int64_t n) {
  Mean m;
  for (std::uint64_t seed : {11, 12, 13}) {
    const Sample s = make(kind, n, seed);
    const StructureAnalysis a = analyze_structure(s, mat);
    m.filling += a.filling_factor / 3;
    m.coordination += a.coordination_number / 3;
    m.height += a.height_m.value_or(0) / 3;
    m.outer += a.outer_radius_m / 3;
    m.dimension += a.fractal_dimension.value_or(0) / 3;
    if (!s.floor_y_m) m.shell_filling += shell_filling_factor(s) / 3;
  }
  return m;
}

TEST(Generators, RbdCakeStatistics) {
  // §9 #7: interior phi 0.155, n_c 2.0, height 70-74 um for 1e5 monomers on 100 x 100 um, i.e. for an
  // areal density of 10 monomers per um^2. Here 6000 monomers on 25 x 25 um (9.6 per um^2): height
  // 68-72 um expected. Seed scatter at this size: phi 0.002, n_c 0.001, height 2 um. (At the paper's
  // 100 x 100 um the rougher top pulls the same core box down to 0.146: docs/generators.md.)
  const Mean m = mean_over_seeds("rbd", 6000);
  EXPECT_NEAR(m.filling, 0.155, 0.008);
  // Each arriving monomer makes one contact (with a monomer: counted for both; with the wall: once),
  // so n_c = 2 - (floor monomers)/N, just below 2.
  EXPECT_NEAR(m.coordination, 1.98, 0.02);
  EXPECT_GT(m.height, 64e-6);
  EXPECT_LT(m.height, 76e-6);
}

TEST(Generators, PcaAggregateStatistics) {
  // §9 #8: phi 0.19-0.21 in 0.3-0.7 R_out, n_c about 2. At 4000 monomers the shell phi is 0.21-0.22
  // (scatter 0.004): the aggregate is slightly denser than at 8e4 (0.192, measured), as the core
  // dominates more of a small sphere. n_c is exactly 2 - 2/N for hit-and-stick.
  const Mean m = mean_over_seeds("pca", 4000);
  EXPECT_GT(m.shell_filling, 0.185);
  EXPECT_LT(m.shell_filling, 0.23);
  EXPECT_NEAR(m.coordination, 2.0, 0.01);
  // Compact: fractal dimension near 3 (boundary effects lower the slope below R_g / 2).
  EXPECT_GT(m.dimension, 2.6);
}

TEST(Generators, BamAggregateStatistics) {
  // §9 #9: BAM1 phi 0.44, n_c 4.1; BAM2 phi 0.46, n_c 6.2. Measured here (inside sqrt(5/3) r_g, 4000
  // monomers, scatter 0.005): BAM1 0.47, BAM2 0.49 -- 7 % denser than the quoted re-implementation,
  // whose way of measuring phi is not stated (docs/generators.md). n_c is 4 and 6 up to the monomers
  // whose migration found no valid place; we never accept an accidental off-d_eq contact, which is
  // where the quoted 0.1-0.2 extra would come from. Bounds: target -0.02 .. measured +0.02.
  const Mean bam1 = mean_over_seeds("bam1", 4000);
  const Mean bam2 = mean_over_seeds("bam2", 4000);
  EXPECT_GT(bam1.filling, 0.42);
  EXPECT_LT(bam1.filling, 0.49);
  EXPECT_GT(bam2.filling, 0.44);
  EXPECT_LT(bam2.filling, 0.51);
  EXPECT_GT(bam2.filling, bam1.filling);
  EXPECT_NEAR(bam1.coordination, 4.0, 0.1);
  EXPECT_NEAR(bam2.coordination, 6.0, 0.2);
}

TEST(Generators, BccaIsFractalWithDimensionNearTwo) {
  // The mass - radius relation over the hierarchy, N ~ R_g^D, from one aggregate per size
  // (2^8 .. 2^13 monomers): BCCA gives D about 1.9 (1.8-2.0 in the literature; our correlation
  // dimension of single aggregates scatters by 0.1).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int points = 0;
  for (int k = 8; k <= 13; ++k) {
    const Sample s = make("bcca", std::int64_t{1} << k, 100 + k);
    const double rg = analyze_structure(s, mat).radius_of_gyration_m;
    const double x = std::log(rg), y = std::log(static_cast<double>(s.position_m.size()));
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++points;
  }
  const double dimension = (points * sxy - sx * sy) / (points * sxx - sx * sx);
  EXPECT_GT(dimension, 1.75);
  EXPECT_LT(dimension, 2.05);
  const Mean m = mean_over_seeds("bcca", 4096);
  EXPECT_GT(m.dimension, 1.7);
  EXPECT_LT(m.dimension, 2.1);
  EXPECT_LT(m.filling, 0.05);
}

TEST(Generators, EverySampleIsForceFree) {
  // One reference-engine step moves no monomer by more than 1e-9 r: all contacts sit at d_eq (to
  // round-off), where the JKR force vanishes, and start with zero tangential displacement.
  const double r = mat.radius_m;
  for (const std::string& kind : generator_kinds()) {
    const Sample s = make(kind, kind == "bcca" ? 1024 : 1500, 5);
    Particles p;
    for (const Vec3& x : s.position_m) p.add(x, Vec3::Zero());
    EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, {}, {}};
    reference::ReferenceEngine engine(config, p);
    ASSERT_FALSE(engine.contacts().empty()) << kind;
    engine.step();
    double largest = 0;
    for (std::size_t i = 0; i < s.position_m.size(); ++i)
      largest = std::max(largest, (engine.particles().position_m[i] - s.position_m[i]).norm());
    EXPECT_LT(largest, 1e-9 * r) << kind;
  }
}

TEST(Generators, NoOverlapsAndOneComponent) {
  const double closest_allowed = 2 * mat.radius_m - 1.1 * sphere_sphere_law(mat).delta0_m;
  for (const std::string& kind : generator_kinds()) {
    const Sample s = make(kind, kind == "bcca" ? 1024 : 2000, 6);
    const ContactGraph g = find_contacts(s, mat);
    for (const auto& [i, j] : g.pairs) ASSERT_GT((s.position_m[i] - s.position_m[j]).norm(), closest_allowed) << kind;
    const StructureAnalysis a = analyze_structure(s, mat);
    EXPECT_EQ(a.n_components, 1u) << kind;
    EXPECT_EQ(a.largest_component, s.position_m.size()) << kind;
  }
}

TEST(Generators, CakeFloorIsInEquilibriumWithTheWall) {
  const Sample s = make("rbd", 2000, 7);
  ASSERT_TRUE(s.floor_y_m.has_value());
  const double floor_height = mat.radius_m - sphere_wall_law(mat).delta0_m;
  std::size_t on_floor = 0;
  for (const Vec3& p : s.position_m) {
    EXPECT_GE(p.y() - *s.floor_y_m, floor_height - 1e-18);
    on_floor += std::fabs(p.y() - *s.floor_y_m - floor_height) < 1e-18;
  }
  EXPECT_GT(on_floor, 0u);
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Generators, SameSeedSameFileOtherSeedOtherSample) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string a = (dir / "dustagg_gen_a.h5").string(), b = (dir / "dustagg_gen_b.h5").string(),
                    c = (dir / "dustagg_gen_c.h5").string();
  for (const std::string& f : {a, b, c}) std::filesystem::remove(f);
  write_sample(a, make("bam2", 800, 21), mat);
  write_sample(b, make("bam2", 800, 21), mat);
  write_sample(c, make("bam2", 800, 22), mat);
  EXPECT_EQ(file_bytes(a), file_bytes(b));
  EXPECT_NE(read_sample(a).position_m, read_sample(c).position_m);
  const Sample back = read_sample(a);
  EXPECT_EQ(back.kind, "bam2");
  EXPECT_EQ(back.seed, 21u);
  EXPECT_EQ(back.position_m, make("bam2", 800, 21).position_m);
  for (const std::string& f : {a, b, c}) std::filesystem::remove(f);
}

TEST(Generators, BadOptionsAreRefusedWithTheReason) {
  // The key the error names (as scenes spell it), and its message.
  const auto reason = [](GeneratorOptions o, std::vector<std::string> given = {}) -> std::string {
    try {
      check_options_given(o, given);
      validate(o, mat);
    } catch (const GeneratorOptionError& e) {
      return e.key + " " + e.what();
    }
    return "";
  };
  GeneratorOptions o;
  o.kind = "pca";
  o.n = 10;
  EXPECT_EQ(reason(o), "");
  o.kind = "dla";
  EXPECT_NE(reason(o).find("unknown generator kind 'dla'"), std::string::npos);
  o.kind = "pca";
  o.n = 0;
  EXPECT_EQ(reason(o).rfind("n must be a positive number of monomers", 0), 0u) << reason(o);
  o.kind = "bcca";
  o.n = 1000;
  EXPECT_EQ(reason(o).rfind("n must be a power of two", 0), 0u) << reason(o);
  o.kind = "rbd";
  o.base_x_m = 1e-6;
  EXPECT_EQ(reason(o).rfind("base_um", 0), 0u) << reason(o);
  // Options given to a generator that would ignore them, or given as "none".
  o = GeneratorOptions{};
  o.kind = "pca", o.n = 10;
  EXPECT_EQ(reason(o, {"base_um"}), "base_um is not used by the pca generator (only by rbd)");
  EXPECT_EQ(reason(o, {"migration"}).rfind("migration is not used by the pca generator", 0), 0u);
  EXPECT_EQ(reason(o, {"cut_sphere_um"}).rfind("cut_sphere_um must be positive when given", 0), 0u);
  o.kind = "rbd", o.target_height_m = 5e-6;
  EXPECT_EQ(reason(o, {"n", "height_um"}).rfind("height_um is a second size", 0), 0u);
  EXPECT_EQ(reason(o, {"height_um"}), "");
}

}  // namespace
}  // namespace dustagg

namespace dustagg {
namespace {

TEST(Generators, CutsKeepTheInsideAndOneComponent) {
  GeneratorOptions o;
  o.kind = "bam2";
  o.n = 3000;
  o.seed = 8;
  o.cut_box_m = Vec3(12e-6, 8e-6, 12e-6);
  const Sample box = generate(o, mat);
  Vec3 com = Vec3::Zero();
  for (const Vec3& p : box.position_m) com += p;
  com /= static_cast<double>(box.position_m.size());
  Vec3 extent = Vec3::Zero();
  for (const Vec3& p : box.position_m) extent = extent.cwiseMax((p - com).cwiseAbs());
  // Centres lie inside the box about the (original) centre of mass; the kept part's own centre of mass
  // moves a little, so allow one monomer diameter.
  EXPECT_LT(extent.y(), 4e-6 + 2 * mat.radius_m);
  EXPECT_GT(box.position_m.size(), 100u);
  EXPECT_LT(box.position_m.size(), 3000u);
  EXPECT_EQ(analyze_structure(box, mat).n_components, 1u);
  o.cut_box_m = Vec3::Zero();
  o.cut_sphere_radius_m = 5e-6;
  const Sample ball = generate(o, mat);
  EXPECT_LT(analyze_structure(ball, mat).outer_radius_m, 5e-6 + 2 * mat.radius_m);
  o.kind = "rbd";
  o.cut_sphere_radius_m = 0.0;
  o.n = 3000;
  o.base_x_m = o.base_z_m = 25e-6;  // as make() builds the whole cake
  o.slice_top_fraction = 0.25;
  const Sample sliced = generate(o, mat);
  const Sample whole = make("rbd", 3000, 8);
  EXPECT_LT(analyze_structure(sliced, mat).height_m.value(), 0.8 * analyze_structure(whole, mat).height_m.value());
}

}  // namespace
}  // namespace dustagg
