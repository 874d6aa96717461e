
#include "model.h"
/* Exact-assignment programs of the refresh plans. */
typedef int RmcAssignUnit;

static int rmc_asg_p0(ModelInstance* m) {
    double r[8]; (void)r;
    r[1] = m->p[13];
    r[2] = m->p[11];
    r[3] = (r[1] * r[2]);
    r[4] = m->p[10];
    r[6] = (r[4] + r[2]);
    r[7] = (r[3] / r[6]);
    m->y[4] = r[7];    if (!isfinite(m->y[4])) return 1;
    return 0;
}
static int rmc_asg_p1(ModelInstance* m) {
    double r[31]; (void)r;
    r[1] = m->p[25];
    r[2] = 60000.0;
    r[3] = (r[1] / r[2]);
    r[4] = m->p[23];
    r[5] = fmax(r[3], r[4]);
    r[6] = m->p[24];
    r[7] = fmin(r[5], r[6]);
    m->y[3] = r[7];    if (!isfinite(m->y[3])) return 1;
    r[9] = m->p[16];
    r[10] = m->y[2];
    r[11] = m->p[14];
    r[12] = pow(r[10], r[11]);
    r[13] = (r[9] * r[12]);
    r[14] = m->y[4];
    r[15] = m->p[15];
    r[16] = pow(r[14], r[15]);
    r[17] = (r[13] * r[16]);
    r[18] = m->p[17];
    r[19] = m->y[0];
    r[20] = m->p[19];
    r[21] = (r[19] - r[20]);
    r[22] = (r[18] * r[21]);
    r[23] = m->p[20];
    r[25] = (r[23] * r[19]);
    r[27] = (r[25] * r[20]);
    r[28] = (r[22] / r[27]);
    r[29] = exp(r[28]);
    r[30] = (r[17] * r[29]);
    m->y[5] = r[30];    if (!isfinite(m->y[5])) return 1;
    return 0;
}
static int rmc_asg_p2(ModelInstance* m) {
    double r[43]; (void)r;
    r[1] = m->p[25];
    r[2] = 60000.0;
    r[3] = (r[1] / r[2]);
    r[4] = m->p[23];
    r[5] = fmax(r[3], r[4]);
    r[6] = m->p[24];
    r[7] = fmin(r[5], r[6]);
    m->y[3] = r[7];    if (!isfinite(m->y[3])) return 1;
    r[9] = m->y[0];
    r[10] = 273.15;
    r[11] = (r[9] - r[10]);
    m->y[6] = r[11];    if (!isfinite(m->y[6])) return 1;
    r[13] = m->y[1];
    r[15] = (r[13] - r[10]);
    m->y[7] = r[15];    if (!isfinite(m->y[7])) return 1;
    r[19] = (r[7] * r[2]);
    m->y[8] = r[19];    if (!isfinite(m->y[8])) return 1;
    r[21] = m->p[16];
    r[22] = m->y[2];
    r[23] = m->p[14];
    r[24] = pow(r[22], r[23]);
    r[25] = (r[21] * r[24]);
    r[26] = m->y[4];
    r[27] = m->p[15];
    r[28] = pow(r[26], r[27]);
    r[29] = (r[25] * r[28]);
    r[30] = m->p[17];
    r[32] = m->p[19];
    r[33] = (r[9] - r[32]);
    r[34] = (r[30] * r[33]);
    r[35] = m->p[20];
    r[37] = (r[35] * r[9]);
    r[39] = (r[37] * r[32]);
    r[40] = (r[34] / r[39]);
    r[41] = exp(r[40]);
    r[42] = (r[29] * r[41]);
    m->y[5] = r[42];    if (!isfinite(m->y[5])) return 1;
    return 0;
}
typedef int (*RmcAssign)(ModelInstance* m);
static const RmcAssign rmc_asg_fn[3] = { rmc_asg_p0,rmc_asg_p1,rmc_asg_p2, };
static const size_t rmc_asg_seq[4] = {
    0,1,0,2,
};
/* One issued schedule, in order; the first non-zero program result stops it. */
RMC_API int rmc_assign(ModelInstance* m, size_t first, size_t count) {
    for (size_t k = first; k < first + count; ++k) { int result = rmc_asg_fn[rmc_asg_seq[k]](m); if (result != 0) return result; }
    return 0;
}
