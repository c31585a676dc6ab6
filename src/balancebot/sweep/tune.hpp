#pragma once
/// @file tune.hpp
/// Robust tuning (`balancebot tune`, docs/sweeps.md "Robust tuning"): a search
/// over the balance controller's parameters (the LQR's Q diagonal, R and the
/// wheel-rate filter; or the PID cascade's D1 and D2 gains and D1's
/// derivative filter) that maximises the worst case over a set of simulated
/// robots unlike the configured one (a sweep of plant-only `--vary` grids),
/// while the nominal robot's step response stays within bounds.
///
/// Score of a candidate, compared in this order:
///   1. feasible: the nominal step-position run settles with overshoot at most
///      max_overshoot_pct and settling time at most max_settling_s;
///   2. the number of mismatch runs that succeed (sweep_success: every target
///      of the run's verdict met, as the report judges it);
///   3. the worst primary metric of the succeeded runs (sweep_primary_metric,
///      e.g. RMS cross-track on the square), the lower the better.
///
/// Search: a (1+λ) evolution strategy in log10 of every parameter (each stays
/// positive), deterministic for a seed: each iteration draws λ candidates
/// around the incumbent with step σ (start 0.3 decades), keeps the best if it
/// beats the incumbent, and widens σ by 1.5 after a success, narrows it by
/// 0.85 after a failure (σ stays in [0.02, 1]).

#include "balancebot/control/control_params.hpp"
#include "balancebot/sweep/sweep.hpp"

#include <functional>
#include <string>
#include <vector>

namespace bb {

/// One searched parameter: a configuration key (as `--set KEY=VALUE`) and its value.
struct TuneParam {
  std::string key;
  double value = 0.0;
};

struct TuneSpec {
  ControllerKind controller = ControllerKind::lqr;
  ScenarioOptions base;             ///< scenario (default square), configuration, seed; the controller is set from `controller`
  std::vector<SweepParam> mismatch; ///< plant-only variations (--vary); grids give a fixed set
  std::int64_t runs = 1;            ///< runs per grid point of the mismatch set
  int iterations = 20;
  int population = 4;               ///< λ
  std::uint64_t seed = 1;
  double max_overshoot_pct = 30.0;  ///< nominal step-position bound
  double max_settling_s = 8.0;      ///< nominal step-position bound
  int jobs = 1;
};

/// The searched parameters of `kind` with their values in the configuration
/// `spec.base` names (config_path and sets).
/// @throws SweepError if a value is not positive (a log search needs > 0).
std::vector<TuneParam> tune_space(ControllerKind kind, const ScenarioOptions& base);

/// What one candidate scored.
struct TuneEval {
  std::vector<double> values;       ///< one per TuneParam
  std::int64_t runs = 0;
  std::int64_t succeeded = 0;
  double worst_metric = 0.0;        ///< worst primary metric over the succeeded runs (NaN if none)
  double nominal_overshoot_pct = 0.0;
  double nominal_settling_s = 0.0;  ///< NaN if it did not settle
  bool feasible = false;            ///< nominal bounds met
  std::string error;                ///< a candidate the configuration rejects (e.g. the LQR design fails)
};

/// True if `a` scores strictly better than `b` (see above).
bool tune_better(const TuneEval& a, const TuneEval& b);

/// The candidate's `--set` texts ("%.17g" values; control.lqr.q as a list).
std::vector<std::string> tune_sets(const std::vector<TuneParam>& space, const std::vector<double>& values);

/// Runs the mismatch set and the nominal step for one candidate (never throws
/// for a bad candidate: TuneEval::error).
TuneEval tune_evaluate(const TuneSpec& spec, const std::vector<TuneParam>& space, const std::vector<double>& values);

struct TuneResult {
  std::vector<TuneParam> space;
  TuneEval before;              ///< the configuration as given
  TuneEval best;                ///< the best candidate found (== before if none beat it)
  std::vector<TuneEval> history;  ///< every candidate evaluated, in order (before first)
};

/// The search. `progress(iteration, evaluated, best)` after each iteration (may be empty).
/// @throws SweepError for a bad spec (checked as a sweep, check_sweep).
TuneResult run_tune(const TuneSpec& spec, const std::function<void(int, const TuneResult&)>& progress = {});

/// The tuned section as YAML to merge into a configuration file
/// (`control:` with `lqr:` or `pid:`, and `estimation:` for a filter key).
std::string tuned_yaml(const std::vector<TuneParam>& space, const std::vector<double>& values);

/// The sweep of the mismatch set with the candidate's values (for the
/// before/after maps: sweep_table + write_sweep_outputs).
SweepSpec tune_sweep_spec(const TuneSpec& spec, const std::vector<TuneParam>& space, const std::vector<double>& values);

/// The default mismatch set for a configuration: body mass and centre-of-mass
/// height at -30 %, 0 and +30 % of the configured values (3 x 3 grid).
std::vector<SweepParam> default_mismatch(const ScenarioOptions& base);

}  // namespace bb
