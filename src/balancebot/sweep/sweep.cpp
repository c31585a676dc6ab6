#include "balancebot/sweep/sweep.hpp"
#include "balancebot/core/atomic_file.hpp"

#include "balancebot/core/suggest.hpp"
#include "balancebot/sim/random.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace bb {

namespace {

/// Shortest text that reads back to the same double ("" for NaN).
std::string num(double x) {
  if (std::isnan(x)) return "";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}

double cell_number(const std::string& s) {
  double x = std::nan("");
  if (!parse_double(s, x)) return std::nan("");
  return x;
}

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const auto at = s.find(sep, start);
    out.emplace_back(s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  return out;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Grid values rounded to 12 significant digits, so that grid:0:1:11 gives 0.3, not 0.30000000000000004.
double round12(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", x);
  double y = x;
  parse_double(buf, y);
  return y;
}

std::string shell_quote(const std::string& a) {
  const bool plain = !a.empty() && std::all_of(a.begin(), a.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || std::string_view("_./=:@,+-%").find(c) != std::string_view::npos;
  });
  if (plain) return a;
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

double json_number(const nlohmann::json& s, const std::string& pointer) {
  const nlohmann::json::json_pointer p(pointer);
  if (!s.contains(p)) return std::nan("");
  const auto& v = s[p];
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  if (v.is_number()) return v.get<double>();
  return std::nan("");
}

}  // namespace

// --- distributions and parameters ---------------------------------------------------------------

double Distribution::grid_value(int i) const {
  if (n <= 1) return a;
  return round12(a + (b - a) * static_cast<double>(i) / static_cast<double>(n - 1));
}

Distribution parse_distribution(std::string_view text) {
  const std::string t(text);
  const auto parts = split(text, ':');
  const std::vector<std::string> kinds = {"uniform", "normal", "grid"};
  const std::string& kind = parts[0];
  auto bad = [&](const std::string& why) { return SweepError("distribution '" + field_literal(t) + "': " + why); };
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    throw bad("unknown kind '" + field_literal(kind) + "'" + field_literal(did_you_mean(kind, kinds)) + "; expected uniform:LO:HI, normal:MEAN:SD or grid:LO:HI:N");
  const std::size_t want = kind == "grid" ? 4 : 3;
  if (parts.size() != want)
    throw bad("expected " + std::string(kind == "grid" ? "grid:LO:HI:N" : kind == "normal" ? "normal:MEAN:SD" : "uniform:LO:HI") + ", got " +
              std::to_string(parts.size() - 1) + " numbers");
  Distribution d;
  for (std::size_t i = 1; i < 3; ++i) {
    double x = 0.0;
    if (!parse_double(parts[i], x) || !std::isfinite(x)) throw bad("'" + field_literal(parts[i]) + "' is not a finite number");
    (i == 1 ? d.a : d.b) = x;
  }
  if (kind == "uniform") {
    d.kind = DistributionKind::uniform;
    if (d.a > d.b) throw bad("LO > HI");
  } else if (kind == "normal") {
    d.kind = DistributionKind::normal;
    if (d.b < 0.0) throw bad("SD < 0");
  } else {
    d.kind = DistributionKind::grid;
    if (d.a > d.b) throw bad("LO > HI");
    int n = 0;
    const auto& s = parts[3];
    const auto r = std::from_chars(s.data(), s.data() + s.size(), n);
    if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) throw bad("N '" + field_literal(s) + "' is not an integer");
    if (n < 1 || n > 100000) throw bad("N must be in [1, 100000], got " + field_literal(s));
    if (n > 1 && d.a == d.b) throw bad("LO = HI with N > 1 (the same point N times: use {runs})");
    d.n = n;
  }
  return d;
}

SweepParam parse_sweep_param(const std::string& text, bool config) {
  const std::string opt = config ? "{vary_config}" : "{vary}";
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SweepError(opt + " " + field_literal(text) + ": expected KEY=DIST, e.g. robot.body_mass_kg=uniform:0.9:1.3");
  SweepParam p;
  p.key = text.substr(0, eq);
  p.config = config;
  p.text = text;
  if (p.is_option()) {
    std::vector<std::string> keys(kSweepOptionKeys.begin(), kSweepOptionKeys.end());
    if (std::find(keys.begin(), keys.end(), p.key) == keys.end()) {
      std::string known;
      for (const auto& k : keys) known += (known.empty() ? "" : ", ") + k;
      throw SweepError(opt + " " + field_literal(text) + ": unknown key '" + field_literal(p.key) + "'" + field_literal(did_you_mean(p.key, keys)) +
                       " (a key is a configuration key, section.key such as robot.body_mass_kg, or a scenario option: " + known + ")");
    }
    if (config)
      throw SweepError("{vary_config} " + field_literal(text) + ": '" + field_literal(p.key) + "' is an option of the scenario, not a configuration key: use {vary}");
  }
  try {
    p.dist = parse_distribution(std::string_view(text).substr(eq + 1));
  } catch (const SweepError& e) {
    throw SweepError(opt + " " + field_literal(text) + ": " + e.template_text());
  }
  return p;
}

