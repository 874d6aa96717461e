"""C sources and model descriptions of the exported controller FMUs (used by :mod:`pyid.export`).

Templates only: the numbers come from :mod:`pyid.export`. One C core (the difference equation,
saturation, parameters, checks) is shared by the FMI 2.0 and FMI 3.0 Co-Simulation wrappers.
The FMI headers are not copied: they come from fmpy's ``c-code`` folder at build time (the
CMake project of ``fmpy.build``), and any importing tool supplies its own.

Value references (the same in both versions): 0 time (FMI 3 only), 1 r, 2 y, 3 u, 4 u_min,
5 u_max, 6 u_op, 7 Ts.
"""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

VR = {"time": 0, "r": 1, "y": 2, "u": 3, "u_min": 4, "u_max": 5, "u_op": 6, "Ts": 7}

CORE = r"""/* Discrete controller exported by pyid (pyid.export). Generated file: do not edit.
 *
@PROVENANCE@
 *
 * All controller signals are deviations from the operating point (y_op, u_op). With the error
 * e = r - y and the saturated command v = sat(u) the controller is, at period Ts,
 *     A(z) u = N(z) e + (A(z) - P(z)) v            (anti-windup observer form)
 * which is P(z) u = N(z) e while the valve is not saturated. Realised in observable canonical
 * form with state x (u_k = x_k[0]), exactly as pyid.controller.DiscreteController runs it:
 *     x_{k+1}[i] = -A[i+1] x_k[0] + x_k[i+1] + N[i+1] e_k + (A[i+1] - P[i+1]) v_k
 * The output at t_k is u = u_op + sat(x_k[0]) to [u_min, u_max]; a doStep from t_k reads r_k,
 * y_k and advances the state to t_{k+1}. There is no direct feed-through (N[0] = 0).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NX @NX@
#define TS @TS@
#define VR_TIME 0
#define VR_R 1
#define VR_Y 2
#define VR_U 3
#define VR_U_MIN 4
#define VR_U_MAX 5
#define VR_U_OP 6
#define VR_TS 7
#define NV 8

static const double N_[NX + 1] = {@N@};
static const double P_[NX + 1] = {@P@};
static const double A_[NX + 1] = {@A@};
static const double START[NV] = {0.0, @Y_OP@, @Y_OP@, @U_OP@, @U_MIN@, @U_MAX@, @U_OP@, TS};
static const char *NAMES[NV] = {"time", "r", "y", "u", "u_min", "u_max", "u_op", "Ts"};

enum { ST_INSTANTIATED, ST_INITIALISATION, ST_STEP, ST_TERMINATED };

typedef struct {
    double v[NV];
    double x[NX];
    int state;
    char name[64];
    char msg[256];
    void *env;
    void (*logger)(void);     /* the FMI version's logger, cast back by the wrapper */
} Instance;

static double ctrl_sat(const Instance *m) {
    double u = m->x[0], lo = m->v[VR_U_MIN] - m->v[VR_U_OP], hi = m->v[VR_U_MAX] - m->v[VR_U_OP];
    return u > hi ? hi : (u < lo ? lo : u);
}

static void ctrl_output(Instance *m) { m->v[VR_U] = ctrl_sat(m) + m->v[VR_U_OP]; }

static void ctrl_reset(Instance *m) {
    memcpy(m->v, START, sizeof START);
    memset(m->x, 0, sizeof m->x);     /* the operating point: u = u_op */
    m->state = ST_INSTANTIATED;
    ctrl_output(m);
}

static void ctrl_step(Instance *m) {
    double e = m->v[VR_R] - m->v[VR_Y], v = ctrl_sat(m), x[NX];
    for (int i = 0; i < NX; i++) {
        double s = -A_[i + 1] * m->x[0];
        if (i + 1 < NX) s += m->x[i + 1];
        s += N_[i + 1] * e;
        s += (A_[i + 1] - P_[i + 1]) * v;
        x[i] = s;
    }
    memcpy(m->x, x, sizeof x);
    ctrl_output(m);
}

/* The functions below return NULL or a message (in m->msg) for the wrapper to log. */
static const char *ctrl_check_limits(Instance *m) {
    if (!(m->v[VR_U_MIN] < m->v[VR_U_MAX])) {
        snprintf(m->msg, sizeof m->msg, "u_min (%g) must be less than u_max (%g)", m->v[VR_U_MIN], m->v[VR_U_MAX]);
        return m->msg;
    }
    return NULL;
}

static const char *ctrl_set(Instance *m, unsigned int vr, double value) {
    if (vr >= NV || vr == VR_TIME || vr == VR_U || vr == VR_TS) {
        snprintf(m->msg, sizeof m->msg, "value reference %u (%s) cannot be set: only r, y, u_min, u_max and u_op can",
                 vr, vr < NV ? NAMES[vr] : "unknown");
        return m->msg;
    }
    if (!isfinite(value)) {
        snprintf(m->msg, sizeof m->msg, "%s = %g is not finite", NAMES[vr], value);
        return m->msg;
    }
    if (vr == VR_U_OP && m->state >= ST_STEP) {
        snprintf(m->msg, sizeof m->msg, "u_op is a fixed parameter: set it before exitInitializationMode");
        return m->msg;
    }
    m->v[vr] = value;
    ctrl_output(m);
    return NULL;
}

static const char *ctrl_get(Instance *m, unsigned int vr, double *value) {
    if (vr >= NV) {
        snprintf(m->msg, sizeof m->msg, "unknown value reference %u", vr);
        return m->msg;
    }
    *value = m->v[vr];
    return NULL;
}

static const char *ctrl_do_step(Instance *m, double t, double h) {
    if (m->state != ST_STEP) {
        snprintf(m->msg, sizeof m->msg, "doStep is allowed only after exitInitializationMode");
        return m->msg;
    }
    if (fabs(h - TS) > 1e-9 * TS) {
        snprintf(m->msg, sizeof m->msg, "communication step %.17g s: this sampled controller steps by Ts = %.17g s only", h, TS);
        return m->msg;
    }
    if (fabs(t - m->v[VR_TIME]) > 1e-9 * (TS + fabs(t))) {
        snprintf(m->msg, sizeof m->msg, "currentCommunicationPoint %.17g s differs from the controller's time %.17g s",
                 t, m->v[VR_TIME]);
        return m->msg;
    }
    const char *bad = ctrl_check_limits(m);
    if (bad) return bad;
    ctrl_step(m);
    m->v[VR_TIME] = t + h;
    return NULL;
}
"""

