
#include "model.h"
/* Target isolators and causal runs of the projection blocks. */
typedef int RmcIsolatorsUnit;


static int rmc_iso_p0(ModelInstance* m, double* o) {
    double r[8]; (void)r; (void)m; (void)o;
    r[0] = m->y[3];
    r[1] = m->p[25];
    r[2] = 60000.0;
    r[3] = (r[1] / r[2]);
    r[4] = m->p[23];
    r[5] = fmax(r[3], r[4]);
    r[6] = m->p[24];
    r[7] = fmin(r[5], r[6]);
    o[0] = r[7];
    return 0;
}

static int rmc_iso_p1(ModelInstance* m, double* o) {
    double r[8]; (void)r; (void)m; (void)o;
    r[0] = m->y[4];
    r[1] = m->p[13];
    r[2] = m->p[11];
    r[3] = (r[1] * r[2]);
    r[4] = m->p[10];
    r[5] = m->p[11];
    r[6] = (r[4] + r[5]);
    r[7] = (r[3] / r[6]);
    o[0] = r[7];
    return 0;
}

static int rmc_iso_p2(ModelInstance* m, double* o) {
    double r[23]; (void)r; (void)m; (void)o;
    r[0] = m->y[5];
    r[1] = m->p[16];
    r[2] = m->y[2];
    r[3] = m->p[14];
    r[4] = pow(r[2], r[3]);
    r[5] = (r[1] * r[4]);
    r[6] = m->y[4];
    r[7] = m->p[15];
    r[8] = pow(r[6], r[7]);
    r[9] = (r[5] * r[8]);
    r[10] = m->p[17];
    r[11] = m->y[0];
    r[12] = m->p[19];
    r[13] = (r[11] - r[12]);
    r[14] = (r[10] * r[13]);
    r[15] = m->p[20];
    r[16] = m->y[0];
    r[17] = (r[15] * r[16]);
    r[18] = m->p[19];
    r[19] = (r[17] * r[18]);
    r[20] = (r[14] / r[19]);
    r[21] = exp(r[20]);
    r[22] = (r[9] * r[21]);
    o[0] = r[22];
    return 0;
}

static int rmc_iso_p3(ModelInstance* m, double* o) {
    double r[4]; (void)r; (void)m; (void)o;
    r[0] = m->y[6];
    r[1] = m->y[0];
    r[2] = 273.15;
    r[3] = (r[1] - r[2]);
    o[0] = r[3];
    return 0;
}

static int rmc_iso_p4(ModelInstance* m, double* o) {
    double r[4]; (void)r; (void)m; (void)o;
    r[0] = m->y[7];
    r[1] = m->y[1];
    r[2] = 273.15;
    r[3] = (r[1] - r[2]);
    o[0] = r[3];
    return 0;
}

static int rmc_iso_p5(ModelInstance* m, double* o) {
    double r[4]; (void)r; (void)m; (void)o;
    r[0] = m->y[8];
    r[1] = m->y[3];
    r[2] = 60000.0;
    r[3] = (r[1] * r[2]);
    o[0] = r[3];
    return 0;
}
RMC_API const RmcProgram rmc_iso_fn[6] = { rmc_iso_p0,rmc_iso_p1,rmc_iso_p2,rmc_iso_p3,rmc_iso_p4,rmc_iso_p5, };
RMC_API const size_t rmc_iso_group[6] = { 0,1,2,3,4,5, };
RMC_API const size_t rmc_iso_slot[6] = { 0,0,0,0,0,0, };
