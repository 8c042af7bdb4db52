"""UWB asset localization by inverted trilateration from the robot's own poses."""
