// Per frame, the passes (Renderer::render): the sun's shadow map, then sky, ground, bark,
// leaves, impostors and skeleton lines into the multisampled target, resolved for read-back.
#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "render/level_choice.h"
#include "render/renderer_impl.h"
#include "treesway/core/error.h"

namespace treesway::render {

void Renderer::Impl::bind_common(ShaderProgram& p, const Mat4& view_proj, const Mat4& light_vp, const Vec3& eye, bool shadows) {
  p.use();
  p.set("u_view_proj", view_proj);
  p.set("u_light_view_proj", light_vp);
  p.set("u_frames", 1);
  p.set("u_leaves", 2);
  p.set("u_flutter", 3);
  p.set("u_shadow", 4);
  p.set("u_bark", 0);
  p.set("u_leaf", 0);
  p.set("u_bark_normal", 5);
  p.set("u_leaf_normal", 5);
  p.set("u_bark_base", 6);
  p.set("u_bark_base_normal", 7);
  p.set("u_imp_color", 0);
  p.set("u_imp_normal", 5);
  p.set("u_imp_depth", 6);
  p.set("u_mode", 0);
  p.set("u_specular", lighting.specular);
  p.set("u_use_shadow", shadows ? 1 : 0);
  const float s = static_cast<float>(std::max(options.shadow_map_size, 1));
  p.set("u_shadow_texel", Vec2(1.0f / s));
  p.set("u_sun_dir", lighting.sun_direction());
  p.set("u_sun_color", lighting.sun_color * lighting.sun_intensity);
  p.set("u_sky_zenith", lighting.sky_zenith);
  p.set("u_sky_horizon", lighting.sky_horizon);
  p.set("u_ground_color", lighting.ground_color);
  p.set("u_ambient", lighting.ambient);
  p.set("u_eye", eye);
  p.set("u_fog_distance", fog_distance());
  p.set("u_translucency", lighting.translucency);
  p.set("u_bump", lighting.bump_m);
}

void Renderer::Impl::draw_instanced(const gl::VertexArray& vao, GLsizei index_count, const gl::Buffer& records, Range r,
                                    GLuint divisor, size_t instances, bool color) {
  glBindVertexArray(vao.get());
  attrib_instance(records.get(), divisor, r.first);
  glDrawElementsInstanced(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(instances));
  ++stats.draw_calls;
  if (color) stats.triangles += static_cast<size_t>(index_count / 3) * instances;
}

void Renderer::Impl::draw_meshes(ShaderProgram& bark_prog, ShaderProgram& leaf_prog, bool color, const DrawOptions& draw) {
  if (draw.bark) {
    bark_prog.use();
    bark_prog.set("u_flat", draw.wireframe ? 1 : 0);
    glEnable(GL_CULL_FACE);
    for (size_t si = 0; si < species.size(); ++si) {
      Species& sp = species[si];
      const LookTextures& tx = looks[sp.textures];
      bool bound = false;
      for (size_t l = 0; l < sp.levels.size(); ++l) {
        MeshLevel& lv = sp.levels[l];
        const Range r = draws[si][l].pass(color);
        if (!lv.present || r.count == 0 || lv.bark_index_count == 0) continue;
        if (!bound) {
          glActiveTexture(GL_TEXTURE0);
          glBindTexture(GL_TEXTURE_2D, tx.bark.get());
          glActiveTexture(GL_TEXTURE5);
          glBindTexture(GL_TEXTURE_2D, tx.bark_normal.get());
          glActiveTexture(GL_TEXTURE6);
          glBindTexture(GL_TEXTURE_2D, tx.bark_base ? tx.bark_base.get() : tx.bark.get());
          glActiveTexture(GL_TEXTURE7);
          glBindTexture(GL_TEXTURE_2D, tx.bark_base_normal ? tx.bark_base_normal.get() : tx.bark_normal.get());
          bark_prog.set("u_base_height", sp.base_height);
          bound = true;
        }
        draw_instanced(lv.bark_vao, lv.bark_index_count, lv.instance_vbo, r, 1, r.count, color);
      }
    }
    glDisable(GL_CULL_FACE);
  }
  if (draw.leaves) {
    leaf_prog.use();
    leaf_prog.set("u_alpha_to_coverage", color && samples > 1 ? 1 : 0);
    leaf_prog.set("u_flat", draw.wireframe ? 1 : 0);
    if (color && samples > 1) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    for (size_t si = 0; si < species.size(); ++si) {
      Species& sp = species[si];
      for (size_t l = 0; l < sp.levels.size(); ++l) {
        MeshLevel& lv = sp.levels[l];
        const Range r = draws[si][l].pass(color);
        if (!lv.present || r.count == 0 || lv.leaf_count == 0 || !lv.leaf_vao) continue;
        const LookTextures& tx = looks[lv.textures];
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, lv.leaf_tex ? lv.leaf_tex.get() : user_leaf_tex ? user_leaf_tex.get() : tx.leaf.get());
        glActiveTexture(GL_TEXTURE5);
        glBindTexture(GL_TEXTURE_2D, lv.leaf_tex || user_leaf_tex ? flat_normal_tex.get() : tx.leaf_normal.get());
        leaf_prog.set("u_leaf_scale", lv.leaf_scale);
        leaf_prog.set("u_leaf_count", static_cast<int>(lv.leaf_count));
        glActiveTexture(GL_TEXTURE2);
        glBindTexture(GL_TEXTURE_BUFFER, lv.leaf_data.texture.get());
        // One instance per (tree, leaf): the tree's record advances every leaf_count instances.
        const size_t n = lv.leaf_count * r.count;
        draw_instanced(lv.leaf_vao, lv.leaf_index_count, lv.instance_vbo, r, static_cast<GLuint>(lv.leaf_count), n, color);
        if (color) stats.leaves += n;
      }
    }
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  }
}

