
#include "model.h"

static const char* rmc_text(const ModelInstance* m, size_t index) { (void)m; (void)index; return NULL; }
static bool rmc_set_text(ModelInstance* m, size_t index, const char* value) { (void)m; (void)index; (void)value; return false; }
static void rmc_release_text(ModelInstance* m) { (void)m; }
static inline bool rmc_own_text(ModelInstance* dst, const ModelInstance* src) { (void)dst; (void)src; return true; }

static void initialize_values(ModelInstance* m) {
    static const double initial_y[Y_LEN] = {
        303.15, 301.3, 575.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0,
    };
    static const double initial_p[P_LEN] = {
        0.00095, 0.065, 0.0002, 1000.0, 4180.0, 1000.0, 4180.0, 700.0,
        0.0, 298.15, 0.0000035, 0.0000005, 1142.857142857143, 8.0, 1.0, 1.0,
        0.00119, 40000.0, 98000.0, 298.15, 8.314462618, 298.15, 288.15, 0.0,
        0.00000233, 0.06,
    };
    m->assertions_initialized=false; m->assertion_failed=false; m->parameters_dirty=true; m->tolerance=0.0; m->rmc_cs_substep=0.0; rmc_release_text(m); m->rmc_dtop = 0; m->rmc_stop = 0; m->rmc_tol = 1e-10; m->rmc_certify = true; m->rmc_seeding = false; m->rmc_mark_pending = false; m->rmc_mark_resolved = false; memset(m->rmc_seed, 0, sizeof(m->rmc_seed)); memset(m->rmc_fb_calls, 0, sizeof(m->rmc_fb_calls)); memset(m->rmc_fb_count, 0, sizeof(m->rmc_fb_count)); memset(m->rmc_fb_mark, 0, sizeof(m->rmc_fb_mark)); memset(m->rmc_fb_active, 0, sizeof(m->rmc_fb_active)); memset(m->rmc_fb_reported, 0, sizeof(m->rmc_fb_reported));
    memcpy(m->y, initial_y, sizeof(m->y));
    memcpy(m->p, initial_p, sizeof(m->p));
    m->time = 0.0;
}



#define RMC_LOG(m, message) do { if ((m)->callbacks.logger) (m)->callbacks.logger((m)->callbacks.componentEnvironment, "Rumoca", fmi2Error, "error", "%s", (message)); } while (0)
#define RMC_LOG_AT(m, category, message) do { if ((m)->callbacks.logger) (m)->callbacks.logger((m)->callbacks.componentEnvironment, "Rumoca", fmi2Warning, (category), "%s", (message)); } while (0)

static fmi2Status check_assertions(ModelInstance* m) {
    (void)m;
    return fmi2OK;
}
/* MLS §8.3.7 warning-level assertions (SPEC_0008 WX001): evaluated only at
   an accepted point, never aborting, each site logged once at the importer's
   warning status. */
static fmi2Status report_warnings(ModelInstance* m) {
    (void)m;
    return fmi2OK;
}
/* The parameter-determined discrete equations, settled with the bindings. */
static fmi2Status update_discrete_equations(ModelInstance* m) {
    (void)m;
    return fmi2OK;
}
/* The condition memories after the algebraic refresh, then the event commit:
   every pre() history takes the value its source settled to. */
static fmi2Status update_assertion_memory(ModelInstance* m) {
    (void)m;
    return fmi2OK;
}

/* relation_memory.rs: apply_initialization_updates. The checked parameter
   bindings run in dependency order, each reading only settled parameters and
   constants, so one pass reaches the runtime's repeated-sweep fixed point; a
   change is a change of bits. A state whose start reads a settable parameter
   is assigned from it while initializing only (MLS §8.6: a start is an
   initial value). The parameter-determined discrete equations follow: they
   read only parameters, so they settle with them.
   -1 error, 0 unchanged, 1 changed */
static int rmc_apply_updates(ModelInstance* m, bool initializing) {
    (void)initializing;
    return update_discrete_equations(m) == fmi2OK ? 0 : -1;
}
static fmi2Status refresh_parameters(ModelInstance* m) {
    if (!m->parameters_dirty) return fmi2OK;
    if (rmc_apply_updates(m, false) < 0) return fmi2Error;
    m->parameters_dirty = false;
    return fmi2OK;
}

#define RMC_TOL 1e-10
#define RMC_REFRESH_ITERS 128
#define RMC_REFINE_ITERS 32
#define RMC_TRUST_FRACTION 0.25
#define RMC_TORN_ITERS 64
#define RMC_TORN_BACKTRACKS 24
#define RMC_TORN_DECREASE 0.5
#define RMC_SEED_LEN 35
#define RMC_DWORK 530
#define RMC_SWORK 45
#define RMC_ISOLATION_UNAVAILABLE 0
#define RMC_ISOLATION_OUTPUT_VALUE 1
#define RMC_ISOLATION_PROGRAM 2
#define RMC_RUN_ISOLATOR 1

static const double rmc_variable_scale[9] = { 303.15, 301.3, 575.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0 };
typedef struct { bool changed; bool settled; } RmcUpdate;

/* ── workspace: one per-instance arena, released on every return ─────── */
RMC_COLD static int rmc_exhausted(ModelInstance* m) { RMC_LOG(m, "algebraic projection workspace exhausted"); return -1; }
static double* rmc_dalloc(ModelInstance* m, size_t count) {
    if (count > RMC_DWORK - m->rmc_dtop) return NULL;
    double* values = m->rmc_d + m->rmc_dtop; m->rmc_dtop += count;
    for (size_t i = 0; i < count; ++i) values[i] = 0.0;
    return values;
}
/* A buffer its caller writes completely before reading it. */
static inline double* rmc_dalloc_raw(ModelInstance* m, size_t count) {
    if (count > RMC_DWORK - m->rmc_dtop) return NULL;
    double* values = m->rmc_d + m->rmc_dtop; m->rmc_dtop += count;
    return values;
}
static size_t* rmc_salloc(ModelInstance* m, size_t count) {
    if (count > RMC_SWORK - m->rmc_stop) return NULL;
    size_t* values = m->rmc_s + m->rmc_stop; m->rmc_stop += count;
    for (size_t i = 0; i < count; ++i) values[i] = 0;
    return values;
}
#define RMC_MARK size_t rmc_dmark = m->rmc_dtop, rmc_smark = m->rmc_stop
#define RMC_RELEASE (m->rmc_dtop = rmc_dmark, m->rmc_stop = rmc_smark)

/* scaling.rs: valid_variable_scale */
/* fmax for operands known not to be NaN, where it is the plain comparison. */
static inline double rmc_max(double a, double b) { return a > b ? a : b; }
static inline double rmc_valid_scale(double scale) { return (isfinite(scale) && scale > 0.0) ? scale : 1.0; }
/* scaling.rs: scaled_tolerance */
static double rmc_scaled_tolerance(double tol, double scale) {
    double scaled = fabs(tol) * rmc_valid_scale(scale);
    return isfinite(scaled) ? rmc_max(scaled, DBL_MIN) : DBL_MAX;
}
/* scaling.rs: scaled_residual_converged / scaled_correction_converged */
static bool rmc_scaled_converged(double tol, const double* values, const double* scales, size_t n) {
    for (size_t i = 0; i < n; ++i) if (!isfinite(values[i]) || fabs(values[i]) > rmc_scaled_tolerance(tol, scales[i])) return false;
    return true;
}
/* scaling.rs: scaled_residual_norm */
static double rmc_scaled_norm(const double* values, const double* scales, size_t n) {
    double norm = 0.0;
    for (size_t i = 0; i < n; ++i) {
        double quotient = fabs(values[i]) / rmc_valid_scale(scales[i]);
        if (!isfinite(quotient)) return INFINITY;
        norm = rmc_max(norm, quotient);
    }
    return norm;
}
/* scaling.rs: model_variable_scale over SolveModel::solver_variable_scale */
static double rmc_model_scale(size_t index, double value) {
    double magnitude = isfinite(value) ? fabs(value) : 0.0;
    return rmc_max(rmc_valid_scale(rmc_variable_scale[index]), magnitude);
}
static bool rmc_all_finite(const double* values, size_t n) {
    for (size_t i = 0; i < n; ++i) if (!isfinite(values[i])) return false;
    return true;
}

/* nalgebra LU with partial pivoting on the row-major n x n matrix `a`. An
   exactly zero multiplier or pivot-row entry contributes nothing to a finite
   update, so those products are skipped; the arithmetic that remains is the
   dense factorization's, in its order. */
static void rmc_lu(double* a, size_t n, size_t* ipiv, size_t* columns) {
    for (size_t i = 0; i < n; ++i) {
        size_t piv = i; double best = fabs(a[i * n + i]);
        for (size_t row = i + 1; row < n; ++row) { double value = fabs(a[row * n + i]); if (value > best) { best = value; piv = row; } }
        ipiv[i] = i;
        double diag = a[piv * n + i];
        if (diag == 0.0) continue;
        if (piv != i) {
            ipiv[i] = piv;
            for (size_t col = 0; col < n; ++col) { double tmp = a[i * n + col]; a[i * n + col] = a[piv * n + col]; a[piv * n + col] = tmp; }
        }
        double inv = 1.0 / diag; size_t count = 0; bool finite_row = true;
        for (size_t col = i + 1; col < n; ++col) {
            double pivot = a[i * n + col];
            if (pivot != 0.0) columns[count++] = col;
            if (!isfinite(pivot)) finite_row = false;
        }
        for (size_t row = i + 1; row < n; ++row) {
            double multiplier = a[row * n + i] * inv;
            a[row * n + i] = multiplier;
            if (multiplier == 0.0 && finite_row) continue;
            if (!finite_row || !isfinite(multiplier)) {
                for (size_t col = i + 1; col < n; ++col) a[row * n + col] += -a[i * n + col] * multiplier;
                continue;
            }
            for (size_t c = 0; c < count; ++c) { size_t col = columns[c]; a[row * n + col] += -a[i * n + col] * multiplier; }
        }
    }
}
/* nalgebra LU::solve_mut */
static bool rmc_lu_solve(const double* lu, size_t n, const size_t* ipiv, double* b) {
    for (size_t i = 0; i < n; ++i) if (ipiv[i] != i) { double tmp = b[i]; b[i] = b[ipiv[i]]; b[ipiv[i]] = tmp; }
    for (size_t i = 0; i < n; ++i) { double coeff = b[i]; for (size_t row = i + 1; row < n; ++row) b[row] += -coeff * lu[row * n + i]; }
    for (size_t i = n; i-- > 0;) {
        double diag = lu[i * n + i];
        if (diag == 0.0) return false;
        double coeff = b[i] / diag; b[i] = coeff;
        for (size_t row = 0; row < i; ++row) b[row] += -coeff * lu[row * n + i];
    }
    return true;
}
/* Rank-deficient least-squares fallback: one-sided Jacobi SVD, dropping
   singular values at or below `eps` (nalgebra SVD::solve); -1 error */
RMC_COLD static int rmc_svd_solve(ModelInstance* m, const double* a, size_t n, const double* rhs, double eps, double* x) {
    RMC_MARK;
    double* u = rmc_dalloc(m, n * n); double* v = rmc_dalloc(m, n * n);
    if (!u || !v) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t i = 0; i < n * n; ++i) u[i] = a[i];
    for (size_t i = 0; i < n; ++i) v[i * n + i] = 1.0;
    for (int sweep = 0; sweep < 64; ++sweep) {
        bool rotated = false;
        for (size_t p = 0; p + 1 < n; ++p) for (size_t q = p + 1; q < n; ++q) {
            double alpha = 0.0, beta = 0.0, gamma = 0.0;
            for (size_t i = 0; i < n; ++i) { alpha += u[i * n + p] * u[i * n + p]; beta += u[i * n + q] * u[i * n + q]; gamma += u[i * n + p] * u[i * n + q]; }
            if (fabs(gamma) <= DBL_EPSILON * sqrt(alpha * beta)) continue;
            rotated = true;
            double zeta = (beta - alpha) / (2.0 * gamma);
            double t = (zeta >= 0.0 ? 1.0 : -1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
            double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
            for (size_t i = 0; i < n; ++i) {
                double up = u[i * n + p], uq = u[i * n + q]; u[i * n + p] = c * up - s * uq; u[i * n + q] = s * up + c * uq;
                double vp = v[i * n + p], vq = v[i * n + q]; v[i * n + p] = c * vp - s * vq; v[i * n + q] = s * vp + c * vq;
            }
        }
        if (!rotated) break;
    }
    for (size_t i = 0; i < n; ++i) x[i] = 0.0;
    for (size_t j = 0; j < n; ++j) {
        double sigma2 = 0.0, projection = 0.0;
        for (size_t i = 0; i < n; ++i) { sigma2 += u[i * n + j] * u[i * n + j]; projection += u[i * n + j] * rhs[i]; }
        if (!(sqrt(sigma2) > eps)) continue;
        double coefficient = projection / sigma2;
        for (size_t i = 0; i < n; ++i) x[i] += coefficient * v[i * n + j];
    }
    RMC_RELEASE; return 0;
}

/* One scaled dense Newton factorization, reused for every right-hand side
   while its matrix and scales are fixed (sparse_newton/dense.rs). */
typedef struct { size_t n; double* scaled; double* lu; size_t* ipiv; const double* rscale; const double* vscale; } RmcDenseFactor;
/* Allocate and factor; -1 error. */
static int rmc_dense_factor(ModelInstance* m, const double* jac, size_t n, const double* rscale, const double* vscale, RmcDenseFactor* f) {
    size_t* columns = NULL;
    f->n = n; f->rscale = rscale; f->vscale = vscale;
    f->scaled = rmc_dalloc(m, n * n); f->lu = rmc_dalloc(m, n * n); f->ipiv = rmc_salloc(m, n); columns = rmc_salloc(m, n);
    if (!f->scaled || !f->lu || !f->ipiv || !columns) return rmc_exhausted(m);
    for (size_t row = 0; row < n; ++row)
        for (size_t col = 0; col < n; ++col) f->scaled[row * n + col] = jac[row * n + col] * rmc_valid_scale(vscale[col]) / rmc_valid_scale(rscale[row]);
    for (size_t i = 0; i < n * n; ++i) f->lu[i] = f->scaled[i];
    rmc_lu(f->lu, n, f->ipiv, columns);
    return 0;
}
/* scaling.rs: scaled_newton_delta over a prepared factor (dense LU, then the
   SVD fallback); -1 error, 0 no solution, 1 solved */
