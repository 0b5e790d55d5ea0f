// Reading and validating wind parameters; Beaufort presets.
#include "wind/wind_config.h"

#include <cmath>
#include <limits>

#include "treesway/core/det_math.h"
#include "treesway/core/error.h"

namespace treesway {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Beaufort scale, mean wind speed at 10 m in m/s (WMO, "Manual on Codes", WMO-No. 306, code
// table 1100): force b covers [kBeaufortLo[b], kBeaufortLo[b + 1]); the published ranges
// are given to 0.1 m/s (force 3: 3.4-5.4), so consecutive ranges meet at the next lower bound.
constexpr double kBeaufortLo[14] = {0.0, 0.3, 1.6, 3.4, 5.5, 8.0, 10.8, 13.9, 17.2, 20.8, 24.5, 28.5, 32.7, kInf};

// The ranges every parameter must lie in, shared by validate() and the file reader.
struct Bound {
  double lo, hi;
  bool open_lo;  // lo itself not allowed
};
constexpr Bound kMeanSpeed{0, 100, false}, kDirection{-360, 360, false}, kLacunarity{1.5, 4, false},
    kPersistence{0, 1, true}, kLoop{0, 1e6, true}, kSpeed100{0, 100, false}, kPhase{-2 * 3.14159265358979323846,
                                                                                   2 * 3.14159265358979323846, false},
    kNoiseFreq{0, 100, true}, kIntensity{0, 1, false}, kRatio{0, 2, false}, kGustLength{0.1, 1e4, false},
    kZ0{0, 10, true}, kZref{0, 1000, true}, kWander{0, 180, false}, kWanderPeriod{1, 1e6, false},
    kInterval{1, 1e6, false}, kProbability{0, 1, false}, kStrength{0, 5, false}, kDuration{0, 1e5, false};
constexpr int kMaxOctaves = 12;

void check(double v, const Bound& b, const std::string& key, const std::string& unit, const SourceLocation& where) {
  const std::string u = unit.empty() ? "" : " " + unit;
  // `where` names the key (file:line: wind.key, or the key alone for code), so the message
  // itself only says what is wrong.
  (void)key;
  if (!std::isfinite(v)) throw InputError(where, "must be a finite number");
  if (v < b.lo || v > b.hi || (b.open_lo && v == b.lo)) {
    auto num = [](double x) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", x);
      return std::string(buf);
    };
    throw InputError(where, num(v) + u + " is out of range: allowed " + (b.open_lo ? "(" : "[") +
                                num(b.lo) + ", " + num(b.hi) + "]" + u);
  }
}

// Checks that involve more than one field. `at(key)` says where each came from.
template <class At>
void check_combination(const WindParams& w, At at) {
  if (w.roughness_length >= w.reference_height)
    throw InputError(at("roughness_length"), "roughness_length (" + std::to_string(w.roughness_length) +
                                                 " m) must be below reference_height (" +
                                                 std::to_string(w.reference_height) + " m)");
  if (w.loop_period > 0) {
    // A loop makes each octave periodic with a whole number of lattice cells per period;
    // that number must fit the integer lattice (2^30 cells).
    const double finest = dm::pow(w.lacunarity, w.octaves - 1);
    const double cells = std::max(finest / w.gust_length * w.mean_speed, finest * w.paper_noise_frequency) *
                         w.loop_period;
    if (cells > 1073741824.0)
      throw InputError(at("loop_period"), "loop_period " + std::to_string(w.loop_period) +
                                              " s is too long for the finest noise octave (" +
                                              std::to_string(cells) +
                                              " lattice cells per loop, at most 2^30): shorten it, use fewer "
                                              "octaves or a longer gust_length");
  }
  const double dur = w.gust_rise + w.gust_hold + w.gust_fall;
  if (w.gust_probability > 0 && w.gust_strength > 0) {
    double slot = w.gust_interval;
    if (w.loop_period > 0) slot = w.loop_period / std::max(1.0, std::round(w.loop_period / w.gust_interval));
    if (dur >= slot)
      throw InputError(at("gust_interval"),
                       "gust events do not fit: gust_rise + gust_hold + gust_fall = " + std::to_string(dur) +
                           " s must be shorter than the gust slot of " + std::to_string(slot) +
                           " s (gust_interval" + (w.loop_period > 0 ? ", rounded to whole slots per loop_period)" : ")") +
                           "; set gust_probability = 0 to turn events off");
  }
}

}  // namespace

