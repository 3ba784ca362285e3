#include "erosion/results.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <hdf5.h>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/atomic_output.hpp"
#include "io/hdf5_util.hpp"

namespace dustagg {

double ResultRow::number(const std::string& column) const {
  for (const auto& [name, cell] : cells)
    if (name == column && std::holds_alternative<double>(cell)) return std::get<double>(cell);
  throw std::out_of_range(fmt::format("result column '{}' is missing or not a number", column));
}

const std::string& ResultRow::text(const std::string& column) const {
  for (const auto& [name, cell] : cells)
    if (name == column && std::holds_alternative<std::string>(cell)) return std::get<std::string>(cell);
  throw std::out_of_range(fmt::format("result column '{}' is missing or not text", column));
}

std::vector<ResultRow> result_rows(const Sweep& s, const SweepRun& run, const ExperimentResult& result, const std::string& backend) {
  const SweepVariant& variant = s.variants[run.variant];
  const char* damping = variant.effects.damping == DampingModel::viscoelastic ? "viscoelastic"
                        : variant.effects.damping == DampingModel::constant   ? "constant"
                                                                              : "none";
  std::vector<ResultRow> rows;
  for (const BarrageResult& b : result.barrages) {
    const auto n = [](auto v) { return Cell(static_cast<double>(v)); };
    ResultRow row;
    row.cells = {{"sweep", s.name},
                 {"run", run.id},
                 {"protocol", std::string(protocol_name(s.protocol))},
                 {"target", s.targets[run.target].name},
                 {"target_kind", result.before.kind},
                 {"variant", variant.name},
                 {"damping", std::string(damping)},
                 {"constant_damping_g_s", n(variant.material.constant_damping_kg_s * 1e3)},
                 {"velocity_m_s", n(run.speed_m_s)},
                 {"projectile_size", n(run.projectile_size)},
                 {"projectiles", n(s.projectiles)},
                 {"seed", n(run.seed)},
                 {"barrage", n(b.barrage)},
                 {"n_target", n(b.n_target)},
                 {"projectile_monomers", n(b.projectile_monomers)},
                 {"cumulative_projectile_monomers", n(b.cumulative_projectile_monomers)},
                 {"epsilon", n(b.count.epsilon)},
                 {"epsilon_max", n(b.count.epsilon_max)},
                 {"n_body", n(b.count.n_body)},
                 {"n_largest", n(b.count.n_largest)},
                 {"fragments", n(b.count.fragments)},
                 {"eroded_target_monomers", n(b.count.eroded_target)},
                 {"accreted_projectile_monomers", n(b.count.accreted_projectile)},
                 {"bounced_projectile_monomers", n(b.count.bounced_projectile)},
                 {"ended_by", std::string(b.stopped_by_rule ? "stopping_rule" : "max_duration")},
                 {"steps", n(b.steps)},
                 {"simulated_time_s", n(b.simulated_time_s)},
                 {"wall_time_s", n(b.wall_time_s)},
                 {"frozen_monomers", n(b.frozen_monomers)},
                 {"launch_size", n(b.launch_size)},
                 {"dt_s", n(s.dt_s)},
                 {"backend", backend}};
    rows.push_back(row);
  }
  return rows;
}

void write_run_file(const std::string& path, const std::vector<ResultRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const ResultRow& row : rows) {
    nlohmann::json object = nlohmann::json::array();  // an array of pairs keeps the column order
    for (const auto& [name, cell] : row.cells) {
      if (std::holds_alternative<double>(cell)) object.push_back({name, std::get<double>(cell)});
      else object.push_back({name, std::get<std::string>(cell)});
    }
    out.push_back(object);
  }
  StagedFile staged(path, /*overwrite=*/true);
  {
    std::ofstream file(staged.staging());
    file << out.dump(1) << "\n";
    if (!file) throw std::runtime_error(fmt::format("cannot write '{}'", path));
  }
  staged.commit();
}

std::vector<ResultRow> read_run_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(fmt::format("run result '{}': cannot be opened", path));
  std::vector<ResultRow> rows;
  try {
    const nlohmann::json in = nlohmann::json::parse(file);
    for (const auto& object : in) {
      ResultRow row;
      for (const auto& pair : object) {
        const std::string name = pair.at(0).get<std::string>();
        if (pair.at(1).is_number()) row.cells.emplace_back(name, pair.at(1).get<double>());
        else row.cells.emplace_back(name, pair.at(1).get<std::string>());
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
  // One dataset per column in /results: doubles, or variable-length strings.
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
      if (std::holds_alternative<double>(rows.front().cells[c].second)) {
        std::vector<double> values;
        for (const ResultRow& row : rows) values.push_back(row.number(name));
        const hid_t set = H5Dcreate2(group, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        ok = set >= 0 && H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0;
        H5Dclose(set);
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

SweepFits fit_sweep(const std::vector<ResultRow>& rows) {
  // (target, variant, size) -> (v, eps) of the first barrages.
  std::map<std::tuple<std::string, std::string, int>, std::pair<std::vector<double>, std::vector<double>>> points;
  for (const ResultRow& row : rows) {
    if (row.number("barrage") != 1.0) continue;
    auto& p = points[{row.text("target"), row.text("variant"), static_cast<int>(row.number("projectile_size"))}];
    p.first.push_back(row.number("velocity_m_s"));
    p.second.push_back(row.number("epsilon"));
  }
  SweepFits out;
  std::map<std::pair<std::string, std::string>, CrossoverFit> crossover;
  for (const auto& [key, xy] : points) {
    EpsilonFit f{std::get<0>(key), std::get<1>(key), std::get<2>(key), fit_line(xy.first, xy.second)};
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

void write_fits(const std::string& json_path, const std::string& csv_path, const SweepFits& fits) {
  nlohmann::json out;
  out["epsilon_vs_velocity"] = nlohmann::json::array();
  std::string csv = "target,variant,projectile_size,points,a_per_m_s,a_error,b,b_error,v_AE_m_s,v_AE_error_m_s\n";
  for (const EpsilonFit& f : fits.epsilon) {
    nlohmann::json j{{"target", f.target}, {"variant", f.variant}, {"projectile_size", f.projectile_size}};
    if (f.line) {
      const LineFit& l = *f.line;
      j.update({{"points", l.points}, {"a_per_m_s", l.slope}, {"a_error", l.slope_error}, {"b", l.intercept},
                {"b_error", l.intercept_error}, {"v_AE_m_s", l.zero_crossing()}, {"v_AE_error_m_s", l.zero_crossing_error()}});
      csv += fmt::format("{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", f.target, f.variant, f.projectile_size, l.points,
                         l.slope, l.slope_error, l.intercept, l.intercept_error, l.zero_crossing(), l.zero_crossing_error());
    } else {
      j["note"] = "no fit: needs 3 runs at 2 or more velocities";
      csv += fmt::format("{},{},{},,,,,,,\n", f.target, f.variant, f.projectile_size);
    }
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
