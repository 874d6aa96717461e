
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
    memcpy(m->y, initial_y, sizeof(m->y)); memcpy(m->p, initial_p, sizeof(m->p)); m->time = 0.0;
}


#define RMC_LOG(m, message) do { if ((m)->logger) (m)->logger((m)->environment, fmi3Error, "error", (message)); } while (0)
#define RMC_LOG_AT(m, category, message) do { if ((m)->logger) (m)->logger((m)->environment, fmi3Warning, (category), (message)); } while (0)

static fmi3Status check_assertions(ModelInstance* m) {
    (void)m;
    return fmi3OK;
}
/* MLS §8.3.7 warning-level assertions (SPEC_0008 WX001): evaluated only at
   an accepted point, never aborting, each site logged once at the importer's
   warning status. */
static fmi3Status report_warnings(ModelInstance* m) {
    (void)m;
    return fmi3OK;
}
/* The parameter-determined discrete equations, settled with the bindings. */
static fmi3Status update_discrete_equations(ModelInstance* m) {
    (void)m;
    return fmi3OK;
}
/* The condition memories after the algebraic refresh, then the event commit:
   every pre() history takes the value its source settled to. */
static fmi3Status update_assertion_memory(ModelInstance* m) {
    (void)m;
    return fmi3OK;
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
    if (update_discrete_equations(m) != fmi3OK) return -1;
    for (size_t k = 0; k < 10; ++k) {
        const double after = in_y[k] ? m->y[targets[k]] : m->p[targets[k]];
        if (memcmp(&before[k], &after, sizeof(double)) != 0) return 1;
    }
    return 0;
}
static fmi3Status refresh_parameters(ModelInstance* m) {
    if (!m->parameters_dirty) return fmi3OK;
    if (rmc_apply_updates(m, false) < 0) return fmi3Error;
    m->parameters_dirty = false;
    return fmi3OK;
}


enum { RMC_STEP_ASSIGN, RMC_STEP_COMPLETE, RMC_STEP_PROJECT };
typedef struct { unsigned char kind; size_t first; size_t count; size_t block; size_t seed_first; size_t seed_count; size_t rescue; size_t nrescue; } RmcStep;
static fmi3Status rmc_refresh(ModelInstance* m, const RmcStep* steps, size_t nsteps, const size_t* complete, size_t ncomplete) {
    double incoming[Y_LEN];
    if (refresh_parameters(m) != fmi3OK) return fmi3Error;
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
    return fmi3OK;
failure:
fail:
    memcpy(m->y, incoming, sizeof(incoming));
    return fmi3Error;
}

static const RmcStep rmc_steps_refresh_derivative_values[2] = {
    { 0, 0, 1, 0, 0, 0, 0, 0 },
    { 0, 1, 1, 0, 0, 0, 0, 0 },
};
static fmi3Status refresh_derivative_values(ModelInstance* m) {
    return rmc_refresh(m, rmc_steps_refresh_derivative_values, 2, NULL, 0);
}

static const RmcStep rmc_steps_refresh_algebraics[2] = {
    { 0, 2, 1, 0, 0, 0, 0, 0 },
    { 0, 3, 1, 0, 0, 0, 0, 0 },
};
static fmi3Status refresh_algebraics(ModelInstance* m) {
    return rmc_refresh(m, rmc_steps_refresh_algebraics, 2, NULL, 0);
}

static inline void rmc_seed_commit(ModelInstance* m) { (void)m; }
static inline void rmc_seed_mark(ModelInstance* m) { (void)m; }
static inline void rmc_seed_suspend(ModelInstance* m) { (void)m; }


