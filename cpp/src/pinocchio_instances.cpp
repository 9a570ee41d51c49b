// flexjoint core (library flexjoint_core): the one definition of each Pinocchio instance that
// the kernels share (the list and why: include/flexjoint/pinocchio_instances.hpp).
#define FJ_PINOCCHIO_INSTANCES_HERE
#include "system.hpp"

FJ_PINOCCHIO_INSTANCES()
