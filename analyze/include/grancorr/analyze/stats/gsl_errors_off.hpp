#pragma once
// GSL's default error handler aborts the process. Inside the scope of this guard GSL errors come
// back as return codes instead (a failed fit or minimisation is an outcome, not a crash); the
// previous handler is restored on leaving.
#include <gsl/gsl_errno.h>

namespace grancorr::analyze {

class GslErrorsOff {
 public:
  GslErrorsOff() : old_(gsl_set_error_handler_off()) {}
  ~GslErrorsOff() { gsl_set_error_handler(old_); }
  GslErrorsOff(const GslErrorsOff&) = delete;
  GslErrorsOff& operator=(const GslErrorsOff&) = delete;

 private:
  gsl_error_handler_t* old_;
};

}  // namespace grancorr::analyze
