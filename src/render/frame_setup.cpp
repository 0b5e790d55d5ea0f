// Per frame, before any pass (Renderer::Impl::prepare_frame): which trees are drawn and at
// which level, their skinning matrices (sim/skinning.h) and leaf flutter, uploaded with every
// (species, level)'s instance records.
#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "render/level_choice.h"
#include "render/renderer_impl.h"
#include "sim/skinning.h"
#include "treesway/core/error.h"

namespace treesway::render {

// A tree's matrices for the segments `used` reads (all when null); returns the first's index.
int32_t Renderer::Impl::append_matrices(const TreeInstance& t, const Pose* pose, const std::vector<uint32_t>* used) {
  const Skeleton& sk = species[t.species].tree.skeleton;
  const auto first = static_cast<int32_t>(frames.size() / 3);
  if (!used) {
    for (size_t i = 0; i < sk.size(); ++i) append_skin_rows(frames, t.matrix, sk, pose, i);
    stats.matrices += sk.size();
  } else {
    for (uint32_t i : *used) append_skin_rows(frames, t.matrix, sk, pose, i);
    stats.matrices += used->size();
  }
  return first;
}

int32_t Renderer::Impl::append_rows(const TreeInstance& t, const Pose* pose, const ImpostorLevel& imp) {
  const Skeleton& sk = species[t.species].tree.skeleton;
  const auto first = static_cast<int32_t>(frames.size() / 3);
  for (uint32_t s : imp.row_segment) {
    if (sk.size() == 0) append_skin_rows(frames, t.matrix, sk, nullptr, 0);
    else append_skin_rows(frames, t.matrix, sk, pose, s);
  }
  stats.matrices += imp.row_segment.size();
  return first;
}

void Renderer::Impl::prepare_frame(const Camera& camera, const LodOptions& lod, const std::array<Vec4, 6>& planes, bool shadows) {
  // Culling, levels and this frame's matrices: only for the trees drawn, in tree order.
  draws.resize(species.size());
  for (auto& d : draws)
    for (auto& l : d) l.clear();
  frames.clear();
  flutter.clear();
  const Vec3 sun = lighting.sun_direction();
  const Vec3 sweep = sun.z > 1e-3f ? -sun / sun.z : Vec3(0.0f);  // toward the shadow, per metre of height
  const float px_per_m = static_cast<float>(options.height) / (2.0f * std::tan(glm::radians(camera.fov_deg) * 0.5f));
  for (size_t i = 0; i < trees.size(); ++i) {
    const TreeInstance& t = trees[i];
    Species& sp = species[t.species];
    const bool vis = !lod.cull || sphere_inside(planes, t.center, t.radius);
    // A caster matters where its shadow can fall into view: its sphere swept along the sun's
    // rays down to the ground.
    const bool caster =
        shadows && (!lod.cull || capsule_inside(planes, t.center, t.center + sweep * std::max(t.center.z + t.radius, 0.0f), t.radius));
    if (!vis && !caster) continue;
    stats.visible += vis;
    stats.shadow_casters += caster;
    std::array<bool, kDetailLevels> have{};
    for (size_t l = 0; l < 3; ++l) have[l] = sp.levels[l].present;
    have[3] = lod.impostors && sp.segment_count > 0;
    const float dist = std::max(glm::length(t.center - camera.eye), 1e-3f);
    LevelPick picks[2];
    const int np = pick_levels(lod, have, t.height / dist * px_per_m, picks);
    bool impostor_only = true;
    for (int k = 0; k < np; ++k) impostor_only = impostor_only && picks[k].level == static_cast<int>(DetailLevel::impostor);
    const Pose* pose = pose_of(i, impostor_only);
    for (int k = 0; k < np; ++k) {
      const auto level = static_cast<size_t>(picks[k].level);
      InstanceRecord rec;
      rec.fade_lo = picks[k].lo;
      rec.fade_hi = picks[k].hi;
      if (level == static_cast<size_t>(DetailLevel::impostor)) {
        if (!sp.impostor.baked) bake_impostor(sp);
        rec.frame_offset = append_rows(t, pose, sp.impostor);
      } else {
        const MeshLevel& lv = sp.levels[level];
        rec.frame_offset = append_matrices(t, pose, level == 0 ? nullptr : &lv.used);
        if (level == 0 && pose && sp.leaf_count > 0 && pose->leaf_rotation.size() == sp.leaf_count) {
          rec.flutter_offset = static_cast<int32_t>(flutter.size());
          for (const Quat& q : pose->leaf_rotation) flutter.emplace_back(q.x, q.y, q.z, q.w);
        }
      }
      LevelDraws& d = draws[t.species][level];
      (vis && caster ? d.both : vis ? d.color_only : d.shadow_only).push_back(rec);
      if (vis) ++stats.per_level[level];
    }
  }

  // Every drawn tree's matrices live in one texture buffer addressed with 32-bit ints in GLSL,
  // and a draw's instance count is a GLsizei: refuse frames beyond either rather than draw garbage.
  GLint max_texels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
  const size_t texel_limit = std::min<size_t>(static_cast<size_t>(std::max(max_texels, 1)), size_t{0x7fffffff});
  if (frames.size() > texel_limit || flutter.size() > texel_limit)
    throw RuntimeError("this frame draws " + std::to_string(frames.size() / 3) + " skinning matrices; this GL holds at most " +
                       std::to_string(texel_limit / 3) + " at once (GL_MAX_TEXTURE_BUFFER_SIZE); render fewer or smaller trees");
  for (size_t si = 0; si < species.size(); ++si)
    for (size_t l = 0; l < 3; ++l) {
      const LevelDraws& d = draws[si][l];
      if (species[si].levels[l].leaf_count * (d.color_count() + d.shadow_only.size()) > size_t{0x7fffffff})
        throw RuntimeError("one species draws more than 2^31 - 1 leaves in one frame; render fewer trees at full detail");
    }

  // Uploads: this frame's matrices and flutter, and per (species, level) its instance records.
  frames_tb.upload(frames);
  flutter_tb.upload(flutter);
  std::vector<InstanceRecord> recs;
  for (size_t si = 0; si < species.size(); ++si)
    for (size_t l = 0; l < kDetailLevels; ++l) {
      const LevelDraws& d = draws[si][l];
      if (d.color_count() + d.shadow_only.size() == 0) continue;
      recs.clear();
      recs.insert(recs.end(), d.color_only.begin(), d.color_only.end());
      recs.insert(recs.end(), d.both.begin(), d.both.end());
      recs.insert(recs.end(), d.shadow_only.begin(), d.shadow_only.end());
      const GLuint vbo = l == static_cast<size_t>(DetailLevel::impostor) ? species[si].impostor.instance_vbo.get()
                                                                         : species[si].levels[l].instance_vbo.get();
      glBindBuffer(GL_ARRAY_BUFFER, vbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(recs.size() * sizeof(InstanceRecord)), recs.data(), GL_STREAM_DRAW);
    }
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, frames_tb.texture.get());
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_BUFFER, flutter_tb.texture.get());
}

}  // namespace treesway::render
