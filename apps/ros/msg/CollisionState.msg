# proprio's node publishes one on ~state for every input sample it accepts.
std_msgs/Header header        # stamp: the input sample's
bool in_collision             # an announced event is ongoing
bool over_threshold           # this sample: some |tau_ext_i| > th_i
uint8 link                    # this sample: the most distal joint over its threshold, 0 if none
uint32 event_id               # the ongoing event's id, 0 if none
float64[] tau_ext             # external torque estimate, N m, model joint order (tau_ext = J^T F)
string status                 # "ok" or "warming_up"
float32 latency_us            # receive to publish of this message inside the node, us
