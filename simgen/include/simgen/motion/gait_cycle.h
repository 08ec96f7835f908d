#pragma once
// A parametric gait cycle: a 6-harmonic Fourier series per joint degree of freedom, fitted to
// normative data (coefficients and sources: simgen/src/motion/gait_cycle_coefficients.cc, generated
// by scripts/dev/fit_gait_coefficients.py). Phase 0 is right heel strike; angles in degrees with
// the clinical signs of docs/conventions.md.

#include <array>
#include <cstddef>
#include <string_view>

namespace simgen {

inline constexpr std::size_t kGaitHarmonics = 6;
inline constexpr std::size_t kGaitCurveCount = 10;

struct GaitCurve {
  std::string_view name;                                // e.g. "hip_flexion"
  std::array<double, 1 + 2 * kGaitHarmonics> coef_deg;  // a0, a1, b1, ..., a6, b6
};

// pelvis_tilt, pelvis_list, pelvis_rotation, hip_flexion, hip_adduction, hip_rotation,
// knee_flexion, ankle_flexion, knee_adduction, knee_rotation.
const std::array<GaitCurve, kGaitCurveCount>& NormativeGaitCurves();
// The curve by name; throws std::invalid_argument for an unknown name.
const GaitCurve& NormativeGaitCurve(std::string_view name);

// Value and first two derivatives with respect to the phase [deg, deg/rad, deg/rad^2].
struct CurveValue {
  double f = 0.0, df = 0.0, ddf = 0.0;
};
CurveValue EvalCurve(const GaitCurve& curve, double phase_rad);

// cos(k phase) and sin(k phase), k = 1..kGaitHarmonics: the same for every curve at one phase, so a
// caller that evaluates many curves at one phase computes them once. EvalCurve(curve,
// GaitHarmonics(phase)) is exactly EvalCurve(curve, phase).
struct GaitHarmonics {
  std::array<double, kGaitHarmonics> cos_k{}, sin_k{};
  explicit GaitHarmonics(double phase_rad);
};
CurveValue EvalCurve(const GaitCurve& curve, const GaitHarmonics& harmonics);

}  // namespace simgen