static int rmc_dense_solve(ModelInstance* m, const RmcDenseFactor* f, const double* residual, double* delta) {
    RMC_MARK; size_t n = f->n; int result = 1;
    double* rhs = rmc_dalloc(m, n); double* x = rmc_dalloc(m, n);
    if (!rhs || !x) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t row = 0; row < n; ++row) { rhs[row] = -residual[row] / rmc_valid_scale(f->rscale[row]); x[row] = rhs[row]; }
    if (!rmc_lu_solve(f->lu, n, f->ipiv, x) && rmc_svd_solve(m, f->scaled, n, rhs, m->rmc_tol, x) != 0) result = -1;
    if (result == 1) for (size_t col = 0; col < n; ++col) delta[col] = x[col] * rmc_valid_scale(f->vscale[col]);
    RMC_RELEASE; return result;
}
/* scaling.rs: scaled_newton_delta for a one-shot system; -1 error, 1 solved */
static int rmc_scaled_newton_delta(ModelInstance* m, const double* jac, size_t n, const double* residual, const double* rscale, const double* vscale, double* delta) {
    RMC_MARK; RmcDenseFactor factor;
    int result = rmc_dense_factor(m, jac, n, rscale, vscale, &factor);
    if (result == 0) result = rmc_dense_solve(m, &factor, residual, delta);
    RMC_RELEASE; return result;
}
typedef struct {
    size_t canonical; size_t n; const size_t* y; const size_t* row_target;
    const size_t* row_program; const size_t* row_offset; size_t max_outputs;
    bool affine; bool singleton_exact; bool has_tearing;
    const size_t* row_ptr; const size_t* col_idx; size_t nnz;
    size_t ncolors; const size_t* colors; const size_t* color_seeds; const size_t* color_calls;
    const size_t* placements; size_t jvp_max_outputs;
    bool torn; size_t k; const size_t* tear_col; const size_t* residual_row;
    size_t ncausal; size_t ncruns; const size_t* cruns; const size_t* causal_target; const size_t* causal_col;
    bool elimination; size_t nelim; const size_t* elim_row; const size_t* elim_col;
    size_t nelim_tear; const size_t* elim_residual; const size_t* elim_tear;
    size_t nguards; const size_t* guards; const size_t* guard_step; size_t elim_capacity;
    const size_t* iso_default; const size_t* iso_start; const size_t* iso_entries;
    size_t nlane_calls; const size_t* lane_calls; size_t lane_max_outputs; size_t lane_max;
    size_t nsplit; const size_t* split; const size_t* row_split; size_t inv_len;
    size_t tangent_lanes; bool tangent_directional; size_t ntangent_steps; const size_t* tangent_steps; const size_t* tangent_residuals;
} RmcBlock;
static const size_t rmc_pool[78] = {
    3,4,0,0,0,1,0,0,0,1,0,2,0,4,5,1,0,0,1,0,0,0,1,0,
    2,1,5,6,2,0,0,1,0,0,0,1,0,2,2,6,7,3,0,0,1,0,0,0,
    1,0,2,3,7,8,4,0,0,1,0,0,0,1,0,2,4,8,9,5,0,0,1,0,
    0,0,1,0,2,5,
};
#define RMC_P(offset) (rmc_pool + (offset))
static const RmcBlock rmc_blocks[6] = {
    { 0, 1, RMC_P(0), RMC_P(1), RMC_P(2), RMC_P(3), 1, true, true, false, RMC_P(4), RMC_P(6), 1, 0, RMC_P(0), RMC_P(0), RMC_P(0), RMC_P(0), 0, false, 0, RMC_P(0), RMC_P(0), 0, 0, RMC_P(0), RMC_P(0), RMC_P(0), false, 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(7), RMC_P(8), RMC_P(10), 0, RMC_P(0), 0, 0, 0, RMC_P(0), RMC_P(0), 0, 0, false, 0, RMC_P(0), RMC_P(0) },
    { 1, 1, RMC_P(13), RMC_P(14), RMC_P(15), RMC_P(16), 1, true, true, false, RMC_P(17), RMC_P(19), 1, 0, RMC_P(0), RMC_P(0), RMC_P(0), RMC_P(0), 0, false, 0, RMC_P(0), RMC_P(0), 0, 0, RMC_P(0), RMC_P(0), RMC_P(0), false, 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(20), RMC_P(21), RMC_P(23), 0, RMC_P(0), 0, 0, 0, RMC_P(0), RMC_P(0), 0, 0, false, 0, RMC_P(0), RMC_P(0) },
    { 2, 1, RMC_P(26), RMC_P(27), RMC_P(28), RMC_P(29), 1, true, true, false, RMC_P(30), RMC_P(32), 1, 0, RMC_P(0), RMC_P(0), RMC_P(0), RMC_P(0), 0, false, 0, RMC_P(0), RMC_P(0), 0, 0, RMC_P(0), RMC_P(0), RMC_P(0), false, 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(33), RMC_P(34), RMC_P(36), 0, RMC_P(0), 0, 0, 0, RMC_P(0), RMC_P(0), 0, 0, false, 0, RMC_P(0), RMC_P(0) },
    { 3, 1, RMC_P(39), RMC_P(40), RMC_P(41), RMC_P(42), 1, true, true, false, RMC_P(43), RMC_P(45), 1, 0, RMC_P(0), RMC_P(0), RMC_P(0), RMC_P(0), 0, false, 0, RMC_P(0), RMC_P(0), 0, 0, RMC_P(0), RMC_P(0), RMC_P(0), false, 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(46), RMC_P(47), RMC_P(49), 0, RMC_P(0), 0, 0, 0, RMC_P(0), RMC_P(0), 0, 0, false, 0, RMC_P(0), RMC_P(0) },
    { 4, 1, RMC_P(52), RMC_P(53), RMC_P(54), RMC_P(55), 1, true, true, false, RMC_P(56), RMC_P(58), 1, 0, RMC_P(0), RMC_P(0), RMC_P(0), RMC_P(0), 0, false, 0, RMC_P(0), RMC_P(0), 0, 0, RMC_P(0), RMC_P(0), RMC_P(0), false, 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(59), RMC_P(60), RMC_P(62), 0, RMC_P(0), 0, 0, 0, RMC_P(0), RMC_P(0), 0, 0, false, 0, RMC_P(0), RMC_P(0) },
    { 5, 1, RMC_P(65), RMC_P(66), RMC_P(67), RMC_P(68), 1, true, true, false, RMC_P(69), RMC_P(71), 1, 0, RMC_P(0), RMC_P(0), RMC_P(0), RMC_P(0), 0, false, 0, RMC_P(0), RMC_P(0), 0, 0, RMC_P(0), RMC_P(0), RMC_P(0), false, 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(0), RMC_P(0), 0, RMC_P(72), RMC_P(73), RMC_P(75), 0, RMC_P(0), 0, 0, 0, RMC_P(0), RMC_P(0), 0, 0, false, 0, RMC_P(0), RMC_P(0) },
};
/* The ES016 fold each block reports when its projection fails (Solve IR
   `UnlocalizableGuard`, SPEC_0044 ME-EVENT-008), or NULL. */
static const char* const rmc_block_fold[6] = {
    NULL,
    NULL,
    NULL,
    NULL,
    NULL,
    NULL,
};
/* The failure a stage or complete projection logs: the block's ES016 fold
   when it has one, else the generic convergence failure. */
static const char* rmc_projection_failure(const RmcBlock* b, const char* generic) {
    const char* fold = rmc_block_fold[b - rmc_blocks];
    return fold ? fold : generic;
}
#define RMC_FB_PLAN 6
#define RMC_FALLBACK_RATE 0.05
#define RMC_FALLBACK_MIN_CALLS 20
/* projection_fallbacks.rs: note_fallback. A call counts once however many
   fallbacks it takes, and a fallback ahead of a site's next call (a seed
   rescue) belongs to that call. The first time the share of calls that fell
   back exceeds the policy rate, the site is logged under `projection`. */
RMC_COLD static void rmc_fb_note(ModelInstance* m, size_t site) {
    size_t call = m->rmc_fb_calls[site] + (m->rmc_fb_active[site] ? 0 : 1);
    if (m->rmc_fb_mark[site] == call) return;
    m->rmc_fb_mark[site] = call; m->rmc_fb_count[site] += 1;
    size_t calls = m->rmc_fb_calls[site] > 0 ? m->rmc_fb_calls[site] : 1;
    if (m->rmc_fb_reported[site] || calls < RMC_FALLBACK_MIN_CALLS || (double)m->rmc_fb_count[site] <= RMC_FALLBACK_RATE * (double)calls) return;
    m->rmc_fb_reported[site] = true;
    char message[192];
    if (site == RMC_FB_PLAN) snprintf(message, sizeof message, "the staged algebraic refresh fell back on %zu of %zu calls", m->rmc_fb_count[site], calls);
    else snprintf(message, sizeof message, "projection block %zu (%zu rows) fell back on %zu of %zu calls", rmc_blocks[site].canonical, rmc_blocks[site].n, m->rmc_fb_count[site], calls);
    RMC_LOG_AT(m, "projection", message);
}
static bool rmc_all_zero(const double* values, size_t n) {
    for (size_t i = 0; i < n; ++i) if (values[i] != 0.0) return false;
    return true;
}
static void rmc_save(const ModelInstance* m, const RmcBlock* b, double* saved) { for (size_t i = 0; i < b->n; ++i) saved[i] = m->y[b->y[i]]; }
static void rmc_restore(ModelInstance* m, const RmcBlock* b, const double* saved) { for (size_t i = 0; i < b->n; ++i) m->y[b->y[i]] = saved[i]; }

/* ImplicitProjectionModel::eval_implicit_residual_row */
static int rmc_row(ModelInstance* m, const RmcBlock* b, size_t row, double* value) {
    double out[1];
    if (rmc_row_fn[b->row_program[row]](m, out) != 0) return -1;
    *value = out[b->row_offset[row]];
    return 0;
}
/* projection.rs: implicit_selected_residuals; with the invariant values `inv`
   of an affine projection call (block_residual_split.rs), a split row's
   dependent part evaluates its program; one that fails hands the pass to
   the unsplit program, which raises its own error. */
static int rmc_rows_split(ModelInstance* m, const RmcBlock* b, const double* inv, double* residual) {
    /* Consecutive rows of one multi-output program read one evaluation. */
    double out[1]; size_t last = SIZE_MAX;
    for (size_t row = 0; row < b->n; ++row) {
        size_t program = b->row_program[row];
        if (program != last) {
            size_t dependent = inv ? b->row_split[row] : 0;
            if (!(dependent && rmc_dep_fn[dependent - 1](m, inv, out) == 0) && rmc_row_fn[program](m, out) != 0) return -1;
        }
        last = program; residual[row] = out[b->row_offset[row]];
    }
    return 0;
}
static int rmc_rows(ModelInstance* m, const RmcBlock* b, double* residual) { return rmc_rows_split(m, b, NULL, residual); }
/* block_residual_split.rs: begin_block_residual_split; NULL when the block has
   no split, an invariant part fails, or the arena has no room for the
   invariant values. Each disables the split for this call and reports
   nothing: the rows run their unsplit programs, which raise any error. */
static const double* rmc_block_invariants(ModelInstance* m, const RmcBlock* b) {
    if (b->nsplit == 0) return NULL;
    double* inv = rmc_dalloc_raw(m, b->inv_len + 1);
    if (!inv) return NULL;
    for (size_t s = 0; s < b->nsplit; ++s)
        if (rmc_inv_fn[b->split[2 * s]](m, inv + b->split[2 * s + 1]) != 0) return NULL;
    return inv;
}
/* initial.rs: algebraic_block_jacobian through the issued colored application */
static int rmc_jacobian(ModelInstance* m, const RmcBlock* b, double* values) {
    RMC_MARK; int result = 0;
    double* seed = m->rmc_seed; double* out = rmc_dalloc(m, b->jvp_max_outputs);
    if (!out) { result = rmc_exhausted(m); goto done; }
    for (size_t e = 0; e < b->nnz; ++e) values[e] = 0.0;
    for (size_t c = 0; c < b->ncolors; ++c) {
        const size_t* color = b->colors + 4 * c;
        for (size_t s = color[0]; s < color[1]; ++s) seed[b->color_seeds[s]] = 1.0;
        for (size_t call = color[2]; call < color[3]; ++call) {
            const size_t* entry = b->color_calls + 3 * call;
            if (rmc_jvp_fn[entry[0]](m, seed, out) != 0) result = -1;
            if (result != 0) break;
            for (size_t p = entry[1]; p < entry[2]; ++p) values[b->placements[2 * p + 1]] = out[b->placements[2 * p]];
        }
        for (size_t s = color[0]; s < color[1]; ++s) seed[b->color_seeds[s]] = 0.0;
        if (result != 0) break;
    }
done:
    RMC_RELEASE; return result;
}
/* scaling.rs: jacobian_row_scales over the compressed-row pattern */
static void rmc_row_scales(const RmcBlock* b, const double* jac, const double* vscale, const double* fallback, double* valid, double* rscale) {
    for (size_t col = 0; col < b->n; ++col) valid[col] = rmc_valid_scale(vscale[col]);
    for (size_t row = 0; row < b->n; ++row) {
        double scale = 0.0;
        for (size_t e = b->row_ptr[row]; e < b->row_ptr[row + 1]; ++e) {
            double contribution = fabs(jac[e]) * valid[b->col_idx[e]];
            if (isfinite(contribution)) scale = rmc_max(scale, contribution);
        }
        rscale[row] = scale > 0.0 ? scale : fallback[row];
    }
}
/* scaling.rs: algebraic_block_scales at the solver coordinates `values`; -1 error */
static int rmc_block_scales_at(ModelInstance* m, const RmcBlock* b, const double* jac, const double* values, double* rscale, double* vscale) {
    RMC_MARK;
    double* fallback = rmc_dalloc_raw(m, b->n); double* valid = rmc_dalloc_raw(m, b->n);
    if (!fallback || !valid) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t i = 0; i < b->n; ++i) vscale[i] = rmc_model_scale(b->y[i], values[b->y[i]]);
    for (size_t row = 0; row < b->n; ++row) {
        size_t target = b->row_target[row];
        fallback[row] = target != 0 ? rmc_model_scale(target - 1, values[target - 1]) : vscale[row];
    }
    rmc_row_scales(b, jac, vscale, fallback, valid, rscale);
    RMC_RELEASE; return 0;
}
static int rmc_block_scales(ModelInstance* m, const RmcBlock* b, const double* jac, double* rscale, double* vscale) {
    return rmc_block_scales_at(m, b, jac, m->y, rscale, vscale);
}
static bool rmc_lu_invertible(const double* lu, size_t n) {
    for (size_t i = 0; i < n; ++i) if (lu[i * n + i] == 0.0) return false;
    return true;
}

/* One target isolation: its row's grouped isolator program, one slot. */
static int rmc_isolate(ModelInstance* m, size_t id, double* value) {
    double out[1];
    if (rmc_iso_fn[rmc_iso_group[id]](m, out) != 0) return -1;
    *value = out[rmc_iso_slot[id]];
    return 0;
}
/* projection.rs: assignment_tolerances */
static void rmc_assignment_tolerances(double tol, size_t index, double before, double after, double previous, double value, double* row_tol, double* variable_tol) {
    double vscale = rmc_model_scale(index, fmax(fabs(previous), fabs(value)));
    double step = fabs(previous - value), change = fabs(before - after), rscale = vscale;
    if (isfinite(step) && step > 0.0 && isfinite(change)) { double scale = change / step * vscale; if (isfinite(scale) && scale > 0.0) rscale = scale; }
    *row_tol = rmc_scaled_tolerance(tol, rscale); *variable_tol = rmc_scaled_tolerance(tol, vscale);
}
/* ImplicitProjectionModel::isolation_value: -1 error, 0 none, 1 value */
static int rmc_isolation(ModelInstance* m, const RmcBlock* b, size_t row, size_t col, double* value) {
    size_t kind = b->iso_default[row], function = 0; double result = 0.0;
    for (size_t e = b->iso_start[row]; e < b->iso_start[row + 1]; ++e)
        if (b->iso_entries[3 * e] == col) { kind = b->iso_entries[3 * e + 1]; function = b->iso_entries[3 * e + 2]; break; }
    if (kind == RMC_ISOLATION_UNAVAILABLE) return 0;
    if (kind == RMC_ISOLATION_OUTPUT_VALUE) { if (rmc_row(m, b, row, &result) != 0) return -1; }
    else if (rmc_isolate(m, function, &result) != 0) return -1;
    if (!isfinite(result)) return 0;
    *value = result;
    return 1;
}
/* projection.rs: project_algebraic_singleton_assignment; -1 error, 0 declined, 1 handled */
static int rmc_project_singleton(ModelInstance* m, const RmcBlock* b, RmcUpdate* update) {
    if (b->n != 1) return 0;
    size_t index = b->y[0]; double value = 0.0, before = 0.0, after = 0.0, row_tol = 0.0, variable_tol = 0.0;
    if (b->singleton_exact) {
        int found = rmc_isolation(m, b, 0, 0, &value);
        if (found < 0) return -1;
        if (found == 0) { update->changed = false; update->settled = false; return 1; }
        double previous = m->y[index]; m->y[index] = value;
        update->changed = previous != value; update->settled = true; return 1;
    }
    if (rmc_row(m, b, 0, &before) != 0) return -1;
    if (!isfinite(before)) { update->changed = false; update->settled = false; return 1; }
    int found = rmc_isolation(m, b, 0, 0, &value);
    if (found <= 0) return found;
    double previous = m->y[index]; m->y[index] = value;
    if (rmc_row(m, b, 0, &after) != 0) return -1;
    if (isfinite(after)) {
        rmc_assignment_tolerances(m->rmc_tol, index, before, after, previous, value, &row_tol, &variable_tol);
        /* singleton.rs: singleton_assignment_improves */
        bool improves = fabs(after) + row_tol < fabs(before)
            || (fabs(after) <= row_tol && fabs(after) < fabs(before) && fabs(previous - value) <= variable_tol);
        if (improves) { update->changed = previous != value; update->settled = fabs(after) <= row_tol; return 1; }
    }
    m->y[index] = previous;
    return 0;
}

/* One causal run of the sweep: -1 error, 0 declined, 1 recovered. */
static inline int rmc_torn_run(ModelInstance* m, const RmcBlock* b, size_t run) {
    const size_t* entry = b->cruns + 4 * run;
    if (entry[0] == RMC_RUN_ISOLATOR) {
        double value = 0.0;
        if (rmc_isolate(m, entry[1], &value) != 0) return -1;
        if (!isfinite(value)) return 0;
        m->y[b->causal_target[entry[2]]] = value;
        return 1;
    }
    int result = rmc_causal_fn[entry[1]](m, b->causal_target + entry[2]);
    return result < 0 ? -1 : (result > 0 ? 0 : 1);
}
static inline int rmc_torn_residual(ModelInstance* m, const RmcBlock* b, size_t i, double* residual) {
    double value = 0.0;
    if (rmc_row(m, b, b->residual_row[i], &value) != 0) return -1;
    residual[i] = isfinite(value) ? value : NAN;
    return 0;
}
/* tearing.rs: per_row_torn_block_sweep; -1 error, 0 declined, 1 completed */
static int rmc_torn_sweep(ModelInstance* m, const RmcBlock* b, double* residual) {
    for (size_t run = 0; run < b->ncruns; ++run) { int result = rmc_torn_run(m, b, run); if (result != 1) return result; }
    for (size_t i = 0; i < b->k; ++i) if (rmc_torn_residual(m, b, i, residual) != 0) return -1;
    return 1;
}
/* tangent_lanes.rs: TornTangentEvaluator::eval_directions, the one-direction
   form through the JVP functions: every step group's coefficients with its
   member targets seeded, then each tear column through the steps and the
   reduced rows, one evaluation per group. The seed is all zero on entry and on
   return. -1 error, 0 a non-finite causal coefficient, 1 ok */
