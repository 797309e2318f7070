"""Every arm model says its controller generation, and the control rate follows it unless a
number is given."""
import pytest
from pydantic import ValidationError

from assist_common.params.base import RobotPlacement
from assist_common.params.registry import load_scenario
from assist_common.ur_models import DRIVER_RATE_HZ, GENERATIONS, driver_rate_hz, generation


def _robot(**change):
    r = load_scenario('feeding', 'two_hands').params.robot.model_dump()
    r.update(change)
    return r


def test_every_model_the_schema_offers_has_a_generation():
    for model in GENERATIONS:
        RobotPlacement(**_robot(model=model))                      # the schema takes it
        assert generation(model) in DRIVER_RATE_HZ
    assert driver_rate_hz('ur5') == 125.0 and driver_rate_hz('ur10') == 125.0
    assert driver_rate_hz('ur5e') == 500.0
    with pytest.raises(ValueError, match='ur7'):
        generation('ur7')


@pytest.mark.parametrize('model, rate', [('ur5', 125.0), ('ur10', 125.0), ('ur5e', 500.0)])
def test_the_rate_follows_the_model_unless_given(model, rate):
    r = _robot(model=model)
    r.pop('control_rate_hz')
    assert RobotPlacement(**r).control_rate_hz == rate               # left out
    assert RobotPlacement(**_robot(model=model, control_rate_hz=None)).control_rate_hz == rate
    assert RobotPlacement(**_robot(model=model, control_rate_hz=250.0)).control_rate_hz == 250.0


def test_a_rate_out_of_range_is_still_refused_by_name():
    with pytest.raises(ValidationError, match='control_rate_hz'):
        RobotPlacement(**_robot(control_rate_hz=-5.0))
    with pytest.raises(ValidationError, match='model'):
        RobotPlacement(**_robot(model='ur7', control_rate_hz=None))
