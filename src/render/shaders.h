// GLSL sources of the renderer (OpenGL 3.3 core). Internal header.
#pragma once

namespace treesway::render::glsl {

// Shared by every tree vertex shader: skinning matrices come from one texture buffer, three
// RGBA32F texels (the rows of a 3x4 affine matrix) per segment of every tree.
inline constexpr const char* kFrames = R"(
uniform samplerBuffer u_frames;
mat4 frame_matrix(int i) {
  vec4 r0 = texelFetch(u_frames, 3 * i);
  vec4 r1 = texelFetch(u_frames, 3 * i + 1);
  vec4 r2 = texelFetch(u_frames, 3 * i + 2);
  return transpose(mat4(r0, r1, r2, vec4(0.0, 0.0, 0.0, 1.0)));
}
)";

// Fragment shaders only: the dither of the cross-fade between detail levels. Interleaved
// gradient noise (Jimenez 2014) gives a fixed per-pixel threshold in [0, 1); a tree fading
// between two levels draws each with a complementary range of it (v_fade: [lo, hi) kept), so
// every pixel shows exactly one of them and nothing pops.
inline constexpr const char* kDither = R"(
float dither(vec2 p) { return fract(52.9829189 * fract(dot(floor(p), vec2(0.06711056, 0.00583715)))); }
bool dithered_out(vec2 fade) {
  if (fade.x <= 0.0 && fade.y >= 1.0) return false;
  float d = dither(gl_FragCoord.xy);
  return d < fade.x || d >= fade.y;
}
)";

// Shadow lookup and the sky/sun lighting shared by bark, leaves and ground.
inline constexpr const char* kLighting = R"(
uniform sampler2DShadow u_shadow;
uniform int u_use_shadow;
uniform vec2 u_shadow_texel;
uniform vec3 u_sun_dir;       // toward the sun
uniform vec3 u_sun_color;
uniform vec3 u_sky_zenith;
uniform vec3 u_sky_horizon;
uniform vec3 u_ground_color;
uniform float u_ambient;
uniform vec3 u_eye;
uniform float u_fog_distance;

// Percentage-closer filtering (Reeves, Salesin & Cook 1987) over 3x3 taps, each a bilinear
// 2x2 compare, so shadow edges are soft rather than stair-stepped.
float sun_visibility(vec4 light_pos) {
  if (u_use_shadow == 0) return 1.0;
  vec3 p = light_pos.xyz / light_pos.w * 0.5 + 0.5;
  if (p.x <= 0.0 || p.x >= 1.0 || p.y <= 0.0 || p.y >= 1.0 || p.z >= 1.0) return 1.0;
  float sum = 0.0;
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x)
      sum += texture(u_shadow, vec3(p.xy + vec2(x, y) * u_shadow_texel, p.z));
  return sum / 9.0;
}

// Hemisphere sky light: zenith colour from above, light bounced off the ground from below.
vec3 sky_light(vec3 n) {
  float up = n.z * 0.5 + 0.5;
  return u_ambient * mix(u_ground_color * 0.6, mix(u_sky_horizon, u_sky_zenith, 0.5), up);
}

// Distance haze (aerial perspective): the scene fades toward the horizon colour with
// e-folding distance u_fog_distance, from a few metres off.
vec3 apply_fog(vec3 c, vec3 world) {
  float d = length(world - u_eye);
  float f = 1.0 - exp(-max(d - 0.02 * u_fog_distance, 0.0) / u_fog_distance);
  return mix(c, u_sky_horizon, clamp(f, 0.0, 1.0));
}

// A soft highlight (normalised Blinn-Phong) with Schlick's Fresnel for a dielectric (F0 = 4 %).
float highlight(vec3 n, vec3 l, vec3 v, float shininess) {
  vec3 h = normalize(l + v);
  float f = 0.04 + 0.96 * pow(1.0 - max(dot(h, v), 0.0), 5.0);
  return (shininess + 8.0) / 25.13 * pow(max(dot(n, h), 0.0), shininess) * f * max(dot(n, l), 0.0);
}
)";

