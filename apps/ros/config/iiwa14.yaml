# proprio_node parameters for the KUKA LBR iiwa 14 R820 (iiwa_stack's topics).
robot: iiwa14                      # built-in model name, or a path to a URDF/MJCF file
# robot_description_param: /robot_description   # a parameter holding a URDF's text: wins over robot
joint_states_topic: /iiwa/joint_states
external_torque_topic: ""          # a JointState whose effort is the robot's own estimate; "" = none
# joint_names: [iiwa_joint_1, iiwa_joint_2, iiwa_joint_3, iiwa_joint_4, iiwa_joint_5, iiwa_joint_6, iiwa_joint_7]
frame_id: iiwa_link_0              # the model's base frame, for point, wrench and marker
estimator: momentum                # momentum | direct | robot
calibration: ""                    # a model-error calibration file (proprio calibrate); "" = none
# thresholds: [2.5, 2.5, 2.0, 2.0, 1.0, 1.0, 1.0]   # N m; default: the model's (models/iiwa14/robot.json)
release_ratio: 0.7
collision_ratio: 1.0               # two levels above 1: a contact becomes a collision at this x threshold
# collision_thresholds: [...]      # N m per joint, instead of collision_ratio
reaction: none                     # none | stop | reflex | compliance | admittance: publish ~reaction
# reaction_policy: ["intent=intended:none"]   # rules MATCH:STRATEGY on the learned classes
min_duration: 0.01                 # s over threshold before an event is announced
announce_evidence: 0.001           # s: or sooner, once the integral of (ratio - 1) reaches this
release_hold: 0.15                 # s below release before it ends
continuous_after: 1.0              # s: longer events are "continuous"
localizer: surface                 # surface | paper | track | none
localize_period: 0.05              # s between estimates while a contact lasts
localize_average: 0.02             # s: the final estimate from the mean tau_ext this close to the peak
min_joint_noise: 0.05              # N*m: floor under the tau_ext noise the node measures
learned_models: default            # "default": the robot's shipped set (models/<robot>/learned), if any;
                                   # a directory from proprio train; "none"
class_horizon: 0.2                 # s after an event's start its classes are decided
gap_reset: 0.2                     # s: a longer gap restarts estimator and detector
external_max_age: 0.05             # s
queue_size: 1000
marker_scale: 0.005                # m of arrow per N
