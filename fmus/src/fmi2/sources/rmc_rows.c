
#include "model.h"
/* Residual-row programs of the projection blocks. */
typedef int RmcRowsUnit;

