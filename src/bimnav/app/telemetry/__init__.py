"""What the app shows and records of a drive for ROS tools: the MCAP mission log (:mod:`.mcap_log`),
Foxglove live (:mod:`.foxglove_live`) and the digital twin as a ROS 2 robot (:mod:`.ros2_twin`)."""