static fmi3Status settle_values(ModelInstance* m) {
    if (refresh_algebraics(m) != fmi3OK) return fmi3Error;
    return m->assertions_initialized ? check_assertions(m) : fmi3OK;
}
static fmi3Status settle_derivative_values(ModelInstance* m) {
    if (refresh_derivative_values(m) != fmi3OK) return fmi3Error;
    return m->assertions_initialized ? check_assertions(m) : fmi3OK;
}
static fmi3Status initialize_assertions(ModelInstance* m) {
    if (refresh_algebraics(m) != fmi3OK || update_assertion_memory(m) != fmi3OK) return fmi3Error;
    m->assertions_initialized = true;
    if (check_assertions(m) != fmi3OK) return fmi3Error;
    return report_warnings(m);
}
static fmi3Status settle_assertion_event(ModelInstance* m) {
    if (settle_values(m) != fmi3OK) return fmi3Error;
    if (m->assertions_initialized && report_warnings(m) != fmi3OK) return fmi3Error;
    return update_assertion_memory(m);
}
static fmi3Status evaluate_derivatives(ModelInstance* m) {
    if (settle_derivative_values(m) != fmi3OK) return fmi3Error;


    {
    double r[49]; (void)r;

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
    double r[21]; (void)r;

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



    r[12] = m->y[4];



    r[13] = (r[11] * r[12]);



    r[14] = (r[10] - r[13]);



    m->derivative[2] = r[14];
    }


    for (size_t i = 0, n = 3; i < n; ++i) {
        if (!isfinite(m->derivative[i])) return fmi3Error;
    }
    return fmi3OK;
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
static fmi3Status integrate_dopri5(ModelInstance* m, double start, double step) {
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
        if (attempt >= 100000UL) { RMC_LOG(m, "Co-Simulation step exceeded its substep budget"); return fmi3Discard; }
        const bool last = h >= end - t;
        if (last) h = end - t;
        if (!(h > 0.0) || t + h == t) { RMC_LOG(m, "Co-Simulation substep underflowed"); return fmi3Discard; }
        for (size_t i = 0; i < n; ++i) y0[i] = m->y[i];
        if (!start_derivative) {
            m->time = t;
            if (evaluate_derivatives(m) != fmi3OK) return fmi3Error;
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
            if (evaluate_derivatives(m) != fmi3OK) return fmi3Error;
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
}enum RmcColumn { RMC_COLUMN_TIME, RMC_COLUMN_Y, RMC_COLUMN_P, RMC_COLUMN_DERIVATIVE, RMC_COLUMN_TEXT, RMC_COLUMN_INDICATOR };
enum RmcKind { RMC_KIND_FLOAT64, RMC_KIND_INT32, RMC_KIND_BOOLEAN, RMC_KIND_STRING };
enum RmcAccess { RMC_ACCESS_FIXED, RMC_ACCESS_STATE, RMC_ACCESS_INPUT, RMC_ACCESS_PARAMETER, RMC_ACCESS_TUNABLE_PARAMETER };
typedef struct { unsigned char column; unsigned char kind; unsigned char access; unsigned char marks_parameters; size_t base; size_t count; } RmcValueReference;
static const RmcValueReference rmc_value_references[] = {
    {RMC_COLUMN_TIME, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 0, 1},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 0, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 1, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 2, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 3, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 4, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 5, 1},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 6, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 7, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 8, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 9, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 10, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 11, 1},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 12, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 13, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 14, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 15, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 16, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 17, 1},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 18, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 19, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 20, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 21, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 22, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 23, 1},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 24, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_TUNABLE_PARAMETER, 1, 25, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 26, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 27, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 28, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 29, 1},
    {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 30, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 31, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 32, 1}, {RMC_COLUMN_P, RMC_KIND_FLOAT64, RMC_ACCESS_INPUT, 0, 33, 1}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 0, 1}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 1, 1},
    {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_STATE, 0, 2, 1}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 5, 1}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 3, 1}, {RMC_COLUMN_Y, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 4, 1},
    {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 0, 1}, {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 1, 1}, {RMC_COLUMN_DERIVATIVE, RMC_KIND_FLOAT64, RMC_ACCESS_FIXED, 0, 2, 1},
};
#define RMC_VALUE_REFERENCES (sizeof(rmc_value_references) / sizeof(rmc_value_references[0]))
static const RmcValueReference* rmc_reference(fmi3ValueReference vr, unsigned char kind) {
    return vr < RMC_VALUE_REFERENCES && rmc_value_references[vr].kind == kind ? &rmc_value_references[vr] : NULL;
}
static fmi3Boolean rmc_can_set(const ModelInstance* m, const RmcValueReference* ref) {
    switch (ref->access) {
    case RMC_ACCESS_STATE:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION
            || (m->type == INTERFACE_ME && m->state == MODEL_CONTINUOUS);
    case RMC_ACCESS_INPUT:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION
            || (m->type == INTERFACE_ME && (m->state == MODEL_EVENT || m->state == MODEL_CONTINUOUS))
            || (m->type == INTERFACE_CS && m->state == MODEL_STEP);
    case RMC_ACCESS_PARAMETER:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION;
    case RMC_ACCESS_TUNABLE_PARAMETER:
        return m->state == MODEL_INSTANTIATED || m->state == MODEL_INITIALIZATION
            || (m->type == INTERFACE_ME && m->state == MODEL_EVENT)
            || (m->type == INTERFACE_CS && m->state == MODEL_STEP);
    default: return fmi3False;
    }
}
/* One typed request: every reference names a variable of `kind` (settable
   in the current state when `setting`) and the counts cover `nvalues`. */
