#include "grancorr/analyze/correlation/fft_correlation.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "grancorr/analyze/correlation/pair_correlation.hpp"
#include "grancorr/formats/names.hpp"
#include "grancorr/support/worker_team.hpp"

namespace grancorr::analyze {

namespace {
constexpr formats::Named<Assignment> assignment_names[] = {
    {"ngp", Assignment::ngp}, {"cic", Assignment::cic}, {"tsc", Assignment::tsc}, {"pcs", Assignment::pcs}};
}  // namespace

Assignment parse_assignment(const std::string& name) {
  if (const auto a = formats::value_of(assignment_names, name)) return *a;
  throw std::invalid_argument("--assignment '" + name + "': expected ngp, cic, tsc or pcs");
}

const char* assignment_name(Assignment a) noexcept { return formats::name_of(assignment_names, a).data(); }

StructureFactorBinning StructureFactorBinning::make(double Lx, double Ly, int grid, int n_theta) {
  StructureFactorBinning b;
  b.dk = 2.0 * std::numbers::pi / std::max(Lx, Ly);
  // Inscribed radius of the Nyquist region |n_a| ≤ M/2 for the worst offset |Δ'| = Lx/2.
  const double kmax = std::numbers::pi * grid / std::max(Lx, std::hypot(0.5 * Lx, Ly));
  b.n_k = std::max(1, static_cast<int>(std::floor(kmax / b.dk + 0.5)));
  b.n_theta = n_theta;
  return b;
}

// ---------------------------------------------------------------------------------------------
StructureFactorAccumulator::StructureFactorAccumulator(const StructureFactorBinning& b)
    : binning_(b), blocks_(2 * b.bins() + static_cast<std::size_t>(b.n_k) + 1, 128) {}

void StructureFactorAccumulator::add(const FrameStructureFactor& f) {
  const std::size_t nb = binning_.bins();
  if (f.sum.size() != nb || f.modes.size() != nb)
    throw std::invalid_argument("StructureFactorAccumulator: wrong binning");
  const auto nk = static_cast<std::size_t>(binning_.n_k), nt = static_cast<std::size_t>(binning_.n_theta);
  std::vector<double> row(2 * nb + nk + 1, 0.0);
  for (std::size_t k = 0; k < nb; ++k) {
    row[k] = f.modes[k] > 0 ? f.sum[k] / f.modes[k] : 0.0;
    row[nb + k] = f.modes[k];
  }
  // The frame's isotropic S per |k| bin: the mean over all its modes (every angle).
  for (std::size_t ik = 0; ik < nk; ++ik) {
    double s = 0.0, m = 0.0;
    for (std::size_t it = 0; it < nt; ++it) {
      s += f.sum[ik * nt + it];
      m += f.modes[ik * nt + it];
    }
    row[2 * nb + ik] = m > 0 ? s / m : 0.0;
  }
  row[2 * nb + nk] = 1.0;
  blocks_.add(row);
  ++frames_;
}

void StructureFactorAccumulator::merge(const StructureFactorAccumulator& later) {
  if (!(later.binning_ == binning_))
    throw std::invalid_argument("StructureFactorAccumulator::merge: different binning");
  blocks_.merge(later.blocks_);
  frames_ += later.frames_;
}

StructureFactorResult StructureFactorAccumulator::finish(double block_length) const {
  StructureFactorResult r;
  r.binning = binning_;
  r.frames = frames_;
  const std::size_t nb = binning_.bins();
  const auto nk = static_cast<std::size_t>(binning_.n_k);
  const auto nt = static_cast<std::size_t>(binning_.n_theta);
  const auto groups = support::group_blocks(blocks_, block_length);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // S per |k| bin: the mean over frames of each frame's mean over its modes (frames weigh
  // equally; linear in the frames, so the block means below average back to S exactly).
  const double nan_if_empty = nan;
  const auto j = support::jackknife(groups, [&](std::span<const double> T, std::vector<double>& out) {
    out.assign(nk + nb + nk, 0.0);
    const double F = T[2 * nb + nk];
    for (std::size_t ik = 0; ik < nk; ++ik) {
      double m = 0.0;
      for (std::size_t it = 0; it < nt; ++it) {
        const std::size_t k = ik * nt + it;
        m += T[nb + k] / F;
        out[nk + k] = T[nb + k] > 0 ? T[k] / F : nan_if_empty;
      }
      out[ik] = m > 0 ? T[2 * nb + ik] / F : nan_if_empty;
      out[nk + nb + ik] = m;
    }
  });
  // Block means of S (one row per block group, as /corr/blocks/C), for the block bootstrap of
  // the Ornstein–Zernike ξ.
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& T = groups.sums[g];
    const double F = T[2 * nb + nk];
    for (std::size_t ik = 0; ik < nk; ++ik) {
      double m = 0.0;
      for (std::size_t it = 0; it < nt; ++it) m += T[nb + ik * nt + it];
      r.block_S.push_back(m > 0 ? T[2 * nb + ik] / F : nan);
    }
    r.block_frames.push_back(F);
  }
  r.S.assign(j.value.begin(), j.value.begin() + static_cast<std::ptrdiff_t>(nk));
  r.S_err.assign(j.error.begin(), j.error.begin() + static_cast<std::ptrdiff_t>(nk));
  r.S_theta.assign(j.value.begin() + static_cast<std::ptrdiff_t>(nk),
                   j.value.begin() + static_cast<std::ptrdiff_t>(nk + nb));
  r.modes.assign(j.value.begin() + static_cast<std::ptrdiff_t>(nk + nb), j.value.end());
  return r;
}