inline constexpr const char* kBarkVertex = R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in uint a_segment;
layout(location = 4) in float a_weight;
layout(location = 5) in int a_parent;
layout(location = 6) in int a_frame_offset;  // per tree (instance)
layout(location = 8) in float a_sky;         // crown sky visibility (CrownLight), 0..1
layout(location = 9) in vec2 a_fade;         // per tree: dither range [lo, hi) kept (level cross-fade)
uniform mat4 u_view_proj;
uniform mat4 u_light_view_proj;
uniform float u_normal_offset;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_light_pos;
out float v_sky;
out float v_rest_z;
flat out vec2 v_fade;
void main() {
  v_fade = a_fade;
  v_sky = a_sky;
  v_rest_z = a_pos.z;
  int s = int(a_segment);
  int p = a_parent < 0 ? s : a_parent;
  // Linear blend of the segment's and its parent's skinning matrices: near a joint the
  // mesh builder gives weights below 1, so the tube bends smoothly instead of kinking.
  mat4 m = a_weight * frame_matrix(a_frame_offset + s) + (1.0 - a_weight) * frame_matrix(a_frame_offset + p);
  vec4 world = m * vec4(a_pos, 1.0);
  v_world = world.xyz;
  v_normal = normalize(mat3(m) * a_normal);
  v_uv = a_uv;
  // Normal-offset shadows: look the shadow map up slightly off the surface to avoid acne.
  v_light_pos = u_light_view_proj * vec4(world.xyz + v_normal * u_normal_offset, 1.0);
  gl_Position = u_view_proj * world;
}
)";

// Leaf and impostor fragment shaders: the cut-out test of a card's outline alpha `a`.
// Discards what lies outside; returns the alpha to write, 1 or, with alpha-to-coverage, the
// sharpened ramp (unclamped: the caller clamps it).
inline constexpr const char* kAlphaTest = R"(
uniform int u_alpha_to_coverage;
float alpha_test(float a) {
  if (u_alpha_to_coverage == 1) {
    // Alpha test made antialiased (Golus 2017, "Anti-aliased Alpha Test"): sharpen alpha to a
    // one-pixel ramp around 0.5 and let alpha-to-coverage turn it into MSAA sample coverage.
    a = (a - 0.5) / max(fwidth(a), 1e-4) + 0.5;
    if (a <= 0.0) discard;
  } else {
    if (a < 0.5) discard;
    a = 1.0;
  }
  return a;
}
)";

// Bark and leaf fragment shaders: their colour targets, and what the impostor bake
// (impostor_bake.cpp) has them write instead of the lit colour. Both write the bake's targets
// here, alike but for `leafness` (bark 0, leaves 1), which the impostor reads back.
inline constexpr const char* kBakeTargets = R"(
uniform int u_mode;  // 0 lit; impostor bake: 1 albedo, 2 normal (tree frame) + sky, 3 depth + leafness, 4 all three
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_normal;  // u_mode 4: what mode 2 writes, to a second target
layout(location = 2) out vec4 o_depth;   // u_mode 4: what mode 3 writes, to a third
// Writes what u_mode > 0 asks for and returns true; false at u_mode 0 (the caller lights).
bool bake_output(vec3 albedo, vec3 n, float sky, float leafness) {
  if (u_mode == 1) { o_color = vec4(albedo, 1.0); return true; }
  if (u_mode == 2) { o_color = vec4(n * 0.5 + 0.5, sky); return true; }
  if (u_mode == 3) { o_color = vec4(gl_FragCoord.z, leafness, 0.0, 1.0); return true; }
  if (u_mode == 4) {
    o_color = vec4(albedo, 1.0);
    o_normal = vec4(n * 0.5 + 0.5, sky);
    o_depth = vec4(gl_FragCoord.z, leafness, 0.0, 1.0);
    return true;
  }
  return false;
}
)";

inline constexpr const char* kBarkFragment = R"(
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_light_pos;
in float v_sky;
in float v_rest_z;
flat in vec2 v_fade;
uniform sampler2D u_bark;         // albedo
uniform sampler2D u_bark_normal;  // tangent-space normal map
uniform sampler2D u_bark_base;         // birch: the fissured base (albedo)
uniform sampler2D u_bark_base_normal;
uniform float u_base_height;      // > 0: blend the base textures in below this height (m)
uniform float u_specular;
uniform int u_flat;
// Tangent frame from screen-space derivatives (Schueler 2013, "Followup: Normal Mapping
// Without Precomputed Tangents"): no tangents need to be stored; +x along +u, +y along +v.
mat3 cotangent_frame(vec3 n, vec3 p, vec2 uv) {
  vec3 dp1 = dFdx(p), dp2 = dFdy(p);
  vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
  vec3 dp2perp = cross(dp2, n), dp1perp = cross(n, dp1);
  vec3 t = dp2perp * duv1.x + dp1perp * duv2.x;
  vec3 b = dp2perp * duv1.y + dp1perp * duv2.y;
  float invmax = inversesqrt(max(max(dot(t, t), dot(b, b)), 1e-20));
  return mat3(t * invmax, b * invmax, n);
}