Shard parse_shard(std::string_view text) {
  const std::string t(text);
  const auto slash = t.find('/');
  Shard s;
  auto int_of = [](const std::string& x, std::int64_t& v) {
    const auto r = std::from_chars(x.data(), x.data() + x.size(), v);
    return !x.empty() && r.ec == std::errc{} && r.ptr == x.data() + x.size();
  };
  if (slash == std::string::npos || !int_of(t.substr(0, slash), s.k) || !int_of(t.substr(slash + 1), s.n))
    throw SweepError("{shard} " + field_literal(t) + ": expected K/N (integers), e.g. 2/8");
  if (s.n < 1 || s.k < 1 || s.k > s.n) throw SweepError("{shard} " + field_literal(t) + ": need 1 <= K <= N");
  return s;
}

// --- the runs ---------------------------------------------------------------------------------------

std::int64_t grid_points(const SweepSpec& spec) {
  std::int64_t g = 1;
  for (const auto& p : spec.params)
    if (p.dist.kind == DistributionKind::grid) g *= p.dist.n;
  return g;
}

std::int64_t total_runs(const SweepSpec& spec) { return grid_points(spec) * spec.runs; }

std::vector<std::int64_t> shard_indices(std::int64_t total, const Shard& shard) {
  std::vector<std::int64_t> out;
  for (std::int64_t i = shard.k - 1; i < total; i += shard.n) out.push_back(i);
  return out;
}

std::uint64_t sweep_run_seed(std::uint64_t base_seed, std::int64_t index) {
  const std::uint64_t h = splitmix64(splitmix64(base_seed) ^ static_cast<std::uint64_t>(index));
  return 1 + (h >> 34) % 2147483647ull;  // [1, 2^31)
}

SweepDraw sweep_draw(const SweepSpec& spec, std::int64_t index) {
  SweepDraw d;
  d.index = index;
  d.seed = sweep_run_seed(spec.base.seed, index);
  // The parameters' own draws: a stream of their own, apart from the run's seed.
  SimRandom rng(splitmix64(d.seed ^ 0x5EED5EEDull));
  std::int64_t cell = index % grid_points(spec);
  for (const auto& p : spec.params) {
    double v = 0.0;
    switch (p.dist.kind) {
      case DistributionKind::uniform: v = p.dist.a + (p.dist.b - p.dist.a) * rng.uniform(); break;
      case DistributionKind::normal: v = p.dist.a + p.dist.b * rng.normal(); break;
      case DistributionKind::grid:
        v = p.dist.grid_value(static_cast<int>(cell % p.dist.n));
        cell /= p.dist.n;
        break;
    }
    d.values.push_back(v);
  }
  return d;
}

ScenarioOptions sweep_run_options(const SweepSpec& spec, const SweepDraw& draw) {
  ScenarioOptions o = spec.base;
  o.seed = draw.seed;
  for (std::size_t i = 0; i < spec.params.size(); ++i) {
    const SweepParam& p = spec.params[i];
    const double v = draw.values[i];
    if (p.is_option()) {
      if (p.key == "initial-tilt") o.initial_tilt_rad = v;
      else if (p.key == "initial-rate") o.initial_rate_radps = v;
      else if (p.key == "impulse") o.impulse_ns = v;
      else if (p.key == "step") o.step = v;
      else if (p.key == "side") o.side_m = v;
      else if (p.key.rfind("fault-", 0) == 0) {
        // KIND@T[:DURATION[:VALUE]]: field 1, 2 or 3 of the text split at '@' and ':'.
        const std::size_t field = p.key == "fault-start" ? 1 : p.key == "fault-duration" ? 2 : 3;
        for (std::string& f : o.faults) {
          const auto at = f.find('@');
          if (at == std::string::npos) continue;  // refused by make_context
          std::vector<std::string> parts = split(std::string_view(f).substr(at + 1), ':');
          if (parts.size() < field) continue;     // check_sweep refuses it
          parts[field - 1] = num(v);
          std::string text = f.substr(0, at + 1);
          for (std::size_t k = 0; k < parts.size(); ++k) {
            if (k) text += ':';
            text += parts[k];
          }
          f = text;
        }
      }
      continue;
    }
    const std::string kv = p.key + "=" + num(v);
    if (p.config) {
      o.sets.push_back(kv);
      if (!o.plant_path.empty()) o.plant_sets.push_back(kv);
    } else {
      o.plant_sets.push_back(kv);
    }
  }
  return o;
}

