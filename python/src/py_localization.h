// What the localization bindings share with the others: an estimate as Python holds it.
#pragma once

#include "proprio/localization/localization.h"

namespace proprio::python {

/// An estimate with the robot's joint count (for link_probabilities); proprio.ContactEstimate.
struct PyEstimate {
  ContactEstimate e;
  int dof = 0;
};

}  // namespace proprio::python
