#include "rfu/methods/yi2021.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common.h"
#include "rfu/rfu_methods.h"
#include "yi_cost.h"

namespace rfu {

void YiParams::Validate() const {
  methods::RequireIn("RfuParams.yi.initial_weight", initial_weight, 0.0, 1.0);
  if (!(smoothing_time_s >= 0.0) || !std::isfinite(smoothing_time_s))
    throw std::invalid_argument(
        "RfuParams.yi.smoothing_time_s = " + std::to_string(smoothing_time_s) + ": must be >= 0");
  if (window < 2)
    throw std::invalid_argument("RfuParams.yi.window = " + std::to_string(window) +
                                ": must be >= 2");
  if (interval < 1)
    throw std::invalid_argument("RfuParams.yi.interval = " + std::to_string(interval) +
                                ": must be >= 1");
}

Yi2021Method::Yi2021Method(const RfuContext& context, YiParams params, bool use_magnetometer)
    : p_(params),
      use_magnetometer_(use_magnetometer),
      j1_S1_(context.j1_S1.normalized()),
      j2_S2_(context.j2_S2.normalized()) {
  p_.Validate();
  state_.lambda = p_.initial_weight;
  // 6D orientations: gravity alone (q_acc, weight 0), and it says so.
  if (!use_magnetometer_) {
    state_.status = RfuStatus::kNoMagnetometer;
    state_.lambda = 0.0;
  }
}

void Yi2021Method::Refit() {
  double x = state_.lambda;
  ceres::Problem problem;
  // One residual block for the window: Ceres's per-block overhead once.
  auto* window_cost = new methods::YiWindowCost;
  window_cost->terms.reserve(state_.window.size());
  for (const YiState::Sample& w : state_.window)
    window_cost->terms.emplace_back(w.q_acc, methods::SameHemisphere(w.q_mag, w.q_acc), w.a1_E1,
                                    w.a2_E2);
  // Stride 1: one parameter, so the dual numbers carry one derivative (a stride of 4 computed
  // three unused ones; the values and the derivative are the same).
  auto* cost = new ceres::DynamicAutoDiffCostFunction<methods::YiWindowCost, 1>(window_cost);
  cost->AddParameterBlock(1);
  cost->SetNumResiduals(static_cast<int>(3 * state_.window.size()));
  problem.AddResidualBlock(cost, nullptr, &x);
  problem.SetParameterLowerBound(&x, 0, 0.0);
  problem.SetParameterUpperBound(&x, 0, 1.0);
  ceres::Solver::Options opts;
  opts.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opts.linear_solver_type = ceres::DENSE_QR;
  opts.max_num_iterations = 50;
  opts.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opts, &problem, &summary);
  if (std::isfinite(x)) state_.lambda = std::clamp(x, 0.0, 1.0);
}

Quat Yi2021Method::Update(const PairSample& s) {
  const double dt = state_.first ? 0.0 : s.t_s - state_.t_prev_s;
  const bool was_first = state_.first;
  state_.first = false;
  state_.t_prev_s = s.t_s;
  methods::VectorArcs arcs{state_.last_acc, state_.last_mag};
  const methods::VectorArcs::Arcs a = arcs.Update(s, use_magnetometer_);
  state_.last_acc = arcs.last_acc;
  state_.last_mag = arcs.last_mag;
  if (a.degenerate) methods::MarkDegenerate(&state_.status);
  // Coefficients fitted on the last N samples are used for the following interval I_n (Fig. 9);
  // in 6D the weight stays 0 (gravity alone).
  const auto N = static_cast<std::size_t>(p_.window), I = static_cast<std::size_t>(p_.interval);
  if (use_magnetometer_ && state_.count >= N && (state_.count - N) % I == 0 &&
      !state_.window.empty())
    Refit();
  if (!a.degenerate) {  // unobservable samples stay out of the fit window
    state_.window.push_back({s.t_s, a.q_acc, a.q_mag, s.q_E1S1 * j1_S1_, s.q_E2S2 * j2_S2_});
    if (state_.window.size() > N) state_.window.pop_front();
  }
  ++state_.count;
  const Quat q_corr = FuseCorrections(a.q_acc, a.q_mag, state_.lambda);
  state_.q_E1E2 = was_first || p_.smoothing_time_s == 0.0
                      ? q_corr
                      : methods::LowPassStep(state_.q_E1E2, q_corr, dt, p_.smoothing_time_s);
  return state_.q_E1E2;
}

namespace {

std::unique_ptr<RfuMethod> MakeYi(const RfuContext& c, const RfuParams& p) {
  return std::make_unique<Yi2021Method>(c, p.yi, p.use_magnetometer);
}

const std::vector<std::string> kYiKeys = {"yi_window", "yi_interval", "yi_initial_weight",
                                          "yi_smoothing_time_s"};

}  // namespace

RfuMethodInfo Yi2021MethodInfo() {
  RfuMethodInfo m;
  m.name = "yi2021";
  m.summary =
      "Yi et al. 2021: gravity and field arcs fused with a weight fitted on the joint axes per "
      "window";
  m.param_keys = kYiKeys;
  m.make = MakeYi;
  m.needs_hinge = true;
  return m;
}

RfuMethodInfo Yi2021JcMethodInfo() {
  RfuMethodInfo m;
  m.name = "yi2021_jc";
  m.summary = "beyond the paper: yi2021 on the specific forces at the joint centre";
  m.param_keys = kYiKeys;
  m.uses_joint_centre = [](const RfuParams&) { return true; };
  m.make = MakeYi;
  m.needs_hinge = true;
  return m;
}

}  // namespace rfu
