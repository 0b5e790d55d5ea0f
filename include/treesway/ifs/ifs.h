// The tree as an Iterated Function System with condensation (paper section 1; Barnsley,
// "Fractals Everywhere", 1988, ch. III.9 for the condensation set):
//
//     T = C  u  w_1(T)  u ... u  w_n(T),        T_0 = C,   T_k = C u w_1(T_{k-1}) u ... u w_n(T_{k-1})
//
// C is the base branch: the unit cylinder along local +z (height 1, radius 1) that the trunk
// and every branch are images of. Each map w_i(x) = A_i x + b_i works in the *parent's
// normalised frame* (parent base at the origin, parent axis +z, parent length 1): it places a
// copy of the base branch at `attach` along the parent (b_i = (0, 0, attach)), turned by the
// branching angle, the divergence (phyllotaxis) azimuth and the roll (A_i = R_i S_i with S_i =
// diag(radius_scale, radius_scale, length_scale)).
//
// Composition. Composing the affine matrices exactly would shear a child cylinder whenever
// radius_scale != length_scale (a rotated, non-uniformly scaled cylinder mapped through another
// non-uniform scale is an elliptic, slanted one). Trees are made of round branches, so the
// generator composes *branch frames* instead: orientation R_parent * R_i, length
// length_parent * length_scale, radius radius_parent(attach) * radius_scale. The linear part
// A_i is still what the contraction check measures: its largest singular value bounds how
// much any map can stretch, and < 1 means every level is smaller than the one before.
//
// Level-dependent maps. A real spruce has ~25 whorls on its trunk but ~8 pairs of laterals on a
// branch; one map set for every level would make 25^depth branches. Each map group therefore
// names the parent levels it applies to (`levels`): a "controlled" IFS in which the maps applied
// at depth k depend on k. With n_k maps at level k and s_k segments per branch at level k, the
// tree has N_0 = 1, N_{k+1} = N_k * n_k branches and sum_k s_k * N_k segments (with every map at
// every level this is the familiar sum_{k=0..depth} s * n^k).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "treesway/core/error.h"
#include "treesway/core/limits.h"
#include "treesway/core/math.h"
#include "treesway/core/rng.h"

namespace treesway::ifs {

/// w(x) = linear * x + translation.
struct AffineMap {
  Mat3 linear{1.0f};
  Vec3 translation{0.0f};

  Vec3 apply(Vec3 x) const { return linear * x + translation; }
  /// (this o other)(x) = this(other(x)).
  AffineMap compose(const AffineMap& other) const {
    return {linear * other.linear, linear * other.translation + translation};
  }
};

/// Largest singular value of a 3x3 matrix: sqrt of the largest eigenvalue of A^T A, found by
/// cyclic Jacobi rotations in double precision (Golub & Van Loan, "Matrix Computations",
/// 4th ed., section 8.5). Exact to ~1e-12 relative for any input, including shears.
double largest_singular_value(const Mat3& a);
/// The Lipschitz constant of w: d(w(x), w(y)) <= c d(x, y), c = largest singular value of A.
inline double contraction_factor(const AffineMap& w) { return largest_singular_value(w.linear); }

enum class Pattern : uint8_t {
  monopodial,     ///< the parent axis runs through; only laterals (conifers)
  sympodial,      ///< the apex stops; one apical map takes over, alternating sides (zig-zag)
  dichotomous,    ///< pseudo-dichotomous: the apex stops; two opposite apical maps fork
};
const char* pattern_name(Pattern p);

/// A group of lateral maps: `nodes` positions along the parent with `per_node` branches each
/// (1 alternate, 2 opposite, more a whorl), so nodes * per_node maps. attach, angle, length and
/// radius scale are interpolated from the first node ([0]) to the last ([1]) of the group:
/// a conifer's lower whorls carry longer branches than its upper ones.
struct MapGroup {
  std::string name = "lateral";
  int nodes = 1;
  int per_node = 1;
  int level_min = 0, level_max = 255;  ///< parent branch levels this group applies to
  Vec2 attach{0.5f, 0.5f};             ///< 0 parent base .. 1 parent tip
  float attach_variation = 0.0f;       ///< +- (fraction of the parent)
  Vec2 angle_deg{45.0f, 45.0f};        ///< branching angle from the parent axis
  float angle_variation_deg = 0.0f;
  float divergence_deg = 137.5f;       ///< azimuth step between nodes (golden angle = spiral phyllotaxis)
  float divergence_variation_deg = 0.0f;
  float roll_deg = 0.0f;               ///< turn of the child about its own axis
  float roll_variation_deg = 0.0f;
  Vec2 length_scale{0.5f, 0.5f};       ///< child length / parent length
  float length_variation = 0.0f;       ///< +- absolute
  Vec2 radius_scale{0.5f, 0.5f};       ///< child base radius / parent radius at the attach point
  float radius_variation = 0.0f;       ///< +- absolute
  /// Bending of the branches this group makes, deg per metre toward +z (negative: droop),
  /// instead of the per-level TrunkParams::gravitropism when `own_gravitropism`: a willow's
  /// limbs rise while the whips on them hang.
  bool own_gravitropism = false;
  float gravitropism = 0.0f;
  SourceLocation where;                ///< for error messages ("file:line: maps[2]")

