/// The Python module `balancebot` (docs/python.md): the design, the simulated
/// scenarios and the motor identification of the command-line program, called
/// from Python. Every function is a thin wrapper over the function the matching
/// subcommand calls (apps/cmd_design.cpp, cmd_sim.cpp, cmd_motor_id.cpp); results
/// are NumPy arrays and plain dicts; every bad input raises a Python exception
/// with the message the program prints.
#include "balancebot/analysis/motor_id_output.hpp"
#include "balancebot/analysis/stepinfo.hpp"
#include "balancebot/config/config.hpp"
#include "balancebot/control/cascade.hpp"
#include "balancebot/control/dare.hpp"
#include "balancebot/control/design.hpp"
#include "balancebot/control/design_plots.hpp"
#include "balancebot/core/discrete_tf.hpp"
#include "balancebot/core/linear_system.hpp"
#include "balancebot/io/telemetry.hpp"
#include "balancebot/io/telemetry_csv.hpp"
#include "balancebot/model/planar_model.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <complex>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using Path = std::optional<std::filesystem::path>;
using Strings = std::optional<std::vector<std::string>>;

// ---- exceptions -------------------------------------------------------------

// balancebot.Error and its subclasses, made at import (module lifetime).
PyObject* g_error = nullptr;
PyObject* g_config_error = nullptr;
PyObject* g_scenario_error = nullptr;
PyObject* g_design_error = nullptr;
PyObject* g_measurement_error = nullptr;

/// A class NAME(bases...) in `m`.
PyObject* make_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("balancebot.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));
  return cls;
}

/// Raises `cls(message)` with attribute `name` = `value` (when given).
void raise_with(PyObject* cls, const char* message, const char* name = nullptr, py::object value = py::none()) {
  py::object e = py::reinterpret_borrow<py::object>(cls)(message);
  if (name) e.attr(name) = std::move(value);
  PyErr_SetObject(cls, e.ptr());
}

/// The keyword of sim() or motor_id() for a library's field ("side_m":
/// "side"): the libraries' messages and the scenarios' descriptions in the
/// words a Python user types (core/field_error.hpp).
std::string python_name(std::string_view field) {
  static constexpr std::pair<std::string_view, std::string_view> kNames[] = {
      {"duration_s", "duration"},   {"initial_tilt_rad", "initial_tilt"}, {"initial_rate_radps", "initial_rate"},
      {"impulse_ns", "impulse"},    {"side_m", "side"},                   {"waypoints_path", "waypoints"},
      {"after_fall_s", "after_fall"}, {"out_dir", "out"},
      // motor_id() (MotorIdRequest's fields)
      {"resistance_ohm", "resistance"}, {"nominal_voltage_v", "nominal_voltage"}, {"settle_s", "settle"},
  };
  for (const auto& [f, name] : kNames)
    if (f == field) return std::string(name);
  return std::string(field);  // the others are spelt alike (scenario, step, laps, faults, ...)
}

void translate_exceptions(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const bb::ConfigError& e) {
    py::list issues;
    for (const bb::ConfigIssue& i : e.issues())
      issues.append(py::dict(py::arg("source") = i.source, py::arg("line") = i.line, py::arg("column") = i.column, py::arg("key") = i.key,
                             py::arg("reason") = i.reason));
    raise_with(g_config_error, e.what(), "issues", std::move(issues));
  } catch (const bb::ScenarioOptionError& e) {
    raise_with(g_scenario_error, e.text(python_name).c_str());
  } catch (const bb::FieldError& e) {  // another library's input named by its field (motor_id)
    PyErr_SetString(PyExc_ValueError, e.text(python_name).c_str());
  } catch (const bb::DareError& e) {
    raise_with(g_design_error, e.what(), "failure", py::str(bb::to_string(e.failure())));
  } catch (const bb::MeasurementError& e) {
    raise_with(g_measurement_error, e.what());
  } catch (const py::builtin_exception&) {
    throw;  // pybind11's own (TypeError, ...): its translator raises them
  } catch (const std::runtime_error& e) {
    raise_with(g_error, e.what());  // e.g. an output file that cannot be written
  }
}

