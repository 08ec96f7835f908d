#pragma once
// Joint axis identification for a hinge joint after Seel, Raisch, Schauer 2014 (Sensors 14:6891;
// docs/rfu.md): the rate of a hinge's two segments differs only along the axis, so |gyr1 x j1| =
// |gyr2 x j2| for every sample. The axes are j = (cos(phi) cos(theta), cos(phi) sin(theta),
// sin(phi)) in each sensor frame; the four angles are fitted by Levenberg-Marquardt (Ceres,
// automatic derivatives) from several starts (the cost has local minima), skipping samples with
// little rotation.
//
// The cost is invariant to flipping either axis. Signs are fixed afterwards: with a hint for each
// sensor (e.g. "to the subject's right" from the nominal placements) each axis takes its hint's
// sign; otherwise the relative sign makes the axis components of the two rates correlate
// positively, sum (gyr1.j1)(gyr2.j2) > 0, and the global sign follows the one hint given, else j1's
// largest component is made positive. A flip of one sensor's mounting by 180 deg therefore flips
// its axis with it.

#include <cstdint>
#include <optional>
#include <vector>

#include "rfu/quat.h"

namespace rfu {

struct JointAxisParams {
  double min_rate_rad_s = 0.5;  // skip samples where either |gyr| is below this [rad/s]
  int max_samples = 3000;       // use at most this many samples (evenly spread) [-]
  int starts = 8;               // deterministic starting points spread over the sphere [-]
  int max_iterations = 100;     // per start
  void Validate() const;        // throws std::invalid_argument naming the field and value
};

enum class JointAxisStatus {
  kOk,
  kTooFewSamples,  // fewer than 20 samples with enough rotation: axes are the hints or +x
  kNoConvergence,  // every start failed to converge: best result returned
};

struct JointAxisResult {
  Vec3 j1_S1 = Vec3::UnitX();
  Vec3 j2_S2 = Vec3::UnitX();
  JointAxisStatus status = JointAxisStatus::kTooFewSamples;
  int samples_used = 0;
  double rms_residual_rad_s = 0.0;  // RMS of |gyr1 x j1| - |gyr2 x j2| at the solution
  double relative_residual =
      0.0;  // quality figure: RMS residual / RMS |gyr1| over the samples used (0 = perfect hinge)
};

// gyr1, gyr2: rates of the two sensors at the same instants [rad/s]. Hints (optional) fix the
// global sign.
JointAxisResult IdentifyJointAxis(const std::vector<Vec3>& gyr1_S1,
                                  const std::vector<Vec3>& gyr2_S2,
                                  const JointAxisParams& params = {},
                                  const std::optional<Vec3>& j1_hint_S1 = std::nullopt,
                                  const std::optional<Vec3>& j2_hint_S2 = std::nullopt);

// Streaming form: add samples as they arrive (rates below the threshold are not kept), identify at
// any time. Result() equals IdentifyJointAxis on the samples added so far.
class JointAxisAccumulator {
 public:
  explicit JointAxisAccumulator(JointAxisParams params = {}) : params_(params) {
    params_.Validate();
  }
  void Add(const Vec3& gyr1_S1, const Vec3& gyr2_S2) {
    if (gyr1_S1.norm() >= params_.min_rate_rad_s && gyr2_S2.norm() >= params_.min_rate_rad_s) {
      g1_.push_back(gyr1_S1);
      g2_.push_back(gyr2_S2);
    }
  }
  std::size_t size() const { return g1_.size(); }
  JointAxisResult Result(const std::optional<Vec3>& j1_hint_S1 = std::nullopt,
                         const std::optional<Vec3>& j2_hint_S2 = std::nullopt) const {
    return IdentifyJointAxis(g1_, g2_, params_, j1_hint_S1, j2_hint_S2);
  }

 private:
  JointAxisParams params_;
  std::vector<Vec3> g1_, g2_;
};

}  // namespace rfu