static int rmc_torn_directions(ModelInstance* m, const RmcBlock* b, double* jac, double* recovered) {
    RMC_MARK; size_t tears = b->tangent_lanes - 1; int result = 1;
    double* out = rmc_dalloc_raw(m, b->jvp_max_outputs + 1); double* coefficient = rmc_dalloc_raw(m, b->ntangent_steps + 1);
    if (!out || !coefficient) { RMC_RELEASE; return rmc_exhausted(m); }
    double* seed = m->rmc_seed;
    for (size_t s = 0; s < b->ntangent_steps && result == 1; ++s) {
        const size_t* step = b->tangent_steps + 5 * s;
        if (step[4] == 0) continue;
        for (size_t g = 0; g < step[4]; ++g) seed[step[5 * g + 3]] = 1.0;
        if (rmc_jvp_fn[step[0]](m, seed, out) != 0) result = -1;
        for (size_t g = 0; g < step[4]; ++g) seed[step[5 * g + 3]] = 0.0;
        for (size_t g = 0; g < step[4] && result == 1; ++g) {
            double value = out[step[5 * g + 2]];
            if (!isfinite(value)) result = 0;
            else coefficient[s + g] = value;
        }
    }
    for (size_t c = 0; c < tears && result == 1; ++c) {
        seed[b->y[b->tear_col[c]]] = 1.0;
        for (size_t s = 0; s < b->ntangent_steps && result == 1; ++s) {
            const size_t* step = b->tangent_steps + 5 * s;
            if (step[4] > 0 && rmc_jvp_fn[step[0]](m, seed, out) != 0) { result = -1; break; }
            double value = -out[step[2]] / coefficient[s];
            seed[step[3]] = value;
            recovered[s * tears + c] = value;
        }
        for (size_t row = 0; row < tears && result == 1; ++row) {
            const size_t* entry = b->tangent_residuals + 4 * row;
            if (entry[3] > 0 && rmc_jvp_fn[entry[0]](m, seed, out) != 0) { result = -1; break; }
            jac[row * tears + c] = out[entry[2]];
        }
        seed[b->y[b->tear_col[c]]] = 0.0;
        for (size_t s = 0; s < b->ntangent_steps; ++s) seed[b->tangent_steps[5 * s + 3]] = 0.0;
    }
    RMC_RELEASE; return result;
}
/* tearing.rs: reduced_jacobian from the block's tangent plan; the recovered
   rows matter only when certifying. A singular point or a vanished row or
   column declines the torn solve. -1 error, 0 declined, 1 ok */
static int rmc_reduced_jacobian(ModelInstance* m, const RmcBlock* b, double* jac, double* recovered) {
    size_t k = b->k;
    int result = rmc_torn_directions(m, b, jac, recovered);
    if (result != 1) return result;
    if (!rmc_all_finite(jac, k * k) || (m->rmc_certify && !rmc_all_finite(recovered, b->ncausal * k))) return 0;
    for (size_t row = 0; row < k; ++row) { bool zero = true; for (size_t col = 0; col < k; ++col) zero &= jac[row * k + col] == 0.0; if (zero) return 0; }
    for (size_t col = 0; col < k; ++col) { bool zero = true; for (size_t row = 0; row < k; ++row) zero &= jac[row * k + col] == 0.0; if (zero) return 0; }
    return 1;
}
/* tearing.rs: line_search_step; -1 error, 0 rejected, 1 accepted */
static int rmc_torn_trial(ModelInstance* m, const RmcBlock* b, const double* base, const double* delta, double alpha, const double* rscale, double before, double* residual) {
    rmc_restore(m, b, base);
    for (size_t c = 0; c < b->k; ++c) {
        double candidate = base[b->tear_col[c]] + alpha * delta[c];
        if (!isfinite(candidate)) return 0;
        m->y[b->y[b->tear_col[c]]] = candidate;
    }
    int swept = rmc_torn_sweep(m, b, residual);
    if (swept <= 0) return swept;
    if (!rmc_all_finite(residual, b->k)) return 0;
    double norm = rmc_scaled_norm(residual, rscale, b->k);
    return isfinite(norm) && (rmc_scaled_converged(m->rmc_tol, residual, rscale, b->k) || norm <= (1.0 - RMC_TORN_DECREASE * alpha) * before) ? 1 : 0;
}
/* tearing.rs: recovered_correction_converged */
static bool rmc_recovered_converged(double tol, const RmcBlock* b, const double* base, const double* recovered, const double* delta) {
    for (size_t i = 0; i < b->ncausal; ++i) {
        double correction = -0.0; /* Rust f64 Sum starts at -0.0 */
        for (size_t c = 0; c < b->k; ++c) correction += recovered[i * b->k + c] * delta[c];
        double scale = rmc_model_scale(b->causal_target[i], base[b->causal_col[i]]);
        if (!isfinite(correction) || fabs(correction) > rmc_scaled_tolerance(tol, scale)) return false;
    }
    return true;
}
/* tearing.rs: causal_correction_converged; -1 error, 0 no, 1 yes */
static int rmc_causal_converged(ModelInstance* m, const RmcBlock* b, const double* base, const double* delta, const double* rscale, double before) {
    if (b->ncausal == 0) return 1;
    RMC_MARK;
    double* trial = rmc_dalloc(m, b->k + 1);
    if (!trial) { RMC_RELEASE; return rmc_exhausted(m); }
    int accepted = rmc_torn_trial(m, b, base, delta, 1.0, rscale, before, trial);
    int converged = accepted;
    for (size_t i = 0; accepted == 1 && i < b->ncausal; ++i) {
        double moved = m->y[b->causal_target[i]] - base[b->causal_col[i]];
        double scale = rmc_model_scale(b->causal_target[i], base[b->causal_col[i]]);
        if (!isfinite(moved) || fabs(moved) > rmc_scaled_tolerance(m->rmc_tol, scale)) converged = 0;
    }
    rmc_restore(m, b, base);
    RMC_RELEASE; return converged;
}
/* tearing.rs: line_search; -1 error, 0 declined (y at base), 2 advanced */
static int rmc_torn_line_search(ModelInstance* m, const RmcBlock* b, const double* base, const double* delta, const double* rscale, double before, double* residual) {
    RMC_MARK; double alpha = 1.0; int result = 0;
    double* next = rmc_dalloc(m, b->k + 1);
    if (!next) { RMC_RELEASE; return rmc_exhausted(m); }
    for (int step = 0; step < RMC_TORN_BACKTRACKS; ++step) {
        bool stalled = true;
        for (size_t c = 0; c < b->k; ++c) if (base[b->tear_col[c]] + alpha * delta[c] != base[b->tear_col[c]]) stalled = false;
        if (stalled) break;
        int accepted = rmc_torn_trial(m, b, base, delta, alpha, rscale, before, next);
        if (accepted < 0) { result = -1; break; }
        if (accepted == 1) { for (size_t i = 0; i < b->k; ++i) residual[i] = next[i]; result = 2; break; }
        alpha *= 0.5;
    }
    if (result == 0) rmc_restore(m, b, base);
    RMC_RELEASE; return result;
}
/* tearing.rs: advance_torn_newton; an exactly zero residual settles an
   uncertified refresh. An advanced step leaves its row scales in `step_scales`.
   -1 error, 0 declined, 1 settled, 2 advanced */
static int rmc_torn_newton(ModelInstance* m, const RmcBlock* b, double* residual, const double* vscale, double* step_scales) {
    if (!m->rmc_certify && rmc_all_zero(residual, b->k)) return 1;
    RMC_MARK; size_t k = b->k; int result = 0;
    double* base = rmc_dalloc(m, b->n); double* rscale = rmc_dalloc(m, k + 1); double* delta = rmc_dalloc(m, k + 1);
    double* jac = rmc_dalloc(m, k * k + 1); double* recovered = rmc_dalloc(m, b->ncausal * k + 1);
    if (!base || !rscale || !delta || !jac || !recovered) { RMC_RELEASE; return rmc_exhausted(m); }
    rmc_save(m, b, base);
    result = rmc_reduced_jacobian(m, b, jac, recovered);
    if (result == 1) {
        for (size_t row = 0; row < k; ++row) {
            double scale = 0.0;
            for (size_t col = 0; col < k; ++col) { double contribution = fabs(jac[row * k + col]) * rmc_valid_scale(vscale[col]); if (isfinite(contribution)) scale = rmc_max(scale, contribution); }
            rscale[row] = scale > 0.0 ? scale : vscale[row];
        }
        bool converged = rmc_scaled_converged(m->rmc_tol, residual, rscale, k);
        int solved = rmc_scaled_newton_delta(m, jac, k, residual, rscale, vscale, delta);
        if (solved < 0) result = -1;
        else if (!rmc_all_finite(delta, k)) result = 0;
        else {
            double before = rmc_scaled_norm(residual, rscale, k);
            result = 0;
            if (converged && !m->rmc_certify) result = 1;
            else if (converged && rmc_scaled_converged(m->rmc_tol, delta, vscale, k) && rmc_recovered_converged(m->rmc_tol, b, base, recovered, delta))
                result = rmc_causal_converged(m, b, base, delta, rscale, before);
            if (result == 0) result = rmc_torn_line_search(m, b, base, delta, rscale, before, residual);
            if (result == 2) memcpy(step_scales, rscale, k * sizeof(double));
        }
    }
    RMC_RELEASE; return result;
}
/* tearing.rs: project_torn_algebraic_block; -1 error, 0 declined (y restored), 1 settled */
static int rmc_project_torn(ModelInstance* m, const RmcBlock* b, RmcUpdate* update) {
    RMC_MARK; size_t k = b->k; int result = 0;
    double* snapshot = rmc_dalloc(m, b->n); double* residual = rmc_dalloc(m, k + 1); double* vscale = rmc_dalloc(m, k + 1); double* step_scales = rmc_dalloc(m, k + 1);
    if (!snapshot || !residual || !vscale || !step_scales) { RMC_RELEASE; return rmc_exhausted(m); }
    bool stepped = false;
    rmc_save(m, b, snapshot);
    int swept = rmc_torn_sweep(m, b, residual);
    if (swept < 0) { RMC_RELEASE; return -1; }
    if (swept == 1) {
        for (size_t c = 0; c < k; ++c) vscale[c] = rmc_model_scale(b->y[b->tear_col[c]], m->y[b->y[b->tear_col[c]]]);
        if (rmc_all_finite(residual, k)) {
            for (int iteration = 0; iteration < RMC_TORN_ITERS; ++iteration) {
                /* After an exact Newton step its row scales license the residual
                   check at the new point of an uncertified refresh, without
                   forming the Jacobian again. */
                int step = !m->rmc_certify && stepped && rmc_scaled_converged(m->rmc_tol, residual, step_scales, k) ? 1 : rmc_torn_newton(m, b, residual, vscale, step_scales);
                if (step == 2) stepped = true;
                if (step < 0) { RMC_RELEASE; return -1; }
                if (step == 1) {
                    update->changed = false;
                    for (size_t i = 0; i < b->n; ++i) if (m->y[b->y[i]] != snapshot[i]) update->changed = true;
                    update->settled = true;
                    RMC_RELEASE; return 1;
                }
                if (step == 0) break;
            }
        }
    }
    rmc_restore(m, b, snapshot);
    RMC_RELEASE; return result;
}

/* sparse_newton/torn.rs: TornNewtonCache over the affine elimination layout.
   The factorization is prepared once per fixed matrix and scales and reused
   for every right-hand side, as the linked cache reuses it. The recovery
   matrix has one column per tear the capacity (`elim_capacity`, from
   projection_policy::torn_promotion_capacity) allows; `k` counts the issued
   tears plus the causal steps promoted to tears, whose rows extend the
   reduced system in promotion order. */
typedef struct {
    int state; size_t k; double* values; double* recovery; double* reduced; size_t* ipiv;
    size_t* promoted; size_t* residual; size_t* tear;
} RmcElimination;
/* TornSystem::promote; false once the capacity is exhausted */
static bool rmc_eliminate_promote(const RmcBlock* b, RmcElimination* e, size_t step) {
    if (e->k >= b->elim_capacity) return false;
    size_t target = b->elim_col[step];
    e->promoted[step] = 1;
    e->recovery[target * b->elim_capacity + e->k] = 1.0;
    e->tear[e->k] = target; e->residual[e->k] = b->elim_row[step]; e->k += 1;
    return true;
}
/* TornSystem::preflight_guards and initialize_tears over unconditioned
   coefficients; false once the capacity is exhausted */