void Renderer::Impl::draw_impostors(ShaderProgram& prog, bool color, const Vec3& facing) {
  const size_t il = static_cast<size_t>(DetailLevel::impostor);
  bool used = false;
  for (size_t si = 0; si < species.size(); ++si) {
    Species& sp = species[si];
    const LevelDraws& d = draws[si][il];
    const Range r = d.pass(color);
    if (r.count == 0 || !sp.impostor.baked) continue;
    if (!used) {
      prog.use();
      prog.set("u_view_eye", facing);
      prog.set("u_rows", kImpostorRows);
      prog.set("u_alpha_to_coverage", color && samples > 1 ? 1 : 0);
      if (color && samples > 1) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
      used = true;
    }
    // Everything that describes the atlas is set per species, from that species' own atlas:
    // the ring's view count (today RendererOptions::impostor_views for all), the card's rows
    // and its half width (per species).
    const ImpostorLevel& imp = sp.impostor;
    prog.set("u_views", imp.atlas.views);
    glUniform1fv(prog.loc("u_row_z"), static_cast<GLsizei>(imp.row_z.size()), imp.row_z.data());
    prog.set("u_half_width", imp.atlas.half_width_m);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, imp.color.get());
    glActiveTexture(GL_TEXTURE5);
    glBindTexture(GL_TEXTURE_2D, imp.normal.get());
    glActiveTexture(GL_TEXTURE6);
    glBindTexture(GL_TEXTURE_2D, imp.depth.get());
    draw_instanced(imp.vao, imp.index_count, imp.instance_vbo, r, 1, r.count, color);
  }
  glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
}