static bool rmc_request(const ModelInstance* m, const fmi3ValueReference vr[], size_t nvr, size_t nvalues, unsigned char kind, bool setting) {
    size_t total = 0;
    for (size_t k = 0; k < nvr; ++k) {
        const RmcValueReference* ref = rmc_reference(vr[k], kind);
        if (!ref || (setting && !rmc_can_set(m, ref)) || ref->count > nvalues - total) return false;
        total += ref->count;
    }
    return total == nvalues;
}
/* The settled numeric storage one reference reads; NULL on a failed refresh. */
static const double* rmc_numeric_source(ModelInstance* m, const RmcValueReference* ref) {
    if (settle_values(m) != fmi3OK) return NULL;
    switch (ref->column) {
    case RMC_COLUMN_TIME: return &m->time;
    case RMC_COLUMN_Y: return m->y;
    case RMC_COLUMN_P: return m->p;
    case RMC_COLUMN_DERIVATIVE: return evaluate_derivatives(m) == fmi3OK ? m->derivative : NULL;
    default: return NULL;
    }
}
#define RMC_GET_NUMERIC(Name, Type, KIND, CONVERT) \
FMI_EXPORT fmi3Status fmi3Get##Name(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, Type values[], size_t nvalues) { \
    ModelInstance* m = i; size_t cursor = 0; \
    if (!m || (!vr && nvr) || (!values && nvalues) || !rmc_request(m, vr, nvr, nvalues, KIND, false)) return fmi3Error; \
    for (size_t k = 0; k < nvr; ++k) { \
        const RmcValueReference* ref = &rmc_value_references[vr[k]]; const double* source = rmc_numeric_source(m, ref); \
        if (!source) return fmi3Error; \
        for (size_t j = 0; j < ref->count; ++j) { double value = source[ref->base + j]; values[cursor++] = CONVERT; } \
    } \
    return fmi3OK; \
}
#define RMC_SET_NUMERIC(Name, Type, KIND, VALID, STORE) \
FMI_EXPORT fmi3Status fmi3Set##Name(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, const Type values[], size_t nvalues) { \
    ModelInstance* m = i; size_t cursor = 0; \
    if (!m || (!vr && nvr) || (!values && nvalues) || !rmc_request(m, vr, nvr, nvalues, KIND, true)) return fmi3Error; \
    for (size_t k = 0; k < nvalues; ++k) { Type value = values[k]; (void)value; if (!(VALID)) return fmi3Error; } \
    for (size_t k = 0; k < nvr; ++k) { \
        const RmcValueReference* ref = &rmc_value_references[vr[k]]; double* target = ref->column == RMC_COLUMN_Y ? m->y : m->p; \
        for (size_t j = 0; j < ref->count; ++j) { Type value = values[cursor++]; target[ref->base + j] = STORE; } \
        if (ref->marks_parameters) m->parameters_dirty = true; \
    } \
    return fmi3OK; \
}
RMC_GET_NUMERIC(Float64, fmi3Float64, RMC_KIND_FLOAT64, value)
RMC_SET_NUMERIC(Float64, fmi3Float64, RMC_KIND_FLOAT64, isfinite(value), value)
RMC_GET_NUMERIC(Int32, fmi3Int32, RMC_KIND_INT32, (fmi3Int32)value)
RMC_SET_NUMERIC(Int32, fmi3Int32, RMC_KIND_INT32, true, (double)value)
RMC_GET_NUMERIC(Boolean, fmi3Boolean, RMC_KIND_BOOLEAN, value != 0.0)
RMC_SET_NUMERIC(Boolean, fmi3Boolean, RMC_KIND_BOOLEAN, true, value ? 1.0 : 0.0)
FMI_EXPORT fmi3Status fmi3GetString(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, fmi3String values[], size_t nvalues) {
    ModelInstance* m = i; size_t cursor = 0;
    if (!m || (!vr && nvr) || (!values && nvalues) || !rmc_request(m, vr, nvr, nvalues, RMC_KIND_STRING, false)) return fmi3Error;
    for (size_t k = 0; k < nvr; ++k) {
        const RmcValueReference* ref = &rmc_value_references[vr[k]];
        for (size_t j = 0; j < ref->count; ++j) values[cursor++] = rmc_text(m, ref->base + j);
    }
    return fmi3OK;
}
FMI_EXPORT fmi3Status fmi3SetString(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[], size_t nvalues) {
    ModelInstance* m = i; size_t cursor = 0;
    if (!m || (!vr && nvr) || (!values && nvalues) || !rmc_request(m, vr, nvr, nvalues, RMC_KIND_STRING, true)) return fmi3Error;
    for (size_t k = 0; k < nvalues; ++k) if (!values[k]) return fmi3Error;
    for (size_t k = 0; k < nvr; ++k) {
        const RmcValueReference* ref = &rmc_value_references[vr[k]];
        for (size_t j = 0; j < ref->count; ++j) if (!rmc_set_text(m, ref->base + j, values[cursor++])) return fmi3Error;
    }
    return fmi3OK;
}
FMI_EXPORT const char* fmi3GetVersion(void) { return "3.0"; }
FMI_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment environment, fmi3LogMessageCallback logger) {
    (void)name; (void)resources; (void)visible; (void)loggingOn; (void)environment; (void)logger;
    if (!token || strcmp(token, "20876835-b088-5bff-92c9-dbbff31bef6d") != 0) return NULL;
    ModelInstance* m = calloc(1, sizeof(ModelInstance)); if (!m) return NULL; initialize_values(m); m->environment=environment; m->logger=logger; m->type=INTERFACE_ME; m->state = MODEL_INSTANTIATED; return m;
}
FMI_EXPORT fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[], size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment environment, fmi3LogMessageCallback logger, fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)name;(void)resources;(void)visible;(void)loggingOn;(void)earlyReturnAllowed;(void)environment;(void)logger;(void)intermediateUpdate;
    (void)requiredIntermediateVariables;
    if(eventModeUsed || nRequiredIntermediateVariables!=0 || !token || strcmp(token,"20876835-b088-5bff-92c9-dbbff31bef6d")!=0)return NULL;
    ModelInstance* m=calloc(1,sizeof(ModelInstance));if(!m)return NULL;initialize_values(m);m->environment=environment;m->logger=logger;m->type=INTERFACE_CS;m->state=MODEL_INSTANTIATED;return m;
}
FMI_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment environment, fmi3LogMessageCallback logger, fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) { (void)name;(void)token;(void)resources;(void)visible;(void)loggingOn;(void)environment;(void)logger;(void)clockUpdate;(void)lockPreemption;(void)unlockPreemption;return NULL; }
FMI_EXPORT void fmi3FreeInstance(fmi3Instance instance) { if (instance) rmc_release_text(instance); free(instance); }
FMI_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance i, fmi3Boolean loggingOn, size_t n, const fmi3String categories[]) { (void)loggingOn; return i && (categories || n == 0) ? fmi3OK : fmi3Error; }
FMI_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance i, fmi3Boolean td, fmi3Float64 tol, fmi3Float64 start, fmi3Boolean sd, fmi3Float64 stop) { ModelInstance* m=i; if (!m || m->state != MODEL_INSTANTIATED || !isfinite(start) || (td && (!isfinite(tol) || tol < 0.0)) || (sd && (!isfinite(stop) || stop < start))) return fmi3Error; m->time=start; m->tolerance=td ? tol : 0.0; m->state=MODEL_INITIALIZATION; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance i) { ModelInstance* m=i; if (!m || m->state != MODEL_INITIALIZATION || rmc_apply_updates(m, true) < 0 || initialize_assertions(m) != fmi3OK || evaluate_derivatives(m) != fmi3OK) return fmi3Error; m->state=m->type==INTERFACE_ME?MODEL_EVENT:MODEL_STEP; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance i) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || (m->state != MODEL_EVENT && m->state != MODEL_CONTINUOUS)) return fmi3Error; rmc_seed_suspend(m); m->state=MODEL_EVENT; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance i, fmi3Boolean* need, fmi3Boolean* terminate, fmi3Boolean* nominalsChanged, fmi3Boolean* valuesChanged, fmi3Boolean* nextDefined, fmi3Float64* nextTime) { ModelInstance* m=i; if (!m || m->state != MODEL_EVENT || !need || !terminate || !nominalsChanged || !valuesChanged || !nextDefined || !nextTime) return fmi3Error; if (settle_assertion_event(m) != fmi3OK) return fmi3Error; *need=0; *terminate=0; *nominalsChanged=0; *valuesChanged=0; *nextDefined=0; *nextTime=0.0; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance i) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || m->state != MODEL_EVENT) return fmi3Error; rmc_seed_commit(m); m->state=MODEL_CONTINUOUS; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3Terminate(fmi3Instance i) { ModelInstance* m=i; if (!m || (m->state != MODEL_EVENT && m->state != MODEL_CONTINUOUS && m->state != MODEL_STEP)) return fmi3Error; m->state=MODEL_TERMINATED; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3Reset(fmi3Instance i) { ModelInstance* m=i; if (!m) return fmi3Error; initialize_values(m); m->state=MODEL_INSTANTIATED; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3SetTime(fmi3Instance i, fmi3Float64 time) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || m->state != MODEL_CONTINUOUS || !isfinite(time)) return fmi3Error; m->time=time; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance i, const fmi3Float64 x[], size_t nx) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || m->state != MODEL_CONTINUOUS || nx != 3 || (!x && nx)) return fmi3Error; for(size_t k=0;k<nx;++k)if(!isfinite(x[k]))return fmi3Error; for(size_t k=0;k<nx;++k)m->y[k]=x[k]; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance i, fmi3Float64 x[], size_t nx) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || m->state == MODEL_INSTANTIATED || m->state == MODEL_STEP || nx != 3 || (!x && nx)) return fmi3Error; for(size_t k=0;k<nx;++k)x[k]=m->y[k]; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance i, fmi3Float64 dx[], size_t nx) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || m->state == MODEL_INSTANTIATED || m->state == MODEL_STEP || nx != 3 || (!dx && nx) || evaluate_derivatives(m)!=fmi3OK) return fmi3Error; for(size_t k=0;k<nx;++k)dx[k]=m->derivative[k]; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance i, fmi3Float64 values[], size_t nx) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || nx != 3 || (!values && nx)) return fmi3Error; for(size_t k=0;k<nx;++k)values[k]=1.0; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance i, fmi3Float64 values[], size_t ni) { ModelInstance* m=i; if (!m || m->type != INTERFACE_ME || m->state == MODEL_INSTANTIATED || m->state == MODEL_STEP || ni != 0 || (!values && ni)) return fmi3Error; (void)values; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance i, size_t* nx) { ModelInstance* m=i; if(!m||m->type!=INTERFACE_ME||!nx)return fmi3Error; *nx=3; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance i, size_t* ni) { ModelInstance* m=i; if(!m||m->type!=INTERFACE_ME||!ni)return fmi3Error; *ni=0; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance i, fmi3Boolean noSetState, fmi3Boolean* enterEventMode, fmi3Boolean* terminate) { (void)noSetState; ModelInstance* m=i; if(!m||m->type!=INTERFACE_ME||m->state!=MODEL_CONTINUOUS||!enterEventMode||!terminate)return fmi3Error; *enterEventMode=fmi3False; *terminate=fmi3False; rmc_seed_mark(m); return fmi3OK; }