void main() {
  if (dithered_out(v_fade)) discard;
  if (u_flat == 1) { o_color = vec4(0.1, 0.1, 0.1, 1.0); return; }
  vec3 albedo = texture(u_bark, v_uv).rgb;
  vec3 tn = texture(u_bark_normal, v_uv).xyz * 2.0 - 1.0;
  if (u_base_height > 0.0) {
    // A ragged line where the old bark gives way to the white.
    float edge = u_base_height * (0.75 + 0.5 * fract(sin(floor(v_uv.x * 7.0) * 12.9898) * 43758.5453));
    float b = 1.0 - smoothstep(0.6 * edge, edge, v_rest_z);
    albedo = mix(albedo, texture(u_bark_base, v_uv).rgb, b);
    tn = normalize(mix(tn, texture(u_bark_base_normal, v_uv).xyz * 2.0 - 1.0, b));
  }
  vec3 n0 = normalize(v_normal);
  if (!gl_FrontFacing) n0 = -n0;
  vec3 n = normalize(cotangent_frame(n0, v_world, v_uv) * tn);
  if (bake_output(albedo, n, v_sky, 0.0)) return;
  float vis = sun_visibility(v_light_pos);
  float ndl = max(dot(n, u_sun_dir), 0.0);
  vec3 view = normalize(u_eye - v_world);
  float ao = 0.25 + 0.75 * v_sky;  // sky light reaching into the crown
  vec3 c = albedo * (u_sun_color * ndl * vis + sky_light(n) * ao);
  c += u_sun_color * (0.2 * u_specular * highlight(n, u_sun_dir, view, 8.0) * vis);
  o_color = vec4(apply_fog(c, v_world), 1.0);
}
)";

inline constexpr const char* kLeafVertex = R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 6) in int a_frame_offset;    // per tree: advances every u_leaf_count instances
layout(location = 7) in int a_flutter_offset;  // < 0: no flutter (rest leaves)
layout(location = 9) in vec2 a_fade;
uniform samplerBuffer u_leaves;   // per leaf of the species: 3 texels rest frame, (size, sky, segment, phase), (rgb colour, 0)
uniform samplerBuffer u_flutter;  // per leaf of every tree: flutter quaternion (x, y, z, w)
uniform int u_leaf_count;
uniform mat4 u_view_proj;
uniform mat4 u_light_view_proj;
uniform float u_normal_offset;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_light_pos;
out vec3 v_color;
out float v_sky;
out vec3 v_tangent;
out vec3 v_bitangent;
flat out vec2 v_fade;
mat3 quat_matrix(vec4 q) {
  float x = q.x, y = q.y, z = q.z, w = q.w;
  return mat3(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y),
              2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x),
              2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y));
}
void main() {
  v_fade = a_fade;
  int leaf = gl_InstanceID % u_leaf_count;
  vec4 r0 = texelFetch(u_leaves, 5 * leaf);
  vec4 r1 = texelFetch(u_leaves, 5 * leaf + 1);
  vec4 r2 = texelFetch(u_leaves, 5 * leaf + 2);
  vec4 info = texelFetch(u_leaves, 5 * leaf + 3);
  v_color = texelFetch(u_leaves, 5 * leaf + 4).rgb;
  v_sky = info.y;
  mat4 rest = transpose(mat4(r0, r1, r2, vec4(0.0, 0.0, 0.0, 1.0)));
  // leaf_world_matrix of sim/pose.h: skin(segment) * rest leaf frame * flutter * size.
  mat4 m = frame_matrix(a_frame_offset + int(info.z)) * rest;
  mat3 f = a_flutter_offset >= 0 ? quat_matrix(texelFetch(u_flutter, a_flutter_offset + leaf)) : mat3(1.0);
  vec4 world = m * vec4(f * (a_pos * info.x), 1.0);
  v_world = world.xyz;
  v_normal = normalize(mat3(m) * (f * a_normal));
  // The card's frame: v runs along the blade (+y of the model), u across it (y x normal).
  v_bitangent = normalize(mat3(m) * (f * vec3(0.0, 1.0, 0.0)));
  v_tangent = normalize(mat3(m) * (f * cross(vec3(0.0, 1.0, 0.0), a_normal)));
  v_uv = a_uv;
  v_light_pos = u_light_view_proj * vec4(world.xyz + v_normal * u_normal_offset, 1.0);
  gl_Position = u_view_proj * world;
}
)";

