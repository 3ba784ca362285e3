#include "erosion/results.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <hdf5.h>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "erosion/placement.hpp"
#include "io/atomic_output.hpp"
#include "io/hdf5_util.hpp"

namespace dustagg {

double ResultRow::number(const std::string& column) const {
  for (const auto& [name, cell] : cells) {
    if (name != column) continue;
    if (std::holds_alternative<double>(cell)) return std::get<double>(cell);
    if (std::holds_alternative<std::int64_t>(cell)) return static_cast<double>(std::get<std::int64_t>(cell));
  }
  throw std::out_of_range(fmt::format("result column '{}' is missing or not a number", column));
}

const std::string& ResultRow::text(const std::string& column) const {
  for (const auto& [name, cell] : cells)
    if (name == column && std::holds_alternative<std::string>(cell)) return std::get<std::string>(cell);
  throw std::out_of_range(fmt::format("result column '{}' is missing or not text", column));
}

namespace {
// Sizes, largest first, as "size:count" pairs: {1097, 3, 1, 1} -> "1097:1 3:1 1:2" (empty: "").
std::string size_distribution(const std::vector<std::size_t>& sizes_largest_first) {
  std::string out;
  for (std::size_t k = 0; k < sizes_largest_first.size();) {
    std::size_t same = k;
    while (same < sizes_largest_first.size() && sizes_largest_first[same] == sizes_largest_first[k]) ++same;
    out += fmt::format("{}{}:{}", out.empty() ? "" : " ", sizes_largest_first[k], same - k);
    k = same;
  }
  return out;
}
}  // namespace

std::vector<ResultRow> result_rows(const Sweep& s, const SweepRun& run, const ExperimentResult& result, const std::string& backend) {
  const SweepVariant& variant = s.variants[run.variant];
  const std::string damping = name_of(variant.effects.damping);
  std::optional<double> cake_height_m_before;  // cakes: their height before the first barrage, every row's
  if (result.before.floor_y_m)
    cake_height_m_before = cake_height_m(TargetBody{result.before.position_m, result.before.floor_y_m}, variant.material.radius_m);
  std::vector<ResultRow> rows;
  for (const BarrageResult& b : result.barrages) {
    const auto n = [](auto v) { return Cell(static_cast<double>(v)); };          // a measured value
    const auto count = [](auto v) { return Cell(static_cast<std::int64_t>(v)); };  // a count, seed or index
    ResultRow row;
    row.cells = {{"sweep", s.name},
                 {"run", run.id},
                 {"protocol", std::string(protocol_name(s.protocol))},
                 {"target", s.targets[run.target].name},
                 {"target_kind", result.before.kind},
                 {"variant", variant.name},
                 {"damping", damping},
                 {"constant_damping_g_s", n(variant.material.constant_damping_kg_s * 1e3)},
                 {"velocity_m_s", n(run.speed_m_s)},
                 {"projectile_size", count(run.projectile_size)},
                 {"projectiles", count(s.projectiles)},
                 {"seed", count(run.seed)},
                 {"barrage", count(b.barrage)},
                 {"n_target", count(b.n_target)}};
    if (cake_height_m_before) row.cells.emplace_back("cake_height_um", n(1e6 * *cake_height_m_before));
    row.cells.insert(row.cells.end(),
                {{"projectile_monomers", count(b.projectile_monomers)},
                 {"cumulative_projectile_monomers", count(b.cumulative_projectile_monomers)},
                 {"epsilon", n(b.count.epsilon)},
                 {"epsilon_max", n(b.count.epsilon_max)},
                 {"n_body", count(b.count.n_body)},
                 {"n_largest", count(b.count.n_largest)},
                 {"fragments", count(b.count.fragments)},
                 {"eroded_target_monomers", count(b.count.eroded_target)},
                 {"accreted_projectile_monomers", count(b.count.accreted_projectile)},
                 {"bounced_projectile_monomers", count(b.count.bounced_projectile)},
                 {"unresolved_projectile_monomers", count(b.count.unresolved_projectile)},
                 {"side_wall_held_target_monomers", count(b.count.side_wall_held_target)},
                 {"fragment_sizes", size_distribution(b.count.target_fragment_sizes)},
                 {"bounced_fragment_sizes", size_distribution(b.count.bounced_fragment_sizes)},
                 {"ended_by", std::string(b.stopped_by_rule ? "stopping_rule" : "max_duration")},
                 {"steps", count(b.steps)},
                 {"simulated_time_s", n(b.simulated_time_s)},
                 {"wall_time_s", n(b.wall_time_s)},
                 {"frozen_monomers", count(b.frozen_monomers)},
                 {"launch_size", count(b.launch_size)},
                 {"dt_s", n(s.dt_s)},
                 {"backend", backend}});
    rows.push_back(row);
  }
  return rows;
}

// A run file: {"rows": [{column: value, ...}, ...]}, columns in table order (an ordered JSON object).
void write_run_file(const std::string& path, const std::vector<ResultRow>& rows) {
  nlohmann::ordered_json out{{"rows", nlohmann::ordered_json::array()}};
  for (const ResultRow& row : rows) {
    nlohmann::ordered_json object = nlohmann::ordered_json::object();
    for (const auto& [name, cell] : row.cells) std::visit([&object, &name = name](const auto& v) { object[name] = v; }, cell);
    out["rows"].push_back(object);
  }
  write_text_file(path, out.dump(1) + "\n");
}

std::vector<ResultRow> read_run_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(fmt::format("run result '{}': cannot be opened", path));
  std::vector<ResultRow> rows;
  try {
    const nlohmann::ordered_json in = nlohmann::ordered_json::parse(file);
    for (const auto& object : in.at("rows")) {
      ResultRow row;
      for (const auto& [name, value] : object.items()) {
        if (value.is_number_integer()) row.cells.emplace_back(name, value.get<std::int64_t>());
        else if (value.is_number()) row.cells.emplace_back(name, value.get<double>());
        else row.cells.emplace_back(name, value.get<std::string>());
      }
      rows.push_back(row);
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("run result '{}' is corrupt: {}", path, e.what()));
  }
  if (rows.empty()) throw std::runtime_error(fmt::format("run result '{}' holds no rows", path));
  return rows;
}

