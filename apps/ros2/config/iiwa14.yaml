# proprio_ros2 parameters for the KUKA LBR iiwa 14 R820 (lbr_fri_ros2_stack's topics):
#   proprio_ros2 --ros-args --params-file iiwa14.yaml [-p name:=value] [-r from:=to]
# The keys and their meaning are the ROS 1 node's (apps/ros/config/iiwa14.yaml).
/**:
  ros__parameters:
    robot: iiwa14                  # built-in model name, or a path to a URDF/MJCF file
    # robot_description_topic: /robot_description   # a std_msgs/String URDF (transient local): wins over robot
    robot_description_timeout: 10.0
    joint_states_topic: joint_states     # relative: in the node's namespace
    external_torque_topic: ""      # a JointState whose effort is the robot's own estimate; "" = none
    frame_id: lbr_link_0           # the model's base frame, for point, wrench and marker
    estimator: momentum            # momentum | direct | robot
    calibration: ""                # a model-error calibration file (proprio calibrate); "" = none
    release_ratio: 0.7
    collision_ratio: 1.0
    reaction: none                 # none | stop | reflex | compliance | admittance: publish ~/reaction
    min_duration: 0.01
    announce_evidence: 0.001
    release_hold: 0.15
    continuous_after: 1.0
    localizer: surface             # surface | paper | track | none
    localize_period: 0.05
    localize_average: 0.02
    min_joint_noise: 0.05
    learned_models: default        # "default": the robot's shipped set; a directory; "none"
    class_horizon: 0.2
    gap_reset: 0.2
    external_max_age: 0.05
    queue_size: 1000
    marker_scale: 0.005
