#include "grancorr/analyze/correlation/correlation_result.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace grancorr::analyze {

CorrelationBinning CorrelationBinning::make(double l_max, double dl, int n_theta) {
  if (!(dl > 0.0) || !std::isfinite(dl)) throw std::invalid_argument("--dl must be a positive number");
  if (!(l_max > 0.0) || !std::isfinite(l_max)) throw std::invalid_argument("--lmax must be a positive number");
  if (n_theta < 1 || n_theta > 3600) throw std::invalid_argument("--ntheta must be in [1, 3600]");
  // A tolerance of 1e-9 relative keeps l_max = 10, dl = 0.1 at 100 bins despite rounding.
  const double n = std::floor(l_max / dl * (1.0 + 1e-9));
  if (n < 1.0)
    throw std::invalid_argument("--dl (" + std::to_string(dl) + ") exceeds --lmax (" + std::to_string(l_max) + ")");
  if (n > 1e7) throw std::invalid_argument("--lmax/--dl gives more than 10^7 bins");
  CorrelationBinning b;
  b.dl = dl;
  b.n_l = static_cast<int>(n);
  b.n_theta = n_theta;
  return b;
}

double CorrelationBinning::annulus_area(int il) const noexcept {
  const double l0 = dl * il;
  const double l1 = dl * (il + 1);
  return std::numbers::pi * (l1 * l1 - l0 * l0);
}

double CorrelationBinning::bin_area(int il) const noexcept { return annulus_area(il) / n_theta; }

const char* time_average_name(TimeAverage t) noexcept { return t == TimeAverage::pooled ? "pooled" : "per-frame"; }

TimeAverage parse_time_average(const std::string& name) {
  if (name == "per-frame") return TimeAverage::per_frame;
  if (name == "pooled") return TimeAverage::pooled;
  throw std::invalid_argument("time average '" + name + "': expected per-frame or pooled");
}

double CorrelationBinning::theta_center(int it) const noexcept { return std::numbers::pi * (it + 0.5) / n_theta; }

ForceFrame make_force_frame(const formats::LeesEdwardsBox& box, const std::vector<double>& position,
                            const std::vector<double>& force, const std::vector<std::int32_t>& pairs) {
  if (position.size() % 2 != 0 || force.size() != position.size()) {
    throw std::invalid_argument("make_force_frame: position and force must both hold 2N values (got " +
                                std::to_string(position.size()) + " and " + std::to_string(force.size()) + ")");
  }
  if (pairs.size() % 2 != 0) throw std::invalid_argument("make_force_frame: contact pairs must hold 2K values");
  const std::size_t n = position.size() / 2;
  std::vector<unsigned char> in(n, 0);
  for (auto p : pairs) {
    if (p < 0 || static_cast<std::size_t>(p) >= n) {
      throw std::invalid_argument("make_force_frame: contact index " + std::to_string(p) + " outside [0, " +
                                  std::to_string(n) + ")");
    }
    in[static_cast<std::size_t>(p)] = 1;
  }
  ForceFrame f;
  f.box = box;
  const auto m = static_cast<std::size_t>(std::count(in.begin(), in.end(), 1));
  f.x.reserve(m);
  f.y.reserve(m);
  f.fx.reserve(m);
  f.fy.reserve(m);
  for (std::size_t i = 0; i < n; ++i) {
    if (!in[i]) continue;
    f.x.push_back(position[2 * i]);
    f.y.push_back(position[2 * i + 1]);
    f.fx.push_back(force[2 * i]);
    f.fy.push_back(force[2 * i + 1]);
  }
  return f;
}

std::vector<double> forces_from_contacts(std::size_t grains, const std::vector<std::int32_t>& pairs,
                                         const std::vector<double>& normal, const std::vector<double>& force_normal,
                                         const std::vector<double>& force_tangential) {
  const std::size_t K = force_normal.size();
  if (pairs.size() != 2 * K || normal.size() != 2 * K || (!force_tangential.empty() && force_tangential.size() != K)) {
    throw std::invalid_argument("forces_from_contacts: contact columns of different lengths");
  }
  std::vector<double> F(2 * grains, 0.0);
  for (std::size_t k = 0; k < K; ++k) {
    const auto i = static_cast<std::size_t>(pairs[2 * k]);
    const auto j = static_cast<std::size_t>(pairs[2 * k + 1]);
    if (i >= grains || j >= grains) throw std::invalid_argument("forces_from_contacts: contact index out of range");
    const double nx = normal[2 * k], ny = normal[2 * k + 1];
    const double ft = force_tangential.empty() ? 0.0 : force_tangential[k];
    const double fx = force_normal[k] * nx - ft * ny;
    const double fy = force_normal[k] * ny + ft * nx;
    F[2 * j] += fx;
    F[2 * j + 1] += fy;
    F[2 * i] -= fx;
    F[2 * i + 1] -= fy;
  }
  return F;
}

