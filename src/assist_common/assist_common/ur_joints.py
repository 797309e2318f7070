"""The Universal Robots arm's joint names, in the order of the driver's commands."""
JOINT_NAMES: tuple[str, ...] = ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
                                'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint')