namespace {
std::string csv_cell(const Cell& cell) {
  if (std::holds_alternative<std::int64_t>(cell)) return std::to_string(std::get<std::int64_t>(cell));
  if (std::holds_alternative<double>(cell)) return fmt::format("{:.10g}", std::get<double>(cell));
  const std::string& t = std::get<std::string>(cell);
  if (t.find_first_of(",\"\n") == std::string::npos) return t;
  std::string quoted = "\"";
  for (char c : t) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}
}  // namespace

void write_results_csv(const std::string& path, const std::vector<ResultRow>& rows) {
  StagedFile staged(path, /*overwrite=*/true);
  {
    std::ofstream file(staged.staging());
    for (std::size_t c = 0; !rows.empty() && c < rows.front().cells.size(); ++c)
      file << (c ? "," : "") << rows.front().cells[c].first;
    file << "\n";
    for (const ResultRow& row : rows) {
      for (std::size_t c = 0; c < row.cells.size(); ++c) file << (c ? "," : "") << csv_cell(row.cells[c].second);
      file << "\n";
    }
    if (!file) throw std::runtime_error(fmt::format("cannot write '{}'", path));
  }
  staged.commit();
}

void write_results_h5(const std::string& path, const std::vector<ResultRow>& rows) {
  // One dataset per column in /results: 64-bit integers (counts, seeds), doubles, or variable-length strings.
  StagedFile staged(path, /*overwrite=*/true);
  {
    hdf5::report_errors_as_exceptions();
    const hid_t file = H5Fcreate(staged.staging().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) throw std::runtime_error(fmt::format("cannot create '{}'", path));
    const hid_t group = H5Gcreate2(file, "results", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t n = rows.size();
    bool ok = group >= 0;
    for (std::size_t c = 0; ok && !rows.empty() && c < rows.front().cells.size(); ++c) {
      const std::string& name = rows.front().cells[c].first;
      const hid_t space = H5Screate_simple(1, &n, nullptr);
      const auto write_numbers = [&](auto zero, hid_t type) {
        std::vector<decltype(zero)> values;
        for (const ResultRow& row : rows) values.push_back(static_cast<decltype(zero)>(row.number(name)));
        const hid_t set = H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        ok = set >= 0 && H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0;
        H5Dclose(set);
      };
      if (std::holds_alternative<std::int64_t>(rows.front().cells[c].second)) {
        write_numbers(std::int64_t{0}, H5T_NATIVE_INT64);
      } else if (std::holds_alternative<double>(rows.front().cells[c].second)) {
        write_numbers(0.0, H5T_NATIVE_DOUBLE);
      } else {
        std::vector<const char*> values;
        for (const ResultRow& row : rows) values.push_back(row.text(name).c_str());
        const hid_t type = H5Tcopy(H5T_C_S1);
        H5Tset_size(type, H5T_VARIABLE);
        const hid_t set = H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        ok = set >= 0 && H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0;
        H5Dclose(set);
        H5Tclose(type);
      }
      H5Sclose(space);
    }
    if (group >= 0) H5Gclose(group);
    if (H5Fclose(file) < 0 || !ok) throw std::runtime_error(fmt::format("cannot write '{}'", path));
  }
  staged.commit();
}

bool unresolved_barrage(const ResultRow& row) {
  return row.text("ended_by") == "max_duration" && row.number("unresolved_projectile_monomers") > 0.0;
}

SweepFits fit_sweep(const std::vector<ResultRow>& rows, bool include_unresolved) {
  // (target, variant, size) -> (v, eps) of the first barrages, and the barrages left out.
  struct Points {
    std::vector<double> v, eps;
    std::size_t left_out = 0;
  };
  std::map<std::tuple<std::string, std::string, int>, Points> points;
  for (const ResultRow& row : rows) {
    if (row.number("barrage") != 1.0) continue;
    Points& p = points[{row.text("target"), row.text("variant"), static_cast<int>(row.number("projectile_size"))}];
    if (!include_unresolved && unresolved_barrage(row)) {
      ++p.left_out;
      continue;
    }
    p.v.push_back(row.number("velocity_m_s"));
    p.eps.push_back(row.number("epsilon"));
  }
  SweepFits out;
  std::map<std::pair<std::string, std::string>, CrossoverFit> crossover;
  for (const auto& [key, p] : points) {
    EpsilonFit f{std::get<0>(key), std::get<1>(key), std::get<2>(key), fit_line(p.v, p.eps), p.left_out};
    out.epsilon.push_back(f);
    if (f.line && f.line->slope > 0.0) {
      CrossoverFit& c = crossover[{f.target, f.variant}];
      c.target = f.target, c.variant = f.variant;
      c.sizes.push_back(f.projectile_size);
      c.crossovers.push_back(f.line->zero_crossing());
    }
  }
  for (auto& [key, c] : crossover) {
    c.power = fit_power_law(c.sizes, c.crossovers);
    out.crossover.push_back(c);
  }
  return out;
}

namespace {
// A number for the fits' files; a value that is not finite (a line of slope 0 has no crossing) is left
// empty (null in JSON) and the note says why.
nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }
}  // namespace