std::string sim_command(const ScenarioOptions& o) {
  const ScenarioOptions d;
  std::vector<std::string> a = {"balancebot", "sim", "--scenario", o.scenario};
  auto add = [&a](const char* opt, const std::string& v) {
    a.emplace_back(opt);
    a.push_back(v);
  };
  if (!o.config_path.empty()) add("--config", o.config_path);
  if (o.controller) add("--controller", std::string(to_string(*o.controller)));
  add("--seed", std::to_string(o.seed));
  if (o.duration_s) add("--duration", num(*o.duration_s));
  if (o.initial_tilt_rad != d.initial_tilt_rad) add("--initial-tilt", num(o.initial_tilt_rad));
  if (o.initial_rate_radps != d.initial_rate_radps) add("--initial-rate", num(o.initial_rate_radps));
  if (o.step) add("--step", num(*o.step));
  if (o.impulse_ns) add("--impulse", num(*o.impulse_ns));
  if (!o.rc_script.empty()) add("--rc-script", o.rc_script);
  if (o.side_m != d.side_m) add("--side", num(o.side_m));
  if (o.laps != d.laps) add("--laps", std::to_string(o.laps));
  if (o.direction != d.direction) add("--direction", o.direction);
  if (o.duty != d.duty) add("--duty", num(o.duty));
  if (o.turn_duty != d.turn_duty) add("--turn-duty", num(o.turn_duty));
  if (o.after_fall_s != d.after_fall_s) add("--after-fall", num(o.after_fall_s));
  for (const auto& s : o.sets) add("--set", s);
  if (!o.plant_path.empty()) add("--plant", o.plant_path);
  for (const auto& s : o.plant_sets) add("--plant-set", s);
  for (const auto& f : o.faults) add("--fault", f);
  add("--out", o.out_dir);
  std::string cmd;
  for (const auto& x : a) {
    if (!cmd.empty()) cmd += ' ';
    cmd += shell_quote(x);
  }
  return cmd;
}

void check_sweep(const SweepSpec& spec) {
  if (spec.runs < 1) throw SweepError("{runs} must be >= 1, got " + std::to_string(spec.runs));
  if (spec.base.realtime || spec.base.live) throw SweepError("a sweep runs faster than real time (no {realtime}, no {live})");
  std::set<std::string> seen;
  for (const auto& p : spec.params)
    if (!seen.insert(p.key).second) throw SweepError("{vary} " + field_literal(p.text) + ": key " + field_literal(p.key) + " is varied twice");
  if (total_runs(spec) > 100000000) throw SweepError("more than 10^8 runs (" + std::to_string(total_runs(spec)) + ")");
  for (const auto& p : spec.params) {
    if (p.key.rfind("fault-", 0) != 0) continue;
    if (spec.base.faults.empty()) throw SweepError("{vary} " + field_literal(p.text) + ": no {faults} to vary (give {faults} KIND@T[:DURATION[:VALUE]])");
    const std::size_t field = p.key == "fault-start" ? 1 : p.key == "fault-duration" ? 2 : 3;
    for (const auto& f : spec.base.faults) {
      const auto at = f.find('@');
      if (at != std::string::npos && split(std::string_view(f).substr(at + 1), ':').size() < field)
        throw SweepError("{vary} " + field_literal(p.text) + ": {faults} " + field_literal(f) + " has no " + (field == 2 ? "DURATION" : "VALUE") +
                         " to vary (give KIND@T:DURATION" + (field == 3 ? ":VALUE" : "") + ")");
    }
  }
  // A run with every parameter at the middle of its range must be accepted.
  SweepDraw mid = sweep_draw(spec, 0);
  for (std::size_t i = 0; i < spec.params.size(); ++i) {
    const Distribution& d = spec.params[i].dist;
    mid.values[i] = d.kind == DistributionKind::normal ? d.a : 0.5 * (d.a + d.b);
  }
  try {
    (void)make_context(sweep_run_options(spec, mid));
  } catch (const ConfigError& e) {
    // Name the parameter as given ("--vary KEY=DIST"), not the override it became.
    std::vector<ConfigIssue> issues = e.issues();
    for (auto& i : issues)
      for (const auto& p : spec.params)
        if (!p.is_option() && (i.source.rfind("--set " + p.key + "=", 0) == 0 || i.source.rfind("--plant-set " + p.key + "=", 0) == 0))
          i.source = (p.config ? "--vary-config " : "--vary ") + p.text + " (at " + i.source.substr(i.source.find('=') + 1) + ")";
    throw ConfigError(std::move(issues));
  }
  if (!find_scenario(spec.base.scenario)->uses_controller)
    for (const auto& p : spec.params)
      if (p.config) throw SweepError("{vary_config} " + field_literal(p.text) + ": scenario " + field_literal(spec.base.scenario) + " runs no controller; use {vary}");
}

