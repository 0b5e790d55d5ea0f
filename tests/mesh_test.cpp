// Meshes and the static exporters: validity of bark and leaf meshes, OBJ/MTL/PLY files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "treesway/io/obj.h"
#include "treesway/tree/mesh.h"
#include "treesway/tree/tree_params.h"

using namespace treesway;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("treesway_mesh_test_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Indices in range, unit normals, no degenerate triangles, a valid segment on every vertex.
void expect_valid(const Mesh& m, const Skeleton& sk, const std::string& what) {
  ASSERT_EQ(m.indices.size() % 3, 0u) << what;
  for (const MeshVertex& v : m.vertices) {
    ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-4f) << what;
    ASSERT_LT(v.segment, sk.size()) << what;
    ASSERT_GT(v.weight, 0.0f) << what;
    ASSERT_LE(v.weight, 1.0f) << what;
    if (v.weight < 1.0f) {
      ASSERT_GE(sk.parent[v.segment], 0) << what << ": a shared weight needs a parent";
    }
    ASSERT_TRUE(std::isfinite(v.position.x) && std::isfinite(v.position.y) && std::isfinite(v.position.z));
  }
  size_t outward = 0;
  for (size_t i = 0; i < m.indices.size(); i += 3) {
    const uint32_t a = m.indices[i], b = m.indices[i + 1], c = m.indices[i + 2];
    ASSERT_LT(a, m.vertices.size()) << what;
    ASSERT_LT(b, m.vertices.size()) << what;
    ASSERT_LT(c, m.vertices.size()) << what;
    const Vec3 pa = m.vertices[a].position, pb = m.vertices[b].position, pc = m.vertices[c].position;
    const Vec3 n = glm::cross(pb - pa, pc - pa);
    ASSERT_GT(0.5f * glm::length(n), 1e-9f) << what << ": degenerate triangle " << i / 3;
    if (glm::dot(n, m.vertices[a].normal + m.vertices[b].normal + m.vertices[c].normal) > 0.0f) ++outward;
  }
  // Counter-clockwise seen from outside: the face normal agrees with the vertex normals.
  EXPECT_GE(double(outward), 0.999 * double(m.indices.size() / 3)) << what;
}

}  // namespace

TEST(BarkMesh, ValidForEveryPreset) {
  for (const auto& info : list_presets()) {
    const Tree t = generate_tree(load_preset(info.name), 2);
    const Mesh m = build_bark_mesh(t.skeleton);
    const MeshSizes s = bark_mesh_sizes(t.skeleton);
    EXPECT_EQ(m.vertices.size(), s.vertices) << info.name;
    EXPECT_EQ(m.indices.size(), s.indices) << info.name;
    expect_valid(m, t.skeleton, info.name);
  }
}

TEST(BarkMesh, TubesFollowTheSkeleton) {
  const Tree t = generate_tree(load_preset("maple"), 4);
  const Skeleton& sk = t.skeleton;
  const Mesh m = build_bark_mesh(sk);
  std::vector<int> seen(sk.size(), 0);
  for (const MeshVertex& v : m.vertices) {
    // Every vertex lies on its segment's (or, at a joint, its parent's) surface: its
    // distance to the segment axis is the segment's radius there.
    const size_t s = v.segment;
    const Vec3 rel = v.position - sk.base[s];
    const float along = glm::dot(rel, sk.axis(s));
    const float dist = glm::length(rel - along * sk.axis(s));
    // Joint rings bisect the bend between two segments, so they lean by half the bend angle.
    const float lean = 0.5f * sk.radius_base[s] + 1e-4f;
    ASSERT_GE(along, -lean);
    ASSERT_LE(along, sk.length[s] + lean);
    ASSERT_NEAR(dist, std::max(sk.radius_base[s], sk.radius_tip[s]), 0.5f * sk.radius_base[s] + 1e-3f);
    ++seen[s];
  }
  for (size_t s = 0; s < sk.size(); ++s) ASSERT_GT(seen[s], 0) << "segment without vertices: " << s;
}

TEST(BarkMesh, FewerRadialSegmentsOnTwigsAndJointWeights) {
  const Tree t = generate_tree(load_preset("spruce"), 1);
  BarkMeshOptions o;
  o.radial_segments = 12;
  o.min_radial_segments = 4;
  const Mesh m = build_bark_mesh(t.skeleton, o);
  // Ring 0 of the trunk: 12 + 1 seam vertices around it, the first vertex at u = 0 and the
  // last at u = 1 on the same spot.
  EXPECT_EQ(m.vertices[0].uv.x, 0.0f);
  EXPECT_EQ(m.vertices[12].uv.x, 1.0f);
  EXPECT_LT(glm::length(m.vertices[0].position - m.vertices[12].position), 1e-5f);
  // The last vertices belong to a twig: 4 + 1 around.
  const size_t n = m.vertices.size();
  EXPECT_EQ(m.vertices[n - 1].uv.x, 1.0f);
  EXPECT_EQ(m.vertices[n - 5].uv.x, 0.0f);
  size_t half = 0, full = 0;
  for (const MeshVertex& v : m.vertices) (v.weight == 0.5f ? half : full) += 1;
  EXPECT_GT(half, 0u);
  EXPECT_GT(full, half);  // mid and tip rings outnumber joint rings
  BarkMeshOptions bad;
  bad.radial_segments = 2;
  EXPECT_THROW((void)bark_mesh_sizes(t.skeleton, bad), InputError);
}

