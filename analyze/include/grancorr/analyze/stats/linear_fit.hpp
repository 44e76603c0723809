#pragma once
// Weighted linear least squares y ≈ X c (gsl_multifit_wlinear), shared by the ξ estimators and the
// anisotropy fit. X is row-major n × m, w the weights (1/σ²). GSL errors are a failed fit (ok =
// false), never an abort; a non-finite χ² or coefficient is a failed fit too.
#include <cstddef>
#include <limits>
#include <vector>

namespace grancorr::analyze {

struct LinFit {
  bool ok = false;
  std::vector<double> c;    // m coefficients
  std::vector<double> cov;  // m × m covariance, row-major
  double chi2 = std::numeric_limits<double>::quiet_NaN();
};

LinFit linear_fit(const std::vector<double>& X, std::size_t m, const std::vector<double>& y,
                  const std::vector<double>& w);

}  // namespace grancorr::analyze