static bool rmc_eliminate_initialize(const RmcBlock* b, const double* jac, RmcElimination* e) {
    size_t cap = b->elim_capacity;
    for (size_t g = 0; g < b->nguards; ++g) {
        size_t holder = b->guard_step[2 * g], solver = b->guard_step[2 * g + 1];
        if (!e->promoted[holder] && jac[b->guards[g]] != 0.0) e->promoted[solver] = 1;
    }
    for (size_t c = 0; c < b->nelim_tear; ++c) {
        e->tear[c] = b->elim_tear[c]; e->residual[c] = b->elim_residual[c];
        e->recovery[b->elim_tear[c] * cap + c] = 1.0;
    }
    e->k = b->nelim_tear;
    for (size_t s = 0; s < b->nelim; ++s) {
        if (!e->promoted[s]) continue;
        e->promoted[s] = 0;
        if (!rmc_eliminate_promote(b, e, s)) return false;
    }
    return true;
}
/* TornSystem::update and refactor; -1 error, 0 rejected, 1 ready */
static int rmc_eliminate_prepare(ModelInstance* m, const RmcBlock* b, const double* jac, const double* rscale, const double* vscale, RmcElimination* e) {
    size_t n = b->n, cap = b->elim_capacity; size_t* columns = NULL;
    /* values and reduced are written in full before any read; the recovery
       relation starts at zero. */
    e->values = rmc_dalloc_raw(m, b->nnz + 1); e->recovery = rmc_dalloc(m, n * cap + 1); e->reduced = rmc_dalloc_raw(m, cap * cap + 1);
    e->ipiv = rmc_salloc(m, cap + 1); columns = rmc_salloc(m, cap + 1);
    e->promoted = rmc_salloc(m, b->nelim + 1); e->residual = rmc_salloc(m, cap + 1); e->tear = rmc_salloc(m, cap + 1);
    if (!e->values || !e->recovery || !e->reduced || !e->ipiv || !columns || !e->promoted || !e->residual || !e->tear) return rmc_exhausted(m);
    /* One accumulator per tear column: each column's sum takes the row
       entries in their pattern order, as one sum per column would. */
    double* valid = rmc_dalloc_raw(m, n); double* acc = rmc_dalloc_raw(m, cap + 1);
    if (!valid || !acc) return rmc_exhausted(m);
    for (size_t col = 0; col < n; ++col) valid[col] = rmc_valid_scale(vscale[col]);
    for (size_t row = 0; row < n; ++row) {
        double row_scale = rmc_valid_scale(rscale[row]);
        for (size_t p = b->row_ptr[row]; p < b->row_ptr[row + 1]; ++p) e->values[p] = jac[p] * valid[b->col_idx[p]] / row_scale;
    }
    if (!rmc_eliminate_initialize(b, jac, e)) return 0;
    /* The recovery matrix is zero except the computed entries and the unit
       tear entries, so its finiteness is that of the computed entries. */
    bool finite = true;
    for (size_t s = 0; s < b->nelim; ++s) {
        if (e->promoted[s]) continue;
        size_t row = b->elim_row[s], target = b->elim_col[s];
        double magnitude = 0.0, pivot = 0.0;
        for (size_t p = b->row_ptr[row]; p < b->row_ptr[row + 1]; ++p) {
            if (!isfinite(e->values[p])) return 0;
            magnitude = rmc_max(magnitude, fabs(e->values[p]));
            if (b->col_idx[p] == target) pivot = e->values[p];
        }
        if (!(fabs(pivot) > sqrt(DBL_EPSILON) * magnitude)) {
            if (!rmc_eliminate_promote(b, e, s)) return 0;
            continue;
        }
        size_t k = e->k; double* out = e->recovery + target * cap;
        for (size_t c = 0; c < k; ++c) acc[c] = 0.0;
        for (size_t p = b->row_ptr[row]; p < b->row_ptr[row + 1]; ++p) {
            if (b->col_idx[p] == target) continue;
            double value = e->values[p]; const double* recovery = e->recovery + b->col_idx[p] * cap;
            for (size_t c = 0; c < k; ++c) acc[c] -= value * recovery[c];
        }
        for (size_t c = 0; c < k; ++c) { out[c] = acc[c] / pivot; finite = finite && isfinite(out[c]); }
    }
    size_t k = e->k;
    for (size_t r = 0; r < k; ++r) {
        size_t source = e->residual[r]; double* out = e->reduced + r * k;
        for (size_t c = 0; c < k; ++c) out[c] = -0.0;
        for (size_t p = b->row_ptr[source]; p < b->row_ptr[source + 1]; ++p) {
            double value = e->values[p]; const double* recovery = e->recovery + b->col_idx[p] * cap;
            for (size_t c = 0; c < k; ++c) out[c] += value * recovery[c];
        }
    }
    if (!finite || !rmc_all_finite(e->reduced, k * k)) return 0;
    rmc_lu(e->reduced, k, e->ipiv, columns);
    return rmc_lu_invertible(e->reduced, k) ? 1 : 0;
}
/* TornSystem::solve; -1 error, 0 no solution, 1 solved */
static int rmc_eliminate_solve(ModelInstance* m, const RmcBlock* b, const RmcElimination* e, const double* residual, const double* rscale, const double* vscale, double* delta) {
    RMC_MARK; size_t n = b->n, k = e->k, cap = b->elim_capacity; int result = 1;
    double* work = rmc_dalloc(m, n); double* rhs = rmc_dalloc_raw(m, n); double* reduced_rhs = rmc_dalloc_raw(m, k + 1);
    if (!work || !rhs || !reduced_rhs) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t row = 0; row < n; ++row) rhs[row] = -residual[row] / rmc_valid_scale(rscale[row]);
    for (size_t s = 0; s < b->nelim; ++s) {
        if (e->promoted[s]) continue;
        size_t row = b->elim_row[s], target = b->elim_col[s]; double value = rhs[row], pivot = 0.0;
        for (size_t p = b->row_ptr[row]; p < b->row_ptr[row + 1]; ++p) {
            if (b->col_idx[p] == target) pivot = e->values[p]; else value -= e->values[p] * work[b->col_idx[p]];
        }
        work[target] = value / pivot;
    }
    for (size_t r = 0; r < k; ++r) {
        size_t source = e->residual[r]; double value = rhs[source];
        for (size_t p = b->row_ptr[source]; p < b->row_ptr[source + 1]; ++p) value -= e->values[p] * work[b->col_idx[p]];
        reduced_rhs[r] = value;
    }
    if (!rmc_lu_solve(e->reduced, k, e->ipiv, reduced_rhs)) result = 0;
    if (result == 1) {
        for (size_t s = 0; s < b->nelim; ++s) {
            if (e->promoted[s]) continue;
            size_t target = b->elim_col[s]; double correction = -0.0;
            for (size_t c = 0; c < k; ++c) correction += e->recovery[target * cap + c] * reduced_rhs[c];
            work[target] += correction;
        }
        for (size_t c = 0; c < k; ++c) work[e->tear[c]] = reduced_rhs[c];
        if (!rmc_all_finite(work, n)) result = 0;
        else for (size_t col = 0; col < n; ++col) delta[col] = work[col] * rmc_valid_scale(vscale[col]);
    }
    RMC_RELEASE; return result;
}
typedef struct {
    const RmcBlock* block; const double* jac; const double* rscale; const double* vscale; const double* magnitudes; const size_t* derived; const double* inv;
    bool prefer_torn; bool used_torn; RmcElimination elimination; bool factored; RmcDenseFactor dense;
} RmcAffineSystem;
/* affine.rs: AffineBlockSystem::solve with the block's cached factors; the
   caches live in the arena frame of the enclosing affine projection. A
   nonzero guard promotes its solving step inside the preparation rather than
   declining. -1 error, 0 no solution, 1 solved */
static int rmc_affine_solve(ModelInstance* m, RmcAffineSystem* s, const double* residual, double* delta) {
    const RmcBlock* b = s->block;
    if (s->prefer_torn && b->elimination) {
        if (s->elimination.state == -1) {
            int prepared = rmc_eliminate_prepare(m, b, s->jac, s->rscale, s->vscale, &s->elimination);
            if (prepared < 0) return -1;
            s->elimination.state = prepared;
        }
        if (s->elimination.state == 1) {
            int solved = rmc_eliminate_solve(m, b, &s->elimination, residual, s->rscale, s->vscale, delta);
            if (solved < 0) return -1;
            if (solved == 1 && rmc_all_finite(delta, b->n)) { s->used_torn = true; return 1; }
            if (solved == 0) rmc_fb_note(m, (size_t)(b - rmc_blocks));
        }
        else rmc_fb_note(m, (size_t)(b - rmc_blocks));
    }
    if (!s->factored) {
        double* dense = rmc_dalloc(m, b->n * b->n);
        if (!dense) return rmc_exhausted(m);
        for (size_t row = 0; row < b->n; ++row)
            for (size_t p = b->row_ptr[row]; p < b->row_ptr[row + 1]; ++p) dense[row * b->n + b->col_idx[p]] = s->jac[p];
        if (rmc_dense_factor(m, dense, b->n, s->rscale, s->vscale, &s->dense) != 0) return -1;
        s->factored = true;
    }
    int solved = rmc_dense_solve(m, &s->dense, residual, delta);
    if (solved < 0) return -1;
    return solved == 1 && rmc_all_finite(delta, b->n) ? 1 : 0;
}
/* affine.rs: AffineBlockSystem::project and refine; -1 error, 0 unsettled, 1
   settled. Its buffers and the cached factors stay in the enclosing
   project_affine_block frame so a second pass can reuse the factors. */
/* scaling.rs: jacobian_row_magnitudes and jacobian_row_derived (a nonzero
   finite contribution at the origin variable scales), over the block pattern */
static void rmc_row_magnitudes(const RmcBlock* b, const double* jac, const double* vscale, double* magnitudes, size_t* derived) {
    for (size_t row = 0; row < b->n; ++row) {
        double magnitude = 0.0, scale = 0.0;
        for (size_t e = b->row_ptr[row]; e < b->row_ptr[row + 1]; ++e) {
            double value = fabs(jac[e]), contribution = value * rmc_valid_scale(vscale[b->col_idx[e]]);
            if (isfinite(value)) magnitude = rmc_max(magnitude, value);
            if (isfinite(contribution)) scale = rmc_max(scale, contribution);
        }
        magnitudes[row] = magnitude; derived[row] = scale > 0.0 ? 1 : 0;
    }
}
/* scaling.rs: origin_bounded_residual_converged: a row within tolerance of
   its origin scale converges under its scale at y when that origin scale came
   from a nonzero contribution or the row has no nonzero entry (no
   contribution falls below its origin value while none overflows, and a row
   without a nonzero entry keeps its growing fallback); any other row forms
   that scale exactly. -1 error */
static int rmc_origin_converged(ModelInstance* m, const RmcBlock* b, const RmcAffineSystem* s, const double* residual, bool* converged) {
    RMC_MARK; size_t n = b->n; double largest = 0.0;
    double* vscale = rmc_dalloc_raw(m, n); double* valid = rmc_dalloc_raw(m, n);
    if (!vscale || !valid) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t i = 0; i < n; ++i) { vscale[i] = rmc_model_scale(b->y[i], m->y[b->y[i]]); valid[i] = rmc_valid_scale(vscale[i]); largest = rmc_max(largest, valid[i]); }
    *converged = true;
    for (size_t row = 0; row < n; ++row) {
        double value = residual[row];
        bool bounded = isfinite(s->magnitudes[row] * largest) && (s->derived[row] || s->magnitudes[row] == 0.0);
        if (bounded && fabs(value) <= rmc_scaled_tolerance(m->rmc_tol, s->rscale[row])) continue;
        double scale = 0.0;
        for (size_t e = b->row_ptr[row]; e < b->row_ptr[row + 1]; ++e) { double contribution = fabs(s->jac[e]) * valid[b->col_idx[e]]; if (isfinite(contribution)) scale = rmc_max(scale, contribution); }
        if (!(scale > 0.0)) { size_t target = b->row_target[row]; scale = target != 0 ? rmc_model_scale(target - 1, m->y[target - 1]) : vscale[row]; }
        if (!isfinite(value) || fabs(value) > rmc_scaled_tolerance(m->rmc_tol, scale)) { *converged = false; break; }
    }
    RMC_RELEASE; return 0;
}
static int rmc_affine_project(ModelInstance* m, RmcAffineSystem* s) {
    const RmcBlock* b = s->block; size_t n = b->n; int result = 0;
    double* residual = rmc_dalloc_raw(m, n); double* delta = rmc_dalloc_raw(m, n);
    if (!residual || !delta) return rmc_exhausted(m);
    if (rmc_rows_split(m, b, s->inv, residual) != 0) return -1;
    int solved = rmc_affine_solve(m, s, residual, delta);
    if (solved <= 0) return solved;
    for (size_t i = 0; i < n; ++i) m->y[b->y[i]] = delta[i];
    for (int iteration = 0; iteration < RMC_REFINE_ITERS; ++iteration) {
        bool converged = false, zero = true;
        if (rmc_rows_split(m, b, s->inv, residual) != 0 || rmc_origin_converged(m, b, s, residual, &converged) != 0) { result = -1; break; }
        for (size_t i = 0; i < n; ++i) if (residual[i] != 0.0) zero = false;
        if (converged && (iteration > 0 || zero)) { result = 1; break; }
        solved = rmc_affine_solve(m, s, residual, delta);
        if (solved <= 0) { result = solved; break; }
        bool changed = false, finite = true;
        for (size_t i = 0; i < n; ++i) {
            double value = m->y[b->y[i]] + delta[i];
            if (!isfinite(value)) { finite = false; break; }
            changed = changed || value != m->y[b->y[i]];
            m->y[b->y[i]] = value;
        }
        if (!finite) { result = 0; break; }
        if (!changed) { result = converged ? 1 : 0; break; }
    }
    return result;
}
/* affine.rs: project_affine_block; -1 error, 0 otherwise */
static int rmc_project_affine(ModelInstance* m, const RmcBlock* b, RmcUpdate* update) {
    RMC_MARK; size_t n = b->n; int result = 0;
    double* original = rmc_dalloc_raw(m, n); double* rscale = rmc_dalloc_raw(m, n); double* vscale = rmc_dalloc_raw(m, n); double* jac = rmc_dalloc_raw(m, b->nnz + 1); double* magnitudes = rmc_dalloc_raw(m, n);
    size_t* derived = rmc_salloc(m, n);
    if (!original || !rscale || !vscale || !jac || !magnitudes || !derived) { RMC_RELEASE; return rmc_exhausted(m); }
    rmc_save(m, b, original);
    /* The call moves only the block's unknowns: the invariant parts of its
       residual programs hold for every pass (SPEC_0043 §6a). */
    const double* inv = rmc_block_invariants(m, b);
    for (size_t i = 0; i < n; ++i) m->y[b->y[i]] = 0.0;
    result = rmc_jacobian(m, b, jac);
    if (result == 0) result = rmc_block_scales(m, b, jac, rscale, vscale);
    if (result == 0) {
        rmc_row_magnitudes(b, jac, vscale, magnitudes, derived);
        RmcAffineSystem system = { b, jac, rscale, vscale, magnitudes, derived, inv, true, false, { -1, 0, NULL, NULL, NULL, NULL, NULL, NULL, NULL }, false, { 0, NULL, NULL, NULL, NULL, NULL } };
        result = rmc_affine_project(m, &system);
        if (result == 0 && system.used_torn) {
            system.prefer_torn = false;
            for (size_t i = 0; i < n; ++i) m->y[b->y[i]] = 0.0;
            result = rmc_affine_project(m, &system);
        }
    }
    if (result >= 0) {
        if (result == 0) { rmc_restore(m, b, original); update->changed = false; update->settled = false; }
        else {
            update->changed = false;
            for (size_t i = 0; i < n; ++i) if (m->y[b->y[i]] != original[i]) update->changed = true;
            update->settled = true;
        }
        result = 0;
    }
    RMC_RELEASE; return result;
}

/* projection.rs: seed_algebraic_block_assignments; -1 error, 0 unchanged, 1 changed */
RMC_COLD static int rmc_seed_assignments(ModelInstance* m, const RmcBlock* b) {
    RMC_MARK; size_t n = b->n; int changed = 0;
    size_t* seeded_rows = rmc_salloc(m, n); size_t* seeded_targets = rmc_salloc(m, n);
    if (!seeded_rows || !seeded_targets) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t pass = 0; pass < n; ++pass) {
        bool seeded_in_pass = false;
        for (size_t row = 0; row < n; ++row) {
            if (seeded_rows[row]) continue;
            for (size_t col = 0; col < n; ++col) {
                if (seeded_targets[col]) continue;
                size_t index = b->y[col]; double before = 0.0, value = 0.0, after = 0.0, row_tol = 0.0, variable_tol = 0.0;
                if (rmc_row(m, b, row, &before) != 0) { RMC_RELEASE; return -1; }
                int found = rmc_isolation(m, b, row, col, &value);
                if (found < 0) { RMC_RELEASE; return -1; }
                if (found == 0) continue;
                double previous = m->y[index]; m->y[index] = value;
                if (rmc_row(m, b, row, &after) != 0) { RMC_RELEASE; return -1; }
                rmc_assignment_tolerances(m->rmc_tol, index, before, after, previous, value, &row_tol, &variable_tol);
                if (isfinite(after) && fabs(after) <= row_tol) {
                    if (previous != value) changed = 1;
                    seeded_rows[row] = 1; seeded_targets[col] = 1; seeded_in_pass = true;
                    break;
                }
                m->y[index] = previous;
            }
        }
        if (!seeded_in_pass) break;
    }
    RMC_RELEASE; return changed;
}
/* projection.rs: nudge_singular_zero_seed; -1 error, 0 unchanged, 1 nudged */
RMC_COLD static int rmc_nudge(ModelInstance* m, const RmcBlock* b, const double* jac, const double* vscale) {
    RMC_MARK; int nudged = 0;
    size_t* live = rmc_salloc(m, b->n);
    if (!live) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t p = 0; p < b->nnz; ++p) if (jac[p] != 0.0) live[b->col_idx[p]] = 1;
    bool vanished_row = false;
    for (size_t row = 0; row < b->n; ++row) { bool zero = true; for (size_t p = b->row_ptr[row]; p < b->row_ptr[row + 1]; ++p) zero &= jac[p] == 0.0; vanished_row |= zero; }
    for (size_t col = 0; col < b->n; ++col) {
        if (m->y[b->y[col]] != 0.0 || (live[col] && !vanished_row)) continue;
        m->y[b->y[col]] = (isfinite(vscale[col]) && vscale[col] > 0.0) ? vscale[col] : 1.0;
        nudged = 1;
    }
    RMC_RELEASE; return nudged;
}
/* projection.rs: accept_algebraic_block_delta under the branch-continuity step limit; -1 error */
static int rmc_accept_delta(ModelInstance* m, const RmcBlock* b, const double* delta, const double* rscale, const double* vscale, double before, RmcUpdate* update) {
    RMC_MARK; size_t n = b->n; int result = 0;
    double* snapshot = rmc_dalloc(m, n); double* residual = rmc_dalloc(m, n);
    update->changed = false; update->settled = false;
    if (!snapshot || !residual) { RMC_RELEASE; return rmc_exhausted(m); }
    if (!isfinite(before)) { RMC_RELEASE; return 0; }
    rmc_save(m, b, snapshot);
    /* step_limit.rs: StepLimit::initial_alpha */
    double alpha = 1.0;
    for (size_t i = 0; i < n; ++i) {
        double bound = RMC_TRUST_FRACTION * fmax(fmax(fabs(m->y[b->y[i]]), fabs(vscale[i])), DBL_MIN);
        if (fabs(delta[i]) > bound) alpha = fmin(alpha, bound / fabs(delta[i]));
    }
    alpha = (isfinite(alpha) && alpha > 0.0) ? fmin(alpha, 1.0) : 1.0;
    for (;;) {
        rmc_restore(m, b, snapshot);
        bool changed = false, at_resolution = true, finite = true;
        for (size_t i = 0; i < n; ++i) {
            double step = alpha * delta[i], current = m->y[b->y[i]];
            double candidate = current + step;
            if (!isfinite(step) || !isfinite(candidate)) { finite = false; break; }
            changed = changed || candidate != current;
            at_resolution = at_resolution && (candidate == current || candidate == nextafter(current, INFINITY) || candidate == nextafter(current, -INFINITY));
            m->y[b->y[i]] = candidate;
        }
        if (!finite || !changed) break;
        if (rmc_rows(m, b, residual) != 0) { result = -1; break; }
        double after = rmc_scaled_norm(residual, rscale, n);
        if (isfinite(after) && (after <= m->rmc_tol || (!at_resolution && after < before))) {
            update->changed = true; update->settled = after <= m->rmc_tol;
            RMC_RELEASE; return 0;
        }
        if (at_resolution) break;
        /* projection.rs: next_scaled_backtrack */
        double next = alpha * 0.5; bool significant = false;
        if (!(next > 0.0 && next < alpha)) break;
        for (size_t i = 0; i < n; ++i) if (fabs(next * delta[i]) > rmc_scaled_tolerance(m->rmc_tol, vscale[i])) significant = true;
        if (!significant) break;
        alpha = next;
    }
    if (result == 0) rmc_restore(m, b, snapshot);
    RMC_RELEASE; return result;
}
/* projection.rs: project_algebraic_residual_block; an uncertified refresh
   settles an exactly zero or scaled-converged residual without a correction.
   -1 error */
