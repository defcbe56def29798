# One collision event of ../shared/DATASET.md section 2, as proprio's node publishes it on
# ~events: once when it starts, on each update while it lasts, once when it ends.
# Fields that DATASET.md allows to be null carry a has_* flag or an empty string.
uint8 STARTED = 0
uint8 UPDATED = 1
uint8 ENDED = 2

std_msgs/Header header        # stamp: the input sample that produced this message; frame: the base
uint8 phase                   # STARTED, UPDATED or ENDED
uint32 id                     # 1, 2, ... in order of detection since the node (re)started
float64 t_start               # first sample over threshold, s (input time)
float64 t_detect              # when it was announced, s
bool has_t_end
float64 t_end                 # first sample of the release that ended it, s (has_t_end)
uint8 link                    # 1..n, 0 = unknown
bool has_point
geometry_msgs/Point point     # contact point, base frame, m (has_point)
bool has_force
geometry_msgs/Vector3 force   # force on the robot at the point, base frame, N (has_force)
bool has_s
float64 s                     # position on the skeleton, [0, 1] (has_s)
string hardness               # "hard", "soft" or "" (unknown)
string hardness_from          # what gave the hardness: "model" (the learned models) or "rise" (its rise, under 40 ms: hard); "" without one
string motion                 # "static", "dynamic" or ""
string intent                 # "accidental", "intended" or ""
string duration               # "single", "continuous" or "" (ongoing and not yet continuous)
string method                 # what produced the event, e.g. "threshold+surface"
float64 peak_ratio            # max over joints and time of |tau_ext_i| / th_i
float64[] peak_tau_ext        # per joint, the signed tau_ext of largest magnitude, N m
bool ambiguous                # the localizer found other points that fit about as well
float64 residual              # localizer residual |tau - J^T F| / |tau|
float64 t_peak                # when point and force hold, s (input time; has_point): the arm moves during a contact
float64[] link_probabilities  # per link 1..n, the localizer's probability (has_point; empty for the paper method)
uint8[] link_set              # the smallest set of links holding 0.9 of link_probabilities, most probable first (empty without them)
bool has_point_sd
float64 point_sd              # RMS spread of the point's posterior over the links, m (has_point_sd: the surface method's posterior mean)
bool has_rise
float64 rise                  # 10-90 % rise of its torque, the observer's lag removed, s (has_rise; 0.2 s after t_start)
string json                   # the same event as a JSON Lines object (DATASET.md section 2)
