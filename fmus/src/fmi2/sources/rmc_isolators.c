
#include "model.h"
/* Target isolators and causal runs of the projection blocks. */
typedef int RmcIsolatorsUnit;