static int rmc_project_dense(ModelInstance* m, const RmcBlock* b, RmcUpdate* update) {
    RMC_MARK; size_t n = b->n; bool changed = false; int result = 0;
    double* residual = rmc_dalloc(m, n); double* rscale = rmc_dalloc(m, n); double* vscale = rmc_dalloc(m, n); double* delta = rmc_dalloc(m, n);
    double* jac = rmc_dalloc(m, b->nnz + 1); double* dense = rmc_dalloc(m, n * n);
    update->changed = false; update->settled = false;
    if (!residual || !rscale || !vscale || !delta || !jac || !dense) { RMC_RELEASE; return rmc_exhausted(m); }
    if (rmc_rows(m, b, residual) != 0) { RMC_RELEASE; return -1; }
    if (!rmc_all_finite(residual, n)) {
        int seeded = rmc_seed_assignments(m, b);
        if (seeded < 0 || rmc_rows(m, b, residual) != 0) { RMC_RELEASE; return -1; }
        changed = seeded == 1;
        if (!rmc_all_finite(residual, n)) { update->changed = changed; RMC_RELEASE; return 0; }
    }
    if (!m->rmc_certify && rmc_all_zero(residual, n)) { update->changed = changed; update->settled = true; RMC_RELEASE; return 0; }
    if (rmc_jacobian(m, b, jac) != 0 || rmc_block_scales(m, b, jac, rscale, vscale) != 0) { RMC_RELEASE; return -1; }
    bool converged = rmc_scaled_converged(m->rmc_tol, residual, rscale, n);
    if (converged && !m->rmc_certify) { update->changed = changed; update->settled = true; RMC_RELEASE; return 0; }
    double before = rmc_scaled_norm(residual, rscale, n);
    for (size_t row = 0; row < n; ++row)
        for (size_t p = b->row_ptr[row]; p < b->row_ptr[row + 1]; ++p) dense[row * n + b->col_idx[p]] = jac[p];
    int solved = rmc_scaled_newton_delta(m, dense, n, residual, rscale, vscale, delta);
    if (solved < 0) result = -1;
    else if (converged && rmc_scaled_converged(m->rmc_tol, delta, vscale, n)) { update->changed = changed; update->settled = true; }
    else {
        RmcUpdate accepted = { false, false };
        result = rmc_accept_delta(m, b, delta, rscale, vscale, before, &accepted);
        if (result == 0) {
            int nudged = (!accepted.changed && !converged) ? rmc_nudge(m, b, jac, vscale) : 0;
            if (nudged < 0) result = -1;
            else if (nudged == 1) update->changed = true;
            else { update->changed = changed || accepted.changed; update->settled = accepted.settled; }
        }
    }
    RMC_RELEASE; return result;
}
/* projection.rs: project_algebraic_block; -1 error */
static int rmc_project_block_paths(ModelInstance* m, const RmcBlock* b, RmcUpdate* update) {
    bool singleton_tried = !b->has_tearing; int handled;
    if (singleton_tried && (handled = rmc_project_singleton(m, b, update)) != 0) return handled < 0 ? -1 : 0;
    if (b->affine) {
        if (!singleton_tried && (handled = rmc_project_singleton(m, b, update)) != 0) return handled < 0 ? -1 : 0;
        return rmc_project_affine(m, b, update);
    }
    if (b->torn && (handled = rmc_project_torn(m, b, update)) != 0) return handled < 0 ? -1 : 0;
    if (b->torn) rmc_fb_note(m, (size_t)(b - rmc_blocks));
    if (!singleton_tried && (handled = rmc_project_singleton(m, b, update)) != 0) return handled < 0 ? -1 : 0;
    return rmc_project_dense(m, b, update);
}
/* projection_fallbacks.rs: begin_call around the block projection */
static int rmc_project_block(ModelInstance* m, const RmcBlock* b, RmcUpdate* update) {
    size_t site = (size_t)(b - rmc_blocks);
    m->rmc_fb_calls[site] += 1; m->rmc_fb_active[site] = true;
    int result = rmc_project_block_paths(m, b, update);
    m->rmc_fb_active[site] = false;
    return result;
}
/* projection.rs: the uncertified end of project_algebraics_with_plan_inner.
   Sweeps that stop unsettled are accepted when the plan's residual converges
   under fresh block scales; a certifying refresh never accepts them. An exact
   singleton block carries no linearization to scale by and is never accepted
   this way. Entries are block ids `stride` apart. 1 converged, 0 not, -1 error */
RMC_COLD static int rmc_plan_converged(ModelInstance* m, const size_t* entries, size_t count, size_t stride) {
    if (m->rmc_certify) return 0;
    for (size_t e = 0; e < count; ++e) {
        const RmcBlock* b = &rmc_blocks[entries[stride * e]];
        for (size_t i = 0; i < b->n; ++i) if (!isfinite(m->y[b->y[i]])) m->y[b->y[i]] = 0.0;
    }
    for (size_t e = 0; e < count; ++e) {
        const RmcBlock* b = &rmc_blocks[entries[stride * e]];
        if (b->singleton_exact) return 0;
        RMC_MARK; int result = 1;
        double* residual = rmc_dalloc(m, b->n); double* rscale = rmc_dalloc(m, b->n); double* vscale = rmc_dalloc(m, b->n); double* jac = rmc_dalloc(m, b->nnz + 1);
        if (!residual || !rscale || !vscale || !jac) result = rmc_exhausted(m);
        else if (rmc_rows(m, b, residual) != 0 || rmc_jacobian(m, b, jac) != 0 || rmc_block_scales(m, b, jac, rscale, vscale) != 0) result = -1;
        else if (!rmc_scaled_converged(m->rmc_tol, residual, rscale, b->n)) result = 0;
        RMC_RELEASE;
        if (result != 1) return result;
    }
    return 1;
}
/* projection.rs: project_algebraics_with_plan_inner for one stage block under
   branch_continuity.rs; 0 settled, 1 not converged, -1 error */
static inline int rmc_project_stage(ModelInstance* m, const RmcBlock* b) {
    for (int iteration = 0; iteration < RMC_REFRESH_ITERS; ++iteration) {
        for (size_t i = 0; i < b->n; ++i) if (!isfinite(m->y[b->y[i]])) m->y[b->y[i]] = 0.0;
        RmcUpdate update = { false, false };
        if (rmc_project_block(m, b, &update) != 0) return -1;
        if (update.settled) return 0;
        if (!update.changed) break;
    }
    size_t id = (size_t)(b - rmc_blocks);
    int accepted = rmc_plan_converged(m, &id, 1, 1);
    return accepted < 0 ? -1 : (accepted ? 0 : 1);
}
/* projection.rs: project_algebraics_with_plan_inner over a complete
   simultaneous plan (pairs of block id and invalidates-earlier flag) under
   branch_continuity.rs; 0 settled, 1 not converged, -1 error */
static inline int rmc_project_complete(ModelInstance* m, const size_t* entries, size_t count) {
    for (int iteration = 0; iteration < RMC_REFRESH_ITERS; ++iteration) {
        bool changed = false, all_settled = true, invalidated = false;
        for (size_t e = 0; e < count; ++e) {
            const RmcBlock* b = &rmc_blocks[entries[2 * e]];
            for (size_t i = 0; i < b->n; ++i) if (!isfinite(m->y[b->y[i]])) m->y[b->y[i]] = 0.0;
        }
        for (size_t e = 0; e < count; ++e) {
            RmcUpdate update = { false, false };
            if (rmc_project_block(m, &rmc_blocks[entries[2 * e]], &update) != 0) return -1;
            if (update.changed && e != 0 && !invalidated) invalidated = entries[2 * e + 1] != 0;
            changed = changed || update.changed;
            all_settled = all_settled && update.settled;
        }
        if (all_settled && !invalidated) return 0;
        if (!changed) break;
    }
    int accepted = rmc_plan_converged(m, entries, count, 2);
    return accepted < 0 ? -1 : (accepted ? 0 : 1);
}

enum { RMC_STEP_ASSIGN, RMC_STEP_COMPLETE, RMC_STEP_PROJECT };
typedef struct { unsigned char kind; size_t first; size_t count; size_t block; size_t seed_first; size_t seed_count; size_t rescue; size_t nrescue; } RmcStep;
static fmi2Status rmc_refresh(ModelInstance* m, const RmcStep* steps, size_t nsteps, const size_t* complete, size_t ncomplete) {
    double incoming[Y_LEN];
    if (refresh_parameters(m) != fmi2OK) return fmi2Error;
    memcpy(incoming, m->y, sizeof(incoming));
    (void)complete; (void)ncomplete;
    size_t failed_site = RMC_FB_PLAN; (void)failed_site;
    if (complete) { m->rmc_fb_calls[RMC_FB_PLAN] += 1; m->rmc_fb_active[RMC_FB_PLAN] = true; }
    for (size_t s = 0; s < nsteps; ++s) {
        const RmcStep* step = &steps[s]; int result = 0; (void)result;
        switch (step->kind) {
        case RMC_STEP_ASSIGN:
            result = rmc_assign(m, step->first, step->count);
            if (result < 0) goto fail;
            if (result > 0) goto failure;
            break;
        case RMC_STEP_COMPLETE:
            if (rmc_project_complete(m, complete, ncomplete) != 0) { RMC_LOG(m, "complete algebraic projection did not establish coordinate convergence"); goto fail; }
            break;
        case RMC_STEP_PROJECT:
            if (step->seed_count > 0) {
                result = rmc_assign(m, step->seed_first, step->seed_count);
                if (result < 0) goto fail;
                if (result > 0) {
                    for (size_t e = 0; e < step->nrescue; ++e) { size_t index = rmc_pool[step->rescue + e]; m->y[index] = incoming[index]; }
                    rmc_fb_note(m, step->block);
                    if (rmc_project_stage(m, &rmc_blocks[step->block]) == 0) break;
                    failed_site = step->block;
                    goto failure;
                }
            }
            if (rmc_project_stage(m, &rmc_blocks[step->block]) != 0) { RMC_LOG(m, rmc_projection_failure(&rmc_blocks[step->block], "algebraic projection did not establish coordinate convergence")); goto fail; }
            break;
        default: goto fail;
        }
    }
    m->rmc_fb_active[RMC_FB_PLAN] = false;
    return fmi2OK;
failure:
    if (complete) {
        rmc_fb_note(m, failed_site); m->rmc_fb_active[RMC_FB_PLAN] = false;
        memcpy(m->y, incoming, sizeof(incoming));
        if (rmc_project_complete(m, complete, ncomplete) == 0) return fmi2OK;
        RMC_LOG(m, "complete algebraic projection did not establish coordinate convergence");
    }
fail:
    memcpy(m->y, incoming, sizeof(incoming));
    m->rmc_fb_active[RMC_FB_PLAN] = false;
    return fmi2Error;
}

static const RmcStep rmc_steps_refresh_derivative_values_plan[2] = {
    { 0, 0, 1, 0, 0, 0, 0, 0 },
    { 0, 1, 1, 0, 0, 0, 0, 0 },
};
static fmi2Status refresh_derivative_values_plan(ModelInstance* m) {
    return rmc_refresh(m, rmc_steps_refresh_derivative_values_plan, 2, NULL, 0);
}

static const RmcStep rmc_steps_refresh_algebraics_plan[2] = {
    { 0, 2, 1, 0, 0, 0, 0, 0 },
    { 0, 3, 1, 0, 0, 0, 0, 0 },
};
static fmi2Status refresh_algebraics_plan(ModelInstance* m) {
    return rmc_refresh(m, rmc_steps_refresh_algebraics_plan, 2, NULL, 0);
}

static bool rmc_at_mark(const ModelInstance* m) {
    return memcmp(&m->time, &m->rmc_mark_t, sizeof(double)) == 0 && memcmp(m->y, m->rmc_mark_x, sizeof(m->rmc_mark_x)) == 0;
}
/* Commit the settled coordinate (event exit) as the continuous-time seed. */
static inline void rmc_seed_commit(ModelInstance* m) {
    memcpy(m->rmc_commit_y, m->y, sizeof(m->y));
    m->rmc_mark_pending = false; m->rmc_mark_resolved = false; m->rmc_seeding = true;
}
/* Mark the accepted point of a completed integrator step. */
static inline void rmc_seed_mark(ModelInstance* m) {
    m->rmc_mark_t = m->time; memcpy(m->rmc_mark_x, m->y, sizeof(m->rmc_mark_x));
    m->rmc_mark_pending = true; m->rmc_mark_resolved = false;
}
/* Event Mode keeps its own iteration warm start. */
static inline void rmc_seed_suspend(ModelInstance* m) { m->rmc_seeding = false; }
static void rmc_seed_load(ModelInstance* m) {
    double x[STATE_LEN]; memcpy(x, m->y, sizeof(x));
    memcpy(m->y, m->rmc_commit_y, sizeof(m->y)); memcpy(m->y, x, sizeof(x));
}
/* The next seed: the derivative refresh at the marked point from the
   current seed. */
static fmi2Status rmc_seed_resolve(ModelInstance* m) {
    if (!m->rmc_mark_pending) return fmi2OK;
    double t = m->time; double x[STATE_LEN]; memcpy(x, m->y, sizeof(x));
    memcpy(m->y, m->rmc_commit_y, sizeof(m->y)); memcpy(m->y, m->rmc_mark_x, sizeof(x)); m->time = m->rmc_mark_t;
    fmi2Status status = refresh_derivative_values_plan(m);
    if (status == fmi2OK) { memcpy(m->rmc_commit_y, m->y, sizeof(m->y)); m->rmc_mark_pending = false; m->rmc_mark_resolved = true; }
    m->time = t; memcpy(m->y, x, sizeof(x));
    return status;
}
static fmi2Status refresh_derivative_values(ModelInstance* m) {
    if (!m->rmc_seeding) return refresh_derivative_values_plan(m);
    if (rmc_seed_resolve(m) != fmi2OK) return fmi2Error;
    rmc_seed_load(m);
    if (m->rmc_mark_resolved && rmc_at_mark(m)) return fmi2OK;
    return refresh_derivative_values_plan(m);
}
static fmi2Status refresh_algebraics(ModelInstance* m) {
    if (!m->rmc_seeding) return refresh_algebraics_plan(m);
    if (rmc_seed_resolve(m) != fmi2OK) return fmi2Error;
    rmc_seed_load(m);
    return refresh_algebraics_plan(m);
}

