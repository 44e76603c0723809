#include "grancorr/analyze/correlation/frame_block_reduction.hpp"

#include <stdexcept>
#include <string>

namespace grancorr::analyze {

namespace {
// One frame in a message: [n_bins, n_sk, norm, grains, pair_sum[n_bins], pair_count[n_bins],
// sk_sum[n_sk], sk_modes[n_sk]] (n_sk = 0 without S(k)). Sizes travel with the frame, so a
// mismatch is caught instead of misread.
constexpr std::size_t header = 4;
// A message is closed once it exceeds this many values (32 MB): bounded memory at rank 0 and well
// inside MPI's int counts, few enough messages not to matter in time.
constexpr std::size_t message_values = std::size_t{4} << 20;

std::size_t to_size(double v) { return static_cast<std::size_t>(v); }
}  // namespace

FrameBlockReduction::FrameBlockReduction(const support::MpiWorld& world, CorrelationAccumulator& acc,
                                         StructureFactorAccumulator* sk)
    : world_(world), acc_(acc), sk_(sk) {}

void FrameBlockReduction::add_local(const FrameHistogram& h, const FrameStructureFactor* frame_sk) {
  acc_.add(h);
  if (sk_ && frame_sk && h.norm > 0.0) sk_->add(*frame_sk);
}

void FrameBlockReduction::add(const FrameHistogram& h, const FrameStructureFactor* frame_sk) {
  ++frames_;
  if (world_.rank() == 0) {
    add_local(h, frame_sk);
    return;
  }
  if (h.pair_count.size() != h.pair_sum.size() || (frame_sk && frame_sk->modes.size() != frame_sk->sum.size())) {
    throw std::invalid_argument("FrameBlockReduction::add: histogram arrays of different lengths");
  }
  if (pending_.empty() || pending_.back().size() > message_values) pending_.emplace_back();
  auto& m = pending_.back();
  const std::size_t nsk = frame_sk && sk_ ? frame_sk->sum.size() : 0;
  m.insert(m.end(), {static_cast<double>(h.pair_sum.size()), static_cast<double>(nsk), h.norm, h.grains});
  m.insert(m.end(), h.pair_sum.begin(), h.pair_sum.end());
  m.insert(m.end(), h.pair_count.begin(), h.pair_count.end());
  if (nsk) {
    m.insert(m.end(), frame_sk->sum.begin(), frame_sk->sum.end());
    m.insert(m.end(), frame_sk->modes.begin(), frame_sk->modes.end());
  }
}

void FrameBlockReduction::unpack_and_add(const std::vector<double>& m) {
  std::size_t p = 0;
  while (p < m.size()) {
    if (m.size() - p < header) throw std::runtime_error("FrameBlockReduction: truncated frame message");
    const std::size_t nb = to_size(m[p]), nsk = to_size(m[p + 1]);
    if (m.size() - p - header < 2 * nb + 2 * nsk)
      throw std::runtime_error("FrameBlockReduction: truncated frame message");
    h_.norm = m[p + 2];
    h_.grains = m[p + 3];
    auto at = m.begin() + static_cast<std::ptrdiff_t>(p + header);
    auto take = [&at](std::vector<double>& v, std::size_t n) {
      v.assign(at, at + static_cast<std::ptrdiff_t>(n));
      at += static_cast<std::ptrdiff_t>(n);
    };
    take(h_.pair_sum, nb);
    take(h_.pair_count, nb);
    take(fsk_.sum, nsk);
    take(fsk_.modes, nsk);
    add_local(h_, nsk ? &fsk_ : nullptr);
    p += header + 2 * nb + 2 * nsk;
  }
}

void FrameBlockReduction::reduce() {
  if (!world_.parallel()) return;
  // An empty message ends a rank's stream (a rank may have no frame at all).
  if (world_.rank() == 0) {
    for (int r = 1; r < world_.size(); ++r) {
      for (auto m = world_.receive(r); !m.empty(); m = world_.receive(r)) unpack_and_add(m);
    }
  } else {
    for (auto& m : pending_) {
      world_.send(m, 0);
      std::vector<double>().swap(m);  // free as we go
    }
    world_.send({}, 0);
  }
}

}  // namespace grancorr::analyze
