#pragma once
// Seeded random streams. One stream per noise source (and per IMU, per trial), each seeded from the
// scenario seed and the stream's name, so that turning one effect off never changes another's draws
// and the same seed gives the same bytes on every platform and thread count.
//
// The engine is std::mt19937_64, whose output sequence the C++ standard fixes; normal deviates come
// from our own Box-Muller transform because std::normal_distribution differs between standard
// libraries.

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
  // Standard normal N(0, 1).
  double Normal();
  // Advances the stream past one Normal() without computing it: the draws after it are those that
  // follow a Normal(). (Box-Muller gives two values per pair of uniforms; a pair whose both values
  // are skipped costs two engine steps, nothing more.)
  void SkipNormal();

 private:
  std::mt19937_64 engine_;
  bool have_spare_ = false;   // the second value of the current pair is next
  bool spare_ready_ = false;  // and spare_ holds it (else it is computed from u1_, u2_)
  double u1_ = 0.0, u2_ = 0.0, spare_ = 0.0;
};

}  // namespace simgen
