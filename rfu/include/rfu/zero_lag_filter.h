#pragma once
// Visual3D's zero-lag Butterworth over a whole series (the optical reference's low-pass,
// docs/omc.md; the joint-centre fit's, rfu/joint_center.h), and the same filter over many channels
// that arrive frame by frame, in overlapping windows, so that a trial of any length is filtered in
// a bounded buffer.

#include <cstddef>
#include <vector>

namespace rfu {

// Zero-lag Butterworth low-pass (Visual3D's Lowpass_Filter): `passes` forward-backward runs of a
// 2nd-order Butterworth (bilinear transform, prewarped) whose cutoff is chosen so that the whole
// filter's gain at cutoff_hz is 1/sqrt(2); the line through the end samples is removed first and
// restored after; `reflected` samples are reflected (odd, about the end sample) at each end.
// Signals shorter than 2 samples are left alone. Throws std::invalid_argument for a cutoff not in
// (0, rate_hz / 2), passes < 1 or reflected < 0.
void ZeroLagButterworth(std::vector<double>* x, double rate_hz, double cutoff_hz, int passes = 1,
                        int reflected = 6);
// Its steady-state gain at f_hz: (1 + (tan(pi f / fs) / tan(pi f_p / fs))^4)^-passes, f_p the
// corrected per-pass cutoff.
double ZeroLagButterworthGain(double f_hz, double rate_hz, double cutoff_hz, int passes = 1);

// ZeroLagButterworth of `channels` series of n samples each, fed one frame (a sample of every
// channel) at a time. Each block of output frames is filtered over a window reaching `margin()`
// frames beyond it on both sides (the series' end treatment where the window reaches an end):
// the 2nd-order sections' transients from the window's edges decay by 1e-50 over the margin, so
// the outputs are ZeroLagButterworth's up to rounding, and a series that fits one window gives
// its values bit for bit. The buffer holds at most block + 2 margin frames, whatever n.
class ZeroLagStream {
 public:
  // `last`: each channel's last sample (the end line needs it before the series has arrived).
  // Throws std::invalid_argument as ZeroLagButterworth does, or for a `last` of another size.
  ZeroLagStream(std::size_t channels, std::size_t n, std::vector<double> last, double rate_hz,
                double cutoff_hz, int passes = 1, int reflected = 6);
  // Frame i of the series (channels values), in order; at most n frames.
  void Push(const double* frame);
  // The next filtered frame, in order, once its window has arrived: writes `channels` values and
  // returns true; false if it is not ready yet.
  bool Pop(double* frame);
  std::size_t margin() const { return margin_; }
  std::size_t block() const { return block_; }
  std::size_t buffered_frames() const { return in_.size() / channels_; }

 private:
  void FilterBlock();

  std::size_t channels_, n_;
  std::vector<double> first_, last_;
  double b0_ = 0, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  int passes_ = 1;
  std::size_t reflected_ = 0;  // min(reflected, n - 1)
  std::size_t margin_ = 0, block_ = 0;
  std::size_t pushed_ = 0;      // frames received
  std::size_t in_base_ = 0;     // the frame in_ starts with
  std::vector<double> in_;      // received frames from in_base_ (frame-major)
  std::size_t done_ = 0;        // frames filtered (the next block starts here)
  std::size_t popped_ = 0;      // frames handed out
  std::vector<double> out_;     // filtered frames [popped_, done_) (frame-major)
  std::size_t out_base_ = 0;    // the frame out_ starts with
  std::vector<double> window_;  // one channel of the window being filtered
};

}  // namespace rfu