// ---- conversions --------------------------------------------------------------

py::array_t<double> to_numpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto v = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v(i, j) = m(i, j);
  return a;
}

py::array_t<double> to_numpy(const std::vector<double>& x) {
  py::array_t<double> a(static_cast<py::ssize_t>(x.size()));
  auto v = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < x.size(); ++i) v(static_cast<py::ssize_t>(i)) = x[i];
  return a;
}

py::array_t<std::complex<double>> to_numpy(const std::vector<std::complex<double>>& x) {
  py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(x.size()));
  auto v = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < x.size(); ++i) v(static_cast<py::ssize_t>(i)) = x[i];
  return a;
}

using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A 2-D (or, with `column`, 1-D as a column, or 0-D as 1 x 1) array of finite numbers.
Eigen::MatrixXd to_matrix(const InArray& a, const char* name, bool vector_is_column = false) {
  Eigen::MatrixXd m;
  if (a.ndim() == 0) {
    m.resize(1, 1);
    m(0, 0) = *a.data();
  } else if (a.ndim() == 1 && vector_is_column) {
    m.resize(a.shape(0), 1);
    for (py::ssize_t i = 0; i < a.shape(0); ++i) m(i, 0) = a.at(i);
  } else if (a.ndim() == 2) {
    m.resize(a.shape(0), a.shape(1));
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      for (py::ssize_t j = 0; j < a.shape(1); ++j) m(i, j) = a.at(i, j);
  } else {
    throw std::invalid_argument(std::string(name) + ": expected a 2-D array, got " + std::to_string(a.ndim()) + " dimensions");
  }
  return m;
}

std::vector<double> to_vector(const InArray& a, const char* name) {
  if (a.ndim() != 1) throw std::invalid_argument(std::string(name) + ": expected a 1-D array, got " + std::to_string(a.ndim()) + " dimensions");
  return {a.data(), a.data() + a.shape(0)};
}

py::object opt(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

py::object from_json(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(from_json(x));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = from_json(v);
      return d;
    }
    default: return py::none();  // binary, discarded: never in the program's documents
  }
}

py::dict margins_dict(const bb::LoopMargins& m) {
  return py::dict(py::arg("gain_margin_abs") = opt(m.gain_margin_abs), py::arg("gain_margin_db") = opt(m.gain_margin_db),
                  py::arg("phase_crossover_radps") = opt(m.phase_crossover_radps), py::arg("phase_margin_deg") = opt(m.phase_margin_deg),
                  py::arg("gain_crossover_radps") = opt(m.gain_crossover_radps));
}

py::dict tf_dict(const bb::Polynomial& num, const bb::Polynomial& den) {
  return py::dict(py::arg("num") = to_numpy(num), py::arg("den") = to_numpy(den));
}

py::dict dtf_dict(const bb::DiscreteTf& h) {
  py::dict d = tf_dict(h.num, h.den);
  d["dt"] = h.dt_s;
  return d;
}

py::dict gains_dict(const bb::PidGains& g) {
  return py::dict(py::arg("kp") = g.kp, py::arg("ki") = g.ki, py::arg("kd") = g.kd, py::arg("tf_s") = g.tf_s);
}

py::dict stepinfo_dict(const bb::StepInfo& s) {
  return py::dict(py::arg("rise_time_s") = opt(s.rise_time_s), py::arg("settling_time_s") = opt(s.settling_time_s),
                  py::arg("settling_min") = opt(s.settling_min), py::arg("settling_max") = opt(s.settling_max),
                  py::arg("overshoot_pct") = s.overshoot_pct, py::arg("undershoot_pct") = s.undershoot_pct, py::arg("peak") = s.peak,
                  py::arg("peak_time_s") = s.peak_time_s, py::arg("steady_state") = s.steady_state, py::arg("initial") = s.initial);
}