// ---------------------------------------------------------------------------------------------
namespace {

using cplx = std::complex<double>;

// Weights of the order-p B-spline window at grid coordinate u on nodes i0, i0+1, ..., i0+p−1.
inline int axis_weights(double u, int p, double* w) {
  switch (p) {
    case 1: {
      w[0] = 1.0;
      return static_cast<int>(std::floor(u + 0.5));
    }
    case 2: {
      const double c = std::floor(u);
      const double f = u - c;
      w[0] = 1.0 - f;
      w[1] = f;
      return static_cast<int>(c);
    }
    case 3: {
      const double c = std::floor(u + 0.5);
      const double d = u - c;
      w[0] = 0.5 * (0.5 - d) * (0.5 - d);
      w[1] = 0.75 - d * d;
      w[2] = 0.5 * (0.5 + d) * (0.5 + d);
      return static_cast<int>(c) - 1;
    }
    default: {
      const double c = std::floor(u);
      const double f = u - c;
      const double f2 = f * f, f3 = f2 * f;
      w[0] = (1.0 - f) * (1.0 - f) * (1.0 - f) / 6.0;
      w[1] = (4.0 - 6.0 * f2 + 3.0 * f3) / 6.0;
      w[2] = (1.0 + 3.0 * f + 3.0 * f2 - 3.0 * f3) / 6.0;
      w[3] = f3 / 6.0;
      return static_cast<int>(c) - 1;
    }
  }
}

inline int wrapi(int i, int M) {
  i %= M;
  return i < 0 ? i + M : i;
}

inline double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

// Runs fn(t) for t = 0 … n−1 on the correlator's kept threads (made at the first parallel stage).
template <class F>
void parallel(std::unique_ptr<support::WorkerTeam>& pool, int T, int n, F&& fn) {
  if (n <= 1) {
    fn(0);
    return;
  }
  if (!pool) pool = std::make_unique<support::WorkerTeam>(T);
  pool->run([&](int t) {
    if (t < n) fn(t);
  });
}

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

struct FftCorrelator::Impl {
  int M = 0, p = 1, T = 1;
  bool interlace = false, compensate = true;
  std::size_t nr = 0, nc = 0;
  int nfields = 3;  // fx, fy, indicator; ×2 with interlacing
  std::vector<double*> real;
  std::vector<fftw_complex*> spec;
  fftw_complex* PF = nullptr;
  fftw_complex* P1 = nullptr;
  double* RF = nullptr;
  double* R1 = nullptr;
  fftw_plan r2c = nullptr, c2r = nullptr;
  std::vector<double> comp;  // 1/W² per mode (or 1)
  std::vector<cplx> phase;   // interlacing phase per mode
  // Self stencils: a grain's own-window autocorrelation is symmetric in each lag separately, so
  // only the lags 0..p−1 per axis are kept (p × p, grids 1 and 2 summed), for q = F·F and q = 1;
  // their transform is then a sum of cosines (cosw[k][l] = 1 for l = 0, 2 cos(2πkl/M) else).
  // Cross stencils (interlacing, grid 1 → grid 2): (2p+1)² with offset p, not symmetric.
  int S = 0;
  std::vector<double> sFh, s1h, xF12, x112;
  std::vector<double> cosw;       // [M][p]
  std::vector<cplx> cross_phase;  // interlacing only: [M][S], e^{−2πi k (l−p)/M}
  // lag map cache
  double cached_D = std::numeric_limits<double>::quiet_NaN();
  double cached_Lx = 0, cached_Ly = 0;
  std::vector<std::int32_t> lag_bin;
  std::vector<double> lag_count;
  // S(k)
  StructureFactorBinning skb;
  double sk_D = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::int32_t> mode_bin;
  std::unique_ptr<support::WorkerTeam> pool;  // ≤ T threads for the stages of compute()

