"""The navigation runtime: cascade planning, path following, missions, site state."""
