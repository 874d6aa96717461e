
/* Declarations shared by the component's translation units. */
#ifndef RUMOCA_FMU_MODEL_H
#define RUMOCA_FMU_MODEL_H
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
/* The generated kernel reproduces the linked kernel's arithmetic operation for
   operation, so no multiply and add may fuse. GCC in ISO C mode and MSVC do
   not contract by default; Clang does unless told otherwise. */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif
#define FMI3_FUNCTION_PREFIX Rumoca_00689cb1_eea8_578f_92f7_e630ca7fb3b6_
#include "fmi3Functions.h"
#define FMI_EXPORT FMI3_Export
enum ModelState { MODEL_INSTANTIATED, MODEL_INITIALIZATION, MODEL_EVENT, MODEL_CONTINUOUS, MODEL_STEP, MODEL_TERMINATED };
enum InterfaceType { INTERFACE_ME, INTERFACE_CS };
#define Y_LEN 9
#define P_LEN 26
#define STATE_LEN 3
typedef struct { bool assertions_initialized; bool assertion_failed; bool parameters_dirty; fmi3InstanceEnvironment environment; fmi3LogMessageCallback logger; double time; double tolerance; double rmc_cs_substep; double y[Y_LEN]; double p[P_LEN]; double derivative[STATE_LEN]; enum ModelState state; enum InterfaceType type; double rmc_d[530]; size_t rmc_s[45]; size_t rmc_dtop; size_t rmc_stop; double rmc_tol; bool rmc_certify; double rmc_commit_y[Y_LEN]; double rmc_mark_x[STATE_LEN]; double rmc_mark_t; bool rmc_seeding; bool rmc_mark_pending; bool rmc_mark_resolved; double rmc_seed[35]; size_t rmc_fb_calls[7]; size_t rmc_fb_count[7]; size_t rmc_fb_mark[7]; bool rmc_fb_active[7]; bool rmc_fb_reported[7]; } ModelInstance;

#if defined(__GNUC__) || defined(__clang__)
#define RMC_API __attribute__((visibility("hidden")))
#define RMC_COLD __attribute__((cold))
#else
#define RMC_API
#define RMC_COLD
#endif
RMC_API int rmc_assign(ModelInstance* m, size_t first, size_t count);
typedef int (*RmcJvpProgram)(ModelInstance* m, const double* seed, double* out);
RMC_API extern const RmcJvpProgram rmc_jvp_fn[4];
typedef int (*RmcProgram)(ModelInstance* m, double* out);
typedef int (*RmcCausalProgram)(ModelInstance* m, const size_t* targets);
RMC_API extern const RmcProgram rmc_row_fn[6];
#define rmc_inv_fn ((const RmcProgram*)0)
#define rmc_dep_fn ((const RmcJvpProgram*)0)
#define rmc_lane_fn ((const RmcJvpProgram*)0)
RMC_API extern const RmcProgram rmc_iso_fn[6];
RMC_API extern const size_t rmc_iso_group[6];
RMC_API extern const size_t rmc_iso_slot[6];
#define rmc_causal_fn ((const RmcCausalProgram*)0)
static inline bool rmc_linear_solve_component(const double* matrix, const double* rhs, size_t n, size_t component, double* work, double* value) {
    size_t stride = n + 1;
    for (size_t row = 0; row < n; ++row) {
        for (size_t col = 0; col < n; ++col) work[row * stride + col] = matrix[row * n + col];
        work[row * stride + n] = rhs[row];
    }
    for (size_t col = 0; col < n; ++col) {
        size_t pivot = col; double best = fabs(work[col * stride + col]);
        for (size_t row = col + 1; row < n; ++row) {
            double candidate = fabs(work[row * stride + col]);
            if (isnan(candidate) || (!isnan(best) && candidate >= best)) { best = candidate; pivot = row; }
        }
        double pivot_value = work[pivot * stride + col];
        if (pivot_value == 0.0 || !isfinite(pivot_value)) return false;
        for (size_t k = 0; k < stride; ++k) { double swap = work[col * stride + k]; work[col * stride + k] = work[pivot * stride + k]; work[pivot * stride + k] = swap; }
        for (size_t k = col; k < stride; ++k) work[col * stride + k] /= pivot_value;
        for (size_t row = 0; row < n; ++row) {
            if (row == col) continue;
            double factor = work[row * stride + col];
            for (size_t k = col; k < stride; ++k) work[row * stride + k] -= factor * work[col * stride + k];
        }
    }
    for (size_t row = 0; row < n; ++row) if (!isfinite(work[row * stride + n])) return false;
    *value = work[component * stride + n];
    return true;
}

#endif