#define RMC_INIT_ROWS 3
#define RMC_INIT_Y_LEN 9
#define RMC_UPDATE_ITERS 32
typedef struct { size_t n; size_t rows; size_t unknowns; size_t fallback; size_t relax; size_t row_ptr; size_t col_idx; bool pattern; } RmcInitBlock;
static const size_t rmc_init_pool[30] = {
    0,2,1,0,1,2,1,2,3,0,1,2,0,1,3,5,2,0,1,0,1,2,0,0,
    1,0,2,0,3,0,
};
static const RmcInitBlock rmc_init_blocks[] = {
    { 3, 0, 9, 6, 3, 12, 16, true },
};
#define RMC_INIT_BLOCKS (sizeof(rmc_init_blocks) / sizeof(rmc_init_blocks[0]))
#define RMC_INIT_PLAN_ROWS 3
static const size_t rmc_init_row_target[RMC_INIT_ROWS] = { 1,3,2, };
/* The complete initialization residual, one output per row. -1 error */
static int rmc_init_residual(ModelInstance* m, double* o) {
    {
    double r[15]; (void)r;
    r[0] = m->p[10];
    r[1] = m->p[12];
    r[2] = (r[0] * r[1]);
    r[3] = m->p[10];
    r[4] = m->p[11];
    r[5] = (r[3] + r[4]);
    r[6] = m->y[2];
    r[7] = (r[5] * r[6]);
    r[8] = (r[2] - r[7]);
    r[9] = m->p[0];
    r[10] = (r[8] / r[9]);
    r[11] = 2.0;
    r[12] = m->y[5];
    r[13] = (r[11] * r[12]);
    r[14] = (r[10] - r[13]);
    o[0] = r[14];
    }
    {
    double r[49]; (void)r;
    r[0] = m->p[18];
    r[1] = 2.0;
    r[2] = (r[0] * r[1]);
    r[3] = m->y[5];
    r[4] = (r[2] * r[3]);
    r[5] = m->p[3];
    r[6] = m->p[4];
    r[7] = (r[5] * r[6]);
    r[8] = (r[4] / r[7]);
    r[9] = m->p[10];
    r[10] = m->p[11];
    r[11] = (r[9] + r[10]);
    r[12] = m->p[0];
    r[13] = (r[11] / r[12]);
    r[14] = m->p[21];
    r[15] = m->y[0];
    r[16] = (r[14] - r[15]);
    r[17] = (r[13] * r[16]);
    r[18] = (r[8] + r[17]);
    r[19] = m->p[1];
    r[20] = m->p[7];
    r[21] = (r[19] * r[20]);
    r[22] = m->p[3];
    r[23] = m->p[4];
    r[24] = (r[22] * r[23]);
    r[25] = m->p[0];
    r[26] = (r[24] * r[25]);
    r[27] = (r[21] / r[26]);
    r[28] = m->y[0];
    r[29] = m->y[1];
    r[30] = (r[28] - r[29]);
    r[31] = (r[27] * r[30]);
    r[32] = (r[18] - r[31]);
    r[33] = m->p[8];
    r[34] = m->p[1];
    r[35] = (r[33] * r[34]);
    r[36] = m->p[7];
    r[37] = (r[35] * r[36]);
    r[38] = m->p[3];
    r[39] = m->p[4];
    r[40] = (r[38] * r[39]);
    r[41] = m->p[0];
    r[42] = (r[40] * r[41]);
    r[43] = (r[37] / r[42]);
    r[44] = m->y[0];
    r[45] = m->p[9];
    r[46] = (r[44] - r[45]);
    r[47] = (r[43] * r[46]);
    r[48] = (r[32] - r[47]);
    o[1] = r[48];
    }
    {
    double r[21]; (void)r;
    r[0] = m->y[3];
    r[1] = m->p[2];
    r[2] = (r[0] / r[1]);
    r[3] = m->p[22];
    r[4] = m->y[1];
    r[5] = (r[3] - r[4]);
    r[6] = (r[2] * r[5]);
    r[7] = m->p[1];
    r[8] = m->p[7];
    r[9] = (r[7] * r[8]);
    r[10] = m->p[5];
    r[11] = m->p[6];
    r[12] = (r[10] * r[11]);
    r[13] = m->p[2];
    r[14] = (r[12] * r[13]);
    r[15] = (r[9] / r[14]);
    r[16] = m->y[0];
    r[17] = m->y[1];
    r[18] = (r[16] - r[17]);
    r[19] = (r[15] * r[18]);
    r[20] = (r[6] + r[19]);
    o[2] = r[20];
    }
    return 0;
}
static double* rmc_init_slot(ModelInstance* m, size_t combined) { return combined < RMC_INIT_Y_LEN ? &m->y[combined] : &m->p[combined - RMC_INIT_Y_LEN]; }
/* CombinedInitializationProjectionModel::variable_scale_for_y_index under
   scaling.rs: model_variable_scale: a solver coordinate takes its solver
   variable scale, a parameter its magnitude when the projection began. */
static double rmc_init_scale(const double* pscale, size_t combined, double value) {
    if (combined < RMC_INIT_Y_LEN) return rmc_model_scale(combined, value);
    return fmax(rmc_valid_scale(pscale[combined - RMC_INIT_Y_LEN]), isfinite(value) ? fabs(value) : 0.0);
}
/* initial_projection.rs: settled_initial_coordinates: the bindings and the
   uncertified algebraic refresh alternate on the instance coordinates until
   the bindings stop changing; the caller saves and restores them. -1 error */
RMC_COLD static int rmc_init_settle_view(ModelInstance* m) {
    for (int pass = 0; pass < RMC_UPDATE_ITERS; ++pass) {
        int changed = rmc_apply_updates(m, true);
        m->parameters_dirty = false;
        if (changed < 0 || refresh_algebraics(m) != fmi2OK) break;
        if (pass > 0 && changed == 0) return 0;
    }
    RMC_LOG(m, "initial residual evaluation view did not converge");
    return -1;
}
/* initial_projection.rs: InitialProjectionModel::eval_initial_residual on the
   settled view of a copy of the coordinates. -1 error */
RMC_COLD static int rmc_init_settled(ModelInstance* m, double* out) {
    RMC_MARK; bool dirty = m->parameters_dirty;
    double* y = rmc_dalloc(m, Y_LEN); double* p = rmc_dalloc(m, P_LEN);
    if (!y || !p) { RMC_RELEASE; return rmc_exhausted(m); }
    memcpy(y, m->y, sizeof(m->y)); memcpy(p, m->p, sizeof(m->p));
    int result = rmc_init_settle_view(m);
    if (result == 0 && rmc_init_residual(m, out) != 0) result = -1;
    memcpy(m->y, y, sizeof(m->y)); memcpy(m->p, p, sizeof(m->p)); m->parameters_dirty = dirty;
    RMC_RELEASE; return result;
}
#define RMC_TAN_OUTPUTS 1
/* JVP rows `(function, output offset, ...)` with `stride` entries each, under
   `seed` over [solver-y | parameter]; consecutive rows of one function share
   its evaluation. -1 error */
RMC_COLD static int rmc_tan_rows(ModelInstance* m, const size_t* entries, size_t count, size_t stride, const double* seed, double* out, double* values) {
    size_t last = (size_t)-1;
    for (size_t i = 0; i < count; ++i) {
        const size_t* e = entries + stride * i;
        if (e[0] != last) { if (rmc_jvp_fn[e[0]](m, seed, out) != 0) return -1; last = e[0]; }
        values[i] = out[e[1]];
    }
    return 0;
}
#define RMC_TAN_BLOCKS 1
#define RMC_TAN_ROWS 1
#define RMC_TAN_MAX_N 1
/* seed_linearization.rs: SeedBlockLinearization::build: the block Jacobian
   at the settled point, one column per unknown from the block rows' full JVP
   (`unit` is all zero on entry and on return), into the block pattern `jac`
   and its partial-pivot LU. -1 error */
RMC_COLD static int rmc_tan_factor(ModelInstance* m, const RmcBlock* b, const size_t* rows, double* unit, double* out, double* column, double* jac, double* lu, size_t* ipiv, size_t* columns) {
    size_t n = b->n;
    for (size_t col = 0; col < n; ++col) {
        unit[b->y[col]] = 1.0;
        int evaluated = rmc_tan_rows(m, rows, n, 2, unit, out, column);
        unit[b->y[col]] = 0.0;
        if (evaluated != 0) return -1;
        for (size_t row = 0; row < n; ++row) lu[row * n + col] = column[row];
    }
    for (size_t row = 0; row < n; ++row)
        for (size_t e = b->row_ptr[row]; e < b->row_ptr[row + 1]; ++e) jac[e] = lu[row * n + b->col_idx[e]];
    rmc_lu(lu, n, ipiv, columns);
    return 0;
}
/* seed_linearization.rs: refine_direction: the residual of the block's
   linearized rows at the current seed, `J x + base` (equal to nalgebra's
   product up to the sign of zero); zero when every entry vanishes, else one
   LU correction. -1 error */
RMC_COLD static int rmc_tan_refine(ModelInstance* m, const RmcBlock* b, const size_t* rows, double* seed, double* inputs, double* unit, double* out, double* scratch, double* lu, size_t* ipiv, size_t* columns) {
    size_t n = b->n; double* base = scratch; double* jac = scratch + n; double* correction = scratch + n + n * n; double* column = correction + n;
    memcpy(inputs, seed, RMC_SEED_LEN * sizeof(double));
    for (size_t i = 0; i < n; ++i) inputs[b->y[i]] = 0.0;
    if (rmc_tan_rows(m, rows, n, 2, inputs, out, base) != 0 || rmc_tan_factor(m, b, rows, unit, out, column, jac, lu, ipiv, columns) != 0) return -1;
    bool zero = true;
    for (size_t row = 0; row < n; ++row) {
        double acc = 0.0;
        for (size_t e = b->row_ptr[row]; e < b->row_ptr[row + 1]; ++e) acc += jac[e] * seed[b->y[b->col_idx[e]]];
        correction[row] = -(acc + base[row]);
        zero &= correction[row] == 0.0;
    }
    if (zero) return 0;
    if (!rmc_lu_solve(lu, n, ipiv, correction)) { RMC_LOG(m, "algebraic projection sensitivity matrix is singular during refinement"); return -1; }
    for (size_t i = 0; i < n; ++i) {
        double value = seed[b->y[i]] + correction[i];
        if (!isfinite(value)) { RMC_LOG(m, "algebraic projection produced a non-finite sensitivity"); return -1; }
        seed[b->y[i]] = value;
    }
    return 0;
}
/* projection.rs: project_algebraic_seed_with_plan over the primary chart's
   complete algebraic plan: every block solves its linearized rows for its
   unknowns' seeds in plan order, then certify_with_refinement checks all
   rows at the scaled tolerance with up to two refinements. -1 error */
RMC_COLD static int rmc_tan_refresh(ModelInstance* m, double* seed) {
    RMC_MARK; int result = 0; size_t n_max = RMC_TAN_MAX_N;
    const size_t* blocks = rmc_init_pool + 21;
    const size_t* rows = rmc_init_pool + 22;
    double* rscale = rmc_dalloc(m, RMC_TAN_ROWS + 1); double* residual = rmc_dalloc(m, RMC_TAN_ROWS + 1);
    double* out = rmc_dalloc(m, RMC_TAN_OUTPUTS + 1); double* inputs = rmc_dalloc(m, RMC_SEED_LEN);
    double* vscale = rmc_dalloc(m, n_max); double* scratch = rmc_dalloc(m, 3 * n_max + n_max * n_max + 1); double* unit = rmc_dalloc(m, RMC_SEED_LEN); double* column = rmc_dalloc(m, n_max); double* lu = rmc_dalloc(m, n_max * n_max);
    size_t* ipiv = rmc_salloc(m, n_max); size_t* columns = rmc_salloc(m, n_max);
    if (!rscale || !residual || !out || !inputs || !vscale || !scratch || !unit || !column || !lu || !ipiv || !columns) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t k = 0; k < RMC_TAN_BLOCKS; ++k) { const RmcBlock* b = &rmc_blocks[blocks[k]]; for (size_t i = 0; i < b->n; ++i) seed[b->y[i]] = 0.0; }
    size_t offset = 0;
    for (size_t k = 0; k < RMC_TAN_BLOCKS && result == 0; ++k) {
        const RmcBlock* b = &rmc_blocks[blocks[k]]; size_t n = b->n; double* rhs = scratch; double* jac = scratch + n;
        if (rmc_tan_rows(m, rows + 2 * offset, n, 2, seed, out, rhs) != 0 || rmc_tan_factor(m, b, rows + 2 * offset, unit, out, column, jac, lu, ipiv, columns) != 0) { result = -1; break; }
        for (size_t i = 0; i < n; ++i) rhs[i] = -rhs[i];
        if (!rmc_lu_solve(lu, n, ipiv, rhs)) { RMC_LOG(m, "algebraic projection sensitivity matrix is singular"); result = -1; break; }
        for (size_t i = 0; i < n && result == 0; ++i) {
            if (!isfinite(rhs[i])) { RMC_LOG(m, "algebraic projection produced a non-finite sensitivity"); result = -1; }
            else seed[b->y[i]] = rhs[i];
        }
        if (result == 0 && rmc_block_scales_at(m, b, jac, seed, rscale + offset, vscale) != 0) result = -1;
        offset += n;
    }
    for (int iteration = 0; iteration <= 2 && result == 0; ++iteration) {
        if (rmc_tan_rows(m, rows, RMC_TAN_ROWS, 2, seed, out, residual) != 0) { result = -1; break; }
        if (rmc_scaled_converged(m->rmc_tol, residual, rscale, RMC_TAN_ROWS)) break;
        if (iteration == 2) { RMC_LOG(m, "algebraic projection sensitivity did not satisfy the selected residual system"); result = -1; break; }
        offset = 0;
        for (size_t k = 0; k < RMC_TAN_BLOCKS && result == 0; ++k) {
            const RmcBlock* b = &rmc_blocks[blocks[k]];
            if (rmc_tan_refine(m, b, rows + 2 * offset, seed, inputs, unit, out, scratch, lu, ipiv, columns) != 0) result = -1;
            else if (rmc_block_scales_at(m, b, scratch + b->n, seed, rscale + offset, vscale) != 0) result = -1;
            offset += b->n;
        }
    }
    RMC_RELEASE; return result;
}
/* initial_projection.rs: SolveRuntime::settled_initial_tangent at the settled
   view: the update tangents and the refresh's seed projection alternate until
   the update tangents stop changing. -1 error */
RMC_COLD static int rmc_init_tangent(ModelInstance* m, double* seed) {
    RMC_MARK; int result = -1; bool failed = false;
    double* out = rmc_dalloc(m, RMC_TAN_OUTPUTS + 1); double* values = rmc_dalloc(m, 0 + 1);
    if (!out || !values) { RMC_RELEASE; return rmc_exhausted(m); }
    (void)values;
    for (int pass = 0; pass < RMC_UPDATE_ITERS && !failed; ++pass) {
        bool changed = false;
        if (rmc_tan_refresh(m, seed) != 0) { failed = true; break; }
        if (pass > 0 && !changed) { result = 0; break; }
    }
    if (result != 0 && !failed) RMC_LOG(m, "initial residual tangent did not converge");
    RMC_RELEASE; return result;
}
/* initial.rs: initial_block_jacobian through eval_settled_initial_jacobian_v:
   the residual rows' JVP at the settled view along the settled tangent of
   each unknown. Row-major over the block. -1 error */
RMC_COLD static int rmc_init_jacobian(ModelInstance* m, const RmcInitBlock* b, double* jac) {
    RMC_MARK; int result = 0; size_t n = b->n; bool dirty = m->parameters_dirty;
    const size_t* rows = rmc_init_pool + 24;
    double* y = rmc_dalloc(m, Y_LEN); double* p = rmc_dalloc(m, P_LEN); double* seed = rmc_dalloc(m, RMC_SEED_LEN);
    double* residual = rmc_dalloc(m, RMC_INIT_ROWS); double* out = rmc_dalloc(m, RMC_TAN_OUTPUTS + 1);
    if (!y || !p || !seed || !residual || !out) { RMC_RELEASE; return rmc_exhausted(m); }
    memcpy(y, m->y, sizeof(m->y)); memcpy(p, m->p, sizeof(m->p));
    if (rmc_init_settle_view(m) != 0) result = -1;
    for (size_t col = 0; col < n && result == 0; ++col) {
        memset(seed, 0, RMC_SEED_LEN * sizeof(double));
        seed[rmc_init_pool[b->unknowns + col]] = 1.0;
        if (rmc_init_tangent(m, seed) != 0 || rmc_tan_rows(m, rows, RMC_INIT_ROWS, 2, seed, out, residual) != 0) { result = -1; break; }
        for (size_t row = 0; row < n; ++row) jac[row * n + col] = residual[rmc_init_pool[b->rows + row]];
    }
    memcpy(m->y, y, sizeof(m->y)); memcpy(m->p, p, sizeof(m->p)); m->parameters_dirty = dirty;
    RMC_RELEASE; return result;
}
/* scaling.rs: initial_block_scales (variable scales, the row-target
   fallbacks, and jacobian_row_scales over the issued pattern when present). */
