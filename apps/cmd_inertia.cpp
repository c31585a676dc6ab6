/// `balancebot inertia`: a body moment of inertia from a bifilar pendulum test
/// (analysis/bifilar.hpp), from a measured period or a logged gyro trace.
#include "command.hpp"

#include "balancebot/analysis/bifilar.hpp"
#include "balancebot/sim/bench_params.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace bb::app {
namespace {

struct InertiaCli {
  CommonOptions common;
  std::string input;
  std::string column = "gyro";
  double period_s = std::nan("");
  double amplitude_rad = 0.0;
  double period_error_s = 0.0;
  double mass_kg = std::nan("");
  double length_m = std::nan("");
  double separation_m = std::nan("");
  double gravity = std::nan("");
  std::string axis = "pitch";
};

void setup_inertia(CLI::App& root) {
  auto o = std::make_shared<InertiaCli>();
  CLI::App* sub = root.add_subcommand(
      "inertia", "Body moment of inertia from a bifilar (two-string) pendulum: measured period or a gyro trace t,gyro");
  add_common_options(sub, o->common);
  auto* in = sub->add_option("--input", o->input, "Gyro trace CSV with columns t (s) and the rate about the vertical axis (rad/s)");
  sub->add_option("--column", o->column, "Name of the rate column in --input (default gyro; e.g. gyro_y in a telemetry.csv)");
  auto* per = sub->add_option("--period", o->period_s, "Measured oscillation period, s (instead of --input)");
  in->excludes(per);
  sub->add_option("--period-error", o->period_error_s, "Standard error of --period, s (e.g. stopwatch error / number of cycles timed; default 0)");
  sub->add_option("--amplitude", o->amplitude_rad, "Swing amplitude of the --period measurement, rad (large-amplitude correction; default 0)");
  sub->add_option("--mass", o->mass_kg, "Mass of everything that hangs, kg")->required();
  sub->add_option("--length", o->length_m, "String length L, m")->required();
  sub->add_option("--separation", o->separation_m, "Distance d between the two strings, m")->required();
  sub->add_option("--gravity", o->gravity, "g, m/s^2 (default: robot.gravity_mps2)");
  sub->add_option("--axis", o->axis, "Body axis that hung vertical: pitch, roll or yaw (names the configuration key)")
      ->check(CLI::IsMember({"pitch", "roll", "yaw"}));
  sub->footer(
      "\nExamples:\n"
      "  balancebot inertia --period 1.4274 --period-error 0.001 --amplitude 0.3 --mass 1.062 --length 0.8 --separation 0.15  # from a timed period\n"
      "  balancebot sim --scenario bifilar --out bf > /dev/null && balancebot inertia --input bf/bifilar.csv --mass 1.062 --length 0.8 --separation 0.15 --axis pitch  # from a gyro trace\n");
  sub->callback([o] {
    const Config cfg = o->common.load();
    if (o->input.empty() && std::isnan(o->period_s)) throw UsageError("inertia: give --input FILE (gyro trace) or --period S");
    auto positive = [](double v, const char* opt) {
      if (!std::isfinite(v) || v <= 0.0) throw UsageError(std::string(opt) + ": must be a finite number > 0, got " + number_text(v));
    };
    BifilarGeometry geo{o->mass_kg, o->length_m, o->separation_m,
                        std::isnan(o->gravity) ? cfg.robot.gravity_mps2 : o->gravity};
    positive(geo.mass_kg, "--mass");
    positive(geo.string_length_m, "--length");
    positive(geo.separation_m, "--separation");
    positive(geo.gravity_mps2, "--gravity");
    if (!(geo.separation_m < geo.string_length_m))
      throw UsageError("--separation: " + number_text(geo.separation_m) + " m must be less than --length " + number_text(geo.string_length_m) + " m");
    const BenchAxis axis = o->axis == "pitch" ? BenchAxis::pitch : (o->axis == "roll" ? BenchAxis::roll : BenchAxis::yaw);
    const std::string key = inertia_config_key(axis);

    nlohmann::json j = {{"axis", o->axis},
                        {"config_key", key},
                        {"mass_kg", geo.mass_kg},
                        {"string_length_m", geo.string_length_m},
                        {"separation_m", geo.separation_m},
                        {"gravity_mps2", geo.gravity_mps2}};
    MeasuredValue period;
    BifilarTraceFit fit;
    const bool trace = !o->input.empty();
    try {
      if (trace) {
        const NumericColumns c = read_numeric_csv(o->input, {"t", o->column});
        fit = fit_bifilar_trace(c.col("t"), c.col(o->column), o->input);
        period = fit.period_s;
        j["input"] = o->input;
        j["measured_period_s"] = fit.measured_period_s.value;
        j["amplitude_rad"] = fit.amplitude_rad;
        j["first_amplitude_rad"] = fit.first_amplitude_rad;
        j["last_amplitude_rad"] = fit.last_amplitude_rad;
        j["damping_ratio"] = fit.damping_ratio;
        j["gyro_bias_radps"] = fit.gyro_bias_radps;
        j["noise_radps"] = fit.noise_radps;
        j["cycles"] = fit.cycles;
      } else {
        positive(o->period_s, "--period");
        if (!(o->amplitude_rad >= 0.0 && o->amplitude_rad < 1.5))
          throw UsageError("--amplitude: must be in [0, 1.5) rad, got " + number_text(o->amplitude_rad));
        if (!(o->period_error_s >= 0.0 && std::isfinite(o->period_error_s)))
          throw UsageError("--period-error: must be a finite number >= 0, got " + number_text(o->period_error_s));
        const double T0 = small_amplitude_period(o->period_s, o->amplitude_rad);
        period = {T0, o->period_error_s * T0 / o->period_s};
        j["measured_period_s"] = o->period_s;
        j["amplitude_rad"] = o->amplitude_rad;
      }
    } catch (const MeasurementError& e) {
      throw UsageError(std::string("inertia: ") + e.what());
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("inertia: ") + e.what());
    }
    // Main result: the exact bifilar model inverted for I; also the
    // simple-pendulum (elliptic) correction and no correction at all.
    const MeasuredValue I_simple = bifilar_inertia(geo, period);
    MeasuredValue I;
    try {
      if (trace) {
        I = bifilar_inertia_exact(geo, fit);
        if (!std::isfinite(I.std_error)) I.std_error = I_simple.std_error;
      } else {
        I = {bifilar_inertia_exact(geo, o->period_s, o->amplitude_rad), I_simple.std_error};
      }
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("inertia: ") + e.what());
    }
    const MeasuredValue I_naive =
        bifilar_inertia(geo, MeasuredValue{trace ? fit.measured_period_s.value : o->period_s, 0.0});
    const double pi = 3.14159265358979323846;
    period = {std::sqrt(16.0 * pi * pi * geo.string_length_m * I.value /
                        (geo.mass_kg * geo.gravity_mps2 * geo.separation_m * geo.separation_m)),
              0.5 * period.value * I.std_error / I.value};
    j["small_amplitude_period_s"] = {{"value", period.value}, {"std_error", period.std_error}};
    j["inertia_kgm2"] = {{"value", I.value}, {"std_error", I.std_error}};
    j["simple_pendulum_inertia_kgm2"] = I_simple.value;
    j["uncorrected_inertia_kgm2"] = I_naive.value;
    const auto dot = key.find('.');
    const std::string yaml = "# balancebot inertia (" + o->axis + " axis)\n" + key.substr(0, dot) + ":\n  " +
                             key.substr(dot + 1) + ": " + number_text(I.value) + "\n";
    j["yaml"] = yaml;
    if (o->common.json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << "Bifilar pendulum, " << o->axis << " axis: m = " << number_text(geo.mass_kg) << " kg, L = " << number_text(geo.string_length_m)
              << " m, d = " << number_text(geo.separation_m) << " m, g = " << number_text(geo.gravity_mps2) << " m/s^2\n";
    if (trace) {
      std::cout << "  trace " << o->input << ": " << fit.cycles << " full cycles from t = " << number_text(fit.t_first_s, 4) << " to "
                << number_text(fit.t_last_s, 4) << " s; gyro bias " << number_text(fit.gyro_bias_radps, 3) << " rad/s, noise "
                << number_text(fit.noise_radps, 3) << " rad/s\n";
      std::cout << "  measured period " << number_text(fit.measured_period_s.value) << " +- " << number_text(fit.measured_period_s.std_error, 2)
                << " s at amplitude " << number_text(fit.first_amplitude_rad, 3) << " -> " << number_text(fit.last_amplitude_rad, 3)
                << " rad, damping ratio " << number_text(fit.damping_ratio, 3) << "\n";
    } else {
      std::cout << "  measured period " << number_text(o->period_s) << " s at amplitude " << number_text(o->amplitude_rad) << " rad\n";
    }
    std::cout << "  I = " << number_text(I.value) << " +- " << number_text(I.std_error, 2) << " kg m^2";
    if (I.value > 0) std::cout << "  (" << number_text(100 * I.std_error / I.value, 2) << " %)";
    std::cout << "  [exact bifilar model at the measured amplitude]\n";
    std::cout << "  small-amplitude period T0 = " << number_text(period.value) << " s, I = m g d^2 T0^2 / (16 pi^2 L)\n";
    std::cout << "  (simple-pendulum amplitude correction only: " << number_text(I_simple.value) << " kg m^2; no correction: "
              << number_text(I_naive.value) << " kg m^2)\n";
    std::cout << "\nSet " << key << " in the robot configuration:\n\n" << yaml;
  });
}

}  // namespace
BB_REGISTER_COMMAND("inertia", setup_inertia);
}  // namespace bb::app
