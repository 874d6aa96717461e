
#include "model.h"

static const char* rmc_text(const ModelInstance* m, size_t index) { (void)m; (void)index; return NULL; }
static bool rmc_set_text(ModelInstance* m, size_t index, const char* value) { (void)m; (void)index; (void)value; return false; }
static void rmc_release_text(ModelInstance* m) { (void)m; }
static inline bool rmc_own_text(ModelInstance* dst, const ModelInstance* src) { (void)dst; (void)src; return true; }

static void initialize_values(ModelInstance* m) {
    static const double initial_y[Y_LEN] = {
        303.15, 301.3301825258484, 575.5058799135287, 0.0, 0.0, 0.0,
    };
    static const double initial_p[P_LEN] = {
        0.00095, 0.065, 0.0002, 1000.0, 4180.0, 1000.0, 4180.0, 700.0,
        0.0, 298.15, 0.0000035, 0.0000005, 1142.857142857143, 8.0, 1.0, 1.0,
        0.00119, 40000.0, 98000.0, 298.15, 8.314462618, 298.15, 288.15, 0.0,
        0.00000233, 303.15, 0.000004, 1.0, 1.3049123541276415, 575.5058799135287, 0.8936718317609924, 301.3301825258484,
        0.000001502939577764871, 0.000001502939577764871,
    };
    m->assertions_initialized=false; m->assertion_failed=false; m->parameters_dirty=true; m->tolerance=0.0; m->rmc_cs_substep=0.0; rmc_release_text(m);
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
    static const size_t targets[10] = {
        0,1,2,26,28,27,29,30,31,32,
    };
    static const bool in_y[10] = {
        true,true,true,false,false,false,false,false,false,false,
    };
    double before[10];
    for (size_t k = 0; k < 10; ++k) before[k] = in_y[k] ? m->y[targets[k]] : m->p[targets[k]];
    if (initializing) {
    double r[1]; (void)r;
    r[0] = m->p[25];
    m->y[0] = r[0];
    }
    {
    double r[3]; (void)r;
    r[0] = m->p[10];
    r[1] = m->p[11];
    r[2] = (r[0] + r[1]);
    m->p[26] = r[2];
    }
    {
    double r[12]; (void)r;
    r[0] = m->p[17];
    r[1] = m->p[25];
    r[2] = m->p[19];
    r[3] = (r[1] - r[2]);
    r[4] = (r[0] * r[3]);
    r[5] = m->p[20];
    r[6] = m->p[25];
    r[7] = (r[5] * r[6]);
    r[8] = m->p[19];
    r[9] = (r[7] * r[8]);
    r[10] = (r[4] / r[9]);
    r[11] = exp(r[10]);
    m->p[28] = r[11];
    }
    {
    double r[5]; (void)r;
    r[0] = m->p[13];
    r[1] = m->p[11];
    r[2] = (r[0] * r[1]);
    r[3] = m->p[26];
    r[4] = (r[2] / r[3]);
    m->p[27] = r[4];
    }
    {
    double r[17]; (void)r;
    r[0] = m->p[10];
    r[1] = m->p[12];
    r[2] = (r[0] * r[1]);
    r[3] = m->p[26];
    r[4] = 2.0;
    r[5] = m->p[0];
    r[6] = (r[4] * r[5]);
    r[7] = m->p[16];
    r[8] = (r[6] * r[7]);
    r[9] = m->p[27];
    r[10] = m->p[15];
    r[11] = pow(r[9], r[10]);
    r[12] = (r[8] * r[11]);
    r[13] = m->p[28];
    r[14] = (r[12] * r[13]);
    r[15] = (r[3] + r[14]);
    r[16] = (r[2] / r[15]);
    m->p[29] = r[16];
    }
    if (initializing) {
    double r[1]; (void)r;
    r[0] = m->p[29];
    m->y[2] = r[0];
    }
    {
    double r[11]; (void)r;
    r[0] = m->p[16];
    r[1] = m->p[29];
    r[2] = m->p[14];
    r[3] = pow(r[1], r[2]);
    r[4] = (r[0] * r[3]);
    r[5] = m->p[27];
    r[6] = m->p[15];
    r[7] = pow(r[5], r[6]);
    r[8] = (r[4] * r[7]);
    r[9] = m->p[28];
    r[10] = (r[8] * r[9]);
    m->p[30] = r[10];
    }
    {
    double r[45]; (void)r;
    r[0] = m->p[25];
    r[1] = m->p[18];
    r[2] = 2.0;
    r[3] = (r[1] * r[2]);
    r[4] = m->p[30];
    r[5] = (r[3] * r[4]);
    r[6] = m->p[3];
    r[7] = m->p[4];
    r[8] = (r[6] * r[7]);
    r[9] = (r[5] / r[8]);
    r[10] = m->p[26];
    r[11] = m->p[0];
    r[12] = (r[10] / r[11]);
    r[13] = m->p[21];
    r[14] = m->p[25];
    r[15] = (r[13] - r[14]);
    r[16] = (r[12] * r[15]);
    r[17] = (r[9] + r[16]);
    r[18] = m->p[8];
    r[19] = m->p[1];
    r[20] = (r[18] * r[19]);
    r[21] = m->p[7];
    r[22] = (r[20] * r[21]);
    r[23] = m->p[3];
    r[24] = m->p[4];
    r[25] = (r[23] * r[24]);
    r[26] = m->p[0];
    r[27] = (r[25] * r[26]);
    r[28] = (r[22] / r[27]);
    r[29] = m->p[25];
    r[30] = m->p[9];
    r[31] = (r[29] - r[30]);
    r[32] = (r[28] * r[31]);
    r[33] = (r[17] - r[32]);
    r[34] = m->p[3];
    r[35] = (r[33] * r[34]);
    r[36] = m->p[4];
    r[37] = (r[35] * r[36]);
    r[38] = m->p[0];
    r[39] = (r[37] * r[38]);
    r[40] = m->p[1];
    r[41] = m->p[7];
    r[42] = (r[40] * r[41]);
    r[43] = (r[39] / r[42]);
    r[44] = (r[0] - r[43]);
    m->p[31] = r[44];
    }
    if (initializing) {
    double r[1]; (void)r;
    r[0] = m->p[31];
    m->y[1] = r[0];
    }
    {
    double r[15]; (void)r;
    r[0] = m->p[1];
    r[1] = m->p[7];
    r[2] = (r[0] * r[1]);
    r[3] = m->p[25];
    r[4] = m->p[31];
    r[5] = (r[3] - r[4]);
    r[6] = (r[2] * r[5]);
    r[7] = m->p[5];
    r[8] = m->p[6];
    r[9] = (r[7] * r[8]);
    r[10] = m->p[31];
    r[11] = m->p[22];
    r[12] = (r[10] - r[11]);
    r[13] = (r[9] * r[12]);
    r[14] = (r[6] / r[13]);
    m->p[32] = r[14];
    }
    if (update_discrete_equations(m) != fmi2OK) return -1;
    for (size_t k = 0; k < 10; ++k) {
        const double after = in_y[k] ? m->y[targets[k]] : m->p[targets[k]];
        if (memcmp(&before[k], &after, sizeof(double)) != 0) return 1;
    }
    return 0;
}
static fmi2Status refresh_parameters(ModelInstance* m) {
    if (!m->parameters_dirty) return fmi2OK;
    if (rmc_apply_updates(m, false) < 0) return fmi2Error;
    m->parameters_dirty = false;
    return fmi2OK;
}