#define UNSUPPORTED_GET_SET(Type, Name) \
FMI_EXPORT fmi3Status fmi3Get##Name(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, Type values[], size_t nvalues) { (void)vr;(void)values;return i&&nvr==0&&nvalues==0?fmi3OK:fmi3Error; } \
FMI_EXPORT fmi3Status fmi3Set##Name(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, const Type values[], size_t nvalues) { (void)vr;(void)values;return i&&nvr==0&&nvalues==0?fmi3OK:fmi3Error; }
UNSUPPORTED_GET_SET(fmi3Float32, Float32)
UNSUPPORTED_GET_SET(fmi3Int8, Int8)
UNSUPPORTED_GET_SET(fmi3UInt8, UInt8)
UNSUPPORTED_GET_SET(fmi3Int16, Int16)
UNSUPPORTED_GET_SET(fmi3UInt16, UInt16)
UNSUPPORTED_GET_SET(fmi3UInt32, UInt32)
UNSUPPORTED_GET_SET(fmi3Int64, Int64)
UNSUPPORTED_GET_SET(fmi3UInt64, UInt64)

FMI_EXPORT fmi3Status fmi3GetBinary(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,size_t sizes[],fmi3Binary values[],size_t nvalues){(void)vr;(void)sizes;(void)values;return i&&nvr==0&&nvalues==0?fmi3OK:fmi3Error;}
FMI_EXPORT fmi3Status fmi3SetBinary(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,const size_t sizes[],const fmi3Binary values[],size_t nvalues){(void)vr;(void)sizes;(void)values;return i&&nvr==0&&nvalues==0?fmi3OK:fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetClock(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,fmi3Clock values[]){(void)vr;(void)values;return i&&nvr==0?fmi3OK:fmi3Error;}
FMI_EXPORT fmi3Status fmi3SetClock(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,const fmi3Clock values[]){(void)vr;(void)values;return i&&nvr==0?fmi3OK:fmi3Error;}

FMI_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance i,fmi3ValueReference vr,size_t* count){(void)i;(void)vr;(void)count;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance i,fmi3ValueReference dependent,size_t dependentElements[],fmi3ValueReference independents[],size_t independentElements[],fmi3DependencyKind kinds[],size_t count){(void)i;(void)dependent;(void)dependentElements;(void)independents;(void)independentElements;(void)kinds;(void)count;return fmi3Error;}
/* An FMU state is a copy of the instance: values, parameters, texts, the
   refresh policy, and the active reduced chart with any latched basis change.
   The lifecycle state, interface, and logging environment stay the
   instance's own. */
