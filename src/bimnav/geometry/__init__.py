"""Value types shared by every layer: poses and 2D polygons (shapely) in metres."""

from bimnav.geometry.polygons import as_polygon, polygon_parts, polygon_to_coords, union_footprints
from bimnav.geometry.pose import Pose2D, quaternion_yaw, yaw_quaternion

__all__ = ["Pose2D", "as_polygon", "polygon_parts", "polygon_to_coords", "quaternion_yaw", "union_footprints",
           "yaw_quaternion"]
