// The parameter tables in docs/ are generated from the tables in the code (one table per
// parameter struct: key, member, unit, default, range, meaning) and must match them. When a
// parameter changes, regenerate: TREESWAY_UPDATE_DOCS=1 build/tests/params_docs_test.
// And the table drives both ways in: a value out of range is rejected from a file and from
// code alike, with the same key.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "ifs/ifs_param_table.h"
#include "sim/sim_param_table.h"
#include "tree/tree_param_table.h"
#include "wind/wind_param_table.h"
#include "treesway/core/error.h"
#include "treesway/io/scene_file.h"
#include "treesway/sim/scene.h"

using namespace treesway;

namespace {

const char* kEnd = "<!-- end of generated table -->\n";

std::string begin_marker(const std::string& source) {
  return "<!-- generated from " + source + " by tests/params_docs_test.cpp; do not edit -->\n";
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `source` names the table in the begin marker ("src/sim/sim_param_table.cpp", or with the
// section for a doc that holds several tables of one source).
void expect_generated(const std::string& doc, const std::string& table,
                      const std::string& source = "src/sim/sim_param_table.cpp") {
  const std::string path = std::string(TREESWAY_SOURCE_DIR) + "/" + doc;
  std::string text = read(path);
  const std::string begin = begin_marker(source);
  const size_t b = text.find(begin);
  ASSERT_NE(b, std::string::npos) << path << " lacks the marker " << begin;
  const size_t e = text.find(kEnd, b);
  ASSERT_NE(e, std::string::npos) << path << " lacks the marker " << kEnd;
  const size_t from = b + begin.size();
  if (const char* u = std::getenv("TREESWAY_UPDATE_DOCS"); u && std::string(u) == "1") {
    text.replace(from, e - from, table);
    std::ofstream(path, std::ios::binary) << text;
    std::printf("rewrote the generated table in %s\n", path.c_str());
    return;
  }
  EXPECT_EQ(text.substr(from, e - from), table)
      << doc << " is out of date with the parameter table; regenerate: TREESWAY_UPDATE_DOCS=1 " << "params_docs_test";
}

TEST(ParamsDocs, SimTableInSceneFormatIsGenerated) { expect_generated("docs/scene-format.md", sim::sim_params_markdown()); }

TEST(ParamsDocs, WindTablesInWindFormatAreGenerated) {
  expect_generated("docs/wind-format.md", wind_params_markdown(WindSection::both),
                   "src/wind/wind_param_table.cpp (both modes)");
  expect_generated("docs/wind-format.md", wind_params_markdown(WindSection::paper),
                   "src/wind/wind_param_table.cpp (paper mode)");
  expect_generated("docs/wind-format.md", wind_params_markdown(WindSection::field),
                   "src/wind/wind_param_table.cpp (field mode)");
}

// Every numeric [wind] row: a value above its range is rejected from a scene file, from code
// and (where the row has a flag) from `treesway wind`'s flag alike, each naming the key.
TEST(ParamsTable, WindValuesOutOfRangeFailFromFilesAndFromCodeAlike) {
  const std::string dir = ::testing::TempDir();
  int checked = 0;
  for (const WindParamInfo& r : wind_param_table()) {
    if (!is_number(r)) continue;
    const double bad = r.hi + 1.0;
    WindParams p;
    if (auto m = std::get_if<double WindParams::*>(&r.member)) p.**m = bad;
    if (auto i = std::get_if<int WindParams::*>(&r.member)) p.**i = int(bad);
    try {
      validate(p);
      ADD_FAILURE() << r.key << " = " << bad << " accepted from code";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().key, r.key) << e.what();
    }
    const std::string file = dir + "/wind_table_" + r.key + ".toml";
    const bool is_int = std::holds_alternative<int WindParams::*>(r.member);
    std::ofstream(file) << "[wind]\n"
                        << (std::string(r.key) == "persistence" ? "spectrum = \"custom\"\n" : "") << r.key << " = "
                        << (is_int ? std::to_string(int(bad)) : std::to_string(bad)) << "\n[[tree]]\npreset = \"birch\"\n";
    try {
      (void)load_scene_file(file);
      ADD_FAILURE() << r.key << " = " << bad << " accepted from a file";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("wind.") + r.key), std::string::npos) << e.what();
    }
    {  // and just below the lower bound (at it, for an open one)
      WindParams q;
      const double low = r.open_lo ? r.lo : r.lo - 1.0;
      if (auto m = std::get_if<double WindParams::*>(&r.member)) q.**m = low;
      if (auto i = std::get_if<int WindParams::*>(&r.member)) q.**i = int(low);
      if (!(r.zero_is_off && low == 0.0)) EXPECT_THROW(validate(q), InputError) << r.key << " = " << low;
    }
    ++checked;
  }
  EXPECT_GE(checked, 20);
  // Every flag is a distinct name.
  std::set<std::string> flags;
  for (const WindParamInfo& r : wind_param_table())
    if (*r.flag) EXPECT_TRUE(flags.insert(r.flag).second) << r.flag;
}

