// Generation time of every sample generator at 1e4 and 1e5 monomers (bcca: the nearest powers of
// two), and of a 1.5e5-monomer BAM2 aggregate (goal: under 10 s on one core).
// Prints a table and writes JSON (argv[1], default generators.json).
#include <chrono>
#include <fstream>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/structure.hpp"
#include "generators/generators.hpp"

using namespace dustagg;

int main(int argc, char** argv) {
  const std::string json_path = argc > 1 ? argv[1] : "generators.json";
  struct Case {
    std::string kind;
    std::int64_t n;
  };
  std::vector<Case> cases;
  for (const std::string& kind : generator_kinds())
    for (std::int64_t n : {10000, 100000}) cases.push_back({kind, kind == "bcca" ? (n == 10000 ? 16384 : 131072) : n});
  cases.push_back({"bam2", 150000});

  const Material mat = silicate();
  nlohmann::json out{{"benchmark", "generators"}, {"runs", nlohmann::json::array()}};
  fmt::print("{:>6} {:>8} {:>10} {:>10} {:>8} {:>10}\n", "kind", "n", "kept", "seconds", "n_c", "phi");
  for (const Case& c : cases) {
    GeneratorOptions o;
    o.kind = c.kind;
    o.n = c.n;
    o.seed = 1;
    // Cakes: the paper's areal density, 1e5 monomers on 100 x 100 um.
    o.base_x_m = o.base_z_m = 100e-6 * std::sqrt(c.n / 1e5);
    const auto start = std::chrono::steady_clock::now();
    const Sample s = generate(o, mat);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const StructureAnalysis a = analyze_structure(s, mat);
    fmt::print("{:>6} {:>8} {:>10} {:>10.3f} {:>8.4f} {:>10.4f}\n", c.kind, c.n, s.position_m.size(), seconds,
               a.coordination_number, a.filling_factor);
    out["runs"].push_back({{"kind", c.kind}, {"n_requested", c.n}, {"n_monomers", s.position_m.size()},
                           {"seconds", seconds}, {"coordination_number", a.coordination_number},
                           {"filling_factor", a.filling_factor}, {"radius_of_gyration_m", a.radius_of_gyration_m},
                           {"outer_radius_m", a.outer_radius_m}, {"height_m", a.height_m.value_or(0.0)}});
  }
  std::ofstream(json_path) << out.dump(2) << "\n";
  fmt::print("wrote {}\n", json_path);
}