double WindParams::effective_persistence() const {
  return spectrum == WindSpectrum::Kolmogorov ? dm::pow(lacunarity, -1.0 / 3.0) : persistence;
}

BeaufortRange beaufort_range(int b) {
  if (b < 0 || b > 12)
    throw InputError("Beaufort force " + std::to_string(b) + " is out of range: allowed 0..12");
  return {kBeaufortLo[b], kBeaufortLo[b + 1]};
}

double beaufort_speed(int b) {
  const BeaufortRange r = beaufort_range(b);
  // The middle of the published range (force 12 has no upper bound: 35 m/s, a hurricane).
  if (b == 12) return 35.0;
  return 0.5 * (r.lo + (r.hi - 0.1));
}

void apply_beaufort(WindParams& params, int b) {
  params.mean_speed = beaufort_speed(b);
  params.reference_height = 10.0;
}

int beaufort_force(double speed) {
  for (int b = 12; b >= 0; --b)
    if (speed >= kBeaufortLo[b]) return b;
  return 0;
}

const char* to_string(WindMode m) { return m == WindMode::Paper ? "paper" : "field"; }
const char* to_string(WindSpectrum s) { return s == WindSpectrum::Kolmogorov ? "kolmogorov" : "custom"; }
const char* to_string(WindProfile p) { return p == WindProfile::Log ? "log" : "uniform"; }
const char* to_string(PaperNoise n) { return n == PaperNoise::Value ? "value" : "gradient"; }

void validate(const WindParams& w) {
  auto at = [](const std::string& key) { return SourceLocation{"", 0, key}; };
  check(w.mean_speed, kMeanSpeed, "mean_speed", "m/s", at("mean_speed"));
  check(w.direction_deg, kDirection, "direction_deg", "deg", at("direction_deg"));
  if (w.octaves < 1 || w.octaves > kMaxOctaves)
    throw InputError(at("octaves"), std::to_string(w.octaves) + " is out of range: allowed 1.." +
                                        std::to_string(kMaxOctaves));
  check(w.lacunarity, kLacunarity, "lacunarity", "", at("lacunarity"));
  check(w.persistence, kPersistence, "persistence", "", at("persistence"));
  if (w.loop_period != 0) check(w.loop_period, kLoop, "loop_period", "s", at("loop_period"));
  check(w.paper_amplitude, kSpeed100, "paper_amplitude", "m/s", at("paper_amplitude"));
  check(w.paper_omega, kSpeed100, "paper_omega", "rad/s", at("paper_omega"));
  check(w.paper_phase, kPhase, "paper_phase", "rad", at("paper_phase"));
  check(w.paper_noise_scale, kSpeed100, "paper_noise_scale", "m/s", at("paper_noise_scale"));
  check(w.paper_noise_frequency, kNoiseFreq, "paper_noise_frequency", "Hz", at("paper_noise_frequency"));
  check(w.turbulence_intensity, kIntensity, "turbulence_intensity", "", at("turbulence_intensity"));
  check(w.lateral_ratio, kRatio, "lateral_ratio", "", at("lateral_ratio"));
  check(w.vertical_ratio, kRatio, "vertical_ratio", "", at("vertical_ratio"));
  check(w.gust_length, kGustLength, "gust_length", "m", at("gust_length"));
  check(w.roughness_length, kZ0, "roughness_length", "m", at("roughness_length"));
  check(w.reference_height, kZref, "reference_height", "m", at("reference_height"));
  check(w.wander_deg, kWander, "wander_deg", "deg", at("wander_deg"));
  check(w.wander_period, kWanderPeriod, "wander_period", "s", at("wander_period"));
  check(w.gust_interval, kInterval, "gust_interval", "s", at("gust_interval"));
  check(w.gust_probability, kProbability, "gust_probability", "", at("gust_probability"));
  check(w.gust_strength, kStrength, "gust_strength", "", at("gust_strength"));
  check(w.gust_rise, kDuration, "gust_rise", "s", at("gust_rise"));
  check(w.gust_hold, kDuration, "gust_hold", "s", at("gust_hold"));
  check(w.gust_fall, kDuration, "gust_fall", "s", at("gust_fall"));
  check_combination(w, at);
}

