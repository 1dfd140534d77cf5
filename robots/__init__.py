"""Robot specs, kinematics and sensor models."""
