// The parts of the Python module proprio._core, one function per header group.
#pragma once

#include <pybind11/pybind11.h>

namespace proprio::python {

void bindModel(pybind11::module_& m);
void bindRecording(pybind11::module_& m);
void bindDetection(pybind11::module_& m);
void bindLocalization(pybind11::module_& m);
void bindSimulation(pybind11::module_& m);
void bindLearned(pybind11::module_& m);
void bindReaction(pybind11::module_& m);
void bindPipeline(pybind11::module_& m);

}  // namespace proprio::python