inline constexpr const char* kLeafFragment = R"(
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_light_pos;
in vec3 v_color;
in float v_sky;
in vec3 v_tangent;
in vec3 v_bitangent;
flat in vec2 v_fade;
uniform sampler2D u_leaf;         // RGB detail, A outline
uniform sampler2D u_leaf_normal;  // RGB normal, A share of light let through
uniform float u_translucency;
uniform float u_specular;
uniform int u_flat;
uniform vec3 u_leaf_scale;        // leaf colour per unit of v_color: 1 / the texture's mean
void main() {
  if (dithered_out(v_fade)) discard;
  if (u_flat == 1) { o_color = vec4(0.1, 0.35, 0.1, 1.0); return; }  // wireframe: the whole card
  vec4 t = texture(u_leaf, v_uv);
  float a = alpha_test(t.a);
  vec4 tn = texture(u_leaf_normal, v_uv);
  vec3 ng = normalize(v_normal);
  vec3 tg = v_tangent, bt = v_bitangent;
  bool front = gl_FrontFacing;
  if (!front) { ng = -ng; tg = -tg; bt = -bt; }  // two-sided: the other face of the same thin sheet
  vec3 n = normalize(mat3(tg, bt, ng) * (tn.xyz * 2.0 - 1.0));
  // The leaf's colour (sun or shade leaf, autumn; leaf_colors) times the texture's detail;
  // the underside paler.
  vec3 albedo = min(t.rgb * v_color * u_leaf_scale, vec3(1.0));
  if (!front) albedo = mix(albedo, vec3(dot(albedo, vec3(0.3, 0.5, 0.2))), 0.25) * 1.15;
  if (bake_output(albedo, n, v_sky, 1.0)) return;
  float vis = sun_visibility(v_light_pos);
  float ndl = dot(ng, u_sun_dir);
  float lit = max(dot(n, u_sun_dir), 0.0) * step(0.0, ndl);
  // Light through the blade: sunlight from behind the face, tinted by the chlorophyll (the
  // albedo again), less through the veins (tn.a). It has mostly crossed other leaves
  // already and is scattered, so the shadow map (which sees opaque cards) dims it only partly.
  vec3 through = u_translucency * tn.a * max(-ndl, 0.0) * (albedo * 1.6 + vec3(0.02, 0.03, 0.0));
  float ao = 0.15 + 0.85 * v_sky;  // sky light reaching into the crown (CrownLight)
  vec3 view = normalize(u_eye - v_world);
  vec3 c = albedo * (u_sun_color * lit * vis + sky_light(n) * ao) + u_sun_color * through * mix(0.3, 1.0, vis) * ao;
  c += u_sun_color * (u_specular * highlight(n, u_sun_dir, view, 24.0) * vis * step(0.0, ndl));
  o_color = vec4(apply_fog(c, v_world), clamp(a, 0.0, 1.0));
}
)";

inline constexpr const char* kLeafDepthFragment = R"(
in vec2 v_uv;
flat in vec2 v_fade;
uniform sampler2D u_leaf;
void main() {
  if (dithered_out(v_fade)) discard;
  if (texture(u_leaf, v_uv).a < 0.5) discard;
}
)";

inline constexpr const char* kDepthFragment = R"(
flat in vec2 v_fade;
void main() {
  if (dithered_out(v_fade)) discard;
}
)";