std::vector<SweepMetric> sweep_metrics(std::string_view scenario) {
  std::vector<SweepMetric> m = {{"fell", "/fell"}, {"fall_time_s", "/fall_time_s"}};
  const ScenarioInfo* info = find_scenario(scenario);
  if (info && info->uses_controller) m.push_back({"max_abs_true_theta_rad", "/safety_log/max_abs_true_theta_rad"});
  // Metrics named as their summary key, found under the JSON pointer `at`.
  const auto keys = [&m](const std::string& at, std::initializer_list<const char*> names) {
    for (const char* k : names) m.push_back({k, at + k});
  };
  if (scenario == "balance") {
    keys("/", {"max_displacement_m", "rms_displacement_m"});
  } else if (scenario == "push") {
    keys("/", {"recovered", "max_displacement_m", "return_time_s"});
  } else if (scenario == "tilt-recovery") {
    keys("/", {"recovered", "upright_time_s"});
  } else if (scenario == "square") {
    keys("/square/", {"completed", "follow_time_s"});
    keys("/path/", {"rms_cross_track_m", "max_cross_track_m"});
    m.push_back({"end_error_m", "/end_error/distance_m"});
  } else if (scenario.rfind("step-", 0) == 0) {
    keys("/stepinfo/", {"rise_time_s", "settling_time_s", "overshoot_pct", "steady_state_error"});
  } else if (scenario == "fall") {
    keys("/", {"wheel_travel_m"});
  } else if (scenario == "open-loop" || scenario == "rc") {
    keys("/", {"distance_m"});
  }
  return m;
}

std::string sweep_primary_metric(std::string_view scenario) {
  if (scenario == "balance" || scenario == "push") return "max_displacement_m";
  if (scenario == "square") return "rms_cross_track_m";
  if (scenario.rfind("step-", 0) == 0) return "settling_time_s";
  const ScenarioInfo* info = find_scenario(scenario);
  if (info && info->uses_controller) return "max_abs_true_theta_rad";
  return "fall_time_s";
}

bool sweep_success(const nlohmann::json& s) { return run_verdict(s).pass; }

SweepRun run_sweep_index(const SweepSpec& spec, std::int64_t index) {
  SweepRun r;
  r.draw = sweep_draw(spec, index);
  const auto metrics = sweep_metrics(spec.base.scenario);
  r.metrics.assign(metrics.size(), std::nan(""));
  try {
    const nlohmann::json s = run_scenario(sweep_run_options(spec, r.draw), nullptr);
    for (std::size_t i = 0; i < metrics.size(); ++i) r.metrics[i] = json_number(s, metrics[i].pointer);
    const RunVerdict v = run_verdict(s);
    r.success = v.pass;
    r.failed_targets = v.failed_targets();
  } catch (const std::exception& e) {
    r.error = e.what();
    std::replace(r.error.begin(), r.error.end(), '\n', ' ');
    r.success = false;
  }
  return r;
}

std::vector<SweepRun> run_sweep(const SweepSpec& spec, const std::vector<std::int64_t>& indices, int jobs, SweepProgress* progress) {
  std::vector<SweepRun> out(indices.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= indices.size()) return;
      out[k] = run_sweep_index(spec, indices[k]);
      if (progress) {
        if (!out[k].success) progress->failed.fetch_add(1);
        progress->done.fetch_add(1);
      }
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(indices.size())));
  std::vector<std::thread> threads;
  for (int i = 1; i < n; ++i) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return out;
}

// --- the table -----------------------------------------------------------------------------------

nlohmann::json sweep_meta(const SweepSpec& spec, const Shard& shard) {
  nlohmann::json params = nlohmann::json::array();
  for (const auto& p : spec.params) {
    nlohmann::json j = {{"key", p.key}, {"text", p.text}, {"config", p.config}};
    const Distribution& d = p.dist;
    j["kind"] = d.kind == DistributionKind::grid ? "grid" : d.kind == DistributionKind::normal ? "normal" : "uniform";
    if (d.kind == DistributionKind::grid) {
      nlohmann::json v = nlohmann::json::array();
      for (int i = 0; i < d.n; ++i) v.push_back(d.grid_value(i));
      j["values"] = v;
    }
    params.push_back(j);
  }
  nlohmann::json metrics = nlohmann::json::array();
  for (const auto& m : sweep_metrics(spec.base.scenario)) metrics.push_back(m.name);
  ScenarioOptions base = spec.base;
  base.out_dir = "DIR";
  return {{"scenario", spec.base.scenario},
          {"base_seed", spec.base.seed},
          {"runs_per_point", spec.runs},
          {"grid_points", grid_points(spec)},
          {"total_runs", total_runs(spec)},
          {"params", params},
          {"metrics", metrics},
          {"primary_metric", sweep_primary_metric(spec.base.scenario)},
          {"base_command", sim_command(base)},
          {"shard", std::to_string(shard.k) + "/" + std::to_string(shard.n)}};
}

