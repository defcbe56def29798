# proprio's node publishes one on ~reaction for every input sample it accepts when the parameter
# ~reaction names a strategy (docs/design/reaction.md): the joint command to send instead of the
# controller's own, blended: blend * this + (1 - blend) * the controller's.
std_msgs/Header header        # stamp: the input sample's
string strategy               # the reaction on now (or last): stop, reflex, compliance, admittance
string state                  # idle, reacting, holding, recovering
string mode                   # nominal (send your own command), hold (joint impedance around
                              # position/velocity with gravity compensation) or torque (gravity
                              # compensation + effort - damping * q')
float64 blend                 # weight of this command against the controller's, 0..1
float64[] position            # hold: reference, rad (model joint order)
float64[] velocity            # hold: reference, rad/s
float64[] effort              # torque: on top of gravity compensation, N m
float64[] damping             # torque: N m s/rad
float64 t_start               # when the current reaction began, s (input time)
uint32 event_id               # the monitor's event it answers, 0 if none
float32 latency_us            # receive to publish of this message inside the node, us