TEST(LeafModel, QuadAndCrossedQuads) {
  const Mesh q = build_leaf_model(0.5f, false), x = build_leaf_model(0.5f, true);
  EXPECT_EQ(q.vertices.size(), 4u);
  EXPECT_EQ(q.triangle_count(), 2u);
  EXPECT_EQ(x.vertices.size(), 8u);
  EXPECT_EQ(x.triangle_count(), 4u);
  float ymax = 0.0f, xmax = 0.0f;
  for (const MeshVertex& v : x.vertices) {
    EXPECT_GE(v.uv.x, 0.0f);
    EXPECT_LE(v.uv.x, 1.0f);
    EXPECT_GE(v.uv.y, 0.0f);
    EXPECT_LE(v.uv.y, 1.0f);
    EXPECT_EQ(v.segment, 0u);
    EXPECT_EQ(v.weight, 1.0f);
    ymax = std::max(ymax, v.position.y);
    xmax = std::max(xmax, v.position.x);
  }
  EXPECT_FLOAT_EQ(ymax, 1.0f);  // blade length 1 along +y
  EXPECT_FLOAT_EQ(xmax, 0.25f); // width = aspect
  // The single quad faces +z, wound counter-clockwise.
  const Vec3 n = glm::cross(q.vertices[q.indices[1]].position - q.vertices[q.indices[0]].position,
                            q.vertices[q.indices[2]].position - q.vertices[q.indices[0]].position);
  EXPECT_GT(n.z, 0.0f);
}

TEST(LeafMesh, EveryLeafIsTheModelOnItsSegment) {
  const TreeParams p = load_preset("birch");
  const Tree t = generate_tree(p, 3);
  const Mesh model = build_leaf_model(p.leaves.aspect, false);
  std::vector<uint32_t> leaf_of;
  const Mesh m = build_leaf_mesh(t, model, &leaf_of);
  ASSERT_EQ(m.vertices.size(), t.leaves.count() * 4);
  ASSERT_EQ(leaf_of.size(), m.vertices.size());
  expect_valid(m, t.skeleton, "birch leaves");
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    const uint32_t leaf = leaf_of[v];
    ASSERT_EQ(leaf, v / 4);
    ASSERT_EQ(m.vertices[v].segment, uint32_t(t.leaves.segment[leaf]));
    ASSERT_EQ(m.vertices[v].weight, 1.0f);
  }
  // Blade length in the mesh is the leaf's size (the model is scaled per leaf).
  for (size_t i = 0; i < t.leaves.count(); i += 97) {
    const Vec3 stalk = 0.5f * (m.vertices[4 * i].position + m.vertices[4 * i + 1].position);
    const Vec3 tip = 0.5f * (m.vertices[4 * i + 2].position + m.vertices[4 * i + 3].position);
    EXPECT_NEAR(glm::length(tip - stalk), t.leaves.size[i], 1e-4f);
  }
}

TEST(ObjExport, WritesObjMtlAndTexturesThatAgree) {
  TempDir dir;
  const TreeParams p = load_preset("pine");
  const Tree t = generate_tree(p, 1);
  const Mesh bark = build_bark_mesh(t.skeleton);
  const Mesh leaves = build_leaf_mesh(t, build_leaf_model(p.leaves.aspect, p.leaves.crossed));
  ObjMaterials mat;
  mat.leaf_texture_png = std::string("\x89PNG fake", 9);
  const ObjFiles f = write_obj(dir.path / "pine.obj", bark, &leaves, mat);
  EXPECT_EQ(f.vertices, bark.vertices.size() + leaves.vertices.size());
  EXPECT_EQ(f.paths.size(), 3u);  // obj, mtl, leaf png (no bark texture given)
  const std::string obj = read(dir.path / "pine.obj"), mtl = read(dir.path / "pine.mtl");
  EXPECT_EQ(read(dir.path / "pine_leaf.png"), mat.leaf_texture_png);
  EXPECT_NE(obj.find("mtllib pine.mtl"), std::string::npos);
  EXPECT_NE(mtl.find("newmtl bark"), std::string::npos);
  EXPECT_NE(mtl.find("newmtl leaf"), std::string::npos);
  EXPECT_NE(mtl.find("map_Kd pine_leaf.png"), std::string::npos);
  size_t v = 0, vt = 0, vn = 0, faces = 0, max_index = 0;
  std::istringstream lines(obj);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("v ", 0) == 0) ++v;
    else if (line.rfind("vt ", 0) == 0) ++vt;
    else if (line.rfind("vn ", 0) == 0) ++vn;
    else if (line.rfind("f ", 0) == 0) {
      ++faces;
      std::istringstream ls(line.substr(2));
      std::string corner;
      while (ls >> corner) max_index = std::max(max_index, size_t(std::stoull(corner)));
    }
  }
  EXPECT_EQ(v, f.vertices);
  EXPECT_EQ(vt, f.vertices);
  EXPECT_EQ(vn, f.vertices);
  EXPECT_EQ(faces, f.triangles);
  EXPECT_EQ(max_index, f.vertices);  // 1-based, and the last vertex is used
  for (const auto& e : fs::directory_iterator(dir.path))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left behind";
}

