#pragma once
// Seeded random streams. One stream per noise source (and per IMU, per trial), each seeded from the
// scenario seed and the stream's name, so that turning one effect off never changes another's draws
// and the same seed gives the same bytes on every platform and thread count.
//
// The engine is std::mt19937_64, whose output sequence the C++ standard fixes; normal deviates come
// from Boost.Random's ziggurat (rng.cc), not std::normal_distribution, whose algorithm differs
// between standard libraries. Generator version 1 (datasets before 2026-12-25) drew them by
// Box-Muller.

#include <cstdint>
#include <random>
#include <string_view>

namespace simgen {

// SplitMix64 finaliser: a well-mixed 64-bit function of its input.
std::uint64_t Mix64(std::uint64_t x);
// Seed of the stream `name` under `parent` (FNV-1a over the name, mixed with the parent seed).
std::uint64_t DeriveSeed(std::uint64_t parent, std::string_view name);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal N(0, 1): Boost.Random's ziggurat (generator version 2), for the streams drawn
  // per sample or frame (sensor noise, bias processes, jitter, encoder and marker noise).
  double Normal();
  // Standard normal N(0, 1) by Box-Muller (generator version 1's draws, unchanged), for the draws
  // that make a scenario's realisation once: devices, subjects, postures, offsets, placements,
  // markers and the field's random patterns. They keep the values their calibrations rest on (the
  // floor fields' de Vries 2009 strengths were fitted on these patterns). A stream uses one of the
  // two, not both.
  double BoxMullerNormal();
  // Advances the stream past one Normal(): the draws after it are those that follow a Normal().
  // (The ziggurat takes a varying number of engine steps per value, so this draws it and discards
  // it; one engine step for most values.)
  void SkipNormal();

 private:
  std::mt19937_64 engine_;
  bool have_spare_ = false;  // BoxMullerNormal: the pair's second value, spare_, is next
  double spare_ = 0.0;
};

}  // namespace simgen
