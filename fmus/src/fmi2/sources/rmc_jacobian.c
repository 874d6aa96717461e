
#include "model.h"
/* Forward-Jacobian programs of the projection blocks. */
typedef int RmcJacobianUnit;

