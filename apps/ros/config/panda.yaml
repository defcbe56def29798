# proprio_node parameters for the Franka Emika Panda (franka_ros's topics).
robot: panda
joint_states_topic: /franka_state_controller/joint_states
external_torque_topic: ""          # franka_ros publishes tau_ext_hat_filtered in FrankaState only
frame_id: panda_link0
estimator: momentum                # momentum | direct | robot (the hand is not in the model: calibrate, or use robot)
calibration: ""                    # a model-error calibration file (proprio calibrate); "" = none
# thresholds: default: the model's (models/panda/robot.json)
release_ratio: 0.7
collision_ratio: 1.0               # two levels above 1: a contact becomes a collision at this x threshold
# collision_thresholds: [...]      # N m per joint, instead of collision_ratio
reaction: none                     # none | stop | reflex | compliance | admittance: publish ~reaction
# reaction_policy: ["intent=intended:none"]   # rules MATCH:STRATEGY on the learned classes
min_duration: 0.01
announce_evidence: 0.001
release_hold: 0.15
continuous_after: 1.0
localizer: surface
localize_period: 0.05              # s between estimates while a contact lasts
localize_average: 0.02             # s: the final estimate from the mean tau_ext this close to the peak
min_joint_noise: 0.05              # N*m: floor under the tau_ext noise the node measures
learned_models: default            # "default": the robot's shipped set (models/<robot>/learned), if any;
                                   # a directory from proprio train; "none"
class_horizon: 0.2                 # s after an event's start its classes are decided
gap_reset: 0.2
external_max_age: 0.05
queue_size: 1000
marker_scale: 0.005
