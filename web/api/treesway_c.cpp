// The C API of the browser module (web/api/treesway_c.h). Every entry point catches what the
// library throws and keeps its message for tsw_error(), so the page shows the message instead
// of the module aborting.
#include "treesway_c.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "treesway/io/gltf_export.h"
#include "treesway/io/obj.h"
#include "treesway/io/scene_file.h"
#include "treesway/sim/measure.h"
#include "treesway/sim/scene.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/stats.h"
#include "treesway/tree/tree_params.h"
#include "treesway/wind/wind_params.h"

struct tsw_sim {
  treesway::Scene scene;
  double dt;
  std::vector<float> rest, pose, bark, leaves, leaf_model;
  std::vector<uint32_t> bark_indices;
  std::vector<double> info, series;
  double last[5] = {0, 0, 0, 0, 0};
  size_t trunk_tip = 0;
  treesway::Vec3 rest_tip{0.0f};
  float height = 0.0f;
  std::string hash;

  tsw_sim(const treesway::SceneDesc& desc, double step) : scene(desc), dt(step) {}
};

namespace {

std::string g_error;

template <class F>
auto guarded(F&& f, decltype(f()) on_error) -> decltype(f()) {
  g_error.clear();
  try {
    return f();
  } catch (const std::exception& e) {
    g_error = e.what();
  } catch (...) {
    g_error = "unknown error";
  }
  return on_error;
}

int texels_for(size_t segments) {
  const size_t per_row = TSW_TEXTURE_WIDTH / 2;
  const size_t rows = std::max<size_t>(1, (segments + per_row - 1) / per_row);
  return static_cast<int>(rows * TSW_TEXTURE_WIDTH);
}

// What `treesway simulate` reports for tree 0 (app/cmd_simulate.cpp), with the same operations
// in the same order, so the page's series equals the CSV column for column.
void sample(tsw_sim& s) {
  using namespace treesway;
  const double t = s.scene.time();
  const Mat4 m = s.scene.instance_matrix(0);
  const Vec3 probe = Vec3(m * Vec4(0.0f, 0.0f, 2.0f / 3.0f * s.height, 1.0f));
  Vec3 u(0.0f);
  s.scene.wind().velocity_batch(&probe, 1, t, &u);
  // The tree's top (sim/measure.h: the main axis through the crown), as simulate reports it.
  const Vec3 d = top_displacement_world(s.scene, 0, s.trunk_tip);
  s.last[0] = t;
  s.last[1] = std::hypot(double(u.x), double(u.y));
  s.last[2] = std::hypot(double(d.x), double(d.y));
  s.last[3] = d.x;
  s.last[4] = d.y;
  if (s.series.size() < size_t(TSW_SERIES_MAX) * 5) s.series.insert(s.series.end(), s.last, s.last + 5);
}

void pack(std::vector<float>& out, const std::vector<treesway::Vec3>& base, const std::vector<treesway::Quat>& rot,
          const std::vector<int32_t>* parent) {
  out.assign(size_t(texels_for(base.size())) * 4, 0.0f);
  for (size_t i = 0; i < base.size(); ++i) {
    float* o = &out[8 * i];
    o[0] = base[i].x, o[1] = base[i].y, o[2] = base[i].z;
    o[3] = parent ? float((*parent)[i]) : 1.0f;
    o[4] = rot[i].x, o[5] = rot[i].y, o[6] = rot[i].z, o[7] = rot[i].w;
  }
}

tsw_sim* make_sim(const char* path, double dt) {
  using namespace treesway;
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("dt: must be a positive finite number of seconds");
  SceneDesc desc = load_scene_file(path);
  validate_dt(desc.sim, dt, "dt");
#ifndef __EMSCRIPTEN__
  // Natively (treesway_web_hash) the kernels can be lowered as for the command-line tool.
  if (const char* env = std::getenv("TREESWAY_SIMD")) desc.sim.kernels = parse_sway_isa(env, "TREESWAY_SIMD");
#endif
  auto* s = new tsw_sim(desc, dt);
  try {
    const Tree& tree = s->scene.tree(0);
    const Skeleton& k = tree.skeleton;
    const TreeParams& params = s->scene.desc().trees[0].params;
    pack(s->rest, k.base, k.rotation, &k.parent);
    s->pose = s->rest;
    const Mesh bark = build_bark_mesh(k);
    s->bark.reserve(bark.vertices.size() * 8);
    for (const MeshVertex& v : bark.vertices)
      s->bark.insert(s->bark.end(), {v.position.x, v.position.y, v.position.z, v.normal.x, v.normal.y, v.normal.z,
                                     float(v.segment), v.weight});
    s->bark_indices = bark.indices;
    const Leaves& l = tree.leaves;
    s->leaves.reserve(l.count() * 12);
    for (size_t i = 0; i < l.count(); ++i)
      s->leaves.insert(s->leaves.end(), {l.position[i].x, l.position[i].y, l.position[i].z, float(l.segment[i]),
                                         l.rotation[i].x, l.rotation[i].y, l.rotation[i].z, l.rotation[i].w,
                                         l.size[i], l.tint[i], l.phase[i], 0.0f});
    const Mesh model = build_leaf_model(params.leaves.aspect, params.leaves.crossed);
    for (uint32_t idx : model.indices) {
      const MeshVertex& v = model.vertices[idx];
      s->leaf_model.insert(s->leaf_model.end(),
                           {v.position.x, v.position.y, v.position.z, v.normal.x, v.normal.y, v.normal.z, v.uv.x, v.uv.y});
    }
    s->trunk_tip = top_segment(k);
    s->rest_tip = k.tip(s->trunk_tip);
    for (size_t i = 0; i < k.size(); ++i) s->height = std::max(s->height, k.tip(i).z);
    const TreeStats st = tree_stats(tree, params.leaves.crossed);
    s->info = {st.height_m,
               st.crown_width_m,
               s->scene.trunk_frequency_hz(0),
               params.bark_color.x,
               params.bark_color.y,
               params.bark_color.z,
               params.leaves.color.x,
               params.leaves.color.y,
               params.leaves.color.z,
               double(s->trunk_tip),
               double(bark.triangle_count()),
               double(l.count()),
               double(k.size())};
    sample(*s);
  } catch (...) {
    delete s;
    throw;
  }
  return s;
}

}  // namespace

