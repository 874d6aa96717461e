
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
    m->y[3] = r[7];    if (!isfinite(m->y[3])) return 1;
    return 0;
}
static int rmc_asg_p1(ModelInstance* m) {
    double r[29]; (void)r;
    r[1] = m->p[33];
    r[2] = m->p[23];
    r[3] = fmax(r[1], r[2]);
    r[4] = m->p[24];
    r[5] = fmin(r[3], r[4]);
    m->y[5] = r[5];    if (!isfinite(m->y[5])) return 1;
    r[7] = m->p[16];
    r[8] = m->y[2];
    r[9] = m->p[14];
    r[10] = pow(r[8], r[9]);
    r[11] = (r[7] * r[10]);
    r[12] = m->y[3];
    r[13] = m->p[15];
    r[14] = pow(r[12], r[13]);
    r[15] = (r[11] * r[14]);
    r[16] = m->p[17];
    r[17] = m->y[0];
    r[18] = m->p[19];
    r[19] = (r[17] - r[18]);
    r[20] = (r[16] * r[19]);
    r[21] = m->p[20];
    r[23] = (r[21] * r[17]);
    r[25] = (r[23] * r[18]);
    r[26] = (r[20] / r[25]);
    r[27] = exp(r[26]);
    r[28] = (r[15] * r[27]);
    m->y[4] = r[28];    if (!isfinite(m->y[4])) return 1;
    return 0;
}
typedef int (*RmcAssign)(ModelInstance* m);
static const RmcAssign rmc_asg_fn[2] = { rmc_asg_p0,rmc_asg_p1, };
static const size_t rmc_asg_seq[4] = {
    0,1,0,1,
};
/* One issued schedule, in order; the first non-zero program result stops it. */
RMC_API int rmc_assign(ModelInstance* m, size_t first, size_t count) {
    for (size_t k = first; k < first + count; ++k) { int result = rmc_asg_fn[rmc_asg_seq[k]](m); if (result != 0) return result; }
    return 0;
}
