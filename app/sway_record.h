// The time series `treesway simulate` records while a scene sways: per tree the wind at 2/3 of
// its height and the displacement of its top, the largest bend and the segments held at the
// bend limit; shared with `treesway bench --only simulate-cli`, which times the command's
// per-step work against the solver alone.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "treesway/core/parallel.h"
#include "treesway/sim/measure.h"
#include "treesway/sim/scene.h"

namespace treesway::app {

struct SwayRecord {
  /// `branch_seg` < 0: no branch tip series. `along`: the wind's mean direction (tree 0's
  /// along-wind displacement is kept for the spectrum).
  SwayRecord(const Scene& scene, int threads, long branch_seg, Vec3 along)
      : scene_(scene), threads_(threads), branch_seg_(branch_seg), along_(along) {
    const size_t nt = scene.tree_count();
    top.resize(nt), height_.resize(nt);
    wind.resize(nt), topd.resize(nt), topx.resize(nt), topy.resize(nt), per_tree_.resize(nt);
    probes_.resize(nt), winds_.resize(nt);
    std::vector<const Skeleton*> templates;
    for (size_t i = 0; i < nt; ++i) {
      const Skeleton& s = scene.tree(i).skeleton;
      segments += s.size(), leaves += scene.tree(i).leaves.count();
      auto it = std::find(templates.begin(), templates.end(), &s);
      if (it == templates.end()) {  // instances of one template share its top
        templates.push_back(&s);
        tops_.push_back(top_segment(s));
        float h = 0.0f;
        for (size_t k = 0; k < s.size(); ++k) h = std::max(h, s.tip(k).z);
        heights_.push_back(h);
        it = templates.end() - 1;
      }
      const auto ti = size_t(it - templates.begin());
      top[i] = tops_[ti];
      height_[i] = heights_[ti];
    }
  }

  /// Appends one row for the scene's current state. The per-tree work (top, bend figures the
  /// solver recorded while posing: Scene::bend_stats) runs in parallel over the trees, each
  /// tree into its own slot, gathered in tree order: the series do not depend on the thread
  /// count.
  void sample() {
    const size_t nt = scene_.tree_count();
    const double t = scene_.time();
    time.push_back(t);
    // The wind at every tree in one batched call (faster per point, the same values).
    for (size_t i = 0; i < nt; ++i)
      probes_[i] = Vec3(scene_.instance_matrix(i) * Vec4(0.0f, 0.0f, 2.0f / 3.0f * height_[i], 1.0f));
    scene_.wind().velocity_batch(probes_.data(), nt, t, winds_.data());
    // A tree's figures cost microseconds: threads only for forests.
    parallel_for(nt, nt < 64 ? 1 : threads_, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) measure_tree(i);
    });
    double b = 0.0;
    size_t lim = 0;
    for (size_t i = 0; i < nt; ++i) {
      const TreeSample& ts = per_tree_[i];
      const Vec3 d = ts.d;
      wind[i].push_back(ts.wind);
      const double h = std::hypot(double(d.x), double(d.y));
      topd[i].push_back(h);
      topx[i].push_back(d.x);
      topy[i].push_back(d.y);
      if (h > peak) peak = h, peak_t = t, peak_tree = i;
      if (i == 0) along0.push_back(glm::dot(d, along_));
      b = std::max(b, degrees(ts.bend.max_rad));
      lim += ts.bend.at_limit;
      const auto& lv = ts.bend.at_limit_by_level;
      if (limited_by_level.size() < lv.size()) limited_by_level.resize(lv.size(), 0);
      for (size_t l = 0; l < lv.size(); ++l) limited_by_level[l] += lv[l];
    }
    if (branch_seg_ >= 0)
      branchd.push_back(glm::length(tip_displacement(scene_.tree(0).skeleton, scene_.pose(0), size_t(branch_seg_))));
    bend.push_back(b);
    limited.push_back(double(lim));
    peak_bend = std::max(peak_bend, b);
    if (lim > 0) ++samples_limited;
    most_limited = std::max(most_limited, lim);
  }

  std::vector<size_t> top;  ///< per tree: its top segment (top_segment)
  std::vector<double> time;
  std::vector<std::vector<double>> wind, topd, topx, topy;  ///< per tree, per row
  std::vector<double> branchd, bend, limited, along0;       ///< per row
  double peak = 0.0, peak_t = 0.0, peak_bend = 0.0;
  size_t peak_tree = 0, samples_limited = 0, most_limited = 0, segments = 0, leaves = 0;
  std::vector<size_t> limited_by_level;  ///< segment-samples at the bend limit per branch level

 private:
  struct TreeSample {
    double wind = 0.0;
    Vec3 d{0.0f};
    BendStats bend;
  };
  void measure_tree(size_t i) {
    const Vec3 u = winds_[i];
    per_tree_[i].wind = std::hypot(double(u.x), double(u.y));
    per_tree_[i].d = top_displacement_world(scene_, i, top[i]);  // world axes: turned by the instance's yaw
    per_tree_[i].bend = scene_.bend_stats(i);
  }

  const Scene& scene_;
  int threads_;
  long branch_seg_;
  Vec3 along_;
  std::vector<size_t> tops_;
  std::vector<float> heights_, height_;
  std::vector<TreeSample> per_tree_;
  std::vector<Vec3> probes_, winds_;
};

}  // namespace treesway::app
