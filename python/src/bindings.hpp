// The parts of the module pkmlab._core (module.cpp puts them together).
#pragma once

#include <pybind11/pybind11.h>

namespace pkmlab::python {

void bind_machines(pybind11::module_& m);  // machines.cpp
void bind_runs(pybind11::module_& m);      // runs.cpp: simulate, table2, montecarlo, draw

}  // namespace pkmlab::python