FMI2 = r"""
#include "fmi2Functions.h"

#define GUID "{@GUID@}"

static fmi2Status fail(Instance *m, const char *msg) {
    if (m && m->logger)
        ((fmi2CallbackLogger)m->logger)(m->env, m->name, fmi2Error, "logStatusError", "%s", msg);
    return fmi2Error;
}

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }
FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat; return fmi2OK; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                                          const fmi2CallbackFunctions *cb, fmi2Boolean vis, fmi2Boolean log) {
    (void)res; (void)vis; (void)log;
    if (cb && cb->logger && (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0))
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "fmi2Instantiate: need type fmi2CoSimulation and guid %s", GUID);
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
    Instance *m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    if (cb) { m->env = cb->componentEnvironment; m->logger = (void (*)(void))cb->logger; }
    strncpy(m->name, name ? name : "", sizeof(m->name) - 1);
    ctrl_reset(m);
    return m;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { free(c); }
FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start,
                                           fmi2Boolean sd, fmi2Real stop) {
    (void)td; (void)tol; (void)sd; (void)stop; ((Instance *)c)->v[VR_TIME] = start; return fmi2OK; }
FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ((Instance *)c)->state = ST_INITIALISATION; return fmi2OK; }
FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *m = (Instance *)c;
    const char *bad = ctrl_check_limits(m);
    if (bad) return fail(m, bad);
    m->state = ST_STEP; ctrl_output(m); return fmi2OK; }
FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { ((Instance *)c)->state = ST_TERMINATED; return fmi2OK; }
FMI2_Export fmi2Status fmi2Reset(fmi2Component c) { ctrl_reset((Instance *)c); return fmi2OK; }

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *m = (Instance *)c;
    for (size_t i = 0; i < n; i++) { const char *bad = ctrl_get(m, vr[i], &value[i]); if (bad) return fail(m, bad); }
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *m = (Instance *)c;
    for (size_t i = 0; i < n; i++) { const char *bad = ctrl_set(m, vr[i], value[i]); if (bad) return fail(m, bad); }
    return fmi2OK;
}
FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)vr; (void)v; return n ? fail((Instance *)c, "no Integer variables") : fmi2OK; }
FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)vr; (void)v; return n ? fail((Instance *)c, "no Boolean variables") : fmi2OK; }
FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)vr; (void)v; return n ? fail((Instance *)c, "no String variables") : fmi2OK; }
FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)vr; (void)v; return n ? fail((Instance *)c, "no Integer variables") : fmi2OK; }
FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)vr; (void)v; return n ? fail((Instance *)c, "no Boolean variables") : fmi2OK; }
FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)vr; (void)v; return n ? fail((Instance *)c, "no String variables") : fmi2OK; }
FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail((Instance *)c, "FMU state not supported"); }
FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return fail((Instance *)c, "FMU state not supported"); }
FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail((Instance *)c, "FMU state not supported"); }
FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return fail((Instance *)c, "FMU state not supported"); }
FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return fail((Instance *)c, "FMU state not supported"); }
FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)b; (void)n; (void)s; return fail((Instance *)c, "FMU state not supported"); }
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return fail((Instance *)c, "directional derivatives not supported"); }
FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v; return fail((Instance *)c, "input derivatives not supported"); }
FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v; return fail((Instance *)c, "output derivatives not supported"); }

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSet) {
    (void)noSet;
    Instance *m = (Instance *)c;
    const char *bad = ctrl_do_step(m, t, h);
    return bad ? fail(m, bad) : fmi2OK;
}
FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) { return fail((Instance *)c, "cancelStep not supported"); }
FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k == fmi2LastSuccessfulTime) { *v = ((Instance *)c)->v[VR_TIME]; return fmi2OK; } return fmi2Discard; }
FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { (void)c; (void)k; (void)v; return fmi2Discard; }
"""