enum { RMC_STEP_ASSIGN, RMC_STEP_COMPLETE, RMC_STEP_PROJECT };
typedef struct { unsigned char kind; size_t first; size_t count; size_t block; size_t seed_first; size_t seed_count; size_t rescue; size_t nrescue; } RmcStep;
static fmi2Status rmc_refresh(ModelInstance* m, const RmcStep* steps, size_t nsteps, const size_t* complete, size_t ncomplete) {
    double incoming[Y_LEN];
    if (refresh_parameters(m) != fmi2OK) return fmi2Error;
    memcpy(incoming, m->y, sizeof(incoming));
    (void)complete; (void)ncomplete;
    for (size_t s = 0; s < nsteps; ++s) {
        const RmcStep* step = &steps[s]; int result = 0; (void)result;
        switch (step->kind) {
        case RMC_STEP_ASSIGN:
            result = rmc_assign(m, step->first, step->count);
            if (result < 0) goto fail;
            if (result > 0) goto failure;
            break;
        default: goto fail;
        }
    }
    return fmi2OK;
failure:
fail:
    memcpy(m->y, incoming, sizeof(incoming));
    return fmi2Error;
}

static const RmcStep rmc_steps_refresh_derivative_values[2] = {
    { 0, 0, 1, 0, 0, 0, 0, 0 },
    { 0, 1, 1, 0, 0, 0, 0, 0 },
};
static fmi2Status refresh_derivative_values(ModelInstance* m) {
    return rmc_refresh(m, rmc_steps_refresh_derivative_values, 2, NULL, 0);
}