FMI_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance i, fmi3FMUState* state) {
    ModelInstance* m = i; if (!m || !state) return fmi3Error;
    ModelInstance* saved = *state ? (ModelInstance*)*state : malloc(sizeof(ModelInstance));
    if (!saved) return fmi3Error;
    if (*state) rmc_release_text(saved);
    memcpy(saved, m, sizeof(ModelInstance));
    if (!rmc_own_text(saved, m)) { if (!*state) free(saved); return fmi3Error; }
    *state = saved; return fmi3OK;
}
FMI_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance i, fmi3FMUState state) {
    ModelInstance* m = i; const ModelInstance* saved = state; if (!m || !saved) return fmi3Error;
    enum ModelState mode = m->state; enum InterfaceType type = m->type; fmi3InstanceEnvironment environment = m->environment; fmi3LogMessageCallback logger = m->logger;
    rmc_release_text(m);
    memcpy(m, saved, sizeof(ModelInstance));
    m->state = mode; m->type = type; m->environment = environment; m->logger = logger;
    return rmc_own_text(m, saved) ? fmi3OK : fmi3Error;
}
FMI_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance i, fmi3FMUState* state) {
    if (!i || !state) return fmi3Error;
    if (*state) { rmc_release_text(*state); free(*state); *state = NULL; }
    return fmi3OK;
}
FMI_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance i,fmi3FMUState state,size_t* size){(void)i;(void)state;(void)size;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance i,fmi3FMUState state,fmi3Byte bytes[],size_t size){(void)i;(void)state;(void)bytes;(void)size;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance i,const fmi3Byte bytes[],size_t size,fmi3FMUState* state){(void)i;(void)bytes;(void)size;(void)state;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance i,const fmi3ValueReference unknowns[],size_t nunknowns,const fmi3ValueReference knowns[],size_t nknowns,const fmi3Float64 seed[],size_t nseed,fmi3Float64 sensitivity[],size_t nsensitivity){(void)i;(void)unknowns;(void)nunknowns;(void)knowns;(void)nknowns;(void)seed;(void)nseed;(void)sensitivity;(void)nsensitivity;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance i,const fmi3ValueReference unknowns[],size_t nunknowns,const fmi3ValueReference knowns[],size_t nknowns,const fmi3Float64 seed[],size_t nseed,fmi3Float64 sensitivity[],size_t nsensitivity){(void)i;(void)unknowns;(void)nunknowns;(void)knowns;(void)nknowns;(void)seed;(void)nseed;(void)sensitivity;(void)nsensitivity;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance i){(void)i;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance i){(void)i;return fmi3Error;}

