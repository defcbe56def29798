// proprio._core: the library's Python face. proprio/__init__.py re-exports it.
#include "bindings.h"
#include "proprio/core/error.h"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "proprio: collision detection, isolation, localization and classification from the "
      "joint torque sensors of a robot arm (C++ library bindings).";
  // Every proprio::Error (a file, an option, a model the user gave) arrives as proprio.Error
  // with the library's message: the file, line, column and value where it has them.
  pybind11::register_exception<proprio::Error>(m, "Error", PyExc_RuntimeError);
  proprio::python::bindModel(m);
  proprio::python::bindRecording(m);
  proprio::python::bindDetection(m);
  proprio::python::bindLocalization(m);
  proprio::python::bindSimulation(m);
  proprio::python::bindLearned(m);
  proprio::python::bindReaction(m);
  proprio::python::bindPipeline(m);
}
