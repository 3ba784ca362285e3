// Structure analysis on hand-made samples: fragments (with and without a wall node), coordination,
// and the corrupt or foreign files the sample reader must refuse.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "analysis/structure.hpp"
#include "io/sample_io.hpp"
#include "physics/characteristic.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();
const double d_eq = characteristic_scales(mat).equilibrium_distance_m;

// A straight chain of n monomers along x starting at `origin`, in equilibrium contact.
void add_chain(Sample& s, const Vec3& origin, int n) {
  for (int k = 0; k < n; ++k) s.position_m.push_back(origin + Vec3(k * d_eq, 0, 0));
}

TEST(Structure, FragmentsOfHandMadeGraphs) {
  Sample s;
  add_chain(s, Vec3(0, 0, 0), 5);
  add_chain(s, Vec3(0, 10e-6, 0), 3);
  add_chain(s, Vec3(0, 20e-6, 0), 1);
  const ContactGraph g = find_contacts(s, mat);
  EXPECT_EQ(g.pairs.size(), 4u + 2u);
  const Fragments f = find_fragments(s.position_m.size(), g, false);
  EXPECT_EQ(f.size, (std::vector<int>{5, 3, 1}));
  EXPECT_EQ(f.label, (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 2}));
  EXPECT_EQ(f.wall_label, -1);
}

TEST(Structure, TheWallJoinsWhatTouchesIt) {
  // Two separate columns standing on the floor are one fragment with the wall; a third column
  // floating above is not.
  Sample s;
  s.floor_y_m = 0.0;
  const double floor_height = mat.radius_m - sphere_wall_law(mat).delta0_m;
  for (double x : {0.0, 10e-6})
    for (int k = 0; k < 4; ++k) s.position_m.emplace_back(x, floor_height + k * d_eq, 0);
  for (int k = 0; k < 2; ++k) s.position_m.emplace_back(20e-6, 5e-6 + k * d_eq, 0);
  const ContactGraph g = find_contacts(s, mat);
  EXPECT_EQ(g.on_floor, (std::vector<int>{0, 4}));
  const Fragments f = find_fragments(s.position_m.size(), g, true);
  EXPECT_EQ(f.size, (std::vector<int>{8, 2}));
  EXPECT_EQ(f.wall_label, 0);
  const StructureAnalysis a = analyze_structure(s, mat);
  EXPECT_DOUBLE_EQ(a.coordination_number, (2.0 * (3 + 3 + 1) + 2) / 10.0);
  EXPECT_EQ(a.largest_component, 8u);
}

TEST(Structure, TetrahedronHasCoordinationThree) {
  Sample s;
  const double a = d_eq;
  s.position_m = {Vec3(0, 0, 0), Vec3(a, 0, 0), Vec3(a / 2, a * std::sqrt(3.0) / 2, 0),
                  Vec3(a / 2, a * std::sqrt(3.0) / 6, a * std::sqrt(2.0 / 3.0))};
  const StructureAnalysis st = analyze_structure(s, mat);
  EXPECT_EQ(st.n_contacts, 6u);
  EXPECT_DOUBLE_EQ(st.coordination_number, 3.0);
}

std::string error_reading(const std::string& path) {
  try {
    read_sample(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Structure, CorruptAndForeignFilesAreRefused) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_NE(error_reading((dir / "dustagg_missing.h5").string()).find("no such file"), std::string::npos);
  const std::string text = (dir / "dustagg_text.h5").string();
  std::ofstream(text) << "not hdf5";
  EXPECT_NE(error_reading(text).find("not an HDF5 file"), std::string::npos);
  // A real sample, truncated to half its size.
  Sample s;
  add_chain(s, Vec3::Zero(), 50);
  const std::string whole = (dir / "dustagg_whole.h5").string(), cut = (dir / "dustagg_cut.h5").string();
  std::filesystem::remove(whole);
  write_sample(whole, s, mat);
  std::filesystem::copy_file(whole, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, std::filesystem::file_size(whole) / 2);
  EXPECT_NE(error_reading(cut), "");
  EXPECT_EQ(read_sample(whole).position_m.size(), 50u);
  for (const auto& f : {text, whole, cut}) std::filesystem::remove(f);
}

}  // namespace
}  // namespace dustagg