  ~Impl() {
    for (auto* r : real) fftw_free(r);
    for (auto* c : spec) fftw_free(c);
    fftw_free(PF);
    fftw_free(P1);
    fftw_free(RF);
    fftw_free(R1);
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    if (r2c) fftw_destroy_plan(r2c);
    if (c2r) fftw_destroy_plan(c2r);
  }
};

FftCorrelator::FftCorrelator(const CorrelationBinning& binning, const FftOptions& options)
    : binning_(binning), options_(options), impl_(std::make_unique<Impl>()) {
  auto& I = *impl_;
  if (options.grid < 8 || options.grid % 2 != 0 || options.grid > 16384) {
    throw std::invalid_argument("--grid " + std::to_string(options.grid) + ": expected an even size in [8, 16384]");
  }
  I.M = options.grid;
  I.p = static_cast<int>(options.assignment);
  I.interlace = options.interlace;
  I.compensate = options.compensate;
  I.T = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto M = static_cast<std::size_t>(I.M);
  I.nr = M * M;
  I.nc = M * (M / 2 + 1);
  I.nfields = I.interlace ? 6 : 3;
  for (int f = 0; f < I.nfields; ++f) {
    I.real.push_back(fftw_alloc_real(I.nr));
    I.spec.push_back(fftw_alloc_complex(I.nc));
  }
  I.PF = fftw_alloc_complex(I.nc);
  I.P1 = fftw_alloc_complex(I.nc);
  I.RF = fftw_alloc_real(I.nr);
  I.R1 = fftw_alloc_real(I.nr);
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    // MEASURE finds faster plans; it overwrites the arrays, which are filled per frame anyway.
    const unsigned flags = I.M <= 1024 ? FFTW_MEASURE : FFTW_ESTIMATE;
    I.r2c = fftw_plan_dft_r2c_2d(I.M, I.M, I.real[0], I.spec[0], flags);
    I.c2r = fftw_plan_dft_c2r_2d(I.M, I.M, I.PF, I.RF, flags);
  }
  if (!I.r2c || !I.c2r) throw std::runtime_error("FFTW could not plan a " + std::to_string(I.M) + "² transform");
  I.comp.assign(I.nc, 1.0);
  I.phase.assign(I.nc, cplx(1.0, 0.0));
  const std::size_t h2 = M / 2 + 1;
  for (std::size_t k1 = 0; k1 < M; ++k1) {
    const double k1s = k1 < M / 2 ? static_cast<double>(k1) : static_cast<double>(k1) - static_cast<double>(M);
    for (std::size_t k2 = 0; k2 < h2; ++k2) {
      const double k2s = static_cast<double>(k2);
      const double w = std::pow(sinc(std::numbers::pi * k1s / I.M) * sinc(std::numbers::pi * k2s / I.M), I.p);
      if (I.compensate) I.comp[k1 * h2 + k2] = 1.0 / (w * w);
      I.phase[k1 * h2 + k2] = std::polar(1.0, std::numbers::pi * (k1s + k2s) / I.M);
    }
  }
  I.S = 2 * I.p + 1;
  I.cosw.resize(M * static_cast<std::size_t>(I.p));
  for (std::size_t k = 0; k < M; ++k)
    for (int l = 0; l < I.p; ++l)
      I.cosw[k * static_cast<std::size_t>(I.p) + static_cast<std::size_t>(l)] =
          l == 0 ? 1.0 : 2.0 * std::cos(2.0 * std::numbers::pi * static_cast<double>(k) * l / I.M);
  if (I.interlace) {
    const auto SZ = static_cast<std::size_t>(I.S);
    I.cross_phase.resize(M * SZ);
    for (std::size_t k = 0; k < M; ++k)
      for (int l = 0; l < I.S; ++l)
        I.cross_phase[k * SZ + static_cast<std::size_t>(l)] =
            std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(k) * (l - I.p) / I.M);
  }
  I.skb = StructureFactorBinning{};
}

