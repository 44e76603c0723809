#pragma once
// Frame blocks of one run under MPI (scale-out): every rank computes the histograms of a
// contiguous block of the selected frames (rank_block), and rank 0 adds them to the accumulators
// in frame order: its own block as it goes, then the blocks of ranks 1, 2, ... streamed to it in
// messages of whole frames. The accumulators thus see the same histograms in the same order as a
// serial run, so the result equals the serial one bit for bit whenever each frame's histogram is
// computed the same way (same --threads for the direct method; FFTW_MEASURE plans may differ
// between processes, so FFT results agree to rounding). Rank 0 holds one message at a time; a
// rank > 0 keeps its block's histograms until reduce().
// Without MPI (or with one rank) add() goes straight to the accumulators and reduce() is a no-op.
#include <cstddef>
#include <vector>

#include "grancorr/analyze/correlation/correlation_result.hpp"
#include "grancorr/analyze/correlation/fft_correlation.hpp"
#include "grancorr/support/mpi_world.hpp"

namespace grancorr::analyze {

class FrameBlockReduction {
 public:
  // sk may be null (no S(k), the direct method). The accumulators are only touched on rank 0.
  FrameBlockReduction(const support::MpiWorld& world, CorrelationAccumulator& acc, StructureFactorAccumulator* sk);

  // The next frame of this rank's block. frame_sk is added to S(k) only for a frame with forces
  // (h.norm > 0), as the accumulator skips such frames too.
  void add(const FrameHistogram& h, const FrameStructureFactor* frame_sk);

  // Collective, once, after the last add() on every rank (and only when every rank's block
  // succeeded: agree first, e.g. with MpiWorld::first_error). Ranks > 0 send their frames;
  // rank 0 adds them in rank order.
  void reduce();

  [[nodiscard]] std::size_t frames_added() const noexcept { return frames_; }  // on this rank

 private:
  void add_local(const FrameHistogram& h, const FrameStructureFactor* frame_sk);
  void unpack_and_add(const std::vector<double>& message);

  const support::MpiWorld& world_;
  CorrelationAccumulator& acc_;
  StructureFactorAccumulator* sk_;
  std::vector<std::vector<double>> pending_;  // ranks > 0: messages of whole frames, in order
  std::size_t frames_ = 0;
  FrameHistogram h_;  // scratch for unpacking on rank 0
  FrameStructureFactor fsk_;
};

}  // namespace grancorr::analyze
