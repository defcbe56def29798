# An accel with reference coordinate frame and timestamp
std_msgs/Header header
Accel accel
