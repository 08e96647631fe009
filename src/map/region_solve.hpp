#pragma once
// The solves are declared in the public header (register/ uses them too).
#include "gcmap/map/region_solve.hpp"