SweepTable sweep_table(const SweepSpec& spec, const std::vector<SweepRun>& runs) {
  SweepTable t;
  t.header = {"index", "seed"};
  for (const auto& p : spec.params) t.header.push_back(p.key);
  for (const auto& m : sweep_metrics(spec.base.scenario)) t.header.push_back(m.name);
  t.header.insert(t.header.end(), {"success", "failed_targets", "error", "command"});
  std::vector<const SweepRun*> sorted;
  for (const auto& r : runs) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(), [](const SweepRun* a, const SweepRun* b) { return a->draw.index < b->draw.index; });
  for (const SweepRun* r : sorted) {
    std::vector<std::string> row = {std::to_string(r->draw.index), std::to_string(r->draw.seed)};
    for (double v : r->draw.values) row.push_back(num(v));
    for (double v : r->metrics) row.push_back(num(v));
    row.push_back(r->success ? "1" : "0");
    std::string failed;
    for (const auto& k : r->failed_targets) failed += (failed.empty() ? "" : " ") + k;
    row.push_back(failed);
    row.push_back(r->error);
    ScenarioOptions o = sweep_run_options(spec, r->draw);
    o.out_dir = "run-" + std::to_string(r->draw.index);
    row.push_back(sim_command(o));
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string format_sweep_csv(const SweepTable& table) {
  std::string out;
  auto line = [&out](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) out += ',';
      const std::string& c = cells[i];
      if (c.find_first_of(",\"\n\r") == std::string::npos) {
        out += c;
      } else {
        out += '"';
        for (char ch : c) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        out += '"';
      }
    }
    out += '\n';
  };
  line(table.header);
  for (const auto& r : table.rows) line(r);
  return out;
}

SweepTable read_sweep_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  SweepTable t;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  int line_no = 1;
  auto end_row = [&] {
    row.push_back(cell);
    cell.clear();
    if (t.header.empty()) {
      t.header = row;
    } else if (row.size() != t.header.size()) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + std::to_string(row.size()) + " cells, the header has " +
                               std::to_string(t.header.size()));
    } else {
      t.rows.push_back(row);
    }
    row.clear();
    any = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line_no;
        cell += c;
      }
      continue;
    }
    any = true;
    if (c == '"') quoted = true;
    else if (c == ',') {
      row.push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      end_row();
      ++line_no;
    } else if (c != '\r') {
      cell += c;
    }
  }
  if (quoted) throw std::runtime_error(path + ":" + std::to_string(line_no) + ": unterminated quoted cell");
  if (any) end_row();
  if (t.header.size() < 5 || t.header[0] != "index" || t.header.back() != "command")
    throw std::runtime_error(path + ": not a sweep's runs.csv (header index,seed,...,success,error,command)");
  return t;
}

std::pair<nlohmann::json, SweepTable> merge_sweep_dirs(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw SweepError("merge: no directories");
  nlohmann::json meta;
  SweepTable all;
  std::map<std::int64_t, std::size_t> where;  // index -> position in dirs
  std::set<std::string> shards;
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    namespace fs = std::filesystem;
    const std::string meta_path = (fs::path(dirs[d]) / "sweep.json").string();
    const std::string csv_path = (fs::path(dirs[d]) / "runs.csv").string();
    if (!fs::exists(meta_path) || !fs::exists(csv_path))
      throw SweepError("merge: " + field_literal(dirs[d]) + " is not a sweep directory (no sweep.json and runs.csv)");
    nlohmann::json m;
    {
      std::ifstream in(meta_path);
      try {
        m = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        throw SweepError("merge: " + field_literal(meta_path) + ": not valid JSON: " + field_literal(e.what()));
      }
    }
    SweepTable t;
    try {
      t = read_sweep_csv(csv_path);
    } catch (const std::runtime_error& e) {
      throw SweepError("merge: " + field_literal(e.what()));
    }
    const std::string shard = m.value("shard", std::string("1/1"));
    m.erase("shard");
    if (d == 0) {
      meta = m;
      all.header = t.header;
    } else if (m != meta || t.header != all.header) {
      throw SweepError("merge: " + field_literal(dirs[d]) + " is a shard of another sweep than " + field_literal(dirs[0]) + " (sweep.json or the columns differ)");
    }
    if (!shards.insert(shard).second) throw SweepError("merge: shard " + field_literal(shard) + " given twice (" + field_literal(dirs[d]) + ")");
    for (auto& row : t.rows) {
      std::int64_t idx = -1;
      const auto r = std::from_chars(row[0].data(), row[0].data() + row[0].size(), idx);
      if (r.ec != std::errc{} || idx < 0) throw SweepError("merge: " + field_literal(csv_path) + ": bad index '" + field_literal(row[0]) + "'");
      if (where.count(idx)) throw SweepError("merge: run " + field_literal(row[0]) + " is in both " + field_literal(dirs[where[idx]]) + " and " + field_literal(dirs[d]));
      where[idx] = d;
      all.rows.push_back(std::move(row));
    }
  }
  const std::int64_t total = meta.value("total_runs", std::int64_t{0});
  std::int64_t missing = 0, first_missing = -1;
  for (std::int64_t i = 0; i < total; ++i)
    if (!where.count(i)) {
      if (first_missing < 0) first_missing = i;
      ++missing;
    }
  if (missing > 0)
    throw SweepError("merge: " + std::to_string(missing) + " of " + std::to_string(total) + " runs missing (the first: run " +
                     std::to_string(first_missing) + "); give every shard's directory");
  if (static_cast<std::int64_t>(where.size()) != total || (!where.empty() && where.rbegin()->first >= total))
    throw SweepError("merge: run indices beyond the sweep's " + std::to_string(total) + " runs");
  std::sort(all.rows.begin(), all.rows.end(), [](const auto& a, const auto& b) { return std::stoll(a[0]) < std::stoll(b[0]); });
  meta["shard"] = "1/1";
  return {meta, all};
}

