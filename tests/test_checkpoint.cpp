// Checkpoints round-trip an engine's state exactly, and corrupt, truncated or foreign files are refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/checkpoint.hpp"
#include "io/sample_io.hpp"
#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

std::string temp(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

EngineState some_state() {
  const Material mat = silicate();
  const double d = characteristic_scales(mat).equilibrium_distance_m;
  Particles p;
  p.add(Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(1e5, 0, 0));
  p.add(Vec3(d, 0, 0), Vec3(-0.1, 0.02, 0), Vec3(0, 2e4, 0));
  p.add(Vec3(2 * d, 0, 0), Vec3(0, 0, 0.03));
  reference::ReferenceEngine engine({mat, {}, characteristic_scales(mat).dt_default_s, 12, {}, {}}, p);
  for (int k = 0; k < 30; ++k) engine.step();
  return engine.state();
}

TEST(Checkpoint, RoundTripIsExactAndTheEngineContinuesIdentically) {
  EngineState state = some_state();
  ASSERT_FALSE(state.contacts.empty());
  state.storage_order = {2, 0, 1};  // as a sorting engine saves it
  const std::string path = temp("dustagg_checkpoint.h5");
  // Two ledgers, as an ensemble of two members keeps (the second group here has lost its particles).
  std::vector<EnergyLedger> initial(2);
  initial[0].kinetic_translational_J = 1.0 / 3.0, initial[0].elastic_normal_J = -2e-15, initial[0].dissipated_contact_J = 7e-19;
  initial[1].kinetic_rotational_J = 1.0 / 7.0, initial[1].dissipated_twisting_J = 3e-21;
  state.ledgers.push_back(initial[1]);
  write_checkpoint(path, state, {"scene.toml", "text", {"run.steps=5"}, "reference", 3, initial, 17, 1.0 / 7.0 * 1e-9});
  CheckpointInfo info;
  const EngineState back = read_checkpoint(path, info);
  EXPECT_EQ(info.overrides, std::vector<std::string>{"run.steps=5"});
  EXPECT_EQ(info.frames_written, 3u);
  // What a resumed run's summary covers since step 0, to the bit.
  ASSERT_EQ(info.initial_energies.size(), 2u);
  ASSERT_EQ(back.ledgers.size(), 2u);
  for (std::size_t g = 0; g < 2; ++g)
    for (std::size_t c = 0; c < initial[g].channels().size(); ++c) {
      EXPECT_EQ(info.initial_energies[g].channels()[c].second, initial[g].channels()[c].second) << initial[g].channels()[c].first;
      EXPECT_EQ(back.ledgers[g].channels()[c].second, state.ledgers[g].channels()[c].second) << state.ledgers[g].channels()[c].first;
    }
  EXPECT_EQ(info.max_contacts, 17u);
  EXPECT_EQ(info.max_compression_m, 1.0 / 7.0 * 1e-9);
  EXPECT_EQ(back.step, state.step);
  EXPECT_EQ(back.storage_order, state.storage_order);
  EXPECT_EQ(back.particles.position_m, state.particles.position_m);
  EXPECT_EQ(back.force_N, state.force_N);
  ASSERT_EQ(back.contacts.size(), state.contacts.size());
  EXPECT_EQ(back.contacts[0].tangential.pointer_i_body, state.contacts[0].tangential.pointer_i_body);
  // Two engines, one restored from the file, take the same next steps to the bit.
  const Material mat = silicate();
  const EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, {}, {}};
  reference::ReferenceEngine a(config, state.particles), b(config, state.particles);
  a.restore(state);
  b.restore(back);
  for (int k = 0; k < 20; ++k) a.step(), b.step();
  EXPECT_EQ(a.particles().position_m, b.particles().position_m);
  EXPECT_EQ(a.energies().total(), b.energies().total());
  std::filesystem::remove(path);
}

std::string error_reading(const std::string& path) {
  try {
    CheckpointInfo info;
    read_checkpoint(path, info);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, TruncatedCorruptAndForeignFilesAreRefused) {
  const std::string good = temp("dustagg_checkpoint_good.h5"), cut = temp("dustagg_checkpoint_cut.h5"),
                    text = temp("dustagg_checkpoint_text.h5"), sample = temp("dustagg_checkpoint_sample.h5");
  write_checkpoint(good, some_state(), {"s", "t", {}, "reference", 1, {}, 0, 0.0});
  std::filesystem::copy_file(good, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, std::filesystem::file_size(good) * 2 / 3);
  EXPECT_NE(error_reading(cut), "");
  std::ofstream(text) << "not a checkpoint";
  EXPECT_NE(error_reading(text).find("not an HDF5 file"), std::string::npos);
  std::filesystem::remove(sample);
  Sample s;
  s.position_m = {Vec3::Zero()};
  write_sample(sample, s, silicate());
  EXPECT_NE(error_reading(sample).find("not a dustagg checkpoint"), std::string::npos);
  EXPECT_NE(error_reading(temp("dustagg_no_such_checkpoint.h5")).find("no such file"), std::string::npos);
  for (const auto& f : {good, cut, text, sample}) std::filesystem::remove(f);
}

}  // namespace
}  // namespace dustagg