static const RmcStep rmc_steps_refresh_algebraics[2] = {
    { 0, 2, 1, 0, 0, 0, 0, 0 },
    { 0, 3, 1, 0, 0, 0, 0, 0 },
};
static fmi2Status refresh_algebraics(ModelInstance* m) {
    return rmc_refresh(m, rmc_steps_refresh_algebraics, 2, NULL, 0);
}

static inline void rmc_seed_commit(ModelInstance* m) { (void)m; }
static inline void rmc_seed_mark(ModelInstance* m) { (void)m; }
static inline void rmc_seed_suspend(ModelInstance* m) { (void)m; }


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
    r[3] = m->y[4];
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
    r[0] = m->y[5];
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
    r[12] = m->y[4];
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
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 24}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 25}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 26}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 27}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 28}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 29},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 30}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 31}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 32}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_INPUT, 0, 33}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 0}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 1},
    {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 2}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 5}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 3}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 4}, {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 0}, {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 1},
    {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 2},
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
    if ((type != fmi2ModelExchange && type != fmi2CoSimulation) || !guid || strcmp(guid, "{f0b1c9b4-7025-5843-a3c9-d855a2b55489}") != 0 || !callbacks || !callbacks->allocateMemory || !callbacks->freeMemory) return NULL;
    ModelInstance* m = callbacks->allocateMemory(1, sizeof(ModelInstance));
    if (!m) return NULL;
    m->callbacks = *callbacks; m->type = type; m->state = MODEL_INSTANTIATED; initialize_values(m); return m;
}
FMI_EXPORT void fmi2FreeInstance(fmi2Component c) { if (c) { ModelInstance* m = c; rmc_release_text(m); m->callbacks.freeMemory(m); } }
FMI_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start, fmi2Boolean sd, fmi2Real stop) { ModelInstance* m = c; if (!m || m->state != MODEL_INSTANTIATED || !isfinite(start) || (td && (!isfinite(tol) || tol < 0.0)) || (sd && (!isfinite(stop) || stop < start))) return fmi2Error; m->time = start; m->tolerance = td ? tol : 0.0; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { ModelInstance* m = c; if (!m || m->state != MODEL_INSTANTIATED) return fmi2Error; m->state = MODEL_INITIALIZATION; return fmi2OK; }
FMI_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { ModelInstance* m = c; if (!m || m->state != MODEL_INITIALIZATION || rmc_apply_updates(m, true) < 0 || initialize_assertions(m) != fmi2OK || evaluate_derivatives(m) != fmi2OK) return fmi2Error; m->state = m->type == fmi2ModelExchange ? MODEL_EVENT : MODEL_STEP; return fmi2OK; }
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