  int map_count() const { return nodes * per_node; }
  bool applies(int level) const { return level >= level_min && level <= level_max; }
};

/// The apical map(s) of the sympodial and pseudo-dichotomous patterns, at attach 1.
struct ApexParams {
  float angle_deg = 20.0f;            ///< from the parent axis
  float angle_variation_deg = 5.0f;
  float divergence_deg = 180.0f;      ///< azimuth turn per level (180: zig-zag in a plane; 90: decussate forks)
  float divergence_variation_deg = 10.0f;
  float length_scale = 0.8f;
  float length_variation = 0.05f;
  float radius_scale = 0.8f;
  float radius_variation = 0.0f;
  SourceLocation where;
};

/// The base branch C and how it is turned into a chain of segments. Per-level quantities are
/// given for the trunk ([0]) and the deepest level ([1]) and interpolated linearly between.
struct TrunkParams {
  float length = 10.0f;            ///< m
  float length_variation = 0.0f;   ///< +- fraction of length
  float radius = 0.15f;            ///< base radius, m
  float min_radius = 0.0008f;      ///< floor on any radius, m (keeps twig tubes non-degenerate)
  Vec2 taper{0.7f, 0.7f};          ///< tip radius = base radius * (1 - taper), per level
  /// Stem form, per level: r(t) = R ((1 - taper) + taper (1 - t)^taper_shape) along a branch
  /// (t = 0 base .. 1 tip). 1: a cone (linear taper); ~0.5 to 0.7: the paraboloid-like form of
  /// real stems, fuller above breast height (e.g. Larson 1963, Forest Science Monograph 5;
  /// Kozak 1988 taper equations). Allowed [0.2, 3].
  Vec2 taper_shape{1.0f, 1.0f};
  Vec2 segments{8.0f, 3.0f};       ///< segments per branch, per level (whole numbers)
  Vec2 gravitropism{0.0f, 0.0f};   ///< deg per metre of bending toward +z (negative: droop)
  Vec2 wobble_deg{0.0f, 0.0f};     ///< random bend per segment, deg
  float phototropism = 0.0f;       ///< deg per metre of bending away from the trunk axis (outward)
};

struct IfsParams {
  Pattern pattern = Pattern::monopodial;
  int depth = 3;                   ///< levels of recursion (the paper shows 3)
  TrunkParams trunk;
  ApexParams apex;
  std::vector<MapGroup> maps;
};

/// Number of maps applied to a branch of `level` (laterals + apical maps of the pattern).
int maps_at_level(const IfsParams& p, int level);
/// Segments per branch at `level` (rounded from the interpolated TrunkParams::segments).
int segments_at_level(const IfsParams& p, int level);
/// Branches per level: N_0 = 1, N_{k+1} = N_k * maps_at_level(k). Saturates at SIZE_MAX.
std::vector<size_t> branch_counts(const IfsParams& p);
/// sum_k segments_at_level(k) * N_k, saturating. Known before anything is allocated.
size_t segment_count(const IfsParams& p);

/// Every map's worst-case linear part (value + variation): R * diag(r, r, l).
/// Throws InputError naming the map when its contraction factor is >= 1.
void check_contraction(const IfsParams& p);
/// The IFS factor c = max_i c_i over the worst-case linear parts (paper section 1): every
/// level is at most c times the size of the one before. 0 when there are no maps.
double ifs_factor(const IfsParams& p);
/// Validates ranges of fields set from code (files are validated while parsing).
void validate(const IfsParams& p);

/// One sampled map: the numbers drawn for one child branch.
struct MapInstance {
  float attach = 0.0f;        ///< 0..1 along the parent
  float azimuth_rad = 0.0f;   ///< divergence: rotation about the parent axis
  float angle_rad = 0.0f;     ///< branching angle from the parent axis
  float roll_rad = 0.0f;      ///< rotation about the child's own axis
  float length_scale = 0.5f;
  float radius_scale = 0.5f;
  int group = -1;             ///< index into IfsParams::maps; -1 for an apical map

  /// R = Rz(azimuth) * Rx(angle) * Rz(roll): the child's orientation in the parent frame.
  Quat rotation() const;
  /// The affine map in the parent's normalised frame.
  AffineMap affine() const;
};

/// Samples the children of one branch of `level`: all lateral maps (in declaration order,
/// node by node, the divergence accumulating from a random start azimuth) then the pattern's
/// apical map(s). Draws from `rng` deterministically; `out` is cleared first.
void sample_children(const IfsParams& p, int level, Pcg32& rng, std::vector<MapInstance>& out);

/// Map `index` of the maps_at_level(level) maps of a branch (same order as sample_children),
/// drawn with its random variation; used by the chaos game. `azimuth0` is the spiral's start.
MapInstance sample_map(const IfsParams& p, int level, int index, float azimuth0, Pcg32& rng);

// grow_skeleton (the iteration into a tree's skeleton) is declared in treesway/tree/skeleton.h:
// the tree module is built on this one, not the other way round.

/// Chaos-game point cloud of the attractor (Barnsley 1988, ch. III.8, with condensation):
/// each point is w_{i1} o ... o w_{ik}(c), c a random point of C (on its axis, or on its
/// surface when `surface`), the maps chosen at random among those of each level, k up to
/// `depth` (the tree's depth when 0), k drawn in proportion to the total branch length of
/// level k (so the cloud has the density of the wood). Points are in metres in the trunk's
/// frame, so the cloud overlays the tree (without its curvature: the maps are affine).
/// `level_of_point` (optional) receives k.
struct ChaosOptions {
  size_t points = 100000;
  int depth = 0;
  bool surface = false;
};
std::vector<Vec3> chaos_game(const IfsParams& p, uint64_t seed, const ChaosOptions& options,
                             const Limits& limits = {}, std::vector<uint8_t>* level_of_point = nullptr);

}  // namespace treesway::ifs
