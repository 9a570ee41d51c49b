// The kernels' plant for the bindings: the pure header cpp/include/flexjoint/native_plant.hpp
// (NativePlant, IntegratorSettings) with pybind11's Eigen and STL casters.
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "native_plant.hpp"

namespace py = pybind11;
using namespace fj;
