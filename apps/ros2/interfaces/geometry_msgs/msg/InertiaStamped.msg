# An Inertia with a time stamp and reference frame.

std_msgs/Header header
Inertia inertia