// --- summary ---------------------------------------------------------------------------------------

namespace {

/// runs.csv as the summary reads it: columns by name, a row's verdict and
/// missed targets, the primary metric of a row.
struct SummaryView {
  const SweepTable& table;
  std::ptrdiff_t c_success, c_error, c_command, c_targets, c_primary;

  SummaryView(const SweepTable& t, const std::string& primary)
      : table(t), c_success(col("success")), c_error(col("error")), c_command(col("command")), c_targets(col("failed_targets")),
        c_primary(col(primary)) {}
  [[nodiscard]] std::ptrdiff_t col(const std::string& name) const {
    const auto it = std::find(table.header.begin(), table.header.end(), name);
    return it == table.header.end() ? -1 : it - table.header.begin();
  }
  [[nodiscard]] std::size_t size() const { return table.rows.size(); }
  [[nodiscard]] const std::string& cell(std::size_t row, std::ptrdiff_t c) const { return table.rows[row][static_cast<std::size_t>(c)]; }
  [[nodiscard]] bool success(std::size_t row) const { return cell(row, c_success) == "1"; }
  /// The keys of a row's missed targets (none in a table from before the column).
  [[nodiscard]] nlohmann::json missed(std::size_t row) const {
    nlohmann::json keys = nlohmann::json::array();
    if (c_targets >= 0)
      for (auto& k : split(cell(row, c_targets), ' '))
        if (!k.empty()) keys.push_back(k);
    return keys;
  }
  /// The row's primary metric (NaN without one).
  [[nodiscard]] double key(std::size_t row) const { return c_primary < 0 ? std::nan("") : cell_number(cell(row, c_primary)); }
};

/// runs, succeeded, failed, errors, success_rate and how many runs missed each target.
void count_runs(const SummaryView& v, nlohmann::json& s) {
  const std::size_t n = v.size();
  std::int64_t ok = 0, errors = 0;
  nlohmann::json by_target = nlohmann::json::object();
  for (std::size_t i = 0; i < n; ++i) {
    ok += v.success(i);
    errors += !v.cell(i, v.c_error).empty();
    for (const auto& k : v.missed(i)) by_target[k.get<std::string>()] = by_target.value(k.get<std::string>(), std::int64_t{0}) + 1;
  }
  s["runs"] = n;
  s["succeeded"] = ok;
  s["failed"] = static_cast<std::int64_t>(n) - ok;
  s["errors"] = errors;
  s["success_rate"] = n ? static_cast<double>(ok) / static_cast<double>(n) : 0.0;
  s["target_failures"] = by_target;
}

/// Per-metric statistics: n, min, mean, p50, p95, max of the finite values.
nlohmann::json metric_statistics(const SummaryView& v, const nlohmann::json& metrics) {
  nlohmann::json stats = nlohmann::json::object();
  for (const auto& m : metrics) {
    const std::ptrdiff_t c = v.col(m.get<std::string>());
    if (c < 0) continue;
    std::vector<double> xs;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double x = cell_number(v.cell(i, c));
      if (std::isfinite(x)) xs.push_back(x);
    }
    nlohmann::json j = {{"n", xs.size()}};
    if (!xs.empty()) {
      std::sort(xs.begin(), xs.end());
      double sum = 0.0;
      for (double x : xs) sum += x;
      auto q = [&xs](double p) { return xs[static_cast<std::size_t>(std::llround(p * static_cast<double>(xs.size() - 1)))]; };
      j["min"] = xs.front();
      j["mean"] = sum / static_cast<double>(xs.size());
      j["p50"] = q(0.5);
      j["p95"] = q(0.95);
      j["max"] = xs.back();
    }
    stats[m.get<std::string>()] = j;
  }
  return stats;
}