// Impostors: a card of kImpostorRows rows facing the viewer about the tree's vertical axis; row
// k sits at the rest height u_row_z[k] and is carried by the skinning matrix of the trunk
// segment at that height (one matrix per row, per tree), so the card bends and travels with
// the trunk's sway. The atlas holds a ring of u_views horizontal views of the species.
inline constexpr const char* kImpostorVertex = R"(
layout(location = 0) in vec2 a_corner;       // x: -1 left .. 1 right across the card; y: row 0 .. rows
layout(location = 6) in int a_frame_offset;  // per tree: rows + 1 matrices
layout(location = 9) in vec2 a_fade;
uniform mat4 u_view_proj;
uniform float u_row_z[17];
uniform int u_rows;
uniform float u_half_width;
uniform int u_views;
uniform vec3 u_view_eye;  // what the card faces: the camera, or the sun in the shadow pass
out vec2 v_uv;
out vec3 v_world;
out vec3 v_fwd;
out mat3 v_rot;
flat out float v_view;
flat out vec2 v_fade;
void main() {
  v_fade = a_fade;
  int row = int(a_corner.y + 0.5);
  mat4 m0 = frame_matrix(a_frame_offset);
  mat4 m = frame_matrix(a_frame_offset + row);
  // The viewer seen from the trunk's base decides, for the whole card, its facing and the view.
  vec3 e = inverse(mat3(m0)) * (u_view_eye - m0[3].xyz);
  vec2 d = dot(e.xy, e.xy) > 1e-10 ? normalize(e.xy) : vec2(1.0, 0.0);
  v_view = atan(d.y, d.x) / 6.2831853 * float(u_views);
  vec3 right = vec3(-d.y, d.x, 0.0);
  float z = u_row_z[row];
  vec4 world = m * vec4(vec3(0.0, 0.0, z) + right * (a_corner.x * u_half_width), 1.0);
  v_rot = mat3(m);
  v_fwd = mat3(m) * vec3(-d, 0.0);
  v_uv = vec2(a_corner.x * 0.5 + 0.5, (z - u_row_z[0]) / max(u_row_z[u_rows] - u_row_z[0], 1e-6));
  v_world = world.xyz;
  gl_Position = u_view_proj * world;
}
)";

// The atlas cells of the two views either side of the viewer's azimuth, and the weight of the
// second. Shared by the colour and the shadow impostor shaders.
inline constexpr const char* kImpostorSample = R"(
in vec2 v_uv;
in vec3 v_world;
in vec3 v_fwd;
in mat3 v_rot;
flat in float v_view;
flat in vec2 v_fade;
uniform sampler2D u_imp_color;   // albedo, coverage
uniform sampler2D u_imp_normal;  // normal (tree frame) * 0.5 + 0.5, crown sky visibility
uniform sampler2D u_imp_depth;   // depth across the tree (0.5 = its axis), leafness
uniform int u_views;
float impostor_cells(out vec2 uv0, out vec2 uv1) {
  float n = float(u_views);
  float f = v_view - floor(v_view / n) * n;
  float i = floor(f);
  float j = i + 1.0 >= n ? 0.0 : i + 1.0;
  vec2 c = vec2(clamp(v_uv.x, 0.002, 0.998), clamp(v_uv.y, 0.002, 0.998));
  uv0 = vec2((i + c.x) / n, c.y);
  uv1 = vec2((j + c.x) / n, c.y);
  return f - i;
}
// Coverage of the two views blended by angle; colours weighted by their coverage.
float impostor_alpha(vec2 uv0, vec2 uv1, float w) {
  return mix(texture(u_imp_color, uv0).a, texture(u_imp_color, uv1).a, w);
}
vec4 impostor_blend(sampler2D t, vec2 uv0, vec2 uv1, float w, float a0, float a1) {
  float k0 = (1.0 - w) * a0, k1 = w * a1;
  return (texture(t, uv0) * k0 + texture(t, uv1) * k1) / max(k0 + k1, 1e-4);
}
)";

inline constexpr const char* kImpostorFragment = R"(
uniform mat4 u_view_proj;
uniform mat4 u_light_view_proj;
uniform float u_normal_offset;
uniform float u_half_width;
uniform float u_translucency;
uniform float u_specular;
out vec4 o_color;
void main() {
  if (dithered_out(v_fade)) discard;
  vec2 uv0, uv1;
  float w = impostor_cells(uv0, uv1);
  vec4 c0 = texture(u_imp_color, uv0), c1 = texture(u_imp_color, uv1);
  float a = alpha_test(mix(c0.a, c1.a, w));
  vec4 c = impostor_blend(u_imp_color, uv0, uv1, w, c0.a, c1.a);
  vec4 nt = impostor_blend(u_imp_normal, uv0, uv1, w, c0.a, c1.a);
  vec4 dt = impostor_blend(u_imp_depth, uv0, uv1, w, c0.a, c1.a);
  vec3 n = normalize(v_rot * (nt.xyz * 2.0 - 1.0));
  float leafy = dt.g;
  // The baked depth puts the pixel where the tree's surface is, not on the card: for the
  // shadow lookup, the haze and the depth buffer.
  vec3 p = v_world + normalize(v_fwd) * ((dt.r * 2.0 - 1.0) * u_half_width);
  vec3 albedo = c.rgb;
  // The card cannot shadow its own crown's inside in the shadow map as the leaves do: the
  // baked sky visibility stands in for the sun lost inside the crown.
  float vis = sun_visibility(u_light_view_proj * vec4(p + n * u_normal_offset, 1.0)) * mix(1.0, smoothstep(0.05, 0.75, nt.a), leafy);
  float ndl = dot(n, u_sun_dir);
  float ao = mix(0.25 + 0.75 * nt.a, 0.15 + 0.85 * nt.a, leafy);
  vec3 view = normalize(u_eye - p);
  vec3 through = leafy * u_translucency * 0.6 * max(-ndl, 0.0) * (albedo * 1.6 + vec3(0.02, 0.03, 0.0));
  vec3 col = albedo * (u_sun_color * max(ndl, 0.0) * vis + sky_light(n) * ao) + u_sun_color * through * mix(0.3, 1.0, vis) * ao;
  col += u_sun_color * (mix(0.2, 1.0, leafy) * u_specular * highlight(n, u_sun_dir, view, 24.0) * vis);
  o_color = vec4(apply_fog(col, p), clamp(a, 0.0, 1.0));
  vec4 clip = u_view_proj * vec4(p, 1.0);
  gl_FragDepth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
}
)";

