#pragma once
// Object paths of the results files (formats/FORMAT.md, "Results files"), shared by the typed
// writers and readers of formats/src/results/. Nothing outside formats/ spells them. Names
// without a leading slash are members of a group whose path is composed at run time (one group
// per ξ estimator, per histogram, per batch column).
namespace grancorr::formats::results_layout {

namespace corr {
inline constexpr const char* group = "/corr";
inline constexpr const char* l_edges = "/corr/l_edges";
inline constexpr const char* l_centers = "/corr/l_centers";
inline constexpr const char* theta_edges = "/corr/theta_edges";
inline constexpr const char* theta_centers = "/corr/theta_centers";
inline constexpr const char* C = "/corr/C";
inline constexpr const char* C_theta = "/corr/C_theta";
inline constexpr const char* C_pair = "/corr/C_pair";
inline constexpr const char* C_pair_theta = "/corr/C_pair_theta";
inline constexpr const char* pair_count = "/corr/pair_count";
inline constexpr const char* pair_count_theta = "/corr/pair_count_theta";
inline constexpr const char* pair_sum = "/corr/pair_sum";
inline constexpr const char* pair_sum_theta = "/corr/pair_sum_theta";
inline constexpr const char* error_suffix = "_err";  // the standard error of X is X_err
inline constexpr const char* blocks = "/corr/blocks";
inline constexpr const char* blocks_frames = "/corr/blocks/frames";
inline constexpr const char* blocks_weight = "/corr/blocks/weight";
inline constexpr const char* blocks_C = "/corr/blocks/C";
inline constexpr const char* blocks_C_pair = "/corr/blocks/C_pair";
inline constexpr const char* blocks_C_theta = "/corr/blocks/C_theta";
inline constexpr const char* blocks_C_pair_theta = "/corr/blocks/C_pair_theta";
inline constexpr const char* blocks_S = "/corr/blocks/S";
inline constexpr const char* frames_norm = "/corr/frames/norm";
inline constexpr const char* frames_grains = "/corr/frames/grains";
inline constexpr const char* frames_I0 = "/corr/frames/I0";
inline constexpr const char* frames_I1 = "/corr/frames/I1";
inline constexpr const char* sk = "/corr/sk";
inline constexpr const char* sk_k_edges = "/corr/sk/k_edges";
inline constexpr const char* sk_k_centers = "/corr/sk/k_centers";
inline constexpr const char* sk_S = "/corr/sk/S";
inline constexpr const char* sk_S_err = "/corr/sk/S_err";
inline constexpr const char* sk_S_theta = "/corr/sk/S_theta";
inline constexpr const char* sk_modes = "/corr/sk/modes";
}  // namespace corr

namespace xi {
inline constexpr const char* group = "/xi";
inline constexpr const char* estimators = "/xi/estimators";
inline constexpr const char* values = "/xi/values";
inline constexpr const char* standard_errors = "/xi/standard_errors";
inline constexpr const char* cutoff_scan_lmax = "/xi/integral_ratio_cutoff_scan/lmax";
inline constexpr const char* cutoff_scan_xi = "/xi/integral_ratio_cutoff_scan/xi";
// Members of /xi/NAME, one group per estimator NAME listed in /xi/estimators.
inline constexpr const char* value = "value";
inline constexpr const char* not_applicable = "not_applicable";
inline constexpr const char* rule = "rule";
inline constexpr const char* error_method = "error_method";
inline constexpr const char* regime = "regime";
}  // namespace xi

namespace aniso {
inline constexpr const char* group = "/aniso";
inline constexpr const char* theta = "/aniso/theta";
inline constexpr const char* xi = "/aniso/xi";
inline constexpr const char* xi_se = "/aniso/xi_se";
inline constexpr const char* xi_not_applicable = "/aniso/xi_not_applicable";
inline constexpr const char* ratio = "/aniso/ratio";
inline constexpr const char* ratio_se = "/aniso/ratio_se";
inline constexpr const char* info = "/aniso/info";            // one string dataset per text
inline constexpr const char* harmonics = "/aniso/harmonics";  // n, and one column per coefficient
inline constexpr const char* harmonics_n = "/aniso/harmonics/n";
}  // namespace aniso

namespace forces {
inline constexpr const char* group = "/forces";
inline constexpr const char* pdf_linear = "/forces/pdf/linear";
inline constexpr const char* pdf_log = "/forces/pdf/log";
inline constexpr const char* pdf_bc_linear = "/forces/pdf_bc/linear";
inline constexpr const char* pdf_bc_log = "/forces/pdf_bc/log";
inline constexpr const char* kde_f = "/forces/kde/f";
inline constexpr const char* kde_density = "/forces/kde/density";
inline constexpr const char* kde_density_bc = "/forces/kde/density_bc";
inline constexpr const char* fmax = "/forces/fmax";
inline constexpr const char* fmax_bc = "/forces/fmax_bc";
inline constexpr const char* comparison = "/forces/comparison";
inline constexpr const char* comparison_ks = "/forces/comparison/ks";
inline constexpr const char* coordination = "/forces/coordination";
inline constexpr const char* coordination_z = "/forces/coordination/z";
inline constexpr const char* coordination_contacts_per_grain = "/forces/coordination/contacts_per_grain";
inline constexpr const char* coordination_fraction = "/forces/coordination/fraction";
inline constexpr const char* clusters = "/forces/clusters";
inline constexpr const char* clusters_size = "/forces/clusters/size";
inline constexpr const char* clusters_count_per_frame = "/forces/clusters/count_per_frame";
inline constexpr const char* clusters_rg_mean = "/forces/clusters/rg_mean";
inline constexpr const char* friction = "/forces/friction";
inline constexpr const char* friction_mobilisation = "/forces/friction/mobilisation";
// Members of a histogram group (pdf/*, pdf_bc/*, friction/mobilisation).
inline constexpr const char* edges = "edges";
inline constexpr const char* centers = "centers";
inline constexpr const char* density = "density";
inline constexpr const char* error = "error";
inline constexpr const char* count = "count";
// Member of fmax, fmax_bc.
inline constexpr const char* f_max = "f_max";
}  // namespace forces

namespace batch {
inline constexpr const char* group = "/batch";
inline constexpr const char* runs = "/batch/runs";  // one column per member
inline constexpr const char* nu_bc = "/batch/derived/nu_bc";
inline constexpr const char* nu_c = "/batch/derived/nu_c";
inline constexpr const char* info = "/batch/info";  // one string dataset per note
// Members of nu_bc and nu_c.
inline constexpr const char* e = "e";
inline constexpr const char* mu = "mu";
inline constexpr const char* nu_bc_value = "nu_bc";
inline constexpr const char* nu_bc_err = "nu_bc_err";
inline constexpr const char* nu_c_value = "nu_c";
inline constexpr const char* nu_c_err = "nu_c_err";
inline constexpr const char* alpha = "alpha";
inline constexpr const char* alpha_err = "alpha_err";
inline constexpr const char* chi2_dof = "chi2_dof";
inline constexpr const char* note = "note";
}  // namespace batch

namespace batch_run {
inline constexpr const char* group = "/batch_run";
inline constexpr const char* groups = "/batch_run/groups";
inline constexpr const char* group_options = "/batch_run/group_options";
}  // namespace batch_run

}  // namespace grancorr::formats::results_layout