std::string path_text(const Path& p) { return p ? p->string() : std::string(); }
std::vector<std::string> strings(const Strings& s) { return s ? *s : std::vector<std::string>{}; }

/// What `--config FILE --set K=V ...` loads: the same function as the program's.
bb::Config load(const Path& config, const Strings& sets) { return bb::load_config(path_text(config), strings(sets)); }

// ---- design -------------------------------------------------------------------

py::dict linear_model(const Path& config, const Strings& sets) {
  const bb::Config cfg = load(config, sets);
  const bb::LinearModel lin = bb::linearize_upright(cfg.robot, cfg.motors);
  const bb::DiscreteSystem d = bb::c2d_zoh(lin.A, lin.B, cfg.control.dt_s);
  // The controllers feed back the whole state: y = x (C = I, D = 0).
  const Eigen::MatrixXd C = Eigen::MatrixXd::Identity(4, 4), D = Eigen::MatrixXd::Zero(4, 1);
  py::dict r;
  r["A"] = to_numpy(lin.A);
  r["B"] = to_numpy(lin.B);
  r["C"] = to_numpy(C);
  r["D"] = to_numpy(D);
  r["dt"] = d.dt;
  r["Ad"] = to_numpy(d.Ad);
  r["Bd"] = to_numpy(d.Bd);
  r["Cd"] = to_numpy(C);
  r["Dd"] = to_numpy(D);
  r["states"] = std::vector<std::string>{"theta", "theta_dot", "phi", "phi_dot"};
  r["inputs"] = std::vector<std::string>{"u"};
  return r;
}

py::dict design(const Path& config, const Strings& sets) {
  const bb::Config cfg = load(config, sets);
  const bb::DesignResult d = bb::design(cfg);
  const bb::DesignPlots plots = bb::design_plots(cfg, d);
  py::dict r = linear_model(config, sets);
  r["open_loop_poles"] = to_numpy(d.open_loop_poles);
  r["G1"] = tf_dict(d.g1.num, d.g1.den);
  r["G2"] = tf_dict(d.g2.num, d.g2.den);
  py::dict lqr;
  lqr["K"] = to_numpy(Eigen::MatrixXd(d.lqr.K));
  lqr["S"] = to_numpy(Eigen::MatrixXd(d.lqr.S));
  lqr["Q"] = to_numpy(Eigen::MatrixXd(cfg.control.lqr.q));
  lqr["R"] = to_numpy(Eigen::MatrixXd::Constant(1, 1, cfg.control.lqr.r));
  lqr["Nbar"] = d.lqr.nbar;
  lqr["closed_loop_poles"] = to_numpy(d.lqr.closed_loop_poles);
  lqr["riccati_iterations"] = d.lqr.iterations;
  lqr["riccati_relative_residual"] = d.lqr.relative_residual;
  py::dict pid;
  pid["gains"] = py::dict(py::arg("theta") = gains_dict(d.pid.gains.theta), py::arg("phi") = gains_dict(d.pid.gains.phi),
                          py::arg("heading") = gains_dict(d.pid.gains.heading), py::arg("theta_trim_rad") = d.pid.gains.theta_trim_rad);
  pid["D1"] = dtf_dict(d.pid.d1);
  pid["D2"] = dtf_dict(d.pid.d2);
  pid["D3"] = dtf_dict(d.pid.d3);
  pid["closed_loop_poles"] = to_numpy(d.pid.closed_loop_poles);
  pid["stable"] = d.pid.stable;
  pid["inner_loop_margins"] = margins_dict(d.pid.inner);
  for (const bb::DesignLoop& l : plots.loops) {
    if (l.key == "pid_outer") pid["outer_loop_margins"] = margins_dict(l.margins);
    if (l.key == "lqr") lqr["loop_margins"] = margins_dict(l.margins);
  }
  r["lqr"] = lqr;
  r["pid"] = pid;
  return r;
}