// +y up by default (as OBJ readers and glTF take it): the tree stands along +y; ObjUp::Z
// keeps the tree's own +z-up frame. The same vertex in both files: (x, y, z) -> (x, z, -y).
TEST(ObjExport, YUpByDefaultZUpOnRequest) {
  TempDir dir;
  const Tree t = generate_tree(load_preset("birch"), 1);
  const Mesh bark = build_bark_mesh(t.skeleton);
  (void)write_obj(dir.path / "y.obj", bark, nullptr, {});
  (void)write_obj(dir.path / "z.obj", bark, nullptr, {}, ObjUp::Z);
  auto vertices = [](const std::string& text) {
    std::vector<Vec3> out;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line))
      if (line.rfind("v ", 0) == 0) {
        std::istringstream ls(line.substr(2));
        Vec3 v;
        ls >> v.x >> v.y >> v.z;
        out.push_back(v);
      }
    return out;
  };
  const std::string ytext = read(dir.path / "y.obj"), ztext = read(dir.path / "z.obj");
  EXPECT_NE(ytext.find("+y up"), std::string::npos);
  EXPECT_NE(ztext.find("+z up"), std::string::npos);
  const auto vy = vertices(ytext), vz = vertices(ztext);
  ASSERT_EQ(vy.size(), bark.vertices.size());
  ASSERT_EQ(vz.size(), vy.size());
  float top_y = -1e9f, top_z = -1e9f;
  for (size_t i = 0; i < vy.size(); ++i) {
    EXPECT_NEAR(vy[i].x, vz[i].x, 1e-5f);
    EXPECT_NEAR(vy[i].y, vz[i].z, 1e-5f);
    EXPECT_NEAR(vy[i].z, -vz[i].y, 1e-5f);
    top_y = std::max(top_y, vy[i].y), top_z = std::max(top_z, vz[i].z);
  }
  EXPECT_GT(top_y, 2.0f);  // the tree is metres tall along +y
  EXPECT_FLOAT_EQ(top_y, top_z);
}

TEST(ObjExport, UnwritablePathLeavesNothing) {
  const Tree t = generate_tree(load_preset("birch"), 1);
  const Mesh bark = build_bark_mesh(t.skeleton);
  EXPECT_THROW((void)write_obj("/nonexistent/dir/tree.obj", bark, nullptr, {}), RuntimeError);
  EXPECT_FALSE(fs::exists("/nonexistent/dir/tree.obj"));
}

TEST(PlyExport, HeaderAndBinaryBody) {
  TempDir dir;
  const std::vector<Vec3> pts = {{0.0f, 0.0f, 0.0f}, {1.0f, 2.0f, 3.0f}, {-1.5f, 0.25f, 9.0f}};
  const std::vector<uint8_t> level = {0, 1, 2};
  write_ply_points(dir.path / "a.ply", pts, &level);
  const std::string s = read(dir.path / "a.ply");
  const size_t end = s.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(s.find("element vertex 3"), std::string::npos);
  EXPECT_NE(s.find("format binary_little_endian 1.0"), std::string::npos);
  const size_t body = end + std::strlen("end_header\n");
  ASSERT_EQ(s.size() - body, 3u * 16u);
  Vec3 p;
  std::memcpy(&p, s.data() + body + 32, 12);
  EXPECT_EQ(p, pts[2]);
  EXPECT_EQ(uint8_t(s[body + 32 + 12]), 2);
  write_ply_points(dir.path / "b.ply", pts);
  const std::string b = read(dir.path / "b.ply");
  EXPECT_EQ(b.size() - (b.find("end_header\n") + 11), 36u);
  EXPECT_THROW(write_ply_points("/nonexistent/x.ply", pts), RuntimeError);
}
