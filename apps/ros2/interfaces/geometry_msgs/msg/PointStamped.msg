# This represents a Point with reference coordinate frame and timestamp

std_msgs/Header header
Point point
