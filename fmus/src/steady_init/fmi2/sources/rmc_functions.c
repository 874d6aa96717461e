
#include "model.h"
/* Pure functions and their directional derivatives. */
typedef int RmcFunctionsUnit;



