#pragma once
// Gait synthesis for the walking scenario: the paper's protocol (calibration before and after,
// level walking in between) and the joint trajectories of one trial, from a parametric gait cycle
// fitted to normative data (per-subject variation, stride-to-stride variability) or a user's
// OpenSim .mot file.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "simgen/walking_population.h"

namespace simgen {

// The ground-truth angle columns: <joint>_<axis>_deg (clinical signs, docs/conventions.md).
std::vector<std::string> JointAngleColumns();

// Protocol phases of one walking trial: label, start, end [s].
struct ProtocolPhase {
  std::string label;
  double t_start_s, t_end_s;
};
std::vector<ProtocolPhase> WalkingProtocol(const WalkingParams& params, double walking_s);

// Joint trajectories of one trial: q, qd, qdd of every DoF (kLimbDofs order) at time t.
class WalkingMotion {
 public:
  WalkingMotion(const Subject& subject, const WalkingParams& params, double walking_s,
                std::uint64_t seed);
  void Eval(double t, double* q, double* qd, double* qdd) const;  // arrays of kLimbDofs.size()
  const std::vector<ProtocolPhase>& phases() const { return phases_; }
  double duration_s() const { return phases_.back().t_end_s; }

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
  std::vector<ProtocolPhase> phases_;
};

}  // namespace simgen