/// The worst runs (the failed ones by index, then by the primary metric,
/// highest first; `worst` of them) and every failed run.
void worst_runs(const SummaryView& v, const nlohmann::json& params, const std::string& primary, int worst, nlohmann::json& s) {
  const std::size_t n = v.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool fa = !v.success(a), fb = !v.success(b);
    if (fa != fb) return fa;
    if (fa) return false;  // failed: by index (stable)
    const double ka = v.key(a), kb = v.key(b);
    if (std::isnan(ka) || std::isnan(kb)) return !std::isnan(ka) && std::isnan(kb);
    return ka > kb;
  });
  nlohmann::json w = nlohmann::json::array(), failed = nlohmann::json::array();
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    const auto& r = v.table.rows[i];
    nlohmann::json j = {{"index", std::stoll(r[0])}, {"seed", r[1]}, {"success", v.success(i)},
                        {"failed_targets", v.missed(i)}, {"error", v.cell(i, v.c_error)},
                        {"command", v.cell(i, v.c_command)}};
    nlohmann::json values = nlohmann::json::object();
    for (const auto& p : params) values[p["key"].get<std::string>()] = v.cell(i, v.col(p["key"].get<std::string>()));
    j["values"] = values;
    if (v.c_primary >= 0) j[primary] = v.cell(i, v.c_primary);
    if (static_cast<int>(k) < worst) w.push_back(j);
    if (!j["success"].get<bool>()) failed.push_back(j);
  }
  s["primary_metric"] = primary;
  s["worst"] = w;
  s["failed_runs"] = failed;
}

/// A map's axis over parameter `p`: its grid values, or 10 bins over the drawn
/// range; each row's bin. True for a grid.
bool map_axis(const SummaryView& v, const nlohmann::json& p, std::vector<double>& centres, std::vector<std::size_t>& bin_of_row) {
  const std::size_t n = v.size();
  const std::ptrdiff_t c = v.col(p["key"].get<std::string>());
  bin_of_row.assign(n, 0);
  if (p.value("kind", std::string()) == "grid") {
    for (const auto& x : p["values"]) centres.push_back(x.get<double>());
    for (std::size_t i = 0; i < n; ++i) {
      const double x = cell_number(v.cell(i, c));
      std::size_t best = 0;
      for (std::size_t k = 1; k < centres.size(); ++k)
        if (std::abs(centres[k] - x) < std::abs(centres[best] - x)) best = k;
      bin_of_row[i] = best;
    }
    return true;
  }
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = cell_number(v.cell(i, c));
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  const int bins = 10;
  if (!(hi > lo)) hi = lo + 1.0;
  for (int k = 0; k < bins; ++k) centres.push_back(lo + (hi - lo) * (k + 0.5) / bins);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = cell_number(v.cell(i, c));
    bin_of_row[i] = static_cast<std::size_t>(std::clamp(static_cast<int>((x - lo) / (hi - lo) * bins), 0, bins - 1));
  }
  return false;
}

/// Success (and the primary metric's mean) over one parameter, or over a pair.
nlohmann::json success_map(const SummaryView& v, const nlohmann::json* px, const nlohmann::json* py, const std::string& primary) {
  const std::size_t n = v.size();
  std::vector<double> xc, yc = {0.0};
  std::vector<std::size_t> xb, yb(n, 0);
  const bool xgrid = map_axis(v, *px, xc, xb);
  bool ygrid = true;
  if (py) {
    yc.clear();
    ygrid = map_axis(v, *py, yc, yb);
  }
  std::vector<std::int64_t> total(xc.size() * yc.size(), 0), good(total.size(), 0);
  std::vector<double> metric_sum(total.size(), 0.0);
  std::vector<std::int64_t> metric_n(total.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t cell = yb[i] * xc.size() + xb[i];
    ++total[cell];
    good[cell] += v.success(i);
    const double m = v.key(i);
    if (std::isfinite(m)) {
      metric_sum[cell] += m;
      ++metric_n[cell];
    }
  }
  nlohmann::json j = {{"x", (*px)["key"]}, {"x_values", xc}, {"x_grid", xgrid}, {"runs", total}, {"succeeded", good}};
  if (py) {
    j["y"] = (*py)["key"];
    j["y_values"] = yc;
    j["y_grid"] = ygrid;
  }
  nlohmann::json mm = nlohmann::json::array();
  for (std::size_t k = 0; k < total.size(); ++k)
    mm.push_back(metric_n[k] ? nlohmann::json(metric_sum[k] / static_cast<double>(metric_n[k])) : nlohmann::json(nullptr));
  j["metric"] = primary;
  j["metric_mean"] = mm;
  const bool roa = py && (((*px)["key"] == "initial-tilt" && (*py)["key"] == "initial-rate") ||
                          ((*px)["key"] == "initial-rate" && (*py)["key"] == "initial-tilt"));
  j["region_of_attraction"] = roa;
  return j;
}

