// The chaos game: a point cloud of the IFS attractor (ifs.h, ChaosOptions).
#include <algorithm>
#include <cmath>

#include "treesway/core/det_math.h"
#include "ifs/levels.h"
#include "treesway/ifs/ifs.h"

namespace treesway::ifs {

std::vector<Vec3> chaos_game(const IfsParams& p, uint64_t seed, const ChaosOptions& options, const Limits& limits,
                             std::vector<uint8_t>* level_of_point) {
  validate(p);
  if (options.points > limits.max_points)
    throw InputError("--points " + std::to_string(options.points) + " is more than the limit of " +
                     std::to_string(limits.max_points) + " (raise it with --max-points)");
  const int depth = options.depth > 0 ? options.depth : p.depth;
  require_range(depth, 0, 32, "chaos-game depth");
  // Levels deeper than the tree's reuse the maps of its deepest branching level, so the cloud
  // keeps refining toward the attractor of that level's maps.
  const int last = std::max(p.depth - 1, 0);
  IfsParams deep = p;
  deep.depth = 64;
  // Levels are picked in proportion to their total branch length (N_k branches of mean length
  // L * prod_j mean length_scale_j), so every metre of branch in T_depth is equally likely and
  // the cloud has the density of the tree's own wood, trunk and twigs alike.
  std::vector<int> maps(size_t(depth), 0);
  std::vector<double> weight(size_t(depth) + 1, 0.0);
  weight[0] = 1.0;
  for (int k = 0; k < depth; ++k) {
    const int lv = std::min(k, last);
    maps[size_t(k)] = p.depth > 0 ? maps_at_level(deep, lv) : 0;
    double sum_ls = 0.0;
    for (const MapGroup& g : p.maps) {
      if (!g.applies(lv)) continue;
      for (int j = 0; j < g.nodes; ++j) {
        const float u = g.nodes > 1 ? float(j) / float(g.nodes - 1) : 0.0f;
        sum_ls += double(g.per_node) * (g.length_scale[0] + (g.length_scale[1] - g.length_scale[0]) * u);
      }
    }
    if (p.pattern == Pattern::sympodial) sum_ls += p.apex.length_scale;
    if (p.pattern == Pattern::dichotomous) sum_ls += 2.0 * p.apex.length_scale;
    weight[size_t(k) + 1] = weight[size_t(k)] * (maps[size_t(k)] > 0 ? sum_ls : 0.0);
  }
  std::vector<double> cdf(weight.size());
  double sum = 0.0;
  for (size_t k = 0; k < weight.size(); ++k) cdf[k] = (sum += weight[k]);

  std::vector<Vec3> pts(options.points);
  if (level_of_point) level_of_point->resize(options.points);
  Pcg32 rng(mix_seed(seed, 0xC4A05u));
  for (size_t n = 0; n < options.points; ++n) {
    const double x = rng.uniform_double() * sum;
    int k = 0;
    while (k < depth && cdf[size_t(k)] <= x) ++k;
    Vec3 origin(0.0f);
    Quat q(1.0f, 0.0f, 0.0f, 0.0f);
    float length = p.trunk.length, radius = p.trunk.radius;
    for (int j = 0; j < k; ++j) {
      const int lv = std::min(j, last);
      const float taper = lerp_level(p.trunk.taper, j, p.depth);
      const float shape = lerp_level(p.trunk.taper_shape, j, p.depth);
      const int i = int(rng.below(uint32_t(maps[size_t(j)])));
      const MapInstance c = sample_map(deep, lv, i, rng.uniform() * 2.0f * kPiF, rng);
      origin += q * Vec3(0.0f, 0.0f, c.attach * length);
      q = glm::normalize(q * c.rotation());
      radius = std::max(p.trunk.min_radius, radius * taper_at(taper, shape, c.attach)) * c.radius_scale;
      length *= c.length_scale;
    }
    const float z = rng.uniform();
    Vec3 local(0.0f, 0.0f, z * length);
    if (options.surface) {
      const float a = rng.uniform() * 2.0f * kPiF;
      const float r = radius * taper_at(lerp_level(p.trunk.taper, k, p.depth), lerp_level(p.trunk.taper_shape, k, p.depth), z);
      local.x = r * dm::cos(a);
      local.y = r * dm::sin(a);
    }
    pts[n] = origin + q * local;
    if (level_of_point) (*level_of_point)[n] = static_cast<uint8_t>(k);
  }
  return pts;
}

}  // namespace treesway::ifs
