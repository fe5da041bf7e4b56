"""Physics of the energy-fed suspension: plain numpy/scipy, no ROS."""
