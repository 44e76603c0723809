#include "grancorr/analyze/correlation/correlator.hpp"

#include "grancorr/analyze/correlation/hybrid_correlation.hpp"
#include "grancorr/analyze/correlation/pair_correlation.hpp"

namespace grancorr::analyze {

namespace {

class Direct final : public Correlator {
 public:
  Direct(const CorrelationBinning& b, int threads) : c_(b, threads) {}
  void compute(const ForceFrame& frame, FrameHistogram& h, FrameStructureFactor&) override { c_.compute(frame, h); }
  [[nodiscard]] CorrelationMethod method() const noexcept override { return CorrelationMethod::direct; }

 private:
  DirectCorrelator c_;
};

class Fft final : public Correlator {
 public:
  Fft(const CorrelationBinning& b, const FftOptions& fft, const formats::LeesEdwardsBox& box)
      : c_(b, fft), sk_(c_.sk_binning(box)) {
    c_.set_sk_binning(sk_);
  }
  void compute(const ForceFrame& frame, FrameHistogram& h, FrameStructureFactor& sk) override {
    c_.compute(frame, h, &sk);
  }
  [[nodiscard]] CorrelationMethod method() const noexcept override { return CorrelationMethod::fft; }
  [[nodiscard]] std::optional<StructureFactorBinning> structure_factor() const override { return sk_; }
  [[nodiscard]] const FftOptions* grid() const noexcept override { return &c_.options(); }

 private:
  FftCorrelator c_;
  StructureFactorBinning sk_;
};

class Hybrid final : public Correlator {
 public:
  Hybrid(const CorrelationBinning& b, const FftOptions& fft, double l_split, int threads,
         const formats::LeesEdwardsBox& box)
      : c_(b, l_split, fft, threads), sk_(c_.sk_binning(box)) {
    c_.set_sk_binning(sk_);
  }
  void compute(const ForceFrame& frame, FrameHistogram& h, FrameStructureFactor& sk) override {
    c_.compute(frame, h, &sk);
  }
  [[nodiscard]] CorrelationMethod method() const noexcept override { return CorrelationMethod::hybrid; }
  [[nodiscard]] std::optional<StructureFactorBinning> structure_factor() const override { return sk_; }
  [[nodiscard]] const FftOptions* grid() const noexcept override { return &c_.fft_options(); }
  [[nodiscard]] std::optional<Split> split() const override { return Split{c_.split_bins(), c_.split_length()}; }

 private:
  HybridCorrelator c_;
  StructureFactorBinning sk_;
};

}  // namespace

std::unique_ptr<Correlator> make_correlator(CorrelationMethod method, const CorrelationBinning& binning,
                                            const FftOptions& fft, double l_split, int threads,
                                            const formats::LeesEdwardsBox& box) {
  switch (method) {
    case CorrelationMethod::fft:
      return std::make_unique<Fft>(binning, fft, box);
    case CorrelationMethod::hybrid:
      return std::make_unique<Hybrid>(binning, fft, l_split, threads, box);
    case CorrelationMethod::direct:
      break;
  }
  return std::make_unique<Direct>(binning, threads);
}

}  // namespace grancorr::analyze