RMC_COLD static void rmc_init_scales(ModelInstance* m, const RmcInitBlock* b, const double* pscale, const double* jac, double* rscale, double* vscale) {
    size_t n = b->n;
    for (size_t i = 0; i < n; ++i) { size_t u = rmc_init_pool[b->unknowns + i]; vscale[i] = rmc_init_scale(pscale, u, *rmc_init_slot(m, u)); }
    for (size_t row = 0; row < n; ++row) {
        double scale = 0.0;
        size_t first = b->pattern ? rmc_init_pool[b->row_ptr + row] : 0, last = b->pattern ? rmc_init_pool[b->row_ptr + row + 1] : n;
        for (size_t e = first; e < last; ++e) {
            size_t col = b->pattern ? rmc_init_pool[b->col_idx + e] : e;
            double contribution = fabs(jac[row * n + col]) * rmc_valid_scale(vscale[col]);
            if (isfinite(contribution)) scale = fmax(scale, contribution);
        }
        size_t target = rmc_init_pool[b->fallback + row];
        rscale[row] = scale > 0.0 ? scale : (target != 0 ? rmc_init_scale(pscale, target - 1, m->y[target - 1]) : vscale[row]);
    }
}
/* initial.rs: initial_selected_residual_norm; -1 error */
RMC_COLD static int rmc_init_norm(ModelInstance* m, const RmcInitBlock* b, const double* rscale, double* norm) {
    RMC_MARK;
    double* residual = rmc_dalloc(m, RMC_INIT_ROWS); double* selected = rmc_dalloc(m, b->n);
    if (!residual || !selected) { RMC_RELEASE; return rmc_exhausted(m); }
    int result = rmc_init_settled(m, residual);
    *norm = 0.0;
    for (size_t i = 0; i < b->n && result == 0; ++i) selected[i] = residual[rmc_init_pool[b->rows + i]];
    if (result == 0) *norm = rmc_all_finite(selected, b->n) ? rmc_scaled_norm(selected, rscale, b->n) : INFINITY;
    RMC_RELEASE; return result;
}
/* initial.rs: accept_initial_block_delta; -1 error */
RMC_COLD static int rmc_init_accept(ModelInstance* m, const RmcInitBlock* b, const double* delta, const double* rscale, RmcUpdate* update) {
    RMC_MARK; size_t n = b->n; int result = 0; double before = 0.0, after = 0.0, alpha = 1.0;
    double* snapshot = rmc_dalloc(m, n);
    if (!snapshot) { RMC_RELEASE; return rmc_exhausted(m); }
    for (size_t i = 0; i < n; ++i) snapshot[i] = *rmc_init_slot(m, rmc_init_pool[b->unknowns + i]);
    if (rmc_init_norm(m, b, rscale, &before) != 0) { RMC_RELEASE; return -1; }
    for (int attempt = 0; attempt < 12; ++attempt) {
        bool changed = false, finite = true;
        for (size_t i = 0; i < n; ++i) *rmc_init_slot(m, rmc_init_pool[b->unknowns + i]) = snapshot[i];
        for (size_t i = 0; i < n && finite; ++i) {
            double step = alpha * delta[i]; double* slot = rmc_init_slot(m, rmc_init_pool[b->unknowns + i]);
            if (!isfinite(step)) { finite = false; break; }
            double candidate = *slot + step;
            changed = changed || candidate != *slot; *slot = candidate;
        }
        if (!finite || !changed) break;
        if (rmc_init_norm(m, b, rscale, &after) != 0) { result = -1; break; }
        if (isfinite(after) && (after <= m->rmc_tol || after < before)) { update->changed = true; update->settled = after <= m->rmc_tol; RMC_RELEASE; return 0; }
        alpha *= 0.5;
    }
    for (size_t i = 0; i < n; ++i) *rmc_init_slot(m, rmc_init_pool[b->unknowns + i]) = snapshot[i];
    RMC_RELEASE; return result;
}
/* initial.rs: relax_initial_block_from_row_targets for a one-row block;
   -1 error, 0 declined, 1 relaxed */
RMC_COLD static int rmc_init_relax(ModelInstance* m, const RmcInitBlock* b, const double* selected, const double* jac, const double* rscale, const double* vscale) {
    size_t column = rmc_init_pool[b->relax];
    if (column >= b->n || !isfinite(selected[0])) return 0;
    double derivative = jac[column];
    if (!isfinite(derivative) || fabs(derivative) <= 1.0e-15) return 0;
    double delta = -selected[0] / derivative;
    if (!isfinite(delta) || fabs(delta) <= rmc_scaled_tolerance(m->rmc_tol, vscale[column])) return 0;
    RMC_MARK;
    double* residual = rmc_dalloc(m, RMC_INIT_ROWS);
    if (!residual) { RMC_RELEASE; return rmc_exhausted(m); }
    double* slot = rmc_init_slot(m, rmc_init_pool[b->unknowns + column]); double previous = *slot;
    *slot += delta;
    int result = rmc_init_settled(m, residual) != 0 ? -1 : 0;
    if (result == 0) {
        double after = residual[rmc_init_pool[b->rows]];
        if (isfinite(after) && fabs(after) + rmc_scaled_tolerance(m->rmc_tol, rscale[0]) < fabs(selected[0])) result = 1;
    }
    if (result != 1) *slot = previous;
    RMC_RELEASE; return result;
}
/* initial.rs: project_initial_block on the settled rows, where neither
   singleton assignment applies (the settled model isolates no row); -1 error */
RMC_COLD static int rmc_init_block(ModelInstance* m, const RmcInitBlock* b, const double* pscale, RmcUpdate* update) {
    RMC_MARK; size_t n = b->n; int result = 0;
    update->changed = false; update->settled = false;
    if (n == 0) { update->settled = true; RMC_RELEASE; return 0; }
    double* residual = rmc_dalloc(m, RMC_INIT_ROWS); double* selected = rmc_dalloc(m, n); double* jac = rmc_dalloc(m, n * n);
    double* rscale = rmc_dalloc(m, n); double* vscale = rmc_dalloc(m, n); double* delta = rmc_dalloc(m, n);
    if (!residual || !selected || !jac || !rscale || !vscale || !delta) { RMC_RELEASE; return rmc_exhausted(m); }
    if (rmc_init_settled(m, residual) != 0) { RMC_RELEASE; return -1; }
    for (size_t i = 0; i < n; ++i) selected[i] = residual[rmc_init_pool[b->rows + i]];
    if (!rmc_all_finite(selected, n)) { RMC_RELEASE; return 0; }
    if (rmc_init_jacobian(m, b, jac) != 0) { RMC_RELEASE; return -1; }
    rmc_init_scales(m, b, pscale, jac, rscale, vscale);
    if (rmc_scaled_converged(m->rmc_tol, selected, rscale, n)) { update->settled = true; RMC_RELEASE; return 0; }
    if (n == 1) {
        int relaxed = rmc_init_relax(m, b, selected, jac, rscale, vscale);
        if (relaxed != 0) { update->changed = relaxed == 1; RMC_RELEASE; return relaxed < 0 ? -1 : 0; }
    }
    if (rmc_scaled_newton_delta(m, jac, n, selected, rscale, vscale, delta) != 1) result = -1;
    else result = rmc_init_accept(m, b, delta, rscale, update);
    RMC_RELEASE; return result;
}
static bool rmc_init_converged(const double* residual, double tol) {
    for (size_t row = 0; row < RMC_INIT_ROWS; ++row) if (!isfinite(residual[row]) || fabs(residual[row]) > tol) return false;
    return true;
}
static void rmc_init_seed(ModelInstance* m) {
    for (size_t k = 0; k < RMC_INIT_BLOCKS; ++k)
        for (size_t i = 0; i < rmc_init_blocks[k].n; ++i) { double* slot = rmc_init_slot(m, rmc_init_pool[rmc_init_blocks[k].unknowns + i]); if (!isfinite(*slot)) *slot = 0.0; }
}
/* initial.rs: project_initial_variables_by_plan (with the parameter scales of
   project_initial_variables_with_plan) and, when its sweeps stop unsettled,
   the complete residual check under initial_residual_scales; -1 error */
RMC_COLD static int rmc_init_project(ModelInstance* m) {
    RMC_MARK; int result = 1;
    double* pscale = rmc_dalloc(m, P_LEN); double* residual = rmc_dalloc(m, RMC_INIT_ROWS); double* scales = rmc_dalloc(m, RMC_INIT_ROWS);
    if (!pscale || !residual || !scales) { RMC_RELEASE; return rmc_exhausted(m); }
    /* InitializationUnknownScale::at_guess: the start guess magnitude, or 1
       when it is zero or not finite; a declared nominal replaces it. */
    for (size_t k = 0; k < P_LEN; ++k) pscale[k] = (isfinite(m->p[k]) && m->p[k] != 0.0) ? fabs(m->p[k]) : 1.0;
    for (int iteration = 0; iteration < RMC_REFINE_ITERS && result == 1; ++iteration) {
        bool changed = false;
        rmc_init_seed(m);
        if (rmc_init_settled(m, residual) != 0) { result = -1; break; }
        if (iteration > 0 && rmc_init_converged(residual, m->rmc_tol)) { result = 0; break; }
        if (RMC_INIT_PLAN_ROWS == 0) break;
        for (size_t k = 0; k < RMC_INIT_BLOCKS; ++k) {
            RmcUpdate update = { false, false };
            if (rmc_init_block(m, &rmc_init_blocks[k], pscale, &update) != 0) { result = -1; break; }
            changed = changed || update.changed;
        }
        if (result == 1 && !changed) break;
    }
    if (result == 1) {
        rmc_init_seed(m);
        if (rmc_init_settled(m, residual) != 0) result = -1;
        else if (rmc_init_converged(residual, m->rmc_tol)) result = 0;
    }
    if (result == 1)
        for (size_t row = 0; row < RMC_INIT_ROWS; ++row) { size_t target = rmc_init_row_target[row]; scales[row] = target != 0 ? rmc_init_scale(pscale, target - 1, m->y[target - 1]) : 1.0; }
    for (size_t k = 0; k < RMC_INIT_BLOCKS && result == 1; ++k) {
        const RmcInitBlock* b = &rmc_init_blocks[k]; RMC_MARK;
        double* jac = rmc_dalloc(m, b->n * b->n + 1); double* rscale = rmc_dalloc(m, b->n + 1); double* vscale = rmc_dalloc(m, b->n + 1);
        if (!jac || !rscale || !vscale) result = rmc_exhausted(m);
        else if (rmc_init_jacobian(m, b, jac) != 0) result = -1;
        else {
            rmc_init_scales(m, b, pscale, jac, rscale, vscale);
            for (size_t i = 0; i < b->n; ++i) scales[rmc_init_pool[b->rows + i]] = rscale[i];
        }
        RMC_RELEASE;
    }
    if (result == 1) {
        if (rmc_scaled_converged(m->rmc_tol, residual, scales, RMC_INIT_ROWS)) result = 0;
        else { RMC_LOG(m, "initial variable projection did not satisfy the complete residual system"); result = -1; }
    }
    RMC_RELEASE; return result;
}
/* solve_runtime/initial_projection.rs: settle_initialization_system at the
   FMI tolerance; the certified continuous refresh follows at the refresh
   tolerance. */
RMC_COLD static fmi2Status rmc_initialize(ModelInstance* m, double tolerance) {
    fmi2Status status = fmi2Error;
    m->rmc_tol = tolerance > 0.0 ? tolerance : RMC_TOL; m->rmc_certify = false;
    for (int iteration = 0; iteration < RMC_UPDATE_ITERS; ++iteration) {
        if (rmc_apply_updates(m, true) < 0) break;
        m->parameters_dirty = false;
        if (rmc_init_project(m) != 0) break;
        int changed = rmc_apply_updates(m, true);
        if (changed < 0) break;
        if (changed == 0) { status = fmi2OK; break; }
    }
    m->rmc_tol = RMC_TOL; m->rmc_certify = true;
    if (status != fmi2OK) RMC_LOG(m, "initial algebraic/update projection did not converge");
    return status;
}

static fmi2Status settle_values(ModelInstance* m) {
    if (refresh_algebraics(m) != fmi2OK) return fmi2Error;
    return m->assertions_initialized ? check_assertions(m) : fmi2OK;
}
static fmi2Status settle_derivative_values(ModelInstance* m) {
    if (refresh_derivative_values(m) != fmi2OK) return fmi2Error;
    return m->assertions_initialized ? check_assertions(m) : fmi2OK;
}
static fmi2Status initialize_assertions(ModelInstance* m) {
    if (refresh_algebraics(m) != fmi2OK || update_assertion_memory(m) != fmi2OK) return fmi2Error;
    m->assertions_initialized = true;
    if (check_assertions(m) != fmi2OK) return fmi2Error;
    return report_warnings(m);
}
static fmi2Status settle_assertion_event(ModelInstance* m) {
    if (settle_values(m) != fmi2OK) return fmi2Error;
    if (m->assertions_initialized && report_warnings(m) != fmi2OK) return fmi2Error;
    return update_assertion_memory(m);
}

static fmi2Status evaluate_derivatives(ModelInstance* m) {
    if (settle_derivative_values(m) != fmi2OK) return fmi2Error;
    {
    double r[49];
    (void)r;
    r[0] = m->p[18];
    r[1] = 2.0;
    r[2] = (r[0] * r[1]);
    r[3] = m->y[5];
    r[4] = (r[2] * r[3]);
    r[5] = m->p[3];
    r[6] = m->p[4];
    r[7] = (r[5] * r[6]);
    r[8] = (r[4] / r[7]);
    r[9] = m->p[10];
    r[10] = m->p[11];
    r[11] = (r[9] + r[10]);
    r[12] = m->p[0];
    r[13] = (r[11] / r[12]);
    r[14] = m->p[21];
    r[15] = m->y[0];
    r[16] = (r[14] - r[15]);
    r[17] = (r[13] * r[16]);
    r[18] = (r[8] + r[17]);
    r[19] = m->p[1];
    r[20] = m->p[7];
    r[21] = (r[19] * r[20]);
    r[22] = m->p[3];
    r[23] = m->p[4];
    r[24] = (r[22] * r[23]);
    r[25] = m->p[0];
    r[26] = (r[24] * r[25]);
    r[27] = (r[21] / r[26]);
    r[28] = m->y[0];
    r[29] = m->y[1];
    r[30] = (r[28] - r[29]);
    r[31] = (r[27] * r[30]);
    r[32] = (r[18] - r[31]);
    r[33] = m->p[8];
    r[34] = m->p[1];
    r[35] = (r[33] * r[34]);
    r[36] = m->p[7];
    r[37] = (r[35] * r[36]);
    r[38] = m->p[3];
    r[39] = m->p[4];
    r[40] = (r[38] * r[39]);
    r[41] = m->p[0];
    r[42] = (r[40] * r[41]);
    r[43] = (r[37] / r[42]);
    r[44] = m->y[0];
    r[45] = m->p[9];
    r[46] = (r[44] - r[45]);
    r[47] = (r[43] * r[46]);
    r[48] = (r[32] - r[47]);
    m->derivative[0] = r[48];
    }
    {
    double r[21];
    (void)r;
    r[0] = m->y[3];
    r[1] = m->p[2];
    r[2] = (r[0] / r[1]);
    r[3] = m->p[22];
    r[4] = m->y[1];
    r[5] = (r[3] - r[4]);
    r[6] = (r[2] * r[5]);
    r[7] = m->p[1];
    r[8] = m->p[7];
    r[9] = (r[7] * r[8]);
    r[10] = m->p[5];
    r[11] = m->p[6];
    r[12] = (r[10] * r[11]);
    r[13] = m->p[2];
    r[14] = (r[12] * r[13]);
    r[15] = (r[9] / r[14]);
    r[16] = m->y[0];
    r[17] = m->y[1];
    r[18] = (r[16] - r[17]);
    r[19] = (r[15] * r[18]);
    r[20] = (r[6] + r[19]);
    m->derivative[1] = r[20];
    }
    {
    double r[15];
    (void)r;
    r[0] = m->p[10];
    r[1] = m->p[12];
    r[2] = (r[0] * r[1]);
    r[3] = m->p[10];
    r[4] = m->p[11];
    r[5] = (r[3] + r[4]);
    r[6] = m->y[2];
    r[7] = (r[5] * r[6]);
    r[8] = (r[2] - r[7]);
    r[9] = m->p[0];
    r[10] = (r[8] / r[9]);
    r[11] = 2.0;
    r[12] = m->y[5];
    r[13] = (r[11] * r[12]);
    r[14] = (r[10] - r[13]);
    m->derivative[2] = r[14];
    }
    for (size_t i = 0, n = 3; i < n; ++i) {
        if (!isfinite(m->derivative[i])) return fmi2Error;
    }
    return fmi2OK;
}


/* Co-Simulation step rule (Solve IR CoSimulationStepPlan): error-controlled
   Dormand-Prince 5(4) over one communication step [start, start + step].
   - Substeps start from the step size the previous communication step
     proposed and the last one ends exactly at start + step.
   - A substep is accepted when the max-norm of the difference between the
     fifth- and embedded fourth-order solutions stays within
     tol * (1 + max(|y|, |y_new|)); tol is the fmi*SetupExperiment /
     fmi3EnterInitializationMode tolerance, or 0.000001 when
     the importer defines none.
   - The next substep is h * min(max(0.9 * err^(-0.2), 0.2), 5.0)
     (Hairer, Norsett and Wanner, Solving ODEs I, section II.4).
   - A communication step whose substep underflows or which attempts more
     than 100000 substeps returns Discard; a failed derivative
     evaluation returns Error. The caller rolls the state back either way.
   Accuracy therefore follows the tolerance, not the importer's communication
   step size: a stiff mode takes as many substeps as its stability needs. */
