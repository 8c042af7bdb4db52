"""The app's services: the library calls that the CLI and the operator server share (the digital twin and
its missions, the robot backends, the user study's analysis, locating UWB assets and reading their logs)."""
