// Inputs that cannot break it: every valid scene and sweep file of the examples, mutated key by key
// (dropped, wrong type, huge, negative, NaN, an unknown key beside it) and truncated at many points.
// Every mutant must either load (and then build and step) or be refused with an error that names the
// key or the problem; never a crash, never a silent default for a value of the wrong kind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <toml++/toml.h>
#include <cstdlib>
#include <unistd.h>

#include "erosion/sweep.hpp"
#include "reference/reference_engine.hpp"
#include "scene/scene.hpp"

namespace dustagg {
namespace {

namespace fs = std::filesystem;

struct Leaf {
  std::string path;  // dotted, e.g. "run.steps"; array-of-tables elements as "targets[0].n" (toml++ syntax)
  toml::node_type type;
};

void collect(const toml::table& t, const std::string& prefix, std::vector<Leaf>& out) {
  for (const auto& [key, node] : t) {
    const std::string path = prefix + std::string(key.str());
    if (const toml::table* sub = node.as_table()) collect(*sub, path + ".", out);
    else if (const toml::array* array = node.as_array(); array && array->is_array_of_tables())
      for (std::size_t k = 0; k < array->size(); ++k) collect(*array->at(k).as_table(), path + "[" + std::to_string(k) + "].", out);
    else out.push_back({path, node.type()});
  }
}

// The last component of a path, the name an error message must mention.
std::string key_name(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  std::string name = dot == std::string::npos ? path : path.substr(dot + 1);
  return name.substr(0, name.find('['));
}

// Replaces (or with a null node, removes) the leaf at `path` in a copy of root.
toml::table mutated(const toml::table& root, const std::string& path, const toml::node* replacement) {
  toml::table copy = root;
  const std::size_t dot = path.find_last_of('.');
  toml::node* parent = dot == std::string::npos ? &copy : copy.at_path(path.substr(0, dot)).node();
  toml::table* table = parent ? parent->as_table() : nullptr;
  if (!table) throw std::logic_error("no parent table for " + path);
  const std::string key = dot == std::string::npos ? path : path.substr(dot + 1);
  if (replacement) table->insert_or_assign(key, *replacement);
  else table->erase(key);
  return copy;
}

// The fuzzed files name no other file (their samples are generated), so they can live in a temporary directory.
std::string write_temp(const std::string& text, const fs::path& original, int serial) {
  const fs::path path = fs::temp_directory_path() /
                        (original.stem().string() + "-fuzz-" + std::to_string(::getpid()) + "-" + std::to_string(serial) + ".toml");
  std::ofstream(path) << text;
  return path.string();
}

struct Outcome {
  bool loaded = false;
  std::string error;
};

// Loads a scene and, if it loads and is small, builds it and takes two steps.
Outcome try_scene(const std::string& path) {
  try {
    const Scene s = load_scene(path);
    if (s.generator && s.generator->n <= 3000 && s.members <= 4 && s.projectiles.count <= 100) {
      const Ensemble e = build_ensemble(s);
      reference::ReferenceEngine engine({s.material, s.effects, s.dt_s, 12, e.walls, {}}, e.particles);
      engine.step(), engine.step();
    }
    return {true, ""};
  } catch (const std::exception& e) {
    return {false, e.what()};
  }
}

Outcome try_sweep(const std::string& path) {
  try {
    const Sweep s = load_sweep(path);
    (void)sweep_runs(s);
    return {true, ""};
  } catch (const std::exception& e) {
    return {false, e.what()};
  }
}

void fuzz(const fs::path& original, const std::function<Outcome(const std::string&)>& attempt) {
  const toml::table root = toml::parse_file(original.string());
  std::ostringstream text;
  text << root;
  const std::string unmutated = write_temp(text.str(), original, 0);
  const bool unmutated_loads = attempt(unmutated).loaded;
  fs::remove(unmutated);
  ASSERT_TRUE(unmutated_loads) << original << " itself must load";
  std::vector<Leaf> leaves;
  collect(root, "", leaves);
  int serial = 1, refused = 0, accepted = 0;
  const auto check = [&](const toml::table& mutant, const std::string& what, const std::string& path, bool must_refuse) {
    std::ostringstream out;
    out << mutant;
    const std::string file = write_temp(out.str(), original, serial++);
    const Outcome o = attempt(file);
    fs::remove(file);
    if (o.loaded) {
      ++accepted;
      if (std::getenv("DUSTAGG_FUZZ_VERBOSE")) std::printf("  accepted: %s of %s\n", what.c_str(), path.c_str());
      EXPECT_FALSE(must_refuse) << original.filename() << ": " << what << " of '" << path << "' was accepted";
      return;
    }
    ++refused;
    EXPECT_NE(o.error.find(key_name(path)), std::string::npos)
        << original.filename() << ": " << what << " of '" << path << "' refused without naming it: " << o.error;
    EXPECT_EQ(o.error.find('\n'), std::string::npos) << "a one-line error: " << o.error;
  };
  for (const Leaf& leaf : leaves) {
    const bool number = leaf.type == toml::node_type::integer || leaf.type == toml::node_type::floating_point;
    const toml::value<std::string> text_value("surely not this");
    const toml::value<bool> bool_value(true);
    const toml::value<double> nan_value(std::nan("")), huge(1e300), negative(-1.0);
    const toml::value<std::int64_t> huge_int(std::int64_t{1} << 62);
    check(mutated(root, leaf.path, nullptr), "dropping", leaf.path, false);  // documented defaults may apply
    if (leaf.type != toml::node_type::string) check(mutated(root, leaf.path, &text_value), "a string in place", leaf.path, true);
    if (leaf.type != toml::node_type::boolean) check(mutated(root, leaf.path, &bool_value), "a boolean in place", leaf.path, true);
    if (number) {
      check(mutated(root, leaf.path, &nan_value), "NaN in place", leaf.path, true);
      check(mutated(root, leaf.path, &huge), "1e300 in place", leaf.path, leaf.type == toml::node_type::floating_point ? false : true);
      check(mutated(root, leaf.path, &negative), "-1 in place", leaf.path, false);
      if (leaf.type == toml::node_type::integer) check(mutated(root, leaf.path, &huge_int), "2^62 in place", leaf.path, false);
    }
    // An unknown key beside this one.
    const std::size_t dot = leaf.path.find_last_of('.');
    const std::string sibling = (dot == std::string::npos ? "" : leaf.path.substr(0, dot + 1)) + "no_such_key";
    toml::table with_unknown = root;
    toml::node* parent = dot == std::string::npos ? &with_unknown : with_unknown.at_path(leaf.path.substr(0, dot)).node();
    parent->as_table()->insert_or_assign("no_such_key", 1);
    check(with_unknown, "an unknown key", sibling, true);
  }
  // Truncated files: cut at 16 points; a cut may still be valid TOML (then it loads or names a key).
  const std::string full = text.str();
  for (int k = 1; k < 16; ++k) {
    const std::string file = write_temp(full.substr(0, full.size() * k / 16), original, serial++);
    const Outcome o = attempt(file);
    fs::remove(file);
    if (!o.loaded) {
      EXPECT_FALSE(o.error.empty());
    }
  }
  std::printf("[ fuzz ] %s: %d mutants, %d refused with a named error, %d accepted\n", original.filename().c_str(),
              refused + accepted, refused, accepted);
}

TEST(InputFuzz, ScenesEitherLoadOrNameTheProblem) {
  for (const char* name : {"cake_bombardment.toml", "aggregate_at_rest.toml"}) fuzz(fs::path(DUSTAGG_EXAMPLES_DIR) / name, try_scene);
}

TEST(InputFuzz, SweepsEitherLoadOrNameTheProblem) {
  fuzz(fs::path(DUSTAGG_TEST_DATA_DIR) / "sweeps" / "tiny.toml", try_sweep);
  fuzz(fs::path(DUSTAGG_EXAMPLES_DIR) / "erosion" / "calibration_reduced.toml", try_sweep);
}

}  // namespace
}  // namespace dustagg