FMI3 = r"""
#include "fmi3Functions.h"

#define TOKEN "@GUID@"

static fmi3Status fail(Instance *m, const char *msg) {
    if (m && m->logger) ((fmi3LogMessageCallback)m->logger)(m->env, fmi3Error, "logStatusError", msg);
    return fmi3Error;
}
#define NOT_SUPPORTED(what) return fail((Instance *)instance, what " is not supported by this FMU")

FMI3_Export const char *fmi3GetVersion(void) { return fmi3Version; }
FMI3_Export fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n, const fmi3String cat[]) {
    (void)instance; (void)on; (void)n; (void)cat; return fmi3OK; }

FMI3_Export fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res, fmi3Boolean vis,
        fmi3Boolean log, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger) {
    (void)token; (void)res; (void)vis; (void)log;
    if (logger) logger(env, fmi3Error, "logStatusError", "this FMU has no Model Exchange interface");
    (void)name; return NULL; }
FMI3_Export fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String res,
        fmi3Boolean vis, fmi3Boolean log, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
        fmi3ClockUpdateCallback cu, fmi3LockPreemptionCallback lp, fmi3UnlockPreemptionCallback up) {
    (void)name; (void)token; (void)res; (void)vis; (void)log; (void)cu; (void)lp; (void)up;
    if (logger) logger(env, fmi3Error, "logStatusError", "this FMU has no Scheduled Execution interface");
    return NULL; }
FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
        fmi3Boolean vis, fmi3Boolean log, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
        const fmi3ValueReference req[], size_t nreq, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
        fmi3IntermediateUpdateCallback iu) {
    (void)res; (void)vis; (void)log; (void)earlyReturnAllowed; (void)req; (void)nreq; (void)iu;
    if (!token || strcmp(token, TOKEN) != 0 || eventModeUsed) {
        if (logger) logger(env, fmi3Error, "logStatusError",
                           "fmi3InstantiateCoSimulation: need instantiationToken " TOKEN " and no event mode");
        return NULL;
    }
    Instance *m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    m->env = env; m->logger = (void (*)(void))logger;
    strncpy(m->name, name ? name : "", sizeof(m->name) - 1);
    ctrl_reset(m);
    return m;
}
FMI3_Export void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

FMI3_Export fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean td, fmi3Float64 tol,
        fmi3Float64 start, fmi3Boolean sd, fmi3Float64 stop) {
    (void)td; (void)tol; (void)sd; (void)stop;
    Instance *m = (Instance *)instance; m->v[VR_TIME] = start; m->state = ST_INITIALISATION; return fmi3OK; }
FMI3_Export fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Instance *m = (Instance *)instance;
    const char *bad = ctrl_check_limits(m);
    if (bad) return fail(m, bad);
    m->state = ST_STEP; ctrl_output(m); return fmi3OK; }
FMI3_Export fmi3Status fmi3EnterEventMode(fmi3Instance instance) { NOT_SUPPORTED("event mode"); }
FMI3_Export fmi3Status fmi3Terminate(fmi3Instance instance) { ((Instance *)instance)->state = ST_TERMINATED; return fmi3OK; }
FMI3_Export fmi3Status fmi3Reset(fmi3Instance instance) { ctrl_reset((Instance *)instance); return fmi3OK; }

FMI3_Export fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        fmi3Float64 values[], size_t nValues) {
    Instance *m = (Instance *)instance;
    if (nValues != n) return fail(m, "fmi3GetFloat64: nValues must equal nValueReferences (scalar variables)");
    for (size_t i = 0; i < n; i++) { const char *bad = ctrl_get(m, vr[i], &values[i]); if (bad) return fail(m, bad); }
    return fmi3OK;
}
FMI3_Export fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        const fmi3Float64 values[], size_t nValues) {
    Instance *m = (Instance *)instance;
    if (nValues != n) return fail(m, "fmi3SetFloat64: nValues must equal nValueReferences (scalar variables)");
    for (size_t i = 0; i < n; i++) { const char *bad = ctrl_set(m, vr[i], values[i]); if (bad) return fail(m, bad); }
    return fmi3OK;
}

#define NO_GET(T, CT) FMI3_Export fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], \
        size_t n, CT values[], size_t nValues) { (void)vr; (void)values; (void)nValues; \
        return n ? fail((Instance *)instance, "type " #T " is not supported by this FMU") : fmi3OK; }
#define NO_SET(T, CT) FMI3_Export fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference vr[], \
        size_t n, const CT values[], size_t nValues) { (void)vr; (void)values; (void)nValues; \
        return n ? fail((Instance *)instance, "type " #T " is not supported by this FMU") : fmi3OK; }
NO_GET(Float32, fmi3Float32) NO_GET(Int8, fmi3Int8) NO_GET(UInt8, fmi3UInt8) NO_GET(Int16, fmi3Int16)
NO_GET(UInt16, fmi3UInt16) NO_GET(Int32, fmi3Int32) NO_GET(UInt32, fmi3UInt32) NO_GET(Int64, fmi3Int64)
NO_GET(UInt64, fmi3UInt64) NO_GET(Boolean, fmi3Boolean) NO_GET(String, fmi3String)
NO_SET(Float32, fmi3Float32) NO_SET(Int8, fmi3Int8) NO_SET(UInt8, fmi3UInt8) NO_SET(Int16, fmi3Int16)
NO_SET(UInt16, fmi3UInt16) NO_SET(Int32, fmi3Int32) NO_SET(UInt32, fmi3UInt32) NO_SET(Int64, fmi3Int64)
NO_SET(UInt64, fmi3UInt64) NO_SET(Boolean, fmi3Boolean) NO_SET(String, fmi3String)

FMI3_Export fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, size_t sizes[],
        fmi3Binary values[], size_t nValues) { (void)vr; (void)sizes; (void)values; (void)nValues;
    return n ? fail((Instance *)instance, "type Binary is not supported by this FMU") : fmi3OK; }
FMI3_Export fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const size_t sizes[],
        const fmi3Binary values[], size_t nValues) { (void)vr; (void)sizes; (void)values; (void)nValues;
    return n ? fail((Instance *)instance, "type Binary is not supported by this FMU") : fmi3OK; }
FMI3_Export fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Clock values[]) {
    (void)vr; (void)values; return n ? fail((Instance *)instance, "type Clock is not supported by this FMU") : fmi3OK; }
FMI3_Export fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Clock values[]) {
    (void)vr; (void)values; return n ? fail((Instance *)instance, "type Clock is not supported by this FMU") : fmi3OK; }

FMI3_Export fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr, size_t *n) {
    (void)vr; (void)n; NOT_SUPPORTED("variable dependencies"); }
FMI3_Export fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dep, size_t ei[],
        fmi3ValueReference ind[], size_t eii[], fmi3DependencyKind kinds[], size_t n) {
    (void)dep; (void)ei; (void)ind; (void)eii; (void)kinds; (void)n; NOT_SUPPORTED("variable dependencies"); }
FMI3_Export fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *s) { (void)s; NOT_SUPPORTED("FMU state"); }
FMI3_Export fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState s) { (void)s; NOT_SUPPORTED("FMU state"); }
FMI3_Export fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *s) { (void)s; NOT_SUPPORTED("FMU state"); }
FMI3_Export fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState s, size_t *size) {
    (void)s; (void)size; NOT_SUPPORTED("FMU state"); }
FMI3_Export fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState s, fmi3Byte b[], size_t size) {
    (void)s; (void)b; (void)size; NOT_SUPPORTED("FMU state"); }
FMI3_Export fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte b[], size_t size, fmi3FMUState *s) {
    (void)b; (void)size; (void)s; NOT_SUPPORTED("FMU state"); }
FMI3_Export fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens; NOT_SUPPORTED("derivatives"); }
FMI3_Export fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens; NOT_SUPPORTED("derivatives"); }
FMI3_Export fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) { NOT_SUPPORTED("configuration mode"); }
FMI3_Export fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) { NOT_SUPPORTED("configuration mode"); }
FMI3_Export fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        fmi3Float64 iv[], fmi3IntervalQualifier q[]) { (void)vr; (void)n; (void)iv; (void)q; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[]) { (void)vr; (void)n; (void)c; (void)r; (void)q; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        fmi3Float64 s[]) { (void)vr; (void)n; (void)s; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        fmi3UInt64 c[], fmi3UInt64 r[]) { (void)vr; (void)n; (void)c; (void)r; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        const fmi3Float64 iv[]) { (void)vr; (void)n; (void)iv; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        const fmi3UInt64 c[], const fmi3UInt64 r[]) { (void)vr; (void)n; (void)c; (void)r; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        const fmi3Float64 s[]) { (void)vr; (void)n; (void)s; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        const fmi3UInt64 c[], const fmi3UInt64 r[]) { (void)vr; (void)n; (void)c; (void)r; NOT_SUPPORTED("clocks"); }
FMI3_Export fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) { NOT_SUPPORTED("event mode"); }
FMI3_Export fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c,
        fmi3Boolean *d, fmi3Boolean *e, fmi3Float64 *f) { (void)a; (void)b; (void)c; (void)d; (void)e; (void)f; NOT_SUPPORTED("event mode"); }
FMI3_Export fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean ns, fmi3Boolean *em, fmi3Boolean *ts) {
    (void)ns; (void)em; (void)ts; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 t) { (void)t; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t n) {
    (void)x; (void)n; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 d[], size_t n) {
    (void)d; (void)n; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 e[], size_t n) {
    (void)e; (void)n; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    (void)x; (void)n; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    (void)x; (void)n; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) { (void)n; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) { (void)n; NOT_SUPPORTED("Model Exchange"); }
FMI3_Export fmi3Status fmi3EnterStepMode(fmi3Instance instance) { NOT_SUPPORTED("event mode"); }
FMI3_Export fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
        const fmi3Int32 o[], fmi3Float64 v[], size_t nv) { (void)vr; (void)n; (void)o; (void)v; (void)nv; NOT_SUPPORTED("output derivatives"); }
FMI3_Export fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
        fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
        fmi3Float64 *lastSuccessfulTime) {
    (void)noSet;
    Instance *m = (Instance *)instance;
    const char *bad = ctrl_do_step(m, t, h);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = m->v[VR_TIME];
    return bad ? fail(m, bad) : fmi3OK;
}
FMI3_Export fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference c, fmi3Float64 t) {
    (void)c; (void)t; NOT_SUPPORTED("Scheduled Execution"); }
"""


