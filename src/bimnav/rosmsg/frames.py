"""The REP 105 frame names bimnav publishes in and reads: ``map`` → ``odom`` → ``base_link``.

``map`` is the building's plan (world coordinates), ``odom`` where the wheels began, ``base_link`` the
robot. ROS 2 has no tf_prefix: a second robot's frames are renamed where they are published.
"""

MAP_FRAME = "map"
ODOM_FRAME = "odom"
BASE_LINK_FRAME = "base_link"