static fmi2Status integrate_dopri5(ModelInstance* m, double start, double step) {
    static const double a[6][6] = {
        {1.0 / 5.0},
        {3.0 / 40.0, 9.0 / 40.0},
        {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0},
        {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0},
        {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0},
        {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0}};
    static const double c[6] = {1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0};
    static const double low[7] = {5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0};
    double y0[STATE_LEN];
    double k[7][STATE_LEN];
    const size_t n = 3;
    const double tol = m->tolerance > 0.0 ? m->tolerance : 0.000001;
    const double end = start + step;
    double t = start;
    double h = m->rmc_cs_substep > 0.0 ? fmin(m->rmc_cs_substep, step) : step;
    bool start_derivative = false;
    for (unsigned long attempt = 0; t < end; ++attempt) {
        if (attempt >= 100000UL) { RMC_LOG(m, "Co-Simulation step exceeded its substep budget"); return fmi2Discard; }
        const bool last = h >= end - t;
        if (last) h = end - t;
        if (!(h > 0.0) || t + h == t) { RMC_LOG(m, "Co-Simulation substep underflowed"); return fmi2Discard; }
        for (size_t i = 0; i < n; ++i) y0[i] = m->y[i];
        if (!start_derivative) {
            m->time = t;
            if (evaluate_derivatives(m) != fmi2OK) return fmi2Error;
            for (size_t i = 0; i < n; ++i) k[0][i] = m->derivative[i];
            start_derivative = true;
        }
        for (size_t s = 0; s < 6; ++s) {
            for (size_t i = 0; i < n; ++i) {
                double sum = 0.0;
                for (size_t j = 0; j <= s; ++j) sum += a[s][j] * k[j][i];
                m->y[i] = y0[i] + h * sum;
            }
            m->time = s >= 4 && last ? end : t + c[s] * h;
            if (evaluate_derivatives(m) != fmi2OK) return fmi2Error;
            for (size_t i = 0; i < n; ++i) k[s + 1][i] = m->derivative[i];
        }
        double error = 0.0;
        for (size_t i = 0; i < n; ++i) {
            double estimate = 0.0;
            for (size_t j = 0; j < 7; ++j) estimate += low[j] * k[j][i];
            estimate = y0[i] + h * estimate;
            double scale = tol + tol * fmax(fabs(y0[i]), fabs(m->y[i]));
            double ratio = fabs(m->y[i] - estimate) / fmax(scale, DBL_MIN);
            error = isfinite(ratio) ? fmax(error, ratio) : INFINITY;
        }
        double factor = error > 0.0 ? fmin(fmax(0.9 * pow(error, -0.2), 0.2), 5.0) : 5.0;
        if (error <= 1.0) {
            /* First same as last: the seventh stage is the derivative at the
               accepted state. */
            for (size_t i = 0; i < n; ++i) k[0][i] = k[6][i];
            if (!last) m->rmc_cs_substep = h * factor;
            t = last ? end : t + h;
        } else {
            for (size_t i = 0; i < n; ++i) m->y[i] = y0[i];
            m->time = t;
        }
        h *= factor;
    }
    m->time = end;
    return settle_assertion_event(m);
}enum RmcColumn { RMC_COLUMN_TIME, RMC_COLUMN_Y, RMC_COLUMN_P, RMC_COLUMN_DERIVATIVE, RMC_COLUMN_TEXT };
enum RmcKind { RMC_KIND_FLOAT64, RMC_KIND_INT32, RMC_KIND_BOOLEAN, RMC_KIND_STRING };
enum RmcAccess { RMC_ACCESS_FIXED, RMC_ACCESS_STATE, RMC_ACCESS_INPUT, RMC_ACCESS_PARAMETER, RMC_ACCESS_TUNABLE_PARAMETER };
typedef struct { unsigned char column; unsigned char kind; unsigned char access; unsigned char marks_parameters; size_t index; } RmcValueReference;
static const RmcValueReference rmc_value_references[] = {
    {RMC_COLUMN_TIME, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 0},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 0}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 2}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 3}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 4}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 5},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 6}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 7}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 8}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 9}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 10}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 11},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 12}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 13}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 14}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 15}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 16}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 17},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 18}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 19}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 20}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 21}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 22}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 23},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 24}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_INPUT, 0, 25}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 6}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 7}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 8}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 0},
    {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 1}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 2}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 3}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 4}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 5}, {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 0},
    {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 1}, {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 2},
};
#define RMC_VALUE_REFERENCES (sizeof(rmc_value_references) / sizeof(rmc_value_references[0]))

static const RmcValueReference* rmc_reference(fmi2ValueReference vr, unsigned char kind) {
    return vr < RMC_VALUE_REFERENCES && rmc_value_references[vr].kind == kind ? &rmc_value_references[vr] : NULL;
}
/* One settled numeric value. */
static fmi2Status rmc_get_numeric(ModelInstance* m, const RmcValueReference* ref, double* value) {
    if (settle_values(m) != fmi2OK) return fmi2Error;
    switch (ref->column) {
    case RMC_COLUMN_TIME: *value = m->time; return fmi2OK;
    case RMC_COLUMN_Y: *value = m->y[ref->index]; return fmi2OK;
    case RMC_COLUMN_P: *value = m->p[ref->index]; return fmi2OK;
    case RMC_COLUMN_DERIVATIVE: if (evaluate_derivatives(m) != fmi2OK) return fmi2Error; *value = m->derivative[ref->index]; return fmi2OK;
    default: return fmi2Error;
    }
}

static fmi2Boolean rmc_can_set(const ModelInstance* m, const RmcValueReference* ref) {
    switch (ref->access) {
    case RMC_ACCESS_STATE:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION
            || (m->type == fmi2ModelExchange && m->state == MODEL_CONTINUOUS);
    case RMC_ACCESS_INPUT:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION
            || (m->type == fmi2ModelExchange && (m->state == MODEL_EVENT || m->state == MODEL_CONTINUOUS))
            || (m->type == fmi2CoSimulation && m->state == MODEL_STEP);
    case RMC_ACCESS_PARAMETER:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION;
    case RMC_ACCESS_TUNABLE_PARAMETER:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION
            || (m->type == fmi2ModelExchange && m->state == MODEL_EVENT)
            || (m->type == fmi2CoSimulation && m->state == MODEL_STEP);
    default: return fmi2False;
    }
}

#define RMC_GET_NUMERIC(Name, Type, KIND, CONVERT) \
FMI_EXPORT fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference vr[], size_t n, Type values[]) { \
    ModelInstance* m = c; \
    if (!m || (!vr && n) || (!values && n) || m->state == MODEL_INSTANTIATED) return fmi2Error; \
    for (size_t i = 0; i < n; ++i) { \
        const RmcValueReference* ref = rmc_reference(vr[i], KIND); double value = 0.0; \
        if (!ref || rmc_get_numeric(m, ref, &value) != fmi2OK) return fmi2Error; \
        values[i] = CONVERT; \
    } \
    return fmi2OK; \
}
#define RMC_SET_NUMERIC(Name, Type, KIND, VALID, STORE) \
FMI_EXPORT fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference vr[], size_t n, const Type values[]) { \
    ModelInstance* m = c; \
    if (!m || (!vr && n) || (!values && n)) return fmi2Error; \
    for (size_t i = 0; i < n; ++i) { const RmcValueReference* ref = rmc_reference(vr[i], KIND); Type value = values[i]; (void)value; if (!ref || !rmc_can_set(m, ref) || !(VALID)) return fmi2Error; } \
    for (size_t i = 0; i < n; ++i) { \
        const RmcValueReference* ref = &rmc_value_references[vr[i]]; Type value = values[i]; \
        (ref->column == RMC_COLUMN_Y ? m->y : m->p)[ref->index] = STORE; \
        if (ref->marks_parameters) m->parameters_dirty = true; \
    } \
    return fmi2OK; \
}
FMI_EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
FMI_EXPORT const char* fmi2GetVersion(void) { return "2.0"; }
FMI_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) { (void)loggingOn; if (!c || (!categories && n)) return fmi2Error; return fmi2OK; }
FMI_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources, const fmi2CallbackFunctions* callbacks, fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)name; (void)resources; (void)visible; (void)loggingOn;
    if ((type != fmi2ModelExchange && type != fmi2CoSimulation) || !guid || strcmp(guid, "{99d03f96-39a3-57dd-98e2-892c8ed41c93}") != 0 || !callbacks || !callbacks->allocateMemory || !callbacks->freeMemory) return NULL;
    ModelInstance* m = callbacks->allocateMemory(1, sizeof(ModelInstance));
    if (!m) return NULL;
    m->callbacks = *callbacks; m->type = type; m->state = MODEL_INSTANTIATED; initialize_values(m); return m;
}
FMI_EXPORT void fmi2FreeInstance(fmi2Component c) { if (c) { ModelInstance* m = c; rmc_release_text(m); m->callbacks.freeMemory(m); } }
FMI_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start, fmi2Boolean sd, fmi2Real stop) { ModelInstance* m = c; if (!m || m->state != MODEL_INSTANTIATED || !isfinite(start) || (td && (!isfinite(tol) || tol < 0.0)) || (sd && (!isfinite(stop) || stop < start))) return fmi2Error; m->time = start; m->tolerance = td ? tol : 0.0; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { ModelInstance* m = c; if (!m || m->state != MODEL_INSTANTIATED) return fmi2Error; m->state = MODEL_INITIALIZATION; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { ModelInstance* m = c; if (!m || m->state != MODEL_INITIALIZATION || rmc_initialize(m, m->tolerance) != fmi2OK || initialize_assertions(m) != fmi2OK || evaluate_derivatives(m) != fmi2OK) return fmi2Error; m->state = m->type == fmi2ModelExchange ? MODEL_EVENT : MODEL_STEP; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2Terminate(fmi2Component c) { ModelInstance* m = c; if (!m || (m->state != MODEL_EVENT && m->state != MODEL_CONTINUOUS && m->state != MODEL_STEP)) return fmi2Error; m->state = MODEL_TERMINATED; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2Reset(fmi2Component c) { ModelInstance* m = c; if (!m) return fmi2Error; initialize_values(m); m->state = MODEL_INSTANTIATED; return fmi2OK; }
RMC_GET_NUMERIC(Real, fmi2Real, RMC_KIND_FLOAT64, value)
RMC_SET_NUMERIC(Real, fmi2Real, RMC_KIND_FLOAT64, isfinite(value), value)
RMC_GET_NUMERIC(Integer, fmi2Integer, RMC_KIND_INT32, (fmi2Integer)value)
RMC_SET_NUMERIC(Integer, fmi2Integer, RMC_KIND_INT32, true, (double)value)
RMC_GET_NUMERIC(Boolean, fmi2Boolean, RMC_KIND_BOOLEAN, value != 0.0 ? fmi2True : fmi2False)
RMC_SET_NUMERIC(Boolean, fmi2Boolean, RMC_KIND_BOOLEAN, true, value ? 1.0 : 0.0)
FMI_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String values[]) {
    ModelInstance* m = c;
    if (!m || (!vr && n) || (!values && n)) return fmi2Error;
    for (size_t i = 0; i < n; ++i) { const RmcValueReference* ref = rmc_reference(vr[i], RMC_KIND_STRING); if (!ref) return fmi2Error; values[i] = rmc_text(m, ref->index); }
    return fmi2OK;
}
FMI_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String values[]) {
    ModelInstance* m = c;
    if (!m || (!vr && n) || (!values && n)) return fmi2Error;
    for (size_t i = 0; i < n; ++i) { const RmcValueReference* ref = rmc_reference(vr[i], RMC_KIND_STRING); if (!ref || !rmc_can_set(m, ref) || !values[i]) return fmi2Error; }
    for (size_t i = 0; i < n; ++i) if (!rmc_set_text(m, rmc_value_references[vr[i]].index, values[i])) return fmi2Error;
    return fmi2OK;
}
FMI_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) { ModelInstance* m = c; if (!m || m->type != fmi2ModelExchange || m->state != MODEL_CONTINUOUS || !isfinite(time)) return fmi2Error; m->time = time; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) { ModelInstance* m = c; if (!m || m->type != fmi2ModelExchange || m->state != MODEL_CONTINUOUS || nx != 3 || (!x && nx)) return fmi2Error; for (size_t i = 0; i < nx; ++i) if (!isfinite(x[i])) return fmi2Error; for (size_t i = 0; i < nx; ++i) m->y[i] = x[i]; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) { ModelInstance* m = c; if (!m || m->type != fmi2ModelExchange || m->state == MODEL_INSTANTIATED || m->state == MODEL_STEP || nx != 3 || (!x && nx)) return fmi2Error; for (size_t i = 0; i < nx; ++i) x[i] = m->y[i]; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) { ModelInstance* m = c; if (!m || m->type != fmi2ModelExchange || m->state == MODEL_INSTANTIATED || m->state == MODEL_STEP || nx != 3 || (!dx && nx) || evaluate_derivatives(m) != fmi2OK) return fmi2Error; for (size_t i = 0; i < nx; ++i) dx[i] = m->derivative[i]; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real values[], size_t nx) { ModelInstance* m = c; if (!m || m->type != fmi2ModelExchange || nx != 3 || (!values && nx)) return fmi2Error; for (size_t i = 0; i < nx; ++i) values[i] = 1.0; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real values[], size_t ni) { ModelInstance* m = c; if (!m || m->type != fmi2ModelExchange || m->state == MODEL_INSTANTIATED || m->state == MODEL_STEP || ni != 0 || (!values && ni)) return fmi2Error; (void)values; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { ModelInstance* m = c; if (!m || m->type != fmi2ModelExchange || (m->state != MODEL_EVENT && m->state != MODEL_CONTINUOUS)) return fmi2Error; rmc_seed_suspend(m); m->state = MODEL_EVENT; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) { ModelInstance* m = c; if (!m || !info || m->state != MODEL_EVENT) return fmi2Error; if (settle_assertion_event(m) != fmi2OK) return fmi2Error; memset(info, 0, sizeof(*info)); return fmi2OK; }
FMI_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { ModelInstance* m = c; if (!m || m->state != MODEL_EVENT) return fmi2Error; rmc_seed_commit(m); m->state = MODEL_CONTINUOUS; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetState, fmi2Boolean* enterEventMode, fmi2Boolean* terminate) { ModelInstance* m = c; (void)noSetState; if (!m || m->type != fmi2ModelExchange || m->state != MODEL_CONTINUOUS || !enterEventMode || !terminate) return fmi2Error; *enterEventMode = 0; *terminate = 0; rmc_seed_mark(m); return fmi2OK; }
FMI_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* s) { (void)c; (void)s; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* s) { (void)c; (void)s; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t* n) { (void)c; (void)s; (void)n; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t n) { (void)c; (void)s; (void)bytes; (void)n; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t n, fmi2FMUstate* s) { (void)c; (void)bytes; (void)n; (void)s; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference k[], size_t nk, const fmi2Real seed[], fmi2Real sensitivity[]) { (void)c; (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)sensitivity; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], const fmi2Real value[]) { (void)c; (void)vr; (void)order; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
FMI_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], fmi2Real value[]) { (void)c; (void)vr; (void)order; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
FMI_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real current, fmi2Real step, fmi2Boolean noSetState) {
    (void)noSetState;
    ModelInstance* m = c;
    if (!m || m->type != fmi2CoSimulation || m->state != MODEL_STEP || !isfinite(current) || !isfinite(step) || step <= 0.0) return fmi2Error;
    if (fabs(current - m->time) > 1e-12 * fmax(1.0, fmax(fabs(current), fabs(m->time)))) return fmi2Error;
    double old_y[Y_LEN];
    for (size_t i = 0; i < Y_LEN; ++i) old_y[i] = m->y[i];
    fmi2Status advanced = integrate_dopri5(m, current, step);
    if (advanced != fmi2OK) {
        for (size_t i = 0; i < Y_LEN; ++i) m->y[i] = old_y[i];
        m->time = current;
        return advanced == fmi2Discard ? fmi2Discard : fmi2Error;
    }
    return fmi2OK;
}
FMI_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
FMI_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status* value) { (void)kind; if (!c || !value) return fmi2Error; return fmi2Discard; }
FMI_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real* value) { ModelInstance* m = c; if (!m || !value || kind != fmi2LastSuccessfulTime) return fmi2Discard; *value = m->time; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer* value) { (void)c; (void)kind; (void)value; return fmi2Discard; }
FMI_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean* value) { if (!c || !value || kind != fmi2Terminated) return fmi2Discard; *value = fmi2False; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String* value) { (void)c; (void)kind; (void)value; return fmi2Discard; }
