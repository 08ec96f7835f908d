#include "simgen/core/rng.h"

#include <boost/random/normal_distribution.hpp>
#include <cmath>

namespace simgen {

std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t DeriveSeed(std::uint64_t parent, std::string_view name) {
  std::uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a offset basis
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ull;
  }
  return Mix64(Mix64(parent) ^ h);
}

// The 53 bits fit a signed integer, whose conversion is one instruction (the unsigned one is not);
// the value is the same.
double Rng::Uniform() {
  return static_cast<double>(static_cast<std::int64_t>(engine_() >> 11)) * 0x1.0p-53;
}

// Boost.Random's ziggurat (Marsaglia & Tsang 2000 in Boost's 128-layer form, since Boost 1.56): one
// engine step and a table look-up for about 99 % of the draws; the wedges and the tail (exp, log)
// take more steps. Its tables are in the header, so the values depend only on the engine's
// sequence, Boost's version (Debian 12: 1.74) and, in the rare wedge and tail draws, the C
// library's exp and log. Generator version 2 (docs/dataset_format.md, "Generator version").
double Rng::Normal() { return boost::random::normal_distribution<double>(0.0, 1.0)(engine_); }

void Rng::SkipNormal() { static_cast<void>(Normal()); }

namespace {

// GCC's noipa (no inlining, cloning or interprocedural propagation); clang, which builds only the
// fuzz targets here (no dataset bytes are checked there), has no such attribute: noinline.
#if defined(__clang__)
#define RFULAB_NO_IPA __attribute__((noinline))
#else
#define RFULAB_NO_IPA [[gnu::noipa]]
#endif

// Box-Muller on (0, 1] x [0, 1): both values of the pair from one sin/cos evaluation. noipa: the
// compiler must not specialise it for a caller that needs one value (the sine alone might round
// otherwise than the sine of the joint evaluation), so every value comes from the same code.
RFULAB_NO_IPA void BoxMuller(double u1, double u2, double* first, double* second) {
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * 3.14159265358979323846 * u2;
  *second = r * std::sin(a);
  *first = r * std::cos(a);
}

}  // namespace

double Rng::BoxMullerNormal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - Uniform();
  const double u2 = Uniform();
  double first = 0.0;
  BoxMuller(u1, u2, &first, &spare_);
  have_spare_ = true;
  return first;
}

}  // namespace simgen
