#include "simgen/motion/walking_population.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "motion/walking_internal.h"
#include "rfu/units.h"
#include "simgen/core/rng.h"

namespace simgen {
using rfu::DegToRad;
using rfu::Vec3;
using walking_internal::kNominalHeight;
using walking_internal::kNumDofs;

std::vector<Subject> MakePopulation(int n, const WalkingParams& p, std::uint64_t seed) {
  std::vector<Subject> out;
  const int males = static_cast<int>(std::lround(0.7 * n));
  for (int i = 0; i < n; ++i) {
    Subject s;
    Rng rng(DeriveSeed(seed, fmt::format("subject/{}", i + 1)));
    s.id = fmt::format("s{:02d}", i + 1);
    s.sex = i < males ? "male" : "female";
    s.age_years = 20 + static_cast<int>(std::floor(rng.Uniform(0, 11)));
    // Heights spread over the paper's 155-184 cm (women 155-172, men 165-184), BMI 19-26.5 within
    // 50-90 kg.
    s.height_m = s.sex == "male" ? rng.Uniform(1.65, 1.84) : rng.Uniform(1.55, 1.72);
    s.mass_kg = std::clamp(rng.Uniform(19.0, 26.5) * s.height_m * s.height_m, 50.0, 90.0);
    s.speed_m_s = std::max(0.6, p.speed_m_s + p.speed_sd_m_s * rng.BoxMullerNormal());
    // Cadence from speed and stature: stride frequency ~ 1.0 Hz (120 steps/min) at 1.3 m/s for 1.75
    // m, growing with sqrt(speed) and falling with sqrt(height) (Froude scaling of natural
    // cadence).
    s.stride_hz = 1.0 * std::sqrt(s.speed_m_s / 1.3) * std::sqrt(kNominalHeight / s.height_m);
    // de Leva 1996 segment lengths as fractions of stature.
    const bool m = s.sex == "male";
    s.thigh_m = (m ? 0.2425 : 0.2124) * s.height_m;
    s.shank_m = (m ? 0.2493 : 0.2492) * s.height_m;
    s.foot_m = (m ? 0.1482 : 0.1316) * s.height_m;
    for (std::size_t d = 0; d < kNumDofs; ++d) {
      s.offset_deg[d] = d < 3 ? 0.0 : p.offset_sd_deg * rng.BoxMullerNormal();
      s.amplitude[d] = std::max(0.5, 1.0 + 0.01 * p.amplitude_sd_pct * rng.BoxMullerNormal());
    }
    for (std::size_t k = 0; k < kLimbImus.size(); ++k) {
      const double ax = rng.BoxMullerNormal(), ay = rng.BoxMullerNormal(),
                   az = rng.BoxMullerNormal();  // sequenced: same draws everywhere
      const Vec3 axis(ax, ay, az);
      const double angle = DegToRad(rng.Uniform(p.misalignment_min_deg, p.misalignment_max_deg));
      s.misalignment[k] =
          rfu::QuatFromAxisAngle(axis, angle);  // applied on top of the nominal mounting
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace simgen
