#include "balancebot/sweep/tune.hpp"

#include "balancebot/core/text.hpp"
#include "balancebot/sim/random.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace bb {

namespace {

/// A value in a --set (every digit, %.17g) and in a message or a table (%.6g).
std::string num17(double v) { return num_text(v, 17); }
std::string num6(double v) { return num_text(v, 6); }

constexpr const char* kQ = "control.lqr.q";

double nan() { return std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

std::vector<TuneParam> tune_space(ControllerKind kind, const ScenarioOptions& base) {
  const ScenarioContext ctx = make_context(base);
  const Config& c = ctx.config;
  std::vector<TuneParam> s;
  if (kind == ControllerKind::lqr) {
    for (int i = 0; i < 4; ++i) s.push_back({std::string(kQ) + "[" + std::to_string(i) + "]", c.control.lqr.q(i, i)});
    s.push_back({"control.lqr.r", c.control.lqr.r});
    s.push_back({"estimation.phi_dot_cutoff_hz", c.estimation.phi_dot_cutoff_hz});
  } else {
    const PidParams& p = c.control.pid;
    s.push_back({"control.pid.theta.kp", p.theta.kp});
    s.push_back({"control.pid.theta.ki", p.theta.ki});
    s.push_back({"control.pid.theta.kd", p.theta.kd});
    s.push_back({"control.pid.theta.tf_s", p.theta.tf_s});
    s.push_back({"control.pid.phi.kp", p.phi.kp});
    s.push_back({"control.pid.phi.ki", p.phi.ki});
    s.push_back({"control.pid.phi.kd", p.phi.kd});
  }
  for (const auto& t : s)
    if (!(t.value > 0.0) || !std::isfinite(t.value))
      throw SweepError(field_literal(t.key) + " is " + num6(t.value) + " in the configuration; the search needs every tuned value > 0");
  return s;
}

std::vector<std::string> tune_sets(const std::vector<TuneParam>& space, const std::vector<double>& values) {
  std::vector<std::string> sets;
  std::string q;
  for (std::size_t i = 0; i < space.size(); ++i) {
    if (space[i].key.rfind(kQ, 0) == 0) {
      q += (q.empty() ? "[" : ", ") + num17(values[i]);
      continue;
    }
    sets.push_back(space[i].key + "=" + num17(values[i]));
  }
  if (!q.empty()) sets.insert(sets.begin(), std::string(kQ) + "=" + q + "]");
  return sets;
}

bool tune_better(const TuneEval& a, const TuneEval& b) {
  if (!a.error.empty()) return false;
  if (!b.error.empty()) return true;
  if (a.feasible != b.feasible) return a.feasible;
  if (a.succeeded != b.succeeded) return a.succeeded > b.succeeded;
  const double wa = std::isnan(a.worst_metric) ? std::numeric_limits<double>::infinity() : a.worst_metric;
  const double wb = std::isnan(b.worst_metric) ? std::numeric_limits<double>::infinity() : b.worst_metric;
  return wa < wb;
}

SweepSpec tune_sweep_spec(const TuneSpec& spec, const std::vector<TuneParam>& space, const std::vector<double>& values) {
  SweepSpec s;
  s.base = spec.base;
  s.base.controller = spec.controller;
  for (auto& t : tune_sets(space, values)) s.base.sets.push_back(std::move(t));
  s.runs = spec.runs;
  s.params = spec.mismatch;
  return s;
}

TuneEval tune_evaluate(const TuneSpec& spec, const std::vector<TuneParam>& space, const std::vector<double>& values) {
  TuneEval e;
  e.values = values;
  e.worst_metric = nan();
  e.nominal_settling_s = nan();
  const SweepSpec sweep = tune_sweep_spec(spec, space, values);
  // Nominal step first: a candidate the configuration rejects fails here.
  ScenarioOptions nominal = sweep.base;
  nominal.scenario = "step-position";
  nominal.duration_s.reset();
  nominal.given_options.clear();
  try {
    const nlohmann::json s = run_scenario(nominal, nullptr);
    const nlohmann::json& si = s.contains("stepinfo") ? s["stepinfo"] : nlohmann::json();
    const bool ok = !s.value("fell", true) && si.is_object() && si["settling_time_s"].is_number();
    e.nominal_overshoot_pct = si.is_object() && si["overshoot_pct"].is_number() ? si["overshoot_pct"].get<double>() : nan();
    e.nominal_settling_s = ok ? si["settling_time_s"].get<double>() : nan();
    e.feasible = ok && e.nominal_overshoot_pct <= spec.max_overshoot_pct && e.nominal_settling_s <= spec.max_settling_s;
  } catch (const std::exception& ex) {
    e.error = ex.what();
    return e;
  }
  const std::int64_t n = total_runs(sweep);
  std::vector<std::int64_t> idx(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) idx[static_cast<std::size_t>(i)] = i;
  const std::vector<SweepRun> runs = run_sweep(sweep, idx, spec.jobs);
  const auto metrics = sweep_metrics(sweep.base.scenario);
  const std::string primary = sweep_primary_metric(sweep.base.scenario);
  std::size_t pm = 0;
  for (std::size_t i = 0; i < metrics.size(); ++i)
    if (metrics[i].name == primary) pm = i;
  e.runs = n;
  for (const auto& r : runs) {
    if (!r.error.empty() && e.error.empty()) e.error = r.error;
    if (!r.success) continue;
    ++e.succeeded;
    const double m = r.metrics[pm];
    if (std::isfinite(m) && !(m <= e.worst_metric)) e.worst_metric = m;  // NaN start: first finite value wins
  }
  return e;
}

std::vector<SweepParam> default_mismatch(const ScenarioOptions& base) {
  const ScenarioContext ctx = make_context(base);
  const double m = ctx.plant.robot.body_mass_kg, l = ctx.plant.robot.com_height_m;
  return {parse_sweep_param("robot.body_mass_kg=grid:" + num17(0.7 * m) + ":" + num17(1.3 * m) + ":3", false),
          parse_sweep_param("robot.com_height_m=grid:" + num17(0.7 * l) + ":" + num17(1.3 * l) + ":3", false)};
}

TuneResult run_tune(const TuneSpec& spec, const std::function<void(int, const TuneResult&)>& progress) {
  if (spec.iterations < 0 || spec.iterations > 10000) throw SweepError("{iterations} must be in [0, 10000]");
  if (spec.population < 1 || spec.population > 100) throw SweepError("{population} must be in [1, 100]");
  if (!(spec.max_overshoot_pct >= 0.0) || !(spec.max_settling_s > 0.0))
    throw SweepError("{max_overshoot_pct} must be >= 0 and {max_settling_s} > 0");
  {
    SweepSpec check = tune_sweep_spec(spec, {}, {});
    check_sweep(check);
  }
  TuneResult res;
  ScenarioOptions base = spec.base;
  base.controller = spec.controller;
  res.space = tune_space(spec.controller, base);
  std::vector<double> x0;
  for (const auto& p : res.space) x0.push_back(p.value);
  res.before = tune_evaluate(spec, res.space, x0);
  res.best = res.before;
  res.history.push_back(res.before);
  SimRandom rng(spec.seed);
  double sigma = 0.3;
  for (int it = 0; it < spec.iterations; ++it) {
    TuneEval round_best;
    round_best.error = "none";
    for (int k = 0; k < spec.population; ++k) {
      std::vector<double> x = res.best.values;
      for (double& v : x) v *= std::pow(10.0, sigma * rng.normal(1.0));
      TuneEval e = tune_evaluate(spec, res.space, x);
      res.history.push_back(e);
      if (tune_better(e, round_best)) round_best = e;
    }
    if (tune_better(round_best, res.best)) {
      res.best = round_best;
      sigma = std::min(1.0, sigma * 1.5);
    } else {
      sigma = std::max(0.02, sigma * 0.85);
    }
    if (progress) progress(it + 1, res);
  }
  return res;
}

std::string tuned_yaml(const std::vector<TuneParam>& space, const std::vector<double>& values) {
  std::ostringstream y;
  std::string q;
  for (std::size_t i = 0; i < space.size(); ++i)
    if (space[i].key.rfind(kQ, 0) == 0) q += (q.empty() ? "[" : ", ") + num6(values[i]);
  auto value_of = [&](const std::string& key) {
    for (std::size_t i = 0; i < space.size(); ++i)
      if (space[i].key == key) return num6(values[i]);
    return std::string();
  };
  y << "# balancebot tune: the tuned keys; merge them into the robot's configuration file.\n";
  y << "control:\n";
  if (!q.empty()) {
    y << "  lqr:\n    q: " << q << "]\n    r: " << value_of("control.lqr.r") << "\n";
  } else {
    y << "  pid:\n";
    for (const char* loop : {"theta", "phi"}) {
      y << "    " << loop << ":\n";
      for (const char* g : {"kp", "ki", "kd", "tf_s"}) {
        const std::string v = value_of(std::string("control.pid.") + loop + "." + g);
        if (!v.empty()) y << "      " << g << ": " << v << "\n";
      }
    }
  }
  const std::string cut = value_of("estimation.phi_dot_cutoff_hz");
  if (!cut.empty()) y << "estimation:\n  phi_dot_cutoff_hz: " << cut << "\n";
  return y.str();
}

}  // namespace bb