void write_fits(const std::string& json_path, const std::string& csv_path, const SweepFits& fits) {
  nlohmann::json out;
  out["epsilon_vs_velocity"] = nlohmann::json::array();
  std::string csv = "target,variant,projectile_size,points,a_per_m_s,a_error,b,b_error,v_AE_m_s,v_AE_error_m_s,left_out,note\n";
  for (const EpsilonFit& f : fits.epsilon) {
    nlohmann::json j{{"target", f.target}, {"variant", f.variant}, {"projectile_size", f.projectile_size}, {"rows_left_out", f.left_out}};
    std::string note = f.line ? (f.line->slope != 0.0 ? "" : "epsilon does not change with v: no crossing")
                              : "no fit: needs 3 runs at 2 or more velocities";
    if (f.left_out > 0)
      note += fmt::format("{}{} barrage(s) left out: ended by max_duration with projectiles that never arrived "
                          "(run.fit_unresolved = true fits them too)", note.empty() ? "" : "; ", f.left_out);
    if (f.line) {
      const LineFit& l = *f.line;
      const bool crossing = l.slope != 0.0;
      const double v_AE = crossing ? l.zero_crossing() : std::nan(""), v_AE_error = crossing ? l.zero_crossing_error() : std::nan("");
      j.update({{"points", l.points}, {"a_per_m_s", json_number(l.slope)}, {"a_error", json_number(l.slope_error)},
                {"b", json_number(l.intercept)}, {"b_error", json_number(l.intercept_error)}, {"v_AE_m_s", json_number(v_AE)},
                {"v_AE_error_m_s", json_number(v_AE_error)}});
      csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", f.target, f.variant, f.projectile_size, l.points, csv_number(l.slope),
                         csv_number(l.slope_error), csv_number(l.intercept), csv_number(l.intercept_error), csv_number(v_AE),
                         csv_number(v_AE_error), f.left_out, csv_cell(note));
    } else {
      csv += fmt::format("{},{},{},,,,,,,,{},{}\n", f.target, f.variant, f.projectile_size, f.left_out, csv_cell(note));
    }
    if (!note.empty()) j["note"] = note;
    out["epsilon_vs_velocity"].push_back(j);
  }
  out["crossover_vs_size"] = nlohmann::json::array();
  for (const CrossoverFit& c : fits.crossover) {
    nlohmann::json j{{"target", c.target}, {"variant", c.variant}, {"sizes", c.sizes}, {"v_AE_m_s", c.crossovers}};
    if (c.power) j.update({{"c", c.power->c}, {"p", c.power->p}, {"d", c.power->d}, {"residual_rms_m_s", c.power->residual_rms}});
    else j["note"] = "no fit of c N^p + d: needs v_AE at 4 or more sizes (3 distinct)";
    out["crossover_vs_size"].push_back(j);
  }
  StagedFile staged_json(json_path, true), staged_csv(csv_path, true);
  std::ofstream(staged_json.staging()) << out.dump(2) << "\n";
  std::ofstream(staged_csv.staging()) << csv;
  staged_json.commit();
  staged_csv.commit();
}

}  // namespace dustagg
