"""param_ranges.declare on a real rclpy node (in this process, its own context)."""
import math

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from assist_common.param_ranges import ParameterRefused, declare, descriptor


@pytest.fixture
def make_node(ros_domain):
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    nodes = []

    def make(**overrides):
        n = Node('range_test', context=ctx,
                 parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
        nodes.append(n)
        return n
    yield make
    for n in nodes:
        n.destroy_node()
    rclpy.shutdown(context=ctx)


def _refused(node, *args, **kw) -> str:
    with pytest.raises(ParameterRefused) as ei:
        declare(node, *args, **kw)
    text = str(ei.value)
    assert '\n' not in text
    assert ei.value.text == text
    return text


def test_default_when_not_given(make_node):
    n = make_node()
    assert declare(n, 'rate_hz', 500.0, 1.0, 2000.0, 'publish rate') == 500.0
    assert n.get_parameter('rate_hz').value == 500.0


def test_given_value_in_range(make_node):
    assert declare(make_node(rate_hz=250.0), 'rate_hz', 500.0, 1.0, 2000.0) == 250.0


def test_bounds_are_inclusive(make_node):
    n = make_node(a=1.0, b=2000.0)
    assert declare(n, 'a', 500.0, 1.0, 2000.0) == 1.0
    assert declare(n, 'b', 500.0, 1.0, 2000.0) == 2000.0


@pytest.mark.parametrize('given', [0.0, -1.0, 2000.5, 1e9])
def test_float_out_of_range(make_node, given):
    text = _refused(make_node(rate_hz=given), 'rate_hz', 500.0, 1.0, 2000.0)
    assert 'parameter rate_hz' in text and '[1.0, 2000.0]' in text and 'range' in text
    assert repr(given) in text and '[range_test]' in text


def test_int_out_of_range(make_node):
    text = _refused(make_node(qos_depth=0), 'qos_depth', 1000, 1, 100000)
    assert 'parameter qos_depth' in text and 'expected int in [1, 100000]' in text


@pytest.mark.parametrize('given', ['fast', True, [1.0, 2.0]])
def test_wrong_type_for_a_float(make_node, given):
    text = _refused(make_node(gain=given), 'gain', 20.0, 0.1, 200.0)
    assert 'parameter gain' in text and '(type)' in text and 'expected float in [0.1, 200.0]' in text


def test_float_for_an_int_is_refused(make_node):
    text = _refused(make_node(n=2.5), 'n', 3, 1, 10)
    assert 'parameter n' in text and '(type)' in text and 'expected int in [1, 10]' in text


@pytest.mark.parametrize('given', [math.nan, math.inf, -math.inf])
def test_non_finite_with_a_range(make_node, given):
    text = _refused(make_node(kf_r=given), 'kf_r', 1.0, 0.0, 1e6)
    assert 'parameter kf_r' in text and '[0.0, 1000000.0]' in text


@pytest.mark.parametrize('given', [math.nan, math.inf])
def test_non_finite_without_a_range(make_node, given):
    text = _refused(make_node(x=given), 'x', 1.0)
    assert 'parameter x' in text and 'not finite' in text and '[-inf, inf]' in text


def test_open_upper_bound_text(make_node):
    text = _refused(make_node(t=-0.5), 't', 1.0, 0.0, None)
    assert 'parameter t' in text and '[0.0, inf]' in text


def test_int_given_for_a_float_is_accepted_as_float(make_node):
    n = make_node(rate_hz=100)
    v = declare(n, 'rate_hz', 500.0, 1.0, 2000.0)
    assert v == 100.0 and isinstance(v, float)
    assert n.get_parameter('rate_hz').type_ == Parameter.Type.DOUBLE


def test_int_given_for_a_float_is_still_range_checked(make_node):
    text = _refused(make_node(rate_hz=0), 'rate_hz', 500.0, 1.0, 2000.0)
    assert 'parameter rate_hz' in text and '[1.0, 2000.0]' in text


def test_descriptor_carries_range_and_is_read_only(make_node):
    n = make_node()
    declare(n, 'rate_hz', 500.0, 1.0, 2000.0, 'publish rate')
    declare(n, 'depth', 10, 1, 100)
    d = n.describe_parameter('rate_hz')
    assert d.read_only and d.description == 'publish rate'
    assert (d.floating_point_range[0].from_value, d.floating_point_range[0].to_value) == (1.0, 2000.0)
    di = n.describe_parameter('depth')
    assert (di.integer_range[0].from_value, di.integer_range[0].to_value) == (1, 100)
    result = n.set_parameters([Parameter('rate_hz', value=10.0)])[0]
    assert not result.successful          # read-only at run time
    assert n.get_parameter('rate_hz').value == 500.0


def test_writable_when_asked(make_node):
    n = make_node()
    declare(n, 'gain', 20.0, 0.1, 200.0, read_only=False)
    assert n.set_parameters([Parameter('gain', value=30.0)])[0].successful
    assert not n.set_parameters([Parameter('gain', value=300.0)])[0].successful


def test_other_types_pass_through(make_node):
    n = make_node(compression='lz4', loop=True)
    assert declare(n, 'compression', 'zstd') == 'lz4'
    assert declare(n, 'loop', False) is True


def test_bool_default_gets_no_integer_range():
    d = descriptor(False, 0, 1)
    assert not d.integer_range and not d.floating_point_range


def test_refusal_is_a_system_exit():
    assert issubclass(ParameterRefused, SystemExit)