/// The maps: over each pair of parameters; one parameter alone over itself;
/// one grid among drawn parameters over the grid too.
nlohmann::json success_maps(const SummaryView& v, const nlohmann::json& params, const std::string& primary) {
  nlohmann::json maps = nlohmann::json::array();
  std::size_t grids = 0;
  for (const auto& p : params) grids += p.value("kind", std::string()) == "grid";
  for (const auto& p : params)
    if (params.size() == 1 || (grids == 1 && p.value("kind", std::string()) == "grid")) maps.push_back(success_map(v, &p, nullptr, primary));
  for (std::size_t a = 0; a < params.size(); ++a)
    for (std::size_t b = a + 1; b < params.size(); ++b) maps.push_back(success_map(v, &params[a], &params[b], primary));
  return maps;
}

}  // namespace

nlohmann::json sweep_summary(const nlohmann::json& meta, const SweepTable& table, int worst) {
  const std::string primary = meta.value("primary_metric", std::string());
  const SummaryView v(table, primary);
  const auto params = meta.value("params", nlohmann::json::array());
  nlohmann::json s;
  s["scenario"] = meta.value("scenario", std::string());
  count_runs(v, s);
  s["metrics"] = metric_statistics(v, meta.value("metrics", nlohmann::json::array()));
  worst_runs(v, params, primary, worst, s);
  s["maps"] = success_maps(v, params, primary);
  return s;
}

std::string sweep_text(const nlohmann::json& s, int max_failed) {
  std::ostringstream os;
  char pct[32];
  std::snprintf(pct, sizeof pct, "%.1f", 100.0 * s["success_rate"].get<double>());
  os << "sweep " << s["scenario"].get<std::string>() << ": " << s["runs"] << " runs, " << s["succeeded"] << " succeeded (" << pct << " %), "
     << s["failed"] << " failed";
  if (s["errors"].get<std::int64_t>() > 0) os << " (" << s["errors"] << " with an error)";
  os << "\n";
  const auto& failed = s["failed_runs"];
  if (!failed.empty()) {
    os << "failed runs (reproduce with the command):\n";
    int k = 0;
    for (const auto& f : failed) {
      if (k++ == max_failed) {
        os << "  ... and " << failed.size() - static_cast<std::size_t>(max_failed) << " more (runs.csv)\n";
        break;
      }
      os << "  run " << f["index"] << ": " << f["command"].get<std::string>() << "\n";
      if (f.contains("failed_targets") && !f["failed_targets"].empty()) {
        os << "    failed targets:";
        for (const auto& key : f["failed_targets"]) os << " " << key.get<std::string>();
        os << "\n";
      }
      if (!f["error"].get<std::string>().empty()) os << "    error: " << f["error"].get<std::string>() << "\n";
    }
  }
  // Success maps over the grid parameters.
  for (const auto& m : s["maps"]) {
    if (!m["x_grid"].get<bool>() || (m.contains("y") && !m["y_grid"].get<bool>())) continue;
    const auto xs = m["x_values"];
    const bool two = m.contains("y");
    const auto ys = two ? m["y_values"] : nlohmann::json::array({0});
    os << "\nsuccess (succeeded/runs) over " << m["x"].get<std::string>();
    if (two) os << " (columns) and " << m["y"].get<std::string>() << " (rows)";
    os << ":\n\n| " << (two ? m["y"].get<std::string>() + " \\ " + m["x"].get<std::string>() : m["x"].get<std::string>()) << " |";
    for (const auto& x : xs) os << " " << num(x.get<double>()) << " |";
    os << "\n|---|";
    for (std::size_t i = 0; i < xs.size(); ++i) os << "---|";
    os << "\n";
    for (std::size_t yi = 0; yi < ys.size(); ++yi) {
      os << "| " << (two ? num(ys[yi].get<double>()) : std::string("success")) << " |";
      for (std::size_t xi = 0; xi < xs.size(); ++xi) {
        const std::size_t c = yi * xs.size() + xi;
        os << " " << m["succeeded"][c].get<std::int64_t>() << "/" << m["runs"][c].get<std::int64_t>() << " |";
      }
      os << "\n";
    }
  }
  return os.str();
}

void write_sweep_outputs(const std::string& dir, const nlohmann::json& meta, const SweepTable& table) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output directory " + dir + ": " + ec.message());
  write_file_atomically((fs::path(dir) / "runs.csv").string(), format_sweep_csv(table));
  write_file_atomically((fs::path(dir) / "sweep.json").string(), meta.dump(2) + "\n");
  write_file_atomically((fs::path(dir) / "sweep.html").string(), render_sweep_html(meta, table));
}

}  // namespace bb
