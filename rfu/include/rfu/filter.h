#pragma once
// Orientation filters: one interface for all (docs/filters.md).
//
// A filter estimates q_ES, the orientation of the sensor frame S in its own ENU-like reference
// frame E (x East, y magnetic North, z Up). Every IMU gets its own filter, so every IMU gets its
// own E (the paper's [g_i]); the frames drift apart differently, which is what reference frame
// unification repairs.
//
// Streaming: Update() once per sample. The first Update() with a usable accelerometer (TRIAD not
// kNoGravity) initialises the estimate from that sample's accelerometer and magnetometer and does
// not integrate the gyroscope; before it q_ES is identity. Non-finite readings and dt <= 0 are
// skipped (docs/filters.md, "Edge cases"). Batch: EstimateBatch() runs the streaming form over a
// series; both give identical results.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rfu/imu.h"

namespace rfu {

enum class TriadStatus {
  kOk,
  kNoGravity,  // |acc| ~ 0 or acc non-finite: orientation is identity
  kNoHeading,  // field zero, non-finite or parallel to gravity: heading is arbitrary (0)
};

// Initial orientation q_ES from one accelerometer and magnetometer sample (TRIAD with gravity as
// the primary vector): E's z is along acc (specific force at rest points up), E's x along mag x acc
// (East).
Quat TriadInit(const Vec3& acc, const Vec3& mag_uT, TriadStatus* status = nullptr);

// The first step of a filter that starts from its first usable sample (madgwick, mahony,
// complementary, robust): *q_ES = TriadInit(acc, mag_uT); false while the sample has no usable
// gravity (the filter waits for one).
bool StartFromTriad(const Vec3& acc, const Vec3& mag_uT, Quat* q_ES);

// A filter parameter that must be finite and >= 0: std::invalid_argument
// "<params>.<field> = <value>: must be finite and >= 0" otherwise.
void RequireFiniteNonNegative(const char* params, const char* field, double value);

class OrientationFilter {
 public:
  virtual ~OrientationFilter() = default;
  virtual std::string_view Name() const = 0;
  // Forget everything; the next Update() initialises again.
  virtual void Reset() = 0;
  // One sample: gyr [rad/s], acc [m/s^2], mag [uT], dt [s] since the previous sample.
  virtual void Update(const Vec3& gyr, const Vec3& acc, const Vec3& mag_uT, double dt_s) = 0;
  // Current estimate q_ES.
  virtual Quat q_ES() const = 0;
};

// Runs `filter` from its reset state over the series and returns q_ES at every sample.
std::vector<Quat> EstimateBatch(OrientationFilter& filter, const ImuSeries& imu);

// Names of the filters MakeFilter knows: the 9D filters of the registry (rfu/filter_registry.h),
// then each one's 6D mode "<name>_6d" (rfu/magnetometer_free_filter.h). "truth" is not among them:
// it needs the simulation's truth and lives in the estimation pipeline.
std::vector<std::string> FilterNames();
// The pseudo-filter that returns a simulated dataset's true q_WS (eval/orientation.h): the
// pipeline's self-check.
inline constexpr const char* kTruthFilterName = "truth";
// Every name accepted where a dataset's orientations are estimated (`--filter`, `--filters` of
// filter-eval excepted, scenario `analysis.filter`, sweep `filter`): FilterNames() and
// kTruthFilterName.
std::vector<std::string> AnalysisFilterNames();
// A filter with default parameters by name (rfu/filter_registry.h: with parameters); throws
// std::invalid_argument naming the value otherwise.
std::unique_ptr<OrientationFilter> MakeFilter(std::string_view name);

}  // namespace rfu