inline constexpr const char* kImpostorDepthFragment = R"(
void main() {
  if (dithered_out(v_fade)) discard;
  vec2 uv0, uv1;
  float w = impostor_cells(uv0, uv1);
  if (impostor_alpha(uv0, uv1, w) < 0.5) discard;
}
)";

inline constexpr const char* kGroundVertex = R"(
layout(location = 0) in vec3 a_pos;
uniform mat4 u_view_proj;
uniform mat4 u_light_view_proj;
out vec3 v_world;
out vec4 v_light_pos;
void main() {
  v_world = a_pos;
  v_light_pos = u_light_view_proj * vec4(a_pos + vec3(0.0, 0.0, 0.01), 1.0);
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

inline constexpr const char* kGroundFragment = R"(
in vec3 v_world;
in vec4 v_light_pos;
out vec4 o_color;
float hash(vec2 p) { return fract(sin(dot(p, vec2(127.1, 311.7))) * 43758.5453); }
float vnoise(vec2 p) {
  vec2 i = floor(p), f = fract(p);
  f = f * f * (3.0 - 2.0 * f);
  return mix(mix(hash(i), hash(i + vec2(1, 0)), f.x), mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), f.x), f.y);
}
void main() {
  // Grass: patches at two scales, so the ground reads as ground at any distance.
  float n = 0.6 * vnoise(v_world.xy * 0.35) + 0.4 * vnoise(v_world.xy * 2.3);
  vec3 albedo = u_ground_color * (0.75 + 0.5 * n);
  float vis = sun_visibility(v_light_pos);
  vec3 c = albedo * (u_sun_color * max(u_sun_dir.z, 0.0) * vis + sky_light(vec3(0.0, 0.0, 1.0)));
  o_color = vec4(apply_fog(c, v_world), 1.0);
}
)";

inline constexpr const char* kSkyVertex = R"(
out vec2 v_ndc;
void main() {
  // One triangle covering the screen.
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
  v_ndc = p;
  gl_Position = vec4(p, 1.0, 1.0);
}
)";

inline constexpr const char* kSkyFragment = R"(
in vec2 v_ndc;
uniform mat4 u_inv_view_proj;
out vec4 o_color;
void main() {
  vec4 far = u_inv_view_proj * vec4(v_ndc, 1.0, 1.0);
  vec4 near = u_inv_view_proj * vec4(v_ndc, -1.0, 1.0);
  vec3 d = normalize(far.xyz / far.w - near.xyz / near.w);
  float up = clamp(d.z, 0.0, 1.0);
  vec3 c = mix(u_sky_horizon, u_sky_zenith, pow(up, 0.6));
  if (d.z < 0.0) c = u_sky_horizon;
  float s = max(dot(d, u_sun_dir), 0.0);
  c += u_sun_color * (pow(s, 800.0) * 2.0 + pow(s, 12.0) * 0.15);  // sun disc and glow
  o_color = vec4(c, 1.0);
}
)";

inline constexpr const char* kLineVertex = R"(
layout(location = 0) in vec3 a_pos;
layout(location = 3) in uint a_segment;
layout(location = 6) in int a_frame_offset;
uniform mat4 u_view_proj;
void main() {
  gl_Position = u_view_proj * (frame_matrix(a_frame_offset + int(a_segment)) * vec4(a_pos, 1.0));
}
)";

inline constexpr const char* kLineFragment = R"(
uniform vec3 u_color;
out vec4 o_color;
void main() { o_color = vec4(u_color, 1.0); }
)";

}  // namespace treesway::render::glsl
