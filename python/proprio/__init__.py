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
wrong array shapes raise ValueError. docs/python.md has the whole interface.
"""

from ._core import (  # noqa: F401
    Calibration,
    CollisionMonitor,
    ContactEstimate,
    DetectionResult,
    Dynamics,
    Error,
    Event,
    EventLocalizer,
    EventLocalizerOptions,
    LearnedOptions,
    LearnedRun,
    LocalizationResult,
    LocalizerOptions,
    MonitorOptions,
    MonitorOutput,
    PaperLocalizer,
    Reaction,
    ReactionCommand,
    ReactionOptions,
    Recording,
    RobotModel,
    SimulationOptions,
    Status,
    SurfaceLocalizer,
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
