"""proprio: collision information from the joint torque sensors of a robot arm.

The C++ library's Python face (pybind11). Load a robot and a recording, run the monitor over
it, localize its events::

    import proprio
    rec = proprio.Recording.load("recordings/mixed")
    result = proprio.detect(rec)             # as `proprio detect`
    for e in result.events:
        print(e.t_start, e.link)
    loc = proprio.localize(rec)              # as `proprio localize`

Arrays are NumPy float64; a recording's t, q, dq, tau are views of its samples (no copy).
Errors from the library (a file, an option, a model) raise proprio.Error with its message;
wrong array shapes raise ValueError. docs/guide/python.md has the whole interface.
"""

import sys as _sys

# What the module was built for: NumPy and this Python's ABI. Said here, before the extension
# loads, so that a wrong interpreter gets the way out instead of "No module named ...".
_BUILT_FOR = "@PROPRIO_PYTHON@"
_BUILT_VERSION = "@PROPRIO_PYTHON_VERSION@"
_HOW = (
    "Run it with " + _BUILT_FOR + ", or build proprio for this interpreter: "
    "cmake -S <proprio> -B build -DPROPRIO_PYTHON=" + _sys.executable + " && "
    "cmake --build build && bash <proprio>/scripts/install-python.sh " + _sys.executable
)
if "%d.%d" % _sys.version_info[:2] != _BUILT_VERSION:
    raise ImportError(
        "proprio was built for Python " + _BUILT_VERSION + " (" + _BUILT_FOR + "), not Python "
        + "%d.%d" % _sys.version_info[:2] + " (" + _sys.executable + "). " + _HOW
    )
try:
    import numpy as _numpy  # noqa: F401
except ImportError as _missing:
    raise ImportError(
        "proprio needs NumPy, which " + _sys.executable + " cannot import (" + str(_missing)
        + "). Install it for this interpreter (Debian: apt-get install python3-numpy; a virtual "
        "environment made with --system-site-packages sees Debian's). " + _HOW
    ) from _missing

from ._core import (  # noqa: E402, F401
    Calibration,
    CollisionMonitor,
    CollisionPipeline,
    ContactEstimate,
    DetectionResult,
    Dynamics,
    Error,
    Event,
    EventLocalizer,
    EventLocalizerOptions,
    LearnedOptions,
    LearnedRun,
    LinkChoiceOptions,
    LocalizationResult,
    LocalizerOptions,
    MonitorOptions,
    MonitorOutput,
    PaperLocalizer,
    PaperLocalizerOptions,
    Reaction,
    ReactionCommand,
    ReactionOptions,
    Recording,
    RobotModel,
    SimulationOptions,
    Status,
    SurfaceLocalizer,
    SurfaceLocalizerOptions,
    TorqueNoiseOptions,
    check_model_fit,
    default_models_directory,
    detect,
    evaluate_detection,
    fit_calibration,
    localize,
    run_learned,
    scenario_names,
    simulate,
)

__version__ = "@PROJECT_VERSION@"
