"""The 2D digital twin built from a Building: robot, lidar, odometry, IMU, UWB radio."""
