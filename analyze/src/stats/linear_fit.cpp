#include "grancorr/analyze/stats/linear_fit.hpp"
#include "grancorr/analyze/stats/gsl_errors_off.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>

#include <cmath>

namespace grancorr::analyze {

LinFit linear_fit(const std::vector<double>& X, std::size_t m, const std::vector<double>& y,
                  const std::vector<double>& w) {
  GslErrorsOff guard;
  LinFit out;
  const std::size_t n = y.size();
  if (n < m || m == 0) return out;
  gsl_matrix* Xm = gsl_matrix_alloc(n, m);
  gsl_vector* yv = gsl_vector_alloc(n);
  gsl_vector* wv = gsl_vector_alloc(n);
  gsl_vector* cv = gsl_vector_alloc(m);
  gsl_matrix* cov = gsl_matrix_alloc(m, m);
  gsl_multifit_linear_workspace* ws = gsl_multifit_linear_alloc(n, m);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) gsl_matrix_set(Xm, i, j, X[i * m + j]);
    gsl_vector_set(yv, i, y[i]);
    gsl_vector_set(wv, i, w[i]);
  }
  double chi2 = 0;
  if (gsl_multifit_wlinear(Xm, wv, yv, cv, cov, &chi2, ws) == GSL_SUCCESS) {
    out.ok = std::isfinite(chi2);
    out.chi2 = chi2;
    out.c.resize(m);
    out.cov.resize(m * m);
    for (std::size_t j = 0; j < m; ++j) {
      out.c[j] = gsl_vector_get(cv, j);
      out.ok = out.ok && std::isfinite(out.c[j]);
      for (std::size_t k = 0; k < m; ++k) out.cov[j * m + k] = gsl_matrix_get(cov, j, k);
    }
  }
  gsl_multifit_linear_free(ws);
  gsl_matrix_free(cov);
  gsl_vector_free(cv);
  gsl_vector_free(wv);
  gsl_vector_free(yv);
  gsl_matrix_free(Xm);
  return out;
}

}  // namespace grancorr::analyze