FMI_EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,fmi3Float64 intervals[],fmi3IntervalQualifier qualifiers[]){(void)i;(void)vr;(void)nvr;(void)intervals;(void)qualifiers;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,fmi3UInt64 counters[],fmi3UInt64 resolutions[],fmi3IntervalQualifier qualifiers[]){(void)i;(void)vr;(void)nvr;(void)counters;(void)resolutions;(void)qualifiers;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,fmi3Float64 shifts[]){(void)i;(void)vr;(void)nvr;(void)shifts;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,fmi3UInt64 counters[],fmi3UInt64 resolutions[]){(void)i;(void)vr;(void)nvr;(void)counters;(void)resolutions;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,const fmi3Float64 intervals[]){(void)i;(void)vr;(void)nvr;(void)intervals;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,const fmi3UInt64 counters[],const fmi3UInt64 resolutions[]){(void)i;(void)vr;(void)nvr;(void)counters;(void)resolutions;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,const fmi3Float64 shifts[]){(void)i;(void)vr;(void)nvr;(void)shifts;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,const fmi3UInt64 counters[],const fmi3UInt64 resolutions[]){(void)i;(void)vr;(void)nvr;(void)counters;(void)resolutions;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance i){(void)i;return fmi3Error;}

FMI_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance i){(void)i;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance i,const fmi3ValueReference vr[],size_t nvr,const fmi3Int32 orders[],fmi3Float64 values[],size_t nvalues){(void)i;(void)vr;(void)nvr;(void)orders;(void)values;(void)nvalues;return fmi3Error;}
FMI_EXPORT fmi3Status fmi3DoStep(fmi3Instance i,fmi3Float64 current,fmi3Float64 step,fmi3Boolean noSetState,fmi3Boolean* eventNeeded,fmi3Boolean* terminate,fmi3Boolean* earlyReturn,fmi3Float64* lastTime){
    (void)noSetState; ModelInstance* m=i;
    if(!m||m->type!=INTERFACE_CS||m->state!=MODEL_STEP||!eventNeeded||!terminate||!earlyReturn||!lastTime||!isfinite(current)||!isfinite(step)||step<=0.0)return fmi3Error;
    if(fabs(current-m->time)>1e-12*fmax(1.0,fmax(fabs(current),fabs(m->time))))return fmi3Error;
    double old_y[Y_LEN];for(size_t k=0;k<Y_LEN;++k)old_y[k]=m->y[k];
    fmi3Status advanced=integrate_dopri5(m,current,step);
    if(advanced!=fmi3OK){for(size_t k=0;k<Y_LEN;++k)m->y[k]=old_y[k];m->time=current;if(advanced!=fmi3Discard)return fmi3Error;*eventNeeded=fmi3False;*terminate=fmi3False;*earlyReturn=fmi3False;*lastTime=current;return fmi3Discard;}
    *eventNeeded=fmi3False;*terminate=fmi3False;*earlyReturn=fmi3False;*lastTime=m->time;return fmi3OK;
}
FMI_EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance i,fmi3ValueReference clock,fmi3Float64 activationTime){(void)i;(void)clock;(void)activationTime;return fmi3Error;}