void Renderer::render(const Camera& camera, const DrawOptions& draw) {
  auto& m = *impl_;
  m.stats = RenderStats{};
  m.stats.trees = m.trees.size();
  m.stats.species = m.species.size();
  for (const auto& t : m.trees) m.stats.segments += m.species[t.species].segment_count;
  const LodOptions& lod = draw.lod;
  if (!(lod.lod1_px > 0.0f && lod.lod2_px > 0.0f && lod.impostor_px > 0.0f && lod.lod1_px >= lod.lod2_px &&
        lod.lod2_px >= lod.impostor_px && std::isfinite(lod.lod1_px) && lod.fade >= 0.0f && lod.fade <= 4.0f))
    throw InputError("level-of-detail thresholds: need lod1_px >= lod2_px >= impostor_px > 0 and fade in [0, 4]");
  if (lod.pin > static_cast<int>(DetailLevel::impostor)) throw InputError("level pin " + std::to_string(lod.pin) + "; allowed: -1 .. 3");

  const float aspect = static_cast<float>(m.options.width) / static_cast<float>(m.options.height);
  const Mat4 view_proj = camera.projection(aspect) * camera.view();
  const std::array<Vec4, 6> planes = frustum_planes(view_proj);

  // Shadow map: an orthographic view from the sun that encloses all trees.
  const bool shadows = draw.shadows && m.shadow.fbo && !m.trees.empty();
  Mat4 light_vp(1.0f);
  Vec3 light_eye(0.0f);
  if (shadows) {
    const Bounds b = bounds();
    const Vec3 c = b.center();
    const float r = std::max(b.radius(), 0.5f);
    const Vec3 l = m.lighting.sun_direction();
    const Vec3 up = std::abs(l.z) > 0.99f ? Vec3(0.0f, 1.0f, 0.0f) : kUp;
    light_eye = c + l * (2.0f * r);
    const Mat4 lv = glm::lookAt(light_eye, c, up);
    light_vp = glm::ortho(-r, r, -r, r, 0.5f * r, 3.5f * r) * lv;
  }

  m.prepare_frame(camera, lod, planes, shadows);

  if (shadows) {
    const int s = std::clamp(m.options.shadow_map_size, 64, 8192);
    glBindFramebuffer(GL_FRAMEBUFFER, m.shadow.fbo.get());
    glViewport(0, 0, s, s);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glClear(GL_DEPTH_BUFFER_BIT);
    // Slope-scaled depth bias against self-shadowing acne on bark and leaves.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(2.0f, 4.0f);
    m.bind_common(m.bark_depth, light_vp, light_vp, camera.eye, false);
    m.bind_common(m.leaf_depth, light_vp, light_vp, camera.eye, false);
    DrawOptions depth_draw = draw;
    depth_draw.wireframe = false;
    m.draw_meshes(m.bark_depth, m.leaf_depth, false, depth_draw);
    m.bind_common(m.impostor_depth, light_vp, light_vp, camera.eye, false);
    m.draw_impostors(m.impostor_depth, false, light_eye);
    glDisable(GL_POLYGON_OFFSET_FILL);
  }

  glBindFramebuffer(GL_FRAMEBUFFER, m.targets.msaa_fbo.get());
  glViewport(0, 0, m.options.width, m.options.height);
  if (m.samples > 1) glEnable(GL_MULTISAMPLE);
  if (draw.transparent) glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  else glClearColor(m.lighting.sky_horizon.x, m.lighting.sky_horizon.y, m.lighting.sky_horizon.z, 1.0f);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glActiveTexture(GL_TEXTURE4);
  glBindTexture(GL_TEXTURE_2D, m.shadow.texture.get());

  if (draw.sky && !draw.transparent) {
    glDisable(GL_DEPTH_TEST);
    m.bind_common(m.sky, view_proj, light_vp, camera.eye, false);
    m.sky.set("u_inv_view_proj", glm::inverse(view_proj));
    glBindVertexArray(m.empty_vao.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    ++m.stats.draw_calls;
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  if (draw.ground && !draw.transparent) {
    m.bind_common(m.ground, view_proj, light_vp, camera.eye, shadows);
    glBindVertexArray(m.ground_vao.get());
    glDrawArrays(GL_TRIANGLES, 0, 6);
    ++m.stats.draw_calls;
    m.stats.triangles += 2;
  }
  if (draw.wireframe) glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
  m.bind_common(m.bark, view_proj, light_vp, camera.eye, shadows);
  m.bind_common(m.leaf, view_proj, light_vp, camera.eye, shadows);
  m.draw_meshes(m.bark, m.leaf, true, draw);
  if (draw.leaves || draw.bark) {
    m.bind_common(m.impostor, view_proj, light_vp, camera.eye, shadows);
    m.draw_impostors(m.impostor, true, camera.eye);
  }
  if (draw.wireframe) glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  if (draw.skeleton) {
    glDisable(GL_DEPTH_TEST);
    m.bind_common(m.lines, view_proj, light_vp, camera.eye, false);
    m.lines.set("u_color", Vec3(1.0f, 0.55f, 0.1f));
    for (size_t si = 0; si < m.species.size(); ++si) {
      Species& sp = m.species[si];
      const size_t n = m.draws[si][0].color_count();
      if (n == 0 || sp.segment_count == 0) continue;
      glBindVertexArray(sp.line_vao.get());
      attrib_instance(sp.levels[0].instance_vbo.get(), 1, 0);
      glDrawArraysInstanced(GL_LINES, 0, static_cast<GLsizei>(2 * sp.segment_count), static_cast<GLsizei>(n));
      ++m.stats.draw_calls;
    }
    glEnable(GL_DEPTH_TEST);
  }
  glBindVertexArray(0);

  // Resolve the samples into the single-sample texture that read_pixels and blit_to use.
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.targets.msaa_fbo.get());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.targets.resolve_fbo.get());
  glBlitFramebuffer(0, 0, m.options.width, m.options.height, 0, 0, m.options.width, m.options.height, GL_COLOR_BUFFER_BIT,
                    GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("render");
}

}  // namespace treesway::render