py::dict dlqr(const InArray& a, const InArray& b, const InArray& q, const InArray& r) {
  const bb::DlqrResult res = bb::dlqr(to_matrix(a, "A"), to_matrix(b, "B", true), to_matrix(q, "Q"), to_matrix(r, "R"));
  std::vector<std::complex<double>> eig(res.closed_loop_eigenvalues.data(), res.closed_loop_eigenvalues.data() + res.closed_loop_eigenvalues.size());
  return py::dict(py::arg("K") = to_numpy(res.K), py::arg("S") = to_numpy(res.S), py::arg("closed_loop_eigenvalues") = to_numpy(eig),
                  py::arg("iterations") = res.iterations, py::arg("relative_residual") = res.relative_residual);
}

bb::StepInfoOptions step_options(double rise_low, double rise_high, double settling_threshold) {
  bb::StepInfoOptions o;
  o.rise_low = rise_low;
  o.rise_high = rise_high;
  o.settling_threshold = settling_threshold;
  return o;
}

py::dict stepinfo(const InArray& t, const InArray& y, std::optional<double> y_final, double y_init, double rise_low, double rise_high,
                  double settling_threshold) {
  const std::vector<double> tv = to_vector(t, "t"), yv = to_vector(y, "y");
  return stepinfo_dict(bb::stepinfo(tv, yv, y_final, y_init, step_options(rise_low, rise_high, settling_threshold)));
}

py::dict stepinfo_tf(const InArray& num, const InArray& den, std::optional<double> sample_time, double rise_low, double rise_high,
                     double settling_threshold) {
  const bb::TransferFunction tf{to_vector(num, "num"), to_vector(den, "den")};
  return stepinfo_dict(bb::stepinfo(tf, step_options(rise_low, rise_high, settling_threshold), sample_time));
}

py::dict margins(const InArray& num, const InArray& den, double dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) throw std::invalid_argument("dt: the sample period must be a finite number > 0, got " + std::to_string(dt));
  const bb::DiscreteTf h{to_vector(num, "num"), to_vector(den, "den"), dt};
  if (h.num.empty() || h.den.empty()) throw std::invalid_argument("num, den: the loop's polynomials must not be empty");
  for (const double c : h.num)
    if (!std::isfinite(c)) throw std::invalid_argument("num: coefficients must be finite");
  for (const double c : h.den)
    if (!std::isfinite(c)) throw std::invalid_argument("den: coefficients must be finite");
  if (h.den.front() == 0.0) throw std::invalid_argument("den: the leading coefficient must not be 0");
  if (h.num.size() > h.den.size()) throw std::invalid_argument("num, den: the loop must be proper (deg num <= deg den)");
  return margins_dict(bb::loop_margins([&](double w) { return bb::frequency_response(h, w); }, dt));
}

// ---- scenarios ----------------------------------------------------------------

/// Keeps every row in memory (a run from Python writes no file unless asked).
class RowSink final : public bb::TelemetrySink {
 public:
  std::vector<bb::TelemetryRow> rows;
  void write(const bb::TelemetryRow& row) override { rows.push_back(row); }
  void flush() override {}
  void close() override {}
};

py::dict telemetry_dict(const std::vector<bb::TelemetryRow>& rows) {
  py::dict d;
  for (const bb::TelemetryColumn& c : bb::kTelemetryColumns) {
    py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
    auto v = a.mutable_unchecked<1>();
    for (std::size_t i = 0; i < rows.size(); ++i) v(static_cast<py::ssize_t>(i)) = rows[i].*c.member;
    d[py::str(std::string(c.name))] = std::move(a);
  }
  return d;
}

struct SimArgs {
  std::string scenario;
  std::optional<std::string> controller;
  std::uint64_t seed;
  std::optional<double> duration;
  Path config;
  Strings sets;
  Path plant;
  Strings plant_sets;
  Strings faults;
  std::optional<double> initial_tilt, initial_rate, step, impulse;
  Path rc_script;
  std::optional<double> side;
  std::optional<int> laps;
  std::optional<std::string> direction;
  Path waypoints;
  std::optional<double> duty, turn_duty;
  double after_fall;
  Path out;
};

