"""Topic names of the graph (README "Topic graph"); the robot's are the UR driver's."""
START = '/assist/start'
STOP = '/assist/stop'
REPLAN_FROM = '/assist/replan_from'
EE_TARGET = '/assist/ee_target'
EE_TWIST = '/assist/ee_twist'
HAND_ESTIMATE = '/assist/hand_estimate'
ASSIST_MARKERS = '/assist/markers'
DIAGNOSTICS = '/diagnostics'
JOINT_STATES = '/joint_states'
JOINT_COMMANDS = '/forward_position_controller/commands'
SPEED_SCALING = '/speed_scaling_state_broadcaster/speed_scaling'
PROGRAM_RUNNING = '/io_and_status_controller/robot_program_running'
ROBOT_DESCRIPTION = '/robot_description'
ROBOT_MARKERS = '/robot/markers'
ROBOT_CLEARANCE = '/robot/clearance'
HUMAN_MARKERS = '/human/markers'
GLASS_FORCE = '/glass/force_command'
GLASS_JOINT_STATES = '/glass/joint_states'


def measured(part: str, kind: str = 'pose') -> str:
    """``/human/measured/<part>/<kind>`` (kind: pose, twist, path)."""
    return f'/human/measured/{part}/{kind}'


def truth(part: str, kind: str = 'pose') -> str:
    """``/human/truth/<part>/<kind>``: the simulated person's ground truth (metrics only)."""
    return f'/human/truth/{part}/{kind}'