double max_relative_force_deviation(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("max_relative_force_deviation: sizes differ");
  double worst = 0.0, s2 = 0.0;
  for (std::size_t i = 0; i + 1 < a.size(); i += 2) {
    worst = std::max(worst, std::hypot(a[i] - b[i], a[i + 1] - b[i + 1]));
    s2 += a[i] * a[i] + a[i + 1] * a[i + 1];
  }
  const double rms = std::sqrt(s2 / static_cast<double>(std::max<std::size_t>(a.size() / 2, 1)));
  return rms > 0.0 ? worst / rms : (worst > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
}

double integral_ratio(const CorrelationBinning& b, const std::vector<double>& C, int n) {
  n = std::min({n, b.n_l, static_cast<int>(C.size())});
  double num = 0.0;
  double den = 0.0;
  for (int il = 0; il < n; ++il) {
    num += b.l_center(il) * C[static_cast<std::size_t>(il)];
    den += C[static_cast<std::size_t>(il)];
  }
  return num / den;
}

namespace {
std::size_t default_max_blocks(std::size_t width) {
  // Bound the stored blocks to ~64 MB; between 16 and 128 blocks.
  const double budget = 64e6 / (8.0 * static_cast<double>(width));
  return static_cast<std::size_t>(std::clamp(budget, 16.0, 128.0));
}
}  // namespace

CorrelationAccumulator::CorrelationAccumulator(const CorrelationBinning& binning, std::size_t max_blocks)
    : binning_(binning),
      blocks_(4 * binning.bins() + 3, max_blocks ? max_blocks : default_max_blocks(4 * binning.bins() + 3)) {
  if (binning.n_l < 1 || binning.n_theta < 1) throw std::invalid_argument("CorrelationAccumulator: empty binning");
}

void CorrelationAccumulator::add(const FrameHistogram& h) {
  const std::size_t nb = binning_.bins();
  if (h.pair_sum.size() != nb || h.pair_count.size() != nb) {
    throw std::invalid_argument("CorrelationAccumulator::add: histogram does not match the binning");
  }
  if (!(h.norm > 0.0) || !(h.grains > 0.0)) {  // no contacting grain (or all forces zero)
    ++skipped_;
    return;
  }
  scratch_.assign(4 * nb + 3, 0.0);
  double I0 = 0.0;
  double I1 = 0.0;
  for (int il = 0; il < binning_.n_l; ++il) {
    const double inv = 1.0 / (binning_.bin_area(il) * h.norm);
    double ciso = 0.0;
    for (int it = 0; it < binning_.n_theta; ++it) {
      const std::size_t k = binning_.index(il, it);
      const double c = h.pair_sum[k] * inv;
      scratch_[k] = c;
      ciso += c;
    }
    ciso /= binning_.n_theta;
    I0 += ciso * binning_.dl;
    I1 += ciso * binning_.l_center(il) * binning_.dl;
  }
  std::copy(h.pair_sum.begin(), h.pair_sum.end(), scratch_.begin() + static_cast<std::ptrdiff_t>(nb));
  std::copy(h.pair_count.begin(), h.pair_count.end(), scratch_.begin() + static_cast<std::ptrdiff_t>(2 * nb));
  const double inv_FF = h.grains / h.norm;  // 1/⟨F·F⟩_t
  for (std::size_t k = 0; k < nb; ++k) scratch_[3 * nb + k] = h.pair_sum[k] * inv_FF;
  scratch_[4 * nb] = h.norm;
  scratch_[4 * nb + 1] = h.grains;
  scratch_[4 * nb + 2] = 1.0;
  blocks_.add(scratch_);
  ++frames_;
  frame_norm_.push_back(h.norm);
  frame_grains_.push_back(h.grains);
  frame_I0_.push_back(I0);
  frame_I1_.push_back(I1);
}

void CorrelationAccumulator::merge(const CorrelationAccumulator& later) {
  if (!(later.binning_ == binning_)) throw std::invalid_argument("CorrelationAccumulator::merge: different binning");
  blocks_.merge(later.blocks_);
  frames_ += later.frames_;
  skipped_ += later.skipped_;
  frame_norm_.insert(frame_norm_.end(), later.frame_norm_.begin(), later.frame_norm_.end());
  frame_grains_.insert(frame_grains_.end(), later.frame_grains_.begin(), later.frame_grains_.end());
  frame_I0_.insert(frame_I0_.end(), later.frame_I0_.begin(), later.frame_I0_.end());
  frame_I1_.insert(frame_I1_.end(), later.frame_I1_.begin(), later.frame_I1_.end());
}

CorrelationResult CorrelationAccumulator::finish(TimeAverage time_average) const {
  CorrelationResult r;
  r.binning = binning_;
  r.time_average = time_average;
  r.frames = frames_;
  r.skipped_frames = skipped_;
  r.frame_norm = frame_norm_;
  r.frame_grains = frame_grains_;
  r.frame_I0 = frame_I0_;
  r.frame_I1 = frame_I1_;
  if (frames_ == 0) {
    throw std::runtime_error("no frame with contacting grains: the correlation is undefined");
  }
  // Block length from the slowest of the monitored per-frame scalars.
  double tau = 0.5;
  for (const auto* s : {&frame_norm_, &frame_I0_, &frame_I1_})
    tau = std::max(tau, support::integrated_autocorrelation_time(*s));
  r.blocks.tau_int = tau;
  r.blocks.target_length = support::min_block_length(tau);
  r.blocks.stored_base_length = blocks_.base_length();
  const support::BlockGroups groups = support::group_blocks(blocks_, r.blocks.target_length);
  r.blocks.n_blocks = groups.size();
  r.blocks.block_length = blocks_.frames() / static_cast<double>(std::max<std::size_t>(groups.size(), 1));

  const std::size_t nb = binning_.bins();
  const std::size_t nl = static_cast<std::size_t>(binning_.n_l);
  const std::size_t nt = static_cast<std::size_t>(binning_.n_theta);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto ratio = [nan](double a, double b) { return b > 0.0 ? a / b : nan; };

  // Columns of the totals T (see blocks_): C_t, pair sum, pair count, pair sum/⟨F·F⟩_t per bin,
  // then Σ F·F, grains, frames.
  const bool pooled = time_average == TimeAverage::pooled;
  const std::size_t iN = 4 * nb, ig = 4 * nb + 1, iF = 4 * nb + 2;
  // C and C_pair of one (ℓ,θ) bin k from totals T (docs/analyses/corr.md, time average).
  auto C_of = [&](std::span<const double> T, std::size_t k) {
    return pooled ? T[nb + k] / (binning_.bin_area(static_cast<int>(k / nt)) * T[iN]) : T[k] / T[iF];
  };
  auto C_pair_of = [&](std::span<const double> T, std::size_t k) {
    return pooled ? ratio(T[nb + k], T[2 * nb + k]) / ratio(T[iN], T[ig]) : ratio(T[3 * nb + k], T[2 * nb + k]);
  };
  // Anisotropic estimates: [C | C_pair | count | sum] per (ℓ,θ) bin.
  const auto aniso = support::jackknife(groups, [&](std::span<const double> T, std::vector<double>& out) {
    out.assign(4 * nb, 0.0);
    const double F = T[iF];
    for (std::size_t k = 0; k < nb; ++k) {
      out[k] = C_of(T, k);
      out[nb + k] = C_pair_of(T, k);
      out[2 * nb + k] = T[2 * nb + k] / F;
      out[3 * nb + k] = T[nb + k] / F;
    }
  });
  // Isotropic: sum over θ (C_iso = angular mean of C(ℓ,θ)). The sums over θ of ℓ bin il in
  // totals T of the C, C_pair-numerator and count columns:
  struct ThetaSums {
    double c = 0.0, s = 0.0, n = 0.0, q = 0.0;
  };
  auto theta_sums = [nb, nt](std::span<const double> T, std::size_t il) {
    ThetaSums t;
    for (std::size_t it = 0; it < nt; ++it) {
      const std::size_t k = il * nt + it;
      t.c += T[k];
      t.s += T[nb + k];
      t.n += T[2 * nb + k];
      t.q += T[3 * nb + k];
    }
    return t;
  };
  // The isotropic C and C_pair of ℓ bin il from totals T and their θ sums t.
  auto C_iso_of = [&](std::span<const double> T, const ThetaSums& t, std::size_t il) {
    return pooled ? t.s / (binning_.annulus_area(static_cast<int>(il)) * T[iN]) : t.c / static_cast<double>(nt) / T[iF];
  };
  auto C_pair_iso_of = [&](std::span<const double> T, const ThetaSums& t) {
    return pooled ? ratio(t.s, t.n) / ratio(T[iN], T[ig]) : ratio(t.q, t.n);
  };
  const auto iso = support::jackknife(groups, [&](std::span<const double> T, std::vector<double>& out) {
    out.assign(4 * nl, 0.0);
    const double F = T[iF];
    for (std::size_t il = 0; il < nl; ++il) {
      const ThetaSums t = theta_sums(T, il);
      out[il] = C_iso_of(T, t, il);
      out[nl + il] = C_pair_iso_of(T, t);
      out[2 * nl + il] = t.n / F;
      out[3 * nl + il] = t.s / F;
    }
  });
  auto split = [](const support::JackknifeResult& j, std::size_t part, std::size_t n) {
    Estimate e;
    e.value.assign(j.value.begin() + static_cast<std::ptrdiff_t>(part * n),
                   j.value.begin() + static_cast<std::ptrdiff_t>((part + 1) * n));
    e.error.assign(j.error.begin() + static_cast<std::ptrdiff_t>(part * n),
                   j.error.begin() + static_cast<std::ptrdiff_t>((part + 1) * n));
    return e;
  };
  r.C_theta = split(aniso, 0, nb);
  r.C_pair_theta = split(aniso, 1, nb);
  r.pair_count_theta = split(aniso, 2, nb);
  r.pair_sum_theta = split(aniso, 3, nb);
  r.C = split(iso, 0, nl);
  r.C_pair = split(iso, 1, nl);
  r.pair_count = split(iso, 2, nl);
  r.pair_sum = split(iso, 3, nl);
  // A bin that no FFT grid lag reaches (in some frame: fft below the grid spacing, hybrid beyond
  // the split) comes out of the histograms as NaN. It is stored as empty, as FORMAT.md says: no
  // pair counted there (pair_count, pair_sum 0), C and C_pair NaN; xi, aniso and plot skip it.
  const auto mark_empty = [nan](Estimate& C, Estimate& C_pair, Estimate& count, Estimate& sum) {
    for (std::size_t k = 0; k < count.value.size(); ++k) {
      if (std::isfinite(count.value[k])) continue;
      count.value[k] = count.error[k] = sum.value[k] = sum.error[k] = 0.0;
      C.value[k] = C.error[k] = C_pair.value[k] = C_pair.error[k] = nan;
    }
  };
  mark_empty(r.C_theta, r.C_pair_theta, r.pair_count_theta, r.pair_sum_theta);
  mark_empty(r.C, r.C_pair, r.pair_count, r.pair_sum);

  double Tn = 0.0, TN = 0.0, TF = 0.0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::span<const double> s = groups.sums[g];
    TN += s[iN];
    Tn += s[ig];
    TF += s[iF];
    for (std::size_t il = 0; il < nl; ++il) {
      const ThetaSums t = theta_sums(s, il);
      r.block_C.push_back(C_iso_of(s, t, il));
      r.block_C_pair.push_back(C_pair_iso_of(s, t));
    }
    for (std::size_t k = 0; k < nb; ++k) {
      r.block_C_theta.push_back(C_of(s, k));
      r.block_C_pair_theta.push_back(C_pair_of(s, k));
    }
    r.block_frames.push_back(s[iF]);
    r.block_weight.push_back(pooled ? s[iN] : s[iF]);  // the denominator of the block's C
  }
  r.mean_grains = Tn / TF;
  r.mean_norm = TN / TF;
  r.mean_FF = TN / Tn;
  return r;
}

}  // namespace grancorr::analyze