def _a(x) -> str:
    return quoteattr(str(x))


def model_description(fmi: str, *, guid: str, description: str, tool: str, Ts: str, y_op: str, u_op: str,
                      u_min: str, u_max: str, unit_y: str, unit_u: str) -> str:
    """modelDescription.xml for fmi = "2" or "3" (numbers already formatted as exact decimals)."""
    units = sorted({u for u in (unit_y, unit_u, "s") if u})
    ua = {k: (f" unit={_a(v)}" if v else "") for k, v in (("y", unit_y), ("u", unit_u), ("s", "s"))}
    rows = [  # name, vr, causality, variability, initial, start, unit key, description
        ("r", "input", "continuous", None, y_op, "y", "set point"),
        ("y", "input", "continuous", None, y_op, "y", "measurement of the controlled output"),
        ("u", "output", "discrete", "calculated", None, "u", "valve command u_op + sat(controller output)"),
        ("u_min", "parameter", "tunable", "exact", u_min, "u", "valve lower limit (absolute)"),
        ("u_max", "parameter", "tunable", "exact", u_max, "u", "valve upper limit (absolute)"),
        ("u_op", "parameter", "fixed", "exact", u_op, "u", "valve command at the operating point"),
        ("Ts", "local", "constant", "exact", Ts, "s", "sample period: the only communication step size"),
    ]
    head = '<?xml version="1.0" encoding="UTF-8"?>\n'
    if fmi == "2":
        lines = [head, f'<fmiModelDescription fmiVersion="2.0" modelName="Controller" guid={_a("{" + guid + "}")}\n'
                 f'  description={_a(description)}\n  generationTool={_a(tool)}\n'
                 '  variableNamingConvention="flat" numberOfEventIndicators="0">\n',
                 '  <CoSimulation modelIdentifier="Controller" canHandleVariableCommunicationStepSize="false"'
                 ' canNotUseMemoryManagementFunctions="true">\n'
                 '    <SourceFiles>\n      <File name="controller.c"/>\n    </SourceFiles>\n  </CoSimulation>\n',
                 "  <UnitDefinitions>\n" + "".join(f"    <Unit name={_a(u)}/>\n" for u in units) + "  </UnitDefinitions>\n",
                 f'  <DefaultExperiment startTime="0" stepSize={_a(Ts)}/>\n  <ModelVariables>\n']
        for name, caus, var, init, start, uk, desc in rows:
            ini = f" initial={_a(init)}" if init else ""
            st = f" start={_a(start)}" if start is not None else ""
            lines.append(f"    <ScalarVariable name={_a(name)} valueReference=\"{VR[name]}\" causality={_a(caus)}"
                         f" variability={_a(var)}{ini} description={_a(desc)}>\n"
                         f"      <Real{ua[uk]}{st}/>\n    </ScalarVariable>\n")
        lines.append('  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n      <Unknown index="3" dependencies=""/>\n'
                     '    </Outputs>\n    <InitialUnknowns>\n      <Unknown index="3"/>\n    </InitialUnknowns>\n'
                     '  </ModelStructure>\n</fmiModelDescription>\n')
        return "".join(lines)
    lines = [head, f'<fmiModelDescription fmiVersion="3.0" modelName="Controller" instantiationToken={_a(guid)}\n'
             f'  description={_a(description)}\n  generationTool={_a(tool)}\n  variableNamingConvention="flat">\n',
             f'  <CoSimulation modelIdentifier="Controller" canHandleVariableCommunicationStepSize="false"'
             f' fixedInternalStepSize={_a(Ts)} hasEventMode="false"/>\n',
             "  <UnitDefinitions>\n" + "".join(f"    <Unit name={_a(u)}/>\n" for u in units) + "  </UnitDefinitions>\n",
             f'  <DefaultExperiment startTime="0" stepSize={_a(Ts)}/>\n  <ModelVariables>\n',
             '    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"'
             f'{ua["s"]} description="simulation time"/>\n']
    for name, caus, var, init, start, uk, desc in rows:
        ini = f" initial={_a(init)}" if init else ""
        st = f" start={_a(start)}" if start is not None else ""
        lines.append(f"    <Float64 name={_a(name)} valueReference=\"{VR[name]}\" causality={_a(caus)}"
                     f" variability={_a(var)}{ini}{ua[uk]}{st} description={_a(desc)}/>\n")
    lines.append(f'  </ModelVariables>\n  <ModelStructure>\n    <Output valueReference="{VR["u"]}" dependencies=""/>\n'
                 f'    <InitialUnknown valueReference="{VR["u"]}"/>\n  </ModelStructure>\n</fmiModelDescription>\n')
    return "".join(lines)


BUILD_DESCRIPTION_FMI3 = """<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="Controller">
    <SourceFileSet language="C99">
      <SourceFile name="controller.c"/>
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
"""


def c_source(fmi: str, *, guid: str, provenance: list[str], values: dict) -> str:
    """controller.c for fmi = "2" or "3"; ``values`` maps the @KEY@ placeholders to C literals."""
    text = CORE + (FMI2 if fmi == "2" else FMI3)
    prov = "\n".join(" * " + line.replace("*/", "* /") for line in provenance)
    text = text.replace("@PROVENANCE@", prov).replace("@GUID@", guid)
    for key, val in values.items():
        text = text.replace(f"@{key}@", val)
    if "@" in text.replace("@GUID@", ""):
        left = text[text.index("@"):text.index("@") + 20]
        raise ValueError(f"controller.c template: placeholder left unfilled near {left!r}")
    return text