py::dict sim(const SimArgs& a) {
  bb::ScenarioOptions o;
  o.scenario = a.scenario;
  if (a.controller) {
    o.controller = bb::parse_controller_kind(*a.controller);
    if (!o.controller)
      throw bb::ScenarioOptionError("{controller} must be " + bb::kControllerNames.alternatives() + ", got '" + bb::field_literal(*a.controller) + "'");
  }
  o.seed = a.seed;
  o.duration_s = a.duration;
  o.config_path = path_text(a.config);
  o.sets = strings(a.sets);
  o.plant_path = path_text(a.plant);
  o.plant_sets = strings(a.plant_sets);
  o.faults = strings(a.faults);
  o.rc_script = path_text(a.rc_script);
  o.after_fall_s = a.after_fall;
  o.step = a.step;
  o.impulse_ns = a.impulse;
  // The scenario-specific options given, by their ScenarioOptions fields.
  auto given = [&](const char* name, const auto& value, auto& field) {
    if (!value) return;
    field = *value;
    o.given_options.emplace_back(name);
  };
  given("initial_tilt_rad", a.initial_tilt, o.initial_tilt_rad);
  given("initial_rate_radps", a.initial_rate, o.initial_rate_radps);
  given("side_m", a.side, o.side_m);
  given("laps", a.laps, o.laps);
  given("direction", a.direction, o.direction);
  given("duty", a.duty, o.duty);
  given("turn_duty", a.turn_duty, o.turn_duty);
  if (a.step) o.given_options.emplace_back("step");
  if (a.impulse) o.given_options.emplace_back("impulse_ns");
  if (a.waypoints) {
    o.waypoints_path = a.waypoints->string();
    o.given_options.emplace_back("waypoints_path");
  }
  nlohmann::json summary;
  std::vector<bb::TelemetryRow> rows;
  if (a.out) {
    // As `balancebot sim --out DIR`: DIR/telemetry.csv, summary.json, config.yaml and the
    // scenario's own files; the telemetry returned is read back from the CSV.
    o.out_dir = a.out->string();
    {
      py::gil_scoped_release unlocked;
      summary = bb::run_scenario(o);
    }
    bb::TelemetryLog log = bb::read_telemetry_csv((*a.out / "telemetry.csv").string());
    rows = std::move(log.rows);
  } else {
    RowSink sink;
    {
      py::gil_scoped_release unlocked;
      summary = bb::run_scenario(o, &sink);
    }
    summary["telemetry_dropped_rows"] = 0;  // every row kept
    rows = std::move(sink.rows);
  }
  return py::dict(py::arg("telemetry") = telemetry_dict(rows), py::arg("summary") = from_json(summary));
}

py::list scenario_list() {
  py::list l;
  for (const bb::ScenarioInfo& s : bb::scenarios()) {
    std::string options;
    for (std::string_view list = s.options; !list.empty();) {
      const auto sp = list.find(' ');
      if (!options.empty()) options += ' ';
      options += python_name(list.substr(0, sp));
      list = sp == std::string_view::npos ? std::string_view() : list.substr(sp + 1);
    }
    l.append(py::dict(py::arg("name") = std::string(s.name), py::arg("description") = bb::render_field_text(s.description, python_name),
                      py::arg("uses_controller") = s.uses_controller, py::arg("default_duration_s") = s.default_duration_s,
                      py::arg("options") = options));
  }
  return l;
}

py::list telemetry_columns() {
  py::list l;
  for (const bb::TelemetryColumn& c : bb::kTelemetryColumns)
    l.append(py::dict(py::arg("name") = std::string(c.name), py::arg("unit") = std::string(c.unit), py::arg("doc") = std::string(c.doc)));
  return l;
}

// ---- identification -----------------------------------------------------------

