#include "generators/generators.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "analysis/structure.hpp"
#include "generators/generator_detail.hpp"
#include "physics/characteristic.hpp"

namespace dustagg {

const std::vector<std::string>& generator_kinds() {
  static const std::vector<std::string> kinds{"rbd", "pca", "bpca", "bam1", "bam2", "bcca"};
  return kinds;
}

void validate(const GeneratorOptions& o, const Material& mat) {
  const auto& kinds = generator_kinds();
  if (std::find(kinds.begin(), kinds.end(), o.kind) == kinds.end())
    throw GeneratorOptionError("generator", fmt::format("unknown generator kind '{}' (allowed: {})", o.kind, fmt::join(kinds, ", ")));
  const bool by_height = o.kind == "rbd" && o.target_height_m > 0.0;
  if (!by_height && o.n <= 0) throw GeneratorOptionError("n", fmt::format("must be a positive number of monomers, got {}", o.n));
  if (o.n > 100'000'000) throw GeneratorOptionError("n", fmt::format("= {} is more than 1e8 monomers", o.n));
  if (o.kind == "bcca" && (o.n & (o.n - 1)) != 0)
    throw GeneratorOptionError("n", fmt::format("must be a power of two for bcca (it joins equal clusters), got {}", o.n));
  if (o.kind == "rbd") {
    for (double side : {o.base_x_m, o.base_z_m})
      if (!std::isfinite(side) || side < 2.0 * mat.radius_m)
        throw GeneratorOptionError("base_um", fmt::format("({:.4g} x {:.4g} um) must be at least one monomer diameter ({:.4g} um) wide",
                                                          o.base_x_m * 1e6, o.base_z_m * 1e6, 2e6 * mat.radius_m));
    if (!std::isfinite(o.target_height_m) || o.target_height_m < 0.0)
      throw GeneratorOptionError("height_um", "must be a positive length");
  }
  if (!(o.slice_top_fraction >= 0.0 && o.slice_top_fraction < 1.0))
    throw GeneratorOptionError("slice_top", fmt::format("must be a fraction in [0, 1), got {}", o.slice_top_fraction));
  if (!o.cut_box_m.allFinite() || (o.cut_box_m.array() < 0.0).any() ||
      (o.cut_box_m != Vec3::Zero() && (o.cut_box_m.array() <= 0.0).any()))
    throw GeneratorOptionError("cut_box_um", "needs three positive edges");
  if (o.cut_box_m != Vec3::Zero() && o.cut_sphere_radius_m > 0.0)
    throw GeneratorOptionError("cut_box_um", "cut a sphere or a box, not both");
  if (!std::isfinite(o.cut_sphere_radius_m) || o.cut_sphere_radius_m < 0.0)
    throw GeneratorOptionError("cut_sphere_um", "must be a positive length");
  if (o.kind == "rbd" && (o.cut_sphere_radius_m > 0.0 || o.cut_box_m != Vec3::Zero()))
    throw GeneratorOptionError(o.cut_sphere_radius_m > 0.0 ? "cut_sphere_um" : "cut_box_um",
                               "applies to aggregates: a cake (rbd) is cut with its base and slices");
  if (o.kind != "rbd" && o.slice_top_fraction > 0.0) throw GeneratorOptionError("slice_top", "applies only to a cake (rbd)");
}

void check_options_given(const GeneratorOptions& o, const std::vector<std::string>& given) {
  const auto has = [&](const char* key) { return std::find(given.begin(), given.end(), key) != given.end(); };
  // Which generators use each option; any other generator would ignore it.
  const std::vector<std::pair<const char*, std::vector<std::string>>> users{
      {"base_um", {"rbd"}}, {"height_um", {"rbd"}}, {"slice_top", {"rbd"}}, {"migration", {"bam1", "bam2"}},
      {"cut_sphere_um", {"pca", "bpca", "bam1", "bam2", "bcca"}}, {"cut_box_um", {"pca", "bpca", "bam1", "bam2", "bcca"}}};
  for (const auto& [key, kinds] : users)
    if (has(key) && std::find(kinds.begin(), kinds.end(), o.kind) == kinds.end())
      throw GeneratorOptionError(key, fmt::format("is not used by the {} generator (only by {})", o.kind, fmt::join(kinds, ", ")));
  if (has("n") && has("height_um")) throw GeneratorOptionError(
        "height_um", "is a second size for the cake besides the number of monomers: give one of the two");
  for (const auto& [key, value] : {std::pair<const char*, double>{"height_um", o.target_height_m},
                                   {"cut_sphere_um", o.cut_sphere_radius_m}, {"slice_top", o.slice_top_fraction}})
    if (has(key) && !(value > 0.0))
      throw GeneratorOptionError(key, fmt::format("must be positive when given, got {} (leave it out for none)", value));
}

namespace detail {

Geometry geometry_of(const Material& mat) {
  const ContactLaw law = sphere_sphere_law(mat);
  return {mat.radius_m, characteristic_scales(mat).equilibrium_distance_m, 1e-3 * law.delta0_m,
          mat.radius_m - sphere_wall_law(mat).delta0_m};
}

bool equilibrium_position(const SpatialHash& hash, const Geometry& g, const Vec3& p) {
  thread_local std::vector<int> near;  // reused: this runs for every migration candidate
  hash.neighbours(p, 2.0 * g.radius_m, near);
  for (int j : near)
    if (std::fabs((hash.points()[j] - p).norm() - g.d_eq_m) > g.tolerance_m) return false;
  return true;
}

}  // namespace detail

namespace {

void keep_monomers(Sample& sample, const std::vector<bool>& keep) {
  std::vector<Vec3> kept;
  for (std::size_t i = 0; i < sample.position_m.size(); ++i)
    if (keep[i]) kept.push_back(sample.position_m[i]);
  sample.position_m = std::move(kept);
}

}  // namespace

void check_force_free(const Sample& sample, const Material& mat) {
  const detail::Geometry g = detail::geometry_of(mat);
  for (const auto& [i, j] : find_contacts(sample, mat).pairs)
    if (std::fabs((sample.position_m[i] - sample.position_m[j]).norm() - g.d_eq_m) > g.tolerance_m)
      throw std::logic_error(fmt::format("generator bug: monomers {} and {} touch off the equilibrium distance", i, j));
  if (sample.floor_y_m)
    for (std::size_t i = 0; i < sample.position_m.size(); ++i) {
      const double height = sample.position_m[i].y() - *sample.floor_y_m;
      if (height < mat.radius_m && std::fabs(height - g.floor_height_m) > g.tolerance_m)
        throw std::logic_error(fmt::format("generator bug: monomer {} touches the wall off its equilibrium", i));
    }
}

void keep_largest_component(Sample& sample, const Material& mat) {
  const Fragments f = find_fragments(sample.position_m.size(), find_contacts(sample, mat), sample.floor_y_m.has_value());
  // A cake keeps what the wall holds; an aggregate its largest fragment.
  const int wanted = sample.floor_y_m ? f.wall_label : 0;
  std::vector<bool> keep(sample.position_m.size());
  for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = f.label[i] == wanted;
  keep_monomers(sample, keep);
}

namespace {
// Keeps the monomers whose offset from the centre of mass passes `inside`, then the largest component.
template <class Inside>
void cut(Sample& sample, const Material& mat, Inside inside) {
  const Vec3 com = centre_of_mass(sample.position_m);
  std::vector<bool> keep(sample.position_m.size());
  for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = inside(sample.position_m[i] - com);
  keep_monomers(sample, keep);
  keep_largest_component(sample, mat);
}
}  // namespace

void cut_sphere(Sample& sample, const Material& mat, double radius_m) {
  cut(sample, mat, [radius_m](const Vec3& offset) { return offset.norm() < radius_m; });
}

void cut_box(Sample& sample, const Material& mat, const Vec3& edges_m) {
  cut(sample, mat, [half = 0.5 * edges_m](const Vec3& offset) { return (offset.cwiseAbs().array() < half.array()).all(); });
}

Sample generate(const GeneratorOptions& o, const Material& mat) {
  validate(o, mat);
  const detail::Geometry g = detail::geometry_of(mat);
  Random rng(o.seed);
  Sample sample = o.kind == "rbd"    ? detail::random_ballistic_deposition(o, g, rng)
                  : o.kind == "bcca" ? detail::cluster_cluster_aggregation(o, g, rng)
                                     : detail::particle_cluster_aggregation(o, g, rng);
  sample.kind = o.kind;
  sample.seed = o.seed;
  check_force_free(sample, mat);
  keep_largest_component(sample, mat);
  // Only the top can be sliced: an RBD cake is a forest of columns that meet only at the floor, so a
  // bottom slice would leave nothing that the wall holds together.
  if (o.slice_top_fraction > 0.0) {
    double top = *sample.floor_y_m;
    for (const Vec3& p : sample.position_m) top = std::max(top, p.y());
    const double limit = *sample.floor_y_m + (1.0 - o.slice_top_fraction) * (top - *sample.floor_y_m);
    std::vector<Vec3> kept;
    for (const Vec3& p : sample.position_m)
      if (p.y() <= limit) kept.push_back(p);
    sample.position_m = std::move(kept);
    keep_largest_component(sample, mat);
  }
  if (o.cut_sphere_radius_m > 0.0) cut_sphere(sample, mat, o.cut_sphere_radius_m);
  if (o.cut_box_m != Vec3::Zero()) cut_box(sample, mat, o.cut_box_m);
  if (sample.position_m.empty()) throw std::runtime_error("the generated sample is empty after filtering");
  const char* migration = o.migration == MigrationChoice::closest ? "closest" : o.migration == MigrationChoice::interior ? "interior" : "random";
  sample.parameters.text = {{"migration", migration}};
  sample.parameters.integers = {{"n_requested", o.n}};
  sample.parameters.numbers = {{"base_x_m", o.kind == "rbd" ? o.base_x_m : 0.0},
                       {"base_z_m", o.kind == "rbd" ? o.base_z_m : 0.0},
                       {"target_height_m", o.target_height_m},
                       {"slice_top_fraction", o.slice_top_fraction},
                       {"cut_sphere_radius_m", o.cut_sphere_radius_m},
                       {"cut_box_x_m", o.cut_box_m.x()},
                       {"cut_box_y_m", o.cut_box_m.y()},
                       {"cut_box_z_m", o.cut_box_m.z()}};
  return sample;
}

}  // namespace dustagg