extern "C" {

const char* tsw_error(void) { return g_error.c_str(); }
const char* tsw_version(void) { return "0.1.0"; }
const char* tsw_kernel_isa(void) { return treesway::sway_kernel_isa(); }
const char* tsw_sim_kernels(const tsw_sim* sim) { return treesway::sway_kernel_isa(sim->scene.desc().sim.kernels); }

const char* tsw_presets(void) {
  static std::string text;
  return guarded(
      [] {
        text.clear();
        for (const auto& p : treesway::list_presets()) text += p.name + "\t" + p.description + "\n";
        return text.c_str();
      },
      static_cast<const char*>(nullptr));
}

double tsw_beaufort_speed(int b) {
  return guarded([&] { return treesway::beaufort_speed(b); }, -1.0);
}

tsw_sim* tsw_sim_new(const char* scene_path, double dt) {
  return guarded([&] { return make_sim(scene_path, dt); }, static_cast<tsw_sim*>(nullptr));
}
void tsw_sim_free(tsw_sim* sim) { delete sim; }

int tsw_sim_step(tsw_sim* sim, int steps) {
  return guarded(
      [&] {
        for (int k = 0; k < steps; ++k) {
          sim->scene.step(sim->dt, 1);
          sample(*sim);
        }
        return 0;
      },
      -1);
}
double tsw_sim_time(const tsw_sim* sim) { return sim->scene.time(); }
double tsw_sim_dt(const tsw_sim* sim) { return sim->dt; }
int tsw_segment_count(const tsw_sim* sim) { return int(sim->scene.tree(0).skeleton.size()); }
int tsw_leaf_count(const tsw_sim* sim) { return int(sim->scene.tree(0).leaves.count()); }

int tsw_pose_texels(const tsw_sim* sim) { return int(sim->pose.size() / 4); }
const float* tsw_pose_pack(tsw_sim* sim) {
  const treesway::Pose& p = sim->scene.pose(0);
  for (size_t i = 0; i < p.base.size(); ++i) {
    float* o = &sim->pose[8 * i];
    o[0] = p.base[i].x, o[1] = p.base[i].y, o[2] = p.base[i].z, o[3] = 1.0f;
    o[4] = p.rotation[i].x, o[5] = p.rotation[i].y, o[6] = p.rotation[i].z, o[7] = p.rotation[i].w;
  }
  return sim->pose.data();
}
const float* tsw_rest_texels(const tsw_sim* sim) { return sim->rest.data(); }
const float* tsw_leaf_flutter(const tsw_sim* sim) {
  const auto& r = sim->scene.pose(0).leaf_rotation;
  return r.empty() ? nullptr : &r.data()->x;  // GLM_FORCE_XYZW_ONLY: x, y, z, w
}

const float* tsw_bark_vertices(const tsw_sim* sim) { return sim->bark.data(); }
int tsw_bark_vertex_count(const tsw_sim* sim) { return int(sim->bark.size() / 8); }
const uint32_t* tsw_bark_indices(const tsw_sim* sim) { return sim->bark_indices.data(); }
int tsw_bark_index_count(const tsw_sim* sim) { return int(sim->bark_indices.size()); }
const float* tsw_leaf_instances(const tsw_sim* sim) { return sim->leaves.data(); }
const float* tsw_leaf_model(const tsw_sim* sim) { return sim->leaf_model.data(); }
int tsw_leaf_model_count(const tsw_sim* sim) { return int(sim->leaf_model.size() / 8); }
const double* tsw_tree_info(const tsw_sim* sim) { return sim->info.data(); }

const double* tsw_trunk_tip(const tsw_sim* sim) { return sim->last; }
const double* tsw_series(const tsw_sim* sim) { return sim->series.data(); }
int tsw_series_length(const tsw_sim* sim) { return int(sim->series.size() / 5); }

const char* tsw_pose_hash(const tsw_sim* sim) {
  uint64_t h = 1469598103934665603ull;
  auto feed = [&h](const void* data, size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (size_t t = 0; t < sim->scene.tree_count(); ++t) {
    const treesway::Pose& p = sim->scene.pose(t);
    feed(p.rotation.data(), p.rotation.size() * sizeof(treesway::Quat));
    feed(p.base.data(), p.base.size() * sizeof(treesway::Vec3));
    feed(p.leaf_rotation.data(), p.leaf_rotation.size() * sizeof(treesway::Quat));
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  const_cast<tsw_sim*>(sim)->hash = buf;
  return sim->hash.c_str();
}

int tsw_export_glb(const tsw_sim* sim, const char* path, double duration, double fps, int loop) {
  return guarded(
      [&] {
        treesway::GltfExportOptions o;
        o.duration_s = duration;
        o.fps = fps;
        o.loop = loop != 0;
        o.threads = 1;
        treesway::validate(o);
        treesway::export_scene_gltf(sim->scene.desc(), path, o);
        return 0;
      },
      -1);
}

int tsw_export_obj(const tsw_sim* sim, const char* path) {
  return guarded(
      [&] {
        using namespace treesway;
        const Tree& tree = sim->scene.tree(0);
        const TreeParams& params = sim->scene.desc().trees[0].params;
        const Mesh bark = build_bark_mesh(tree.skeleton);
        const Mesh leaves = build_leaf_mesh(tree, build_leaf_model(params.leaves.aspect, params.leaves.crossed));
        ObjMaterials mat;
        mat.bark_color = params.bark_color;
        mat.leaf_color = params.leaves.color;
        write_obj(path, bark, tree.leaves.count() ? &leaves : nullptr, mat);
        return 0;
      },
      -1);
}

}  // extern "C"