py::object motor_id(const std::filesystem::path& input, double resistance, std::optional<double> counts_per_rev, const std::string& side,
                    std::optional<double> nominal_voltage, std::optional<double> settle, bool coulomb, const Path& config, const Strings& sets) {
  const bb::Config cfg = load(config, sets);
  bb::MotorIdRequest req;
  req.input = input.string();
  req.side = side;
  req.resistance_ohm = resistance;
  if (counts_per_rev) req.counts_per_rev = *counts_per_rev;
  if (nominal_voltage) req.nominal_voltage_v = *nominal_voltage;
  if (settle) req.settle_s = *settle;
  req.coulomb = coulomb;
  const bb::MotorParams& current = side == "right" ? cfg.motors.right : cfg.motors.left;
  const bb::MotorIdOptions options = bb::motor_id_options(req, cfg.robot, current);
  nlohmann::json j;
  {
    py::gil_scoped_release unlocked;
    const bb::MotorIdResult r = bb::identify_motor(bb::read_motor_log(req.input), options);
    j = bb::motor_id_json(r, req, bb::motor_id_yaml_block(r, current, req));
  }
  return from_json(j);
}

}  // namespace

PYBIND11_MODULE(balancebot, m) {
  m.doc() =
      "balancebot: design, simulate and identify two-wheeled self-balancing robots (docs/python.md).\n"
      "The functions of the balancebot program: linear_model, design, dlqr, stepinfo, margins, sim, motor_id.";
  m.attr("__version__") = BB_VERSION;

  g_error = make_exception(m, "Error", py::make_tuple(py::handle(PyExc_Exception)), "Base of the errors balancebot raises.");
  const py::tuple value_error = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_config_error = make_exception(m, "ConfigError", value_error,
                                  "A bad configuration file, key or --set override; .issues lists each (source, line, column, key, reason).");
  g_scenario_error = make_exception(m, "ScenarioError", value_error, "A bad scenario option (unknown scenario, an option it does not use, ...).");
  g_design_error = make_exception(m, "DesignError", value_error, "The Riccati equation has no stabilising solution; .failure names why.");
  g_measurement_error = make_exception(m, "MeasurementError", value_error, "A measurement log that cannot be read or cannot identify the motor.");
  py::register_exception_translator(translate_exceptions);

  // Every function that reads a configuration: config=FILE (None: the seed robot), sets=["key=value", ...].
  const py::arg_v cfg_a = py::arg("config") = py::none();
  const py::arg_v sets_a = py::arg("sets") = py::none();

  m.def(
      "config_yaml", [](const Path& config, const Strings& sets) { return bb::dump_config_yaml(load(config, sets)); }, py::kw_only(), cfg_a, sets_a,
      "The configuration (YAML file `config`, default the built-in seed robot, with `sets` overrides \"key=value\") as YAML, as "
      "`balancebot config` prints it. Raises ConfigError.");
  m.def("linear_model", &linear_model, py::kw_only(), cfg_a, sets_a,
        "The linear model about upright: continuous A, B, C, D and the zero-order hold Ad, Bd, Cd, Dd at control.dt_s (dt), as NumPy "
        "arrays; state [theta, theta_dot, phi, phi_dot], input duty u, output the full state. Raises ConfigError.");
  m.def("design", &design, py::kw_only(), cfg_a, sets_a,
        "What `balancebot design` computes: the linear model (as linear_model), open-loop poles, G1, G2, the LQR (K, S, Q, R, Nbar, "
        "closed-loop poles, loop margins) and the PID cascade (gains, D1..D3, closed-loop poles, stable, inner and outer loop margins). "
        "Raises ConfigError, DesignError.");
  m.def("dlqr", &dlqr, py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
        "Discrete LQR u = -K x for x[k+1] = A x[k] + B u[k], cost sum x'Qx + u'Ru (MATLAB dlqr): K, S (the Riccati solution), "
        "closed_loop_eigenvalues (of A - B K, by modulus, descending), iterations, relative_residual. Raises DesignError.");
  m.def("stepinfo", &stepinfo, py::arg("t"), py::arg("y"), py::kw_only(), py::arg("y_final") = py::none(), py::arg("y_init") = 0.0,
        py::arg("rise_low") = 0.1, py::arg("rise_high") = 0.9, py::arg("settling_threshold") = 0.02,
        "Step-response characteristics of samples y(t) as MATLAB stepinfo: rise_time_s, settling_time_s, settling_min, settling_max "
        "(None when not reached), overshoot_pct, undershoot_pct, peak, peak_time_s, steady_state, initial. Raises ValueError.");
  m.def("stepinfo_tf", &stepinfo_tf, py::arg("num"), py::arg("den"), py::kw_only(), py::arg("sample_time") = py::none(),
        py::arg("rise_low") = 0.1, py::arg("rise_high") = 0.9, py::arg("settling_threshold") = 0.02,
        "stepinfo of the step response of the continuous transfer function num(s)/den(s) (descending powers). Raises ValueError.");
  m.def("margins", &margins, py::arg("num"), py::arg("den"), py::arg("dt"),
        "Gain and phase margins of the discrete loop L(z) = num(z)/den(z) at sample period dt (MATLAB margin): gain_margin_abs, "
        "gain_margin_db, phase_crossover_radps, phase_margin_deg, gain_crossover_radps (None when there is no crossing).");

  m.def(
      "sim",
      [](const std::string& scenario, std::optional<std::string> controller, std::uint64_t seed, std::optional<double> duration, Path config,
         Strings sets, Path plant, Strings plant_sets, Strings faults, std::optional<double> initial_tilt, std::optional<double> initial_rate,
         std::optional<double> step, std::optional<double> impulse, Path rc_script, std::optional<double> side, std::optional<int> laps,
         std::optional<std::string> direction, Path waypoints, std::optional<double> duty, std::optional<double> turn_duty, double after_fall,
         Path out) {
        return sim(SimArgs{scenario, controller, seed, duration, config, sets, plant, plant_sets, faults, initial_tilt, initial_rate, step, impulse,
                           rc_script, side, laps, direction, waypoints, duty, turn_duty, after_fall, out});
      },
      py::arg("scenario") = "fall", py::kw_only(), py::arg("controller") = py::none(), py::arg("seed") = 1, py::arg("duration") = py::none(),
      cfg_a, sets_a, py::arg("plant") = py::none(), py::arg("plant_sets") = py::none(), py::arg("faults") = py::none(),
      py::arg("initial_tilt") = py::none(), py::arg("initial_rate") = py::none(), py::arg("step") = py::none(), py::arg("impulse") = py::none(),
      py::arg("rc_script") = py::none(), py::arg("side") = py::none(), py::arg("laps") = py::none(), py::arg("direction") = py::none(),
      py::arg("waypoints") = py::none(), py::arg("duty") = py::none(), py::arg("turn_duty") = py::none(), py::arg("after_fall") = 0.0,
      py::arg("out") = py::none(),
      "Runs a scenario on the simulated robot as `balancebot sim` does (keyword per option: controller, seed, duration, config, sets, "
      "plant, plant_sets, faults, initial_tilt, ...). Returns {'telemetry': {column: NumPy array}, 'summary': dict as summary.json}. "
      "Without `out` nothing is written; with out=DIR the run's files are written there as by sim --out DIR (but report.html). "
      "Raises ConfigError, ScenarioError.");
  m.def("scenarios", &scenario_list, "The scenarios sim runs: name, description, uses_controller, default_duration_s, options.");
  m.def("telemetry_columns", &telemetry_columns, "The telemetry columns in order: name, unit, doc.");

  m.def("motor_id", &motor_id, py::arg("input"), py::kw_only(), py::arg("resistance"), py::arg("counts_per_rev") = py::none(),
        py::arg("side") = "left", py::arg("nominal_voltage") = py::none(), py::arg("settle") = py::none(), py::arg("coulomb") = false, cfg_a,
        sets_a,
        "Identifies one motor from a bench log CSV t,duty,voltage,current,encoder as `balancebot motor-id --json` does; returns the "
        "same document as a dict. Raises MeasurementError, ValueError (bad option), ConfigError.");
}
