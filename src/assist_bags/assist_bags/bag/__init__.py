"""rosbag2-compatible MCAP bags: write (:mod:`.writer`), read (:mod:`.reader`),
``metadata.yaml`` (:mod:`.metadata`), ``ros2msg`` schema text (:mod:`.msgdefs`),
playback timing (:mod:`.schedule`), decoding to rclpy messages (:mod:`.decode`).

For metrics from a recorded run::

    from assist_bags.bag import decoded_messages
    msgs = decoded_messages('bags/feeding', ['/assist/ee_target'])   # {topic: [(t_s, msg)]}
"""
from .metadata import TopicInfo, qos_dict
from .reader import Bag, BagError, BagMessage, open_bag, raw_messages
from .background_writer import BackgroundWriter
from .writer import BagSummary, BagWriteError, BagWriter


def decoded_messages(path, topics=None):
    """See :func:`assist_bags.bag.decode.decoded_messages` (imports rclpy)."""
    from .decode import decoded_messages as _d
    return _d(path, topics)


__all__ = ['BackgroundWriter', 'Bag', 'BagError', 'BagMessage', 'BagSummary', 'BagWriteError', 'BagWriter',
           'TopicInfo', 'decoded_messages', 'open_bag', 'qos_dict', 'raw_messages']
