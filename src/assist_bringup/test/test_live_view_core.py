"""The live view's bookkeeping (served topics, readers, reader QoS) and its printed recipe."""
from urllib.parse import parse_qs, urlparse

from assist_bringup.live_view.channel_book import (ChannelBook, TopicFilter, hidden, readers_to_change,
                                                   reads_latched)
from assist_bringup.live_view.recipe import banner, served_url, web_app_url, ws_url

POSE = 'geometry_msgs/msg/PoseStamped'
MARKERS = 'visualization_msgs/msg/MarkerArray'


def test_filter_takes_every_visible_topic_or_exactly_the_patterns():
    every = TopicFilter()
    assert every('/human/markers') and every('/joint_states')
    assert not every('/_hidden/x') and hidden('/a/_b')
    some = TopicFilter(['/human/*', '/joint_states'])
    assert some('/human/truth/head/pose') and some('/joint_states')
    assert not some('/joint_states_extra') and not some('/assist/markers')
    assert TopicFilter(['/_hidden/x'])('/_hidden/x')   # named explicitly: served


def test_book_adds_new_topics_once_and_only_selected_ones():
    book = ChannelBook(TopicFilter(['/human/*']))
    ch = book.update({'/human/markers': MARKERS, '/joint_states': 'sensor_msgs/msg/JointState'})
    assert ch.added == (('/human/markers', MARKERS),) and ch.removed == ()
    assert not book.update({'/human/markers': MARKERS})
    ch = book.update({'/human/markers': MARKERS, '/human/truth/head/pose': POSE})
    assert ch.added == (('/human/truth/head/pose', POSE),)


def test_book_withdraws_a_topic_after_two_rounds_without_publisher():
    book = ChannelBook()
    book.update({'/a': POSE, '/b': POSE})
    assert not book.update({'/b': POSE})            # one miss: kept
    assert '/a' in book.served
    assert not book.update({'/a': POSE, '/b': POSE})  # back: the miss is forgotten
    book.update({'/b': POSE})
    ch = book.update({'/b': POSE})
    assert ch.removed == ('/a',) and set(book.served) == {'/b'}


def test_book_readvertises_on_type_change_and_remembers_refusals():
    book = ChannelBook()
    book.update({'/a': POSE})
    ch = book.update({'/a': MARKERS})
    assert ch.removed == ('/a',) and ch.added == (('/a', MARKERS),)
    book.refuse('/a', 'no definition')
    assert '/a' not in book.served
    assert not book.update({'/a': MARKERS})          # refused while the type stays
    assert book.update({'/a': POSE}).added == (('/a', POSE),)


def test_readers_follow_client_subscriptions():
    assert readers_to_change([], []) == ([], [])
    assert readers_to_change(['/a', '/b'], ['/b', '/c']) == (['/a'], ['/c'])


def test_latched_only_when_every_publisher_is_reliable_and_transient_local():
    assert reads_latched([(True, True)])
    assert reads_latched([(True, True), (True, True)])
    assert not reads_latched([(True, True), (True, False)])
    assert not reads_latched([(False, True)])
    assert not reads_latched([])


def test_banner_names_the_url_and_the_web_app():
    url = ws_url('127.0.0.1', 8765)
    assert url == 'ws://127.0.0.1:8765'
    text = banner(url, 7, 'LOCALHOST', 30.0, layout=None)
    assert served_url(text.splitlines()[0]) == url
    assert 'ROS_DOMAIN_ID=7' in text and 'Open connection' in text
    q = parse_qs(urlparse(web_app_url(url)).query)
    assert q == {'ds': ['foxglove-websocket'], 'ds.url': [url]}
    assert served_url('something else') is None
    assert not ws_url('0.0.0.0', 1).startswith('ws://0.0.0.0')