FftCorrelator::~FftCorrelator() = default;

const std::vector<double>& FftCorrelator::lag_counts() const noexcept { return impl_->lag_count; }

StructureFactorBinning FftCorrelator::sk_binning(const formats::LeesEdwardsBox& box) const {
  return StructureFactorBinning::make(box.Lx, box.Ly, impl_->M, binning_.n_theta);
}

void FftCorrelator::set_sk_binning(const StructureFactorBinning& b) {
  impl_->skb = b;
  impl_->sk_D = std::numeric_limits<double>::quiet_NaN();
}

void FftCorrelator::compute(const ForceFrame& f, FrameHistogram& h, FrameStructureFactor* sk) {
  auto& I = *impl_;
  const std::size_t nb = binning_.bins();
  h.reset(nb);
  const std::size_t N = f.size();
  if (f.y.size() != N || f.fx.size() != N || f.fy.size() != N) throw std::invalid_argument("ForceFrame: ragged arrays");
  check_l_max(binning_, f.box);
  for (std::size_t i = 0; i < N; ++i) h.norm += f.fx[i] * f.fx[i] + f.fy[i] * f.fy[i];
  h.grains = static_cast<double>(N);

  const int M = I.M, p = I.p, S = I.S;
  const auto Mz = static_cast<std::size_t>(M);
  const std::size_t h2 = Mz / 2 + 1;
  const double Lx = f.box.Lx, Ly = f.box.Ly;
  const double D = f.box.offset >= 0.5 * Lx ? f.box.offset - Lx : f.box.offset;
  const std::size_t SS = static_cast<std::size_t>(S) * static_cast<std::size_t>(S);

  // 1. Deposit (grid set 1, and the half-cell shifted set 2), self and cross stencils.
  const auto P = static_cast<std::size_t>(p);
  std::vector<double> sF_set[2], s1_set[2];
  for (auto& v : sF_set) v.assign(P * P, 0.0);
  for (auto& v : s1_set) v.assign(P * P, 0.0);
  for (auto* v : {&I.xF12, &I.x112}) v->assign(SS, 0.0);
  auto deposit = [&](int set) {
    double* gx = I.real[static_cast<std::size_t>(3 * set)];
    double* gy = I.real[static_cast<std::size_t>(3 * set + 1)];
    double* g1 = I.real[static_cast<std::size_t>(3 * set + 2)];
    std::fill(gx, gx + I.nr, 0.0);
    std::fill(gy, gy + I.nr, 0.0);
    std::fill(g1, g1 + I.nr, 0.0);
    const double shift = set == 0 ? 0.0 : 0.5;
    auto& sF = sF_set[set];
    auto& s1 = s1_set[set];
    double w1[4], w2[4], v1[4], v2[4];
    double A1[9], A2[9], X1[9], X2[9];
    for (std::size_t i = 0; i < N; ++i) {
      double b2 = f.y[i] / Ly;
      double b1 = (f.x[i] - D * b2) / Lx;
      b1 -= std::floor(b1);
      b2 -= std::floor(b2);
      const double u1 = b1 * M, u2 = b2 * M;
      const int i1 = axis_weights(u1 + shift, p, w1);
      const int i2 = axis_weights(u2 + shift, p, w2);
      const double qx = f.fx[i], qy = f.fy[i], qq = qx * qx + qy * qy;
      for (int a = 0; a < p; ++a) {
        const std::size_t row = static_cast<std::size_t>(wrapi(i1 + a, M)) * Mz;
        for (int b = 0; b < p; ++b) {
          const std::size_t g = row + static_cast<std::size_t>(wrapi(i2 + b, M));
          const double w = w1[a] * w2[b];
          gx[g] += qx * w;
          gy[g] += qy * w;
          g1[g] += w;
        }
      }
      // Own-window autocorrelation per axis at lags 0..p−1 (the negative lags mirror them).
      for (int l = 0; l < p; ++l) {
        double a1 = 0.0, a2 = 0.0;
        for (int a = 0; a + l < p; ++a) {
          a1 += w1[a] * w1[a + l];
          a2 += w2[a] * w2[a + l];
        }
        A1[l] = a1;
        A2[l] = a2;
      }
      for (int l1 = 0; l1 < p; ++l1)
        for (int l2 = 0; l2 < p; ++l2) {
          const double a = A1[l1] * A2[l2];
          sF[static_cast<std::size_t>(l1 * p + l2)] += qq * a;
          s1[static_cast<std::size_t>(l1 * p + l2)] += a;
        }
      if (I.interlace && set == 0) {
        // Cross-correlation of this grain's window on grid 1 with its window on grid 2.
        const int j1 = axis_weights(u1 + 0.5, p, v1);
        const int j2 = axis_weights(u2 + 0.5, p, v2);
        for (int l = 0; l < S; ++l) X1[l] = X2[l] = 0.0;
        for (int a = 0; a < p; ++a)
          for (int b = 0; b < p; ++b) {
            X1[(j1 + b) - (i1 + a) + p] += w1[a] * v1[b];
            X2[(j2 + b) - (i2 + a) + p] += w2[a] * v2[b];
          }
        for (int l1 = 0; l1 < S; ++l1) {
          if (X1[l1] == 0.0) continue;
          for (int l2 = 0; l2 < S; ++l2) {
            const double a = X1[l1] * X2[l2];
            I.xF12[static_cast<std::size_t>(l1 * S + l2)] += qq * a;
            I.x112[static_cast<std::size_t>(l1 * S + l2)] += a;
          }
        }
      }
    }
  };
  parallel(I.pool, I.T, I.interlace ? std::min(I.T, 2) : 1, [&](int t) {
    if (I.interlace && I.T < 2) {
      deposit(0);
      deposit(1);
    } else {
      deposit(t);
    }
  });

  // 2. Forward transforms.
  parallel(I.pool, I.T, std::min(I.T, I.nfields), [&](int t) {
    for (int k = t; k < I.nfields; k += std::max(1, std::min(I.T, I.nfields)))
      fftw_execute_dft_r2c(I.r2c, I.real[static_cast<std::size_t>(k)], I.spec[static_cast<std::size_t>(k)]);
  });

  // 3. Spectra minus self pairs, compensated; the stencils' transforms by separable sums.
  const std::vector<cplx>& E = I.cross_phase;
  auto partial = [&](const std::vector<double>& st) {  // Tk[l1][k2] = Σ_l2 st[l1][l2] E[k2][l2]
    std::vector<cplx> Tk(static_cast<std::size_t>(S) * h2, cplx(0, 0));
    for (int l1 = 0; l1 < S; ++l1)
      for (std::size_t k2 = 0; k2 < h2; ++k2) {
        cplx s(0, 0);
        for (int l2 = 0; l2 < S; ++l2)
          s += st[static_cast<std::size_t>(l1 * S + l2)] *
               E[k2 * static_cast<std::size_t>(S) + static_cast<std::size_t>(l2)];
        Tk[static_cast<std::size_t>(l1) * h2 + k2] = s;
      }
    return Tk;
  };
  // Self terms: TF[l1][k2] = Σ_l2 (sF of both grids)[l1][l2] cosw[k2][l2]; the mode's self term is
  // then Σ_l1 cosw[k1][l1] TF[l1][k2] (real: the self stencil is symmetric).
  std::vector<double> TF(P * h2, 0.0), T1(P * h2, 0.0);
  for (std::size_t l1 = 0; l1 < P; ++l1)
    for (std::size_t k2 = 0; k2 < h2; ++k2) {
      double a = 0.0, b = 0.0;
      for (std::size_t l2 = 0; l2 < P; ++l2) {
        const double c = I.cosw[k2 * P + l2];
        const std::size_t q = l1 * P + l2;
        a += (sF_set[0][q] + (I.interlace ? sF_set[1][q] : 0.0)) * c;
        b += (s1_set[0][q] + (I.interlace ? s1_set[1][q] : 0.0)) * c;
      }
      TF[l1 * h2 + k2] = a;
      T1[l1 * h2 + k2] = b;
    }
  std::vector<cplx> TXF, TX1;
  if (I.interlace) {
    TXF = partial(I.xF12);
    TX1 = partial(I.x112);
  }
  // S(k) mode map (depends on the offset).
  const bool want_sk = sk != nullptr && I.skb.n_k > 0;
  if (want_sk && !(I.sk_D == D && I.cached_Lx == Lx && I.cached_Ly == Ly)) {
    I.mode_bin.assign(I.nc, -1);
    for (std::size_t k1 = 0; k1 < Mz; ++k1) {
      const double n1 = k1 < Mz / 2 ? static_cast<double>(k1) : static_cast<double>(k1) - M;
      for (std::size_t k2 = 0; k2 < h2; ++k2) {
        if ((k2 == 0 || k2 == Mz / 2) && n1 < 0) continue;  // conjugate of a stored mode
        const double n2 = static_cast<double>(k2);
        const double kx = 2.0 * std::numbers::pi * n1 / Lx;
        const double ky = 2.0 * std::numbers::pi * (n2 - D * n1 / Lx) / Ly;
        const double kk = std::sqrt(kx * kx + ky * ky);
        const int j = static_cast<int>(std::floor(kk / I.skb.dk + 0.5));
        if (j >= I.skb.n_k) continue;
        const int it =
            std::min(I.skb.n_theta - 1, static_cast<int>(folded_angle(kx, ky) * I.skb.n_theta / std::numbers::pi));
        I.mode_bin[k1 * h2 + k2] = j * I.skb.n_theta + it;
      }
    }
    I.sk_D = D;
  }
  const int TT = I.T;
  std::vector<std::vector<double>> sk_sum(static_cast<std::size_t>(TT)), sk_modes(static_cast<std::size_t>(TT));
  const double norm = h.norm;
  parallel(I.pool, I.T, TT, [&](int t) {
    if (want_sk) {
      sk_sum[static_cast<std::size_t>(t)].assign(I.skb.bins(), 0.0);
      sk_modes[static_cast<std::size_t>(t)].assign(I.skb.bins(), 0.0);
    }
    const std::size_t r0 = Mz * static_cast<std::size_t>(t) / static_cast<std::size_t>(TT);
    const std::size_t r1 = Mz * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(TT);
    for (std::size_t k1 = r0; k1 < r1; ++k1) {
      const cplx* E1 = I.interlace ? E.data() + k1 * static_cast<std::size_t>(S) : nullptr;
      for (std::size_t k2 = 0; k2 < h2; ++k2) {
        const std::size_t m = k1 * h2 + k2;
        auto at = [&](int fidx) {
          return cplx(I.spec[static_cast<std::size_t>(fidx)][m][0], I.spec[static_cast<std::size_t>(fidx)][m][1]);
        };
        cplx X = at(0), Y = at(1), G = at(2);
        double selfF = 0.0, self1 = 0.0;
        for (std::size_t l1 = 0; l1 < P; ++l1) {
          const double c = I.cosw[k1 * P + l1];
          selfF += c * TF[l1 * h2 + k2];
          self1 += c * T1[l1 * h2 + k2];
        }
        double sF, s1;
        if (I.interlace) {
          const cplx ph = I.phase[m];
          X = 0.5 * (X + ph * at(3));
          Y = 0.5 * (Y + ph * at(4));
          G = 0.5 * (G + ph * at(5));
          cplx xF(0, 0), x1(0, 0);
          for (int l1 = 0; l1 < S; ++l1) {
            xF += E1[l1] * TXF[static_cast<std::size_t>(l1) * h2 + k2];
            x1 += E1[l1] * TX1[static_cast<std::size_t>(l1) * h2 + k2];
          }
          sF = 0.25 * (selfF + 2.0 * (ph * xF).real());
          s1 = 0.25 * (self1 + 2.0 * (ph * x1).real());
        } else {
          sF = selfF;
          s1 = self1;
        }
        const double PF = (std::norm(X) + std::norm(Y) - sF) * I.comp[m];
        const double P1 = (std::norm(G) - s1) * I.comp[m];
        I.PF[m][0] = PF;
        I.PF[m][1] = 0.0;
        I.P1[m][0] = P1;
        I.P1[m][1] = 0.0;
        if (want_sk) {
          const int b = I.mode_bin[m];
          if (b >= 0 && norm > 0) {
            sk_sum[static_cast<std::size_t>(t)][static_cast<std::size_t>(b)] += (PF + norm) / norm;
            sk_modes[static_cast<std::size_t>(t)][static_cast<std::size_t>(b)] += 1.0;
          }
        }
      }
    }
  });
  if (want_sk) {
    sk->sum.assign(I.skb.bins(), 0.0);
    sk->modes.assign(I.skb.bins(), 0.0);
    for (int t = 0; t < TT; ++t)
      for (std::size_t b = 0; b < I.skb.bins(); ++b) {
        sk->sum[b] += sk_sum[static_cast<std::size_t>(t)][b];
        sk->modes[b] += sk_modes[static_cast<std::size_t>(t)][b];
      }
  }

  // 4. Inverse transforms: ordered-pair sums per lag (× M²).
  parallel(I.pool, I.T, std::min(I.T, 2), [&](int t) {
    if (I.T < 2) {
      fftw_execute_dft_c2r(I.c2r, I.PF, I.RF);
      fftw_execute_dft_c2r(I.c2r, I.P1, I.R1);
    } else if (t == 0) {
      fftw_execute_dft_c2r(I.c2r, I.PF, I.RF);
    } else {
      fftw_execute_dft_c2r(I.c2r, I.P1, I.R1);
    }
  });

  // 5. Lags → shortest-image ℓ → bins (map cached per offset). Each frame of a sheared run has a
  // new offset, so the map is rebuilt per frame: the reduced-lattice image needs no search, and it
  // is the shortest image for every |ℓ| < ℓ_max ≤ the box limit (ReducedLattice::image).
  const PairBinning pb(binning_);
  if (!(I.cached_D == D && I.cached_Lx == Lx && I.cached_Ly == Ly)) {
    I.lag_bin.assign(I.nr, -1);
    I.lag_count.assign(nb, 0.0);
    const formats::ReducedLattice lattice = f.box.reduced_lattice();
    for (std::size_t a = 0; a < Mz; ++a) {
      const double u1 = (a < Mz / 2 ? static_cast<double>(a) : static_cast<double>(a) - M) / M;
      for (std::size_t b = 0; b < Mz; ++b) {
        const double u2 = (b < Mz / 2 ? static_cast<double>(b) : static_cast<double>(b) - M) / M;
        const auto l = lattice.image(Lx * u1 + D * u2, Ly * u2);
        const double bx = l.x, by = l.y;
        const int bin = pair_bin(bx, by, pb);
        if (bin < 0) continue;
        I.lag_bin[a * Mz + b] = bin;
        I.lag_count[static_cast<std::size_t>(bin)] += 1.0;
      }
    }
    I.cached_D = D;
    I.cached_Lx = Lx;
    I.cached_Ly = Ly;
  }
  std::vector<double> sF(nb, 0.0), s1(nb, 0.0);
  for (std::size_t g = 0; g < I.nr; ++g) {
    const int b = I.lag_bin[g];
    if (b < 0) continue;
    sF[static_cast<std::size_t>(b)] += I.RF[g];
    s1[static_cast<std::size_t>(b)] += I.R1[g];
  }
  const double cell = Lx * Ly / static_cast<double>(I.nr);
  const double inv = 1.0 / static_cast<double>(I.nr);  // c2r is unnormalised
  for (int il = 0; il < binning_.n_l; ++il) {
    const double A = binning_.bin_area(il);
    for (int it = 0; it < binning_.n_theta; ++it) {
      const std::size_t k = binning_.index(il, it);
      if (I.lag_count[k] == 0.0) {
        h.pair_sum[k] = h.pair_count[k] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const double scale = 0.5 * inv * A / (I.lag_count[k] * cell);  // ordered → unordered pairs
      h.pair_sum[k] = sF[k] * scale;
      h.pair_count[k] = s1[k] * scale;
    }
  }
}

// ---------------------------------------------------------------------------------------------
int default_grid(const CorrelationBinning& b, const formats::LeesEdwardsBox& box) {
  const double L = std::max(box.Lx, box.Ly);
  int M = 64;
  while (M < 2048 && L / M > 0.5 * b.dl) M *= 2;  // 2048²: ~0.4 GB of grids and spectra
  return M;
}

}  // namespace grancorr::analyze