// Every row: its upper bound + something is rejected from a scene file and from code, and
// both errors name the key.
TEST(ParamsTable, SimValuesOutOfRangeFailFromFilesAndFromCodeAlike) {
  const std::string dir = ::testing::TempDir();
  int checked = 0;
  for (const sim::SimParamInfo& r : sim::sim_param_table()) {
    if (std::holds_alternative<bool SimParams::*>(r.member)) continue;
    const double bad = r.hi + 1.0;
    SimParams p;
    if (auto m = std::get_if<double SimParams::*>(&r.member)) p.**m = bad;
    if (auto i = std::get_if<int SimParams::*>(&r.member)) p.**i = int(bad);
    try {
      validate_sim_params(p);
      ADD_FAILURE() << r.key << " = " << bad << " accepted from code";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("sim.") + r.key), std::string::npos) << e.what();
    }
    const std::string file = dir + "/params_table_" + r.key + ".toml";
    std::ofstream(file) << "[sim]\n" << r.key << " = " << (std::holds_alternative<int SimParams::*>(r.member) ? std::to_string(int(bad)) : std::to_string(bad)) << "\n[[tree]]\npreset = \"birch\"\n";
    try {
      (void)load_scene_file(file);
      ADD_FAILURE() << r.key << " = " << bad << " accepted from a file";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(r.key), std::string::npos) << e.what();
    }
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

}  // namespace

namespace {
// One tree-file section's rows: each value above its range is rejected from a file and from
// code (validate(TreeParams)) alike, both naming the key.
template <class S, class Set>
int check_tree_rows(const std::vector<config::ParamRow<S>>& rows, const std::string& section, bool array, Set set) {
  int checked = 0;
  for (const config::ParamRow<S>& r : rows) {
    if (std::holds_alternative<bool S::*>(r.member)) continue;
    const double bad = r.hi + 1.0;
    const bool is_vec3 = std::holds_alternative<Vec3 S::*>(r.member);
    const bool is_int = std::holds_alternative<int S::*>(r.member) || r.whole;
    const std::string value = is_vec3 ? "[" + std::to_string(bad) + ", 0, 0]"
                              : is_int ? std::to_string(int(bad))
                                       : std::to_string(bad);
    const std::string text = (array ? "[[" + section + "]]\n" : "[" + section + "]\n") + r.key + " = " + value + "\n";
    try {
      (void)parse_tree_params(text, "rows.toml");
      ADD_FAILURE() << section << "." << r.key << " = " << value << " accepted from a file";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(r.key), std::string::npos) << e.what();
    }
    TreeParams p = load_preset("birch");
    S& s = set(p);
    if (auto m = std::get_if<float S::*>(&r.member)) s.**m = float(bad);
    if (auto d = std::get_if<double S::*>(&r.member)) s.**d = bad;
    if (auto i = std::get_if<int S::*>(&r.member)) s.**i = int(bad);
    if (auto v = std::get_if<Vec2 S::*>(&r.member)) (s.**v)[1] = float(bad);
    if (auto v = std::get_if<Vec3 S::*>(&r.member)) (s.**v)[0] = float(bad);
    try {
      validate(p);
      ADD_FAILURE() << section << "." << r.key << " = " << bad << " accepted from code";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(r.key), std::string::npos) << e.what();
    }
    ++checked;
  }
  return checked;
}
}  // namespace

TEST(ParamsTable, TreeValuesOutOfRangeFailFromFilesAndFromCodeAlike) {
  int n = 0;
  n += check_tree_rows(ifs::trunk_rows(), "trunk", false, [](TreeParams& p) -> ifs::TrunkParams& { return p.ifs.trunk; });
  n += check_tree_rows(ifs::apex_rows(), "apex", false, [](TreeParams& p) -> ifs::ApexParams& { return p.ifs.apex; });
  n += check_tree_rows(ifs::map_rows(), "maps", true, [](TreeParams& p) -> ifs::MapGroup& { return p.ifs.maps.at(0); });
  n += check_tree_rows(leaf_rows(), "leaves", false, [](TreeParams& p) -> LeafParams& { return p.leaves; });
  n += check_tree_rows(shoot_rows(), "shoots", false, [](TreeParams& p) -> ShootParams& { return p.shoots; });
  n += check_tree_rows(wood_rows(), "wood", false, [](TreeParams& p) -> WoodParams& { return p.wood; });
  EXPECT_GE(n, 55);
  // The drift this table removed: wood.density was [1, 5000] from a file, anything above 0
  // from code; leaves.areal_density was never checked from code.
  TreeParams p = load_preset("oak");
  p.wood.density = 0.5;
  EXPECT_THROW(validate(p.wood), InputError);
  p = load_preset("oak");
  p.leaves.areal_density = 9.0f;
  EXPECT_THROW(generate_tree(p, 1), InputError);
  EXPECT_NO_THROW(validate(load_preset("oak")));
}