WindParams parse_wind_table(config::Table& t) {
  WindParams w;
  auto num = [&](const char* key, double& field, const Bound& b, const char* unit) {
    if (!t.has(key)) {
      (void)t.number(key, field, -kInf, kInf, unit);  // marks the key as known
      return;
    }
    // Read without bounds first, so that the range message comes from one place (check()).
    const double v = t.number(key, field, -kInf, kInf, unit);
    check(v, b, key, unit, t.where(key));
    field = v;
  };
  if (t.has("beaufort")) {
    if (t.has("mean_speed"))
      throw InputError(t.where("mean_speed"), "give either beaufort or mean_speed, not both");
    apply_beaufort(w, t.integer("beaufort", 0, 0, 12));
  } else {
    (void)t.integer("beaufort", 0, 0, 12);
  }
  const std::string mode = t.choice("mode", to_string(w.mode), {"field", "paper"});
  w.mode = mode == "paper" ? WindMode::Paper : WindMode::Field;
  num("mean_speed", w.mean_speed, kMeanSpeed, "m/s");
  num("direction_deg", w.direction_deg, kDirection, "deg");
  w.octaves = t.integer("octaves", w.octaves, 1, kMaxOctaves);
  num("lacunarity", w.lacunarity, kLacunarity, "");
  const std::string spectrum =
      t.choice("spectrum", t.has("persistence") ? "custom" : "kolmogorov", {"kolmogorov", "custom"});
  w.spectrum = spectrum == "custom" ? WindSpectrum::Custom : WindSpectrum::Kolmogorov;
  if (t.has("persistence") && w.spectrum == WindSpectrum::Kolmogorov)
    throw InputError(t.where("persistence"),
                     "persistence is set by spectrum = \"kolmogorov\" (lacunarity^(-1/3)); use spectrum = "
                     "\"custom\" to give it");
  num("persistence", w.persistence, kPersistence, "");
  if (t.has("loop_period")) {
    num("loop_period", w.loop_period, kLoop, "s");
  } else {
    (void)t.number("loop_period", 0, 0, 0);
  }
  num("paper_amplitude", w.paper_amplitude, kSpeed100, "m/s");
  num("paper_omega", w.paper_omega, kSpeed100, "rad/s");
  num("paper_phase", w.paper_phase, kPhase, "rad");
  num("paper_noise_scale", w.paper_noise_scale, kSpeed100, "m/s");
  num("paper_noise_frequency", w.paper_noise_frequency, kNoiseFreq, "Hz");
  const std::string pn = t.choice("paper_noise", to_string(w.paper_noise), {"gradient", "value"});
  w.paper_noise = pn == "value" ? PaperNoise::Value : PaperNoise::Gradient;
  num("turbulence_intensity", w.turbulence_intensity, kIntensity, "");
  num("lateral_ratio", w.lateral_ratio, kRatio, "");
  num("vertical_ratio", w.vertical_ratio, kRatio, "");
  num("gust_length", w.gust_length, kGustLength, "m");
  const std::string profile = t.choice("profile", to_string(w.profile), {"log", "uniform"});
  w.profile = profile == "uniform" ? WindProfile::Uniform : WindProfile::Log;
  num("roughness_length", w.roughness_length, kZ0, "m");
  num("reference_height", w.reference_height, kZref, "m");
  num("wander_deg", w.wander_deg, kWander, "deg");
  num("wander_period", w.wander_period, kWanderPeriod, "s");
  num("gust_interval", w.gust_interval, kInterval, "s");
  num("gust_probability", w.gust_probability, kProbability, "");
  num("gust_strength", w.gust_strength, kStrength, "");
  num("gust_rise", w.gust_rise, kDuration, "s");
  num("gust_hold", w.gust_hold, kDuration, "s");
  num("gust_fall", w.gust_fall, kDuration, "s");
  t.finish();
  check_combination(w, [&](const std::string& key) { return t.where(key); });
  validate(w);
  return w;
}

WindParams load_wind_file(const std::string& path, size_t max_file_bytes) {
  const toml::table root = config::parse_file(path, max_file_bytes, "wind file");
  const toml::node* node = root.get("wind");
  if (!node) return WindParams{};
  if (!node->is_table()) {
    config::Table top(root, path, "");
    throw InputError(top.where("wind"), "wrong type: expected a table [wind]");
  }
  config::Table t(*node->as_table(), path, "wind");
  return parse_wind_table(t);
}

}  // namespace treesway
