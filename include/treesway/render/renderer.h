// The one shared OpenGL renderer (3.3 core): draws trees given their rest meshes and current
// poses, into its own multisampled framebuffer. No window code: a headless EglContext or a
// window's context must be current when it is made and used.
//
// Data flow per frame (docs/rendering.md, docs/architecture.md): every tree is culled against
// the view frustum (and, for the shadow map, against the frustum swept toward the sun) by its
// bounding sphere, and given a detail level by its projected height (full, LOD1, LOD2 or an
// impostor card; two levels dithered in a cross-fade band). Only for the trees drawn, and only
// for the segments their level reads, the CPU turns the Pose into 3x4 skinning matrices
// (segment_skin_matrix of sim/pose.h, times the tree's instance matrix), packed into one
// texture buffer. Each (species, level) is one instanced draw per pass over all its trees
// drawn at that level, so draw calls per frame are bounded by species x levels, not trees.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "treesway/core/image.h"
#include "treesway/core/math.h"
#include "treesway/render/camera.h"
#include "treesway/sim/pose.h"
#include "treesway/tree/lod.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/appearance.h"
#include "treesway/tree/skeleton.h"
#include "treesway/tree/tree_params.h"

namespace treesway::render {

struct RendererOptions {
  int width = 1280, height = 720;  ///< framebuffer size, pixels
  int msaa_samples = 4;            ///< 1 = off; clamped to what the GL offers (llvmpipe: 4)
  int shadow_map_size = 2048;      ///< pixels per side; 0 turns shadows off
  std::optional<Image> leaf_texture;  ///< RGBA, alpha = outline; procedural when empty
  uint64_t texture_seed = 1;       ///< seed of the procedural leaf and bark textures
  int texture_size = 512;          ///< pixels per side of the procedural textures (power of two, 16..4096)
  int impostor_views = 8;          ///< impostor atlas: views in the ring around each species, 4..16
  int impostor_size = 256;         ///< impostor atlas: pixels of a view's height, 32..2048
};

/// Detail levels, finest first (docs/rendering.md, "Levels of detail").
enum class DetailLevel : uint8_t { full = 0, lod1 = 1, lod2 = 2, impostor = 3 };
inline constexpr size_t kDetailLevels = 4;
/// "full", "lod1", "lod2", "impostor".
const char* detail_level_name(DetailLevel level);

/// How each tree is culled and given its level. The level follows the tree's projected height
/// h_px = rest height / (distance to its centre x 2 tan(fov / 2)) x frame height: a function of
/// the camera alone, so the same camera gives the same choice. A level a species lacks (no LOD
/// mesh given, impostors off) is skipped: the next finer level it has stands in.
/// Tree height in pixels below which the impostor takes over (LodOptions::impostor_px's
/// default), chosen from the impostor's image error measured at it (tests/gl/lod_gltest.cpp,
/// bench/results/lod.md).
inline constexpr float kImpostorSwitchHeightPx = 100.0f;

struct LodOptions {
  bool cull = true;   ///< frustum-cull each tree (and shadow caster); false draws every tree
  bool impostors = true;  ///< false: the far field keeps the coarsest mesh level
  /// -1: by projected height; 0..3 (DetailLevel): every tree at that level (or the next finer
  /// one its species has).
  int pin = -1;
  /// Projected heights (pixels of the frame drawn) below which a tree leaves full for LOD1,
  /// LOD1 for LOD2, LOD2 for the impostor. Must be positive and descending. Defaults: LOD1 and
  /// LOD2 at tree/lod.h's switching heights (kLodSwitchHeightPx: 280, 120), the impostor at
  /// kImpostorSwitchHeightPx (100).
  float lod1_px = kLodSwitchHeightPx[0], lod2_px = kLodSwitchHeightPx[1], impostor_px = kImpostorSwitchHeightPx;
  /// Cross-fade band: within a factor (1 + fade) either side of a threshold both levels are
  /// drawn, dithered with complementary masks. 0 switches hard.
  float fade = 0.2f;
};

/// Sun, sky and ground. Directions in degrees; colours linear RGB in [0, 1].
struct Lighting {
  float sun_azimuth_deg = 225.0f;   ///< where the sun is, CCW from +x (225: behind-left of the front camera)
  float sun_elevation_deg = 50.0f;  ///< above the horizon, 5..90
  Vec3 sun_color{1.0f, 0.95f, 0.85f};
  float sun_intensity = 1.0f;
  Vec3 sky_zenith{0.25f, 0.45f, 0.80f};
  Vec3 sky_horizon{0.72f, 0.82f, 0.92f};
  Vec3 ground_color{0.30f, 0.42f, 0.17f};
  float ambient = 0.45f;            ///< sky light strength
  float translucency = 0.55f;       ///< share of sunlight that passes through a leaf
  float bump_m = 0.012f;            ///< bark relief depth used for the bump effect
  float fog_distance_m = 250.0f;    ///< distance haze: e-folding distance (m) of the fade into the horizon colour
  /// The haze scales with the scene: its e-folding distance is at least this times the
  /// horizontal diagonal of the trees' rest bounds (Renderer::fog_distance), so a kilometre
  /// forest framed whole is not lost in it; a single tree or a small stand keeps
  /// fog_distance_m. 0: fog_distance_m alone.
  float fog_extent_scale = 4.0f;
  float specular = 0.25f;           ///< strength of the leaves' soft highlight (bark: a fifth of it)
  Vec3 sun_direction() const;       ///< unit vector toward the sun
};

struct DrawOptions {
  bool bark = true, leaves = true, ground = true, sky = true, shadows = true;
  bool wireframe = false;  ///< bark and leaves as lines
  bool skeleton = false;   ///< segment axes drawn over everything
  /// No sky and no ground: the background is cleared to alpha 0, so read_pixels_rgba gives
  /// the trees alone with their coverage in alpha (crown fill, compositing).
  bool transparent = false;
  LodOptions lod;  ///< culling and levels of detail
};

/// How a species looks beyond its geometry (tree/appearance.h, io/textures.h).
struct SpeciesLook {
  /// Mean leaf colour (TreeParams::leaves.color): each leaf gets leaf_colors of it (sun and
  /// shade leaves, autumn), times the procedural leaf texture's detail. A user's leaf texture
  /// keeps its own colours, varied per leaf by the same relative amounts.
  Vec3 leaf_color{0.17f, 0.40f, 0.09f};
  /// Mean bark colour (TreeParams::bark_color): the procedural bark texture's colour.
  Vec3 bark_color{0.35f, 0.27f, 0.20f};
  LeafShape leaf_shape = LeafShape::ovate;   ///< resolved (automatic is drawn ovate)
  BarkPattern bark = BarkPattern::furrowed;  ///< resolved
  LeafSeason season = LeafSeason::summer;
  float leaf_aspect = 0.6f;                  ///< LeafParams::aspect (the texture's outline follows it)
  bool crossed_leaves = false;               ///< LeafParams::crossed (for the crown's density)
};
/// SpeciesLook of a tree description (shape and bark resolved from its name when automatic).
SpeciesLook species_look(const TreeParams& params);

struct RenderStats {
  size_t draw_calls = 0;   ///< glDraw* calls in the last frame, shadow pass included
  size_t triangles = 0;    ///< triangles submitted in the colour pass
  size_t leaves = 0;       ///< leaves drawn (colour pass)
  size_t segments = 0;     ///< segments of all trees
  size_t trees = 0;
  size_t species = 0;
  size_t visible = 0;      ///< trees inside the view frustum (drawn in the colour pass)
  size_t shadow_casters = 0;  ///< trees drawn into the shadow map
  /// Trees drawn at each level in the colour pass (DetailLevel order); a tree in a cross-fade
  /// band counts at both of its levels.
  std::array<size_t, kDetailLevels> per_level{};
  size_t matrices = 0;     ///< skinning matrices computed and uploaded this frame
};

/// Trees' poses read at render time (Renderer::set_pose_source): tree i's current pose, or
/// null for its rest pose. Called only for the trees drawn; `trunk_only` when the tree is
/// drawn as an impostor only, which reads the trunk's segments (skeleton branch 0) alone, so
/// a pose with just those current will do (Scene::simulated_pose).
using PoseSource = std::function<const Pose*(size_t tree, bool trunk_only)>;

class Renderer {
 public:
  /// Needs a current OpenGL 3.3+ core context. Throws RuntimeError when GL lacks something.
  explicit Renderer(const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  void resize(int width, int height);
  int width() const;
  int height() const;

  /// Registers a species template (a tree's rest skeleton and leaves, its bark mesh and the
  /// shared leaf model) and uploads its meshes once. Returns its id. `tree` is copied.
  size_t add_species(const Tree& tree, const Mesh& bark, const Mesh& leaf_model, const SpeciesLook& look = {});
  /// Adds a tree of species `species` placed by `instance_matrix` (tree frame -> world),
  /// initially in its rest pose. Returns its id (0, 1, ... in order of addition).
  size_t add_tree(size_t species, const Mat4& instance_matrix);
  /// Removes every tree and species.
  void clear();
  /// Sets tree i's pose (in the tree's own frame, as Scene::pose gives it); copied. It wins
  /// over the pose source for that tree.
  void set_pose(size_t tree, const Pose& pose);
  /// Where render() reads the poses of the trees it draws (no copy, no work for culled trees
  /// and only the segments a tree's level reads). The source and the poses it returns must
  /// stay valid until the next render(); clear() drops it. scene_view.h's update_poses sets it.
  void set_pose_source(PoseSource source);
  /// Gives species `species` a coarser mesh level (lod1 or lod2) on the same skeleton
  /// (tree/lod.h's LodLevel): a bark mesh (MeshVertex segment and weight, as build_bark_mesh),
  /// its own leaves (on the species' skeleton) drawn with `leaf_model` in `look`
  /// (render/lod_bake.h lod_look); `leaf_texture` (RGBA), when given, replaces the leaf texture
  /// for them (LOD2's cluster cards, bake_card_texture) and keeps its colours.
  void set_species_level(size_t species, DetailLevel level, const Mesh& bark, const Leaves& leaves, const Mesh& leaf_model,
                         const SpeciesLook& look, const Image* leaf_texture = nullptr);
  /// True when species `species` has mesh level `level` (full always; lod1/lod2 when set).
  bool has_level(size_t species, DetailLevel level) const;
  void set_instance_matrix(size_t tree, const Mat4& instance_matrix);
  size_t tree_count() const;
  size_t species_count() const;

  /// World bounds of all trees in their rest pose, widened for sway (for cameras, shadows).
  Bounds bounds() const;

  Lighting& lighting();
  const Lighting& lighting() const;
  /// The haze's e-folding distance drawn with, m: Lighting::fog_distance_m, or
  /// Lighting::fog_extent_scale x the horizontal diagonal of the trees' rest bounds if larger.
  float fog_distance() const;

  /// Draws a frame into the internal framebuffer (resolved to a single-sample texture).
  void render(const Camera& camera, const DrawOptions& draw = {});
  /// The last frame as RGB, rows top to bottom. Waits for the GL to finish.
  Image read_pixels() const;
  /// The last frame as RGBA (alpha 0 where nothing was drawn with DrawOptions::transparent).
  Image read_pixels_rgba() const;
  /// Copies the last frame onto framebuffer `fbo` (0 = the window) of size w x h.
  void blit_to(unsigned fbo, int w, int h) const;

  /// Waits until the GL has finished all drawing (for timing).
  void finish() const;
  const RenderStats& stats() const;

  /// Species `species`'s impostor atlas (render/impostor.h), baked on first use with this
  /// renderer's shaders and textures. Deterministic: the same species and options give the
  /// same bytes.
  const struct ImpostorAtlas& impostor_atlas(size_t species);
  /// "OpenGL 4.5 ... on llvmpipe ..." of the current context.
  static std::string gl_description();

 private:
  Image read_pixels_channels(int channels) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace treesway::render
