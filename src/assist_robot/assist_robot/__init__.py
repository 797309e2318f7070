"""UR arm models, Pinocchio inverse kinematics and a mock UR driver."""
