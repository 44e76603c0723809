#pragma once
// The figures of a results file's groups (what `plot` draws from /corr, /xi, /aniso, /forces):
// described here, drawn by render_figure. Ranges follow the data (figure.hpp): the e^(−ℓ/ξ) lines
// of the estimators and the Eq. 5 fit are model series, clipped to the data's range.
#include <vector>

#include "grancorr/analyze/pictures/figure.hpp"
#include "grancorr/formats/results/aniso_results.hpp"
#include "grancorr/formats/results/corr_results.hpp"
#include "grancorr/formats/results/forces_results.hpp"
#include "grancorr/formats/results/xi_results.hpp"
#include "grancorr/formats/results_file.hpp"

namespace grancorr::analyze {

// corr_C (C(ℓ) over the whole range, error band from /corr's standard errors), corr_C_shell (the
// contact shells, ℓ < 3σ, with the y range of what it shows) and corr_logC (|C(ℓ)| with its band
// and, with `xi`, e^(−ℓ/ξ) of each applicable estimator). ℓ in units of `sigma` (the mean diameter)
// when sigma > 0, else in length units (and the shell view is the first quarter of the range).
std::vector<NamedFigure> corr_figures(const formats::CorrResults& corr, const formats::XiResults* xi, double sigma);

// aniso_xi_theta (ξ(θ)/⟨ξ⟩ with error bars and the Eq. 5 fit) and aniso_polar; none when the
// anisotropy is not applicable.
std::vector<NamedFigure> aniso_figures(const formats::AnisoResults& aniso);

// forces_Pf: P(f) with error bars beside P(f_bc) with its band, log y, f_max marked.
std::vector<NamedFigure> forces_figures(const formats::ForcesResults& forces);

// All of the above for the groups the file holds; σ from the run named in /corr's provenance when
// that file is still there.
std::vector<NamedFigure> results_figures(const formats::ResultsReader& results);

}  // namespace grancorr::analyze
